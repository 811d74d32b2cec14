# The Panda, on the floor beside a table (top 0.50 m high, its front edge 0.40 m from the
# base), takes its gripper from above the table to a pose under it, pointing forward and
# 45° down at the floor under the top: the arm must go around the table's front edge.
# 'avoid: graph' (trajc.roadmap) finds the vias; the straight joint-space move would sweep
# the wrist through the top. `trajc check` lists the vias (joint values, TCP positions) and
# the curves JSON carries them ("vias"), so they can be frozen into the task.
robot: ../robots/panda.urdf
tool: {link: panda_link8, offset: {xyz: [0, 0, 0.1034], rpy: [0, 0, -45deg]}}
payload: {mass: 0.73, com: [0, 0, 0.05], shape: {box: {size: [0.07, 0.21, 0.095]}, pose: {xyz: [0, 0, 0.0475], rpy: [0, 0, -45deg]}}}
start: {pose: {xyz: [0.50, -0.30, 0.62], rpy: [180deg, 0, 0]}, seed: [-25deg, -10deg, 0, -100deg, 0, 90deg, 45deg]}
obstacles:
  - {name: floor, box: {size: [1.2, 1.6, 0.04]}, pose: {xyz: [0.80, 0, -0.02], rpy: [0, 0, 0]}}
  - {name: table_top, box: {size: [0.60, 1.00, 0.04]}, pose: {xyz: [0.70, 0, 0.48], rpy: [0, 0, 0]}}
  - {name: leg_1, box: {size: [0.04, 0.04, 0.46]}, pose: {xyz: [0.42, -0.48, 0.23], rpy: [0, 0, 0]}}
  - {name: leg_2, box: {size: [0.04, 0.04, 0.46]}, pose: {xyz: [0.42, 0.48, 0.23], rpy: [0, 0, 0]}}
  - {name: leg_3, box: {size: [0.04, 0.04, 0.46]}, pose: {xyz: [0.98, -0.48, 0.23], rpy: [0, 0, 0]}}
  - {name: leg_4, box: {size: [0.04, 0.04, 0.46]}, pose: {xyz: [0.98, 0.48, 0.23], rpy: [0, 0, 0]}}
collision: {margin: 10mm, self: on}
controller: {rate: 500}
limits: {velocity_scale: 0.5}
defaults: {scheme: spline}
waypoints:
  - name: under_table
    pose: {xyz: [0.55, 0, 0.22], rpy: [180deg, -45deg, 0]}
    seed: [0, 0.5, 0, -1.8, 0, 3.1, 45deg]
    duration: 6.0
    avoid: graph
