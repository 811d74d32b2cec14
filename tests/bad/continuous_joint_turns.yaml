# expect: 5:23: error: joint 'spin': 350 rad is more than a turn; did you mean 350deg?
# schema: valid
robot: ../data/gripper.urdf
tool: {link: tcp}
start: {joints: [0.1, 350, 0]}
waypoints:
  - {joints: [100mm, 10deg, 10mm], duration: 1}
