# The Panda takes its gripper from above the table into the two cubbies of a shelf unit
# standing on the table (a base cabinet, two sides, a back, a middle board and a top: upper
# cubby z 0.79-1.06 m, lower 0.51-0.77 m, 0.40 m wide, 0.31 m deep), the gripper horizontal
# in them, and back above the table. 'avoid: graph' (trajc.roadmap) finds the vias of the
# moves to the upper cubby's mouth and from the lower cubby's back to the table, which the
# straight joint-space moves would sweep through the shelf; the moves in and out of a cubby
# are straight Cartesian lines. `trajc check` lists the vias (joint values, TCP positions)
# and the curves JSON carries them ("vias"), so they can be frozen into the task.
robot: ../robots/panda.urdf
tool: {link: panda_link8, offset: {xyz: [0, 0, 0.1034], rpy: [0, 0, -45deg]}}
payload: {mass: 0.73, com: [0, 0, 0.05], shape: {box: {size: [0.07, 0.21, 0.095]}, pose: {xyz: [0, 0, 0.0475], rpy: [0, 0, -45deg]}}}
start: {pose: {xyz: [0.35, -0.45, 0.25], rpy: [180deg, 0, 0]}, seed: [-50deg, 20deg, 0, -130deg, 0, 150deg, 45deg]}
obstacles:
  - {name: table, box: {size: [0.8, 1.2, 0.04]}, pose: {xyz: [0.60, 0, -0.02], rpy: [0, 0, 0]}}
  - {name: shelf_base, box: {size: [0.32, 0.44, 0.50]}, pose: {xyz: [0.66, 0, 0.25], rpy: [0, 0, 0]}}
  - {name: shelf_left, box: {size: [0.32, 0.02, 0.56]}, pose: {xyz: [0.66, -0.21, 0.78], rpy: [0, 0, 0]}}
  - {name: shelf_right, box: {size: [0.32, 0.02, 0.56]}, pose: {xyz: [0.66, 0.21, 0.78], rpy: [0, 0, 0]}}
  - {name: shelf_back, box: {size: [0.02, 0.44, 0.56]}, pose: {xyz: [0.81, 0, 0.78], rpy: [0, 0, 0]}}
  - {name: shelf_board, box: {size: [0.32, 0.44, 0.02]}, pose: {xyz: [0.66, 0, 0.78], rpy: [0, 0, 0]}}
  - {name: shelf_top, box: {size: [0.32, 0.44, 0.02]}, pose: {xyz: [0.66, 0, 1.07], rpy: [0, 0, 0]}}
collision: {margin: 10mm, self: on}
controller: {rate: 500}
limits: {velocity_scale: 0.5}
defaults: {scheme: spline}
waypoints:
  # the gripper horizontal, pointing into the shelf (+x), its fingers' plane vertical
  - name: before_upper
    pose: {xyz: [0.44, 0, 0.92], rpy: [180deg, -90deg, 0]}
    seed: [0, -0.3, 0, -1.6, 0, 2.9, 45deg]
    duration: 4.0
    avoid: graph
  - name: in_upper
    pose: {xyz: [0.66, 0, 0.92], rpy: [180deg, -90deg, 0]}
    duration: 3.0
    space: cartesian
    scheme: quintic
  - name: out_of_upper
    pose: {xyz: [0.44, 0, 0.92], rpy: [180deg, -90deg, 0]}
    duration: 3.0
    space: cartesian
    scheme: quintic
  - name: before_lower
    pose: {xyz: [0.42, 0, 0.64], rpy: [180deg, -90deg, 0]}
    duration: 3.0
  - name: in_lower
    pose: {xyz: [0.64, 0, 0.64], rpy: [180deg, -90deg, 0]}
    duration: 3.0
    space: cartesian
    scheme: quintic
  - name: out_of_lower
    pose: {xyz: [0.42, 0, 0.64], rpy: [180deg, -90deg, 0]}
    duration: 3.0
    space: cartesian
    scheme: quintic
  - name: above_table
    pose: {xyz: [0.35, -0.45, 0.25], rpy: [180deg, 0, 0]}
    duration: 9.0
    avoid: graph
