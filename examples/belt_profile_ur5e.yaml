# The pick of conveyor_pick_ur5e.yaml on a belt whose speed is not constant: it speeds up
# from 0.1 to 0.25 m/s over 8 s. profiles/belt_speedup.csv samples the part's pose in the
# base frame every 0.1 s (t, x, y, z in s and m, orientation as a quaternion); trajc
# interpolates it with a C² spline and tracks it with the same program.
robot: ../robots/ur5e.urdf
tool: {link: flange, offset: {xyz: [0, 0, 150mm], rpy: [0, 0, 0]}}
station: {profile: profiles/belt_speedup.csv}  # its t = 0 is the program's ('time' shifts it)
start: {joints: [0, -150deg, 70deg, -10deg, -90deg, 0]}
controller: {rate: 500}
limits: {velocity_scale: 0.5}
defaults: {scheme: quintic}
waypoints:
  - name: above_part
    pose: {xyz: [0, 0, 0.15], rpy: [180deg, 0, 90deg]}
    duration: 2.0
  - name: approach
    pose: {xyz: [0, 0, 0.03], rpy: [180deg, 0, 90deg]}
    duration: 1.0
    space: cartesian
  - name: grasp
    hold: 0.5
  - name: lift
    pose: {xyz: [0, 0, 0.15], rpy: [180deg, 0, 90deg]}
    duration: 1.0
    space: cartesian
  - name: drop
    joints: [60deg, -150deg, 70deg, -10deg, -90deg, 0]
    duration: 2.0
