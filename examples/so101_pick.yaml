# A 5-DoF arm (SO-101) picking with a vertical tool axis: its wrist roll turns about the tool
# axis, so it can keep a tool axis only in the vertical plane through its base, and it meets a
# written axis only to the rounding of its URDF (1.5708 for π/2: ~4e-6 rad), hence the
# tolerances. The 10 cm descent is a straight Cartesian line.
robot: ../robots/so101.urdf
controller: {rate: 200}
ik: {position_tolerance: 1e-6 m, orientation_tolerance: 1e-5 rad}
start: {joints: [0, 0, 0, 0, 0]}
defaults: {scheme: quintic}
waypoints:
  - name: above_pick
    pose: {xyz: [0.20, 0.0, 0.05], tool_axis: [0, 0, -1]}
    duration: 2.0
  - name: pick
    pose: {xyz: [0.20, 0.0, -0.05], tool_axis: [0, 0, -1]}
    duration: 1.5
    space: cartesian
  - name: lift
    pose: {xyz: [0.20, 0.0, 0.05], tool_axis: [0, 0, -1]}
    duration: 1.5
    space: cartesian
