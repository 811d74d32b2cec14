# The Panda pick and place of pick_place_panda.yaml, jerk-limited throughout: every segment
# is a double-S (scheme scurve) under Franka's published velocity, acceleration and jerk
# limits (half the velocity limit), starting and ending every segment at rest with zero
# acceleration. The transfers give no duration: each takes the least one the limits allow
# (rounded up to whole periods), all joints on the straight joint-space line; the approach
# and retreat moves keep their durations and are straight Cartesian lines, the TCP timed by a
# double-S law; their joint paths are C² (quintic pieces from second-order IK), so the joints'
# jerk stays bounded too. `trajc check` reports every segment's seven phases and the limit
# each runs at.
robot: ../robots/panda.urdf
tool: {link: panda_link8, offset: {xyz: [0, 0, 0.1034], rpy: [0, 0, -45deg]}}
station: {pose: {xyz: [0.30, -0.25, 0.0], rpy: [0, 0, 0]}}
start: {pose: {xyz: [0.10, 0.25, 0.35], rpy: [180deg, 0, 0]}, seed: [0, -45deg, 0, -135deg, 0, 90deg, 45deg]}
controller: {rate: 1000}
limits: {velocity_scale: 0.5}  # a/j: Franka's, robots/panda.joint_limits.yaml beside the URDF
defaults: {scheme: scurve}
waypoints:
  - name: above_pick
    pose: {xyz: [0.10, 0.10, 0.20], rpy: [180deg, 0, 0]}
  - name: pick
    pose: {xyz: [0.10, 0.10, 0.05], rpy: [180deg, 0, 0]}
    duration: 1.0
    space: cartesian
  - name: lift
    pose: {xyz: [0.10, 0.10, 0.20], rpy: [180deg, 0, 0]}
    duration: 1.0
    space: cartesian
  - name: above_place
    pose: {xyz: [0.10, 0.45, 0.20], rpy: [180deg, 0, 90deg]}
  - name: place
    pose: {xyz: [0.10, 0.45, 0.05], rpy: [180deg, 0, 90deg]}
    duration: 1.0
    space: cartesian
  - name: retreat
    pose: {xyz: [0.10, 0.45, 0.20], rpy: [180deg, 0, 90deg]}
    duration: 1.0
    space: cartesian
