# Pick a part off a conveyor moving at 0.2 m/s along the base's +y axis, without stopping the
# belt. The station frame is the part: every pose below is relative to it, and a way-point
# reached at time t is at that pose relative to the part as it is at t. The approach and
# the lift are straight lines in the part's frame while it moves; `hold` keeps the gripper
# still on the part while it closes (the tool then moves at exactly the belt's velocity).
robot: ../robots/ur5e.urdf
tool: {link: flange, offset: {xyz: [0, 0, 150mm], rpy: [0, 0, 0]}}
station:
  pose: {xyz: [0.45, -0.55, 0.0], rpy: [0, 0, 0]}  # where the part is at t = 0
  conveyor: {direction: [0, 1, 0], speed: 200mm/s}
start: {joints: [0, -150deg, 70deg, -10deg, -90deg, 0]}
controller: {rate: 500}
limits: {velocity_scale: 0.5}
defaults: {scheme: quintic}
waypoints:
  - name: above_part  # joint space: reached at t = 2 s over the part's position then
    pose: {xyz: [0, 0, 0.15], rpy: [180deg, 0, 90deg]}
    duration: 2.0
  - name: approach
    pose: {xyz: [0, 0, 0.03], rpy: [180deg, 0, 90deg]}
    duration: 1.0
    space: cartesian
  - name: grasp  # the gripper closes while the tool tracks the part
    hold: 0.5
  - name: lift
    pose: {xyz: [0, 0, 0.15], rpy: [180deg, 0, 90deg]}
    duration: 1.0
    space: cartesian
  - name: drop  # a bin fixed beside the robot: joint values, not a pose on the belt
    joints: [60deg, -150deg, 70deg, -10deg, -90deg, 0]
    duration: 2.0
