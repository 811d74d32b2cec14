# Inspect a part on a turntable without stopping it: the table turns at 12°/s about the
# vertical through its centre, and the station frame is fixed to the table top. The camera
# (TCP 0.1 m past the flange) looks down at a feature, stays on it while the table turns
# (`hold`), then scans a straight 80 mm line across the part in the table's frame, so
# relative to the base it moves along an arc while the part turns under it.
robot: ../robots/panda.urdf
tool: {link: panda_link8, offset: {xyz: [0, 0, 0.1034], rpy: [0, 0, -45deg]}}
station:
  pose: {xyz: [0.5, 0.0, 0.1], rpy: [0, 0, 0]}  # the table top at t = 0
  turntable: {axis: [0, 0, 1], rate: 12deg/s}   # about the vertical through its centre
start: {joints: [0, -45deg, 0, -135deg, 0, 90deg, 45deg]}
controller: {rate: 1000}
limits: {velocity_scale: 0.5}
defaults: {scheme: quintic}
waypoints:
  - name: above_feature  # joint space: over the feature as it is at t = 2 s
    pose: {xyz: [0.05, 0.0, 0.25], rpy: [180deg, 0, 0]}
    duration: 2.0
  - name: look  # the camera stays over the feature while the table turns 12°
    hold: 1.0
  - name: scan_start
    pose: {xyz: [0.05, -0.04, 0.20], rpy: [180deg, 0, 0]}
    duration: 1.0
    space: cartesian
  - name: scan_end
    pose: {xyz: [0.05, 0.04, 0.20], rpy: [180deg, 0, 0]}
    duration: 2.0
    space: cartesian
  - name: away
    joints: [0, -45deg, 0, -135deg, 0, 90deg, 45deg]
    duration: 2.0
