# Pick and place over a table with a box fixture between the two places, on the Panda:
# pick_place_panda.yaml's program, checked against the cell (table, fixture) and the arm
# itself at every set-point and between them. table_pick_ur5e.yaml is the same cell for
# the UR5e; failing/table_pick_panda_fixture.yaml moves a way-point into the fixture.
robot: ../robots/panda.urdf
tool: {link: panda_link8, offset: {xyz: [0, 0, 0.1034], rpy: [0, 0, -45deg]}}
station: {pose: {xyz: [0.30, -0.25, 0.0], rpy: [0, 0, 0]}}
# the Franka Hand as a box around its body and fingers (0.73 kg), turned like the hand
payload: {mass: 0.73, com: [0, 0, 0.05], shape: {box: {size: [0.07, 0.21, 0.095]}, pose: {xyz: [0, 0, 0.0475], rpy: [0, 0, -45deg]}}}
start: {pose: {xyz: [0.10, 0.25, 0.35], rpy: [180deg, 0, 0]}, seed: [0, -45deg, 0, -135deg, 0, 90deg, 45deg]}
# --- the cell and the program: identical in both files from here on ---
obstacles:
  - {name: table, box: {size: [0.4, 0.9, 0.04]}, pose: {xyz: [0.10, 0.25, -0.02], rpy: [0, 0, 0]}}
  - {name: fixture, box: {size: [0.12, 0.06, 0.12]}, pose: {xyz: [0.10, 0.29, 0.06], rpy: [0, 0, 0]}}
collision: {margin: 10mm, self: on}
controller: {rate: 1000}
limits: {velocity_scale: 0.5}
defaults: {scheme: quintic}
waypoints:
  - name: above_pick
    pose: {xyz: [0.10, 0.10, 0.20], rpy: [180deg, 0, 0]}
    duration: 1.5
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
    duration: 2.0
  - name: place
    pose: {xyz: [0.10, 0.45, 0.05], rpy: [180deg, 0, 90deg]}
    duration: 1.0
    space: cartesian
  - name: retreat
    pose: {xyz: [0.10, 0.45, 0.20], rpy: [180deg, 0, 90deg]}
    duration: 1.0
    space: cartesian
