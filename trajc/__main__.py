from trajc.cli import main

main()
