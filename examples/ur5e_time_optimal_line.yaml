# A time-optimal Cartesian segment: the tool moves on a straight line while turning 90° about
# its axis (slerp), as fast as the joint velocity (50 %), acceleration and torque limits allow.
# The path is fixed in Cartesian space and mapped through IK; the timing along it is the
# shooting method's (see panda_time_optimal.yaml). The moves before and after are quintics.
robot: ../robots/ur5e.urdf
tool: {link: flange, offset: {xyz: [0, 0, 150mm], rpy: [0, 0, 0]}}
station: {pose: {xyz: [0.30, -0.25, 0.0], rpy: [0, 0, 0]}}
start: {pose: {xyz: [0.10, 0.25, 0.35], rpy: [180deg, 0, 0]}, seed: [0, -90deg, 90deg, -90deg, -90deg, 0]}
limits: {acceleration: 5, velocity_scale: 0.5}
waypoints:
  - name: above
    pose: {xyz: [0.10, 0.10, 0.20], rpy: [180deg, 0, 0]}
    duration: 1.5
    scheme: quintic
  - name: across  # no duration: as fast as the limits allow (a 'duration' would be a bound)
    pose: {xyz: [0.10, 0.45, 0.20], rpy: [180deg, 0, 90deg]}
    space: cartesian
    scheme: time-optimal
  - name: back
    pose: {xyz: [0.10, 0.10, 0.20], rpy: [180deg, 0, 0]}
    duration: 1.5
    scheme: quintic
