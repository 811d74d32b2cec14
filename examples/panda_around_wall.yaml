# The Panda reaches from one side of a wall to the other: 'avoid: graph' on the way-point
# asks trajc for the via points (a roadmap of the free joint space, trajc.roadmap); the
# straight joint-space move would sweep the hand through the wall. The vias are listed by
# `trajc check` and in the JSON ("vias") so they can be frozen into the task.
robot: ../robots/panda.urdf
tool: {link: panda_link8, offset: {xyz: [0, 0, 0.1034], rpy: [0, 0, -45deg]}}
payload: {mass: 0.73, com: [0, 0, 0.05], shape: {box: {size: [0.07, 0.21, 0.095]}, pose: {xyz: [0, 0, 0.0475], rpy: [0, 0, -45deg]}}}
start: {pose: {xyz: [0.45, -0.30, 0.20], rpy: [180deg, 0, 0]}, seed: [-30deg, 30deg, 0, -120deg, 0, 150deg, 45deg]}
obstacles:
  - {name: table, box: {size: [0.6, 1.2, 0.04]}, pose: {xyz: [0.50, 0, -0.02], rpy: [0, 0, 0]}}
  - {name: wall, box: {size: [0.40, 0.04, 0.45]}, pose: {xyz: [0.50, 0, 0.225], rpy: [0, 0, 0]}}
collision: {margin: 10mm, self: on}
controller: {rate: 500}
limits: {velocity_scale: 0.5}
defaults: {scheme: spline}
waypoints:
  - name: other_side
    pose: {xyz: [0.45, 0.30, 0.20], rpy: [180deg, 0, 0]}
    seed: [30deg, 30deg, 0, -120deg, 0, 150deg, 45deg]
    duration: 6.0
    retime: on
    avoid: graph
