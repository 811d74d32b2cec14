# Pick and place over a table with a box fixture between the two places, on the UR5e: the
# cell and program of table_pick_panda.yaml (only `robot`, `tool`, `payload`, `station` and
# `start` differ), checked against the table, the fixture and the arm itself.
robot: ../robots/ur5e.urdf
tool: {link: flange, offset: {xyz: [0, 0, 150mm], rpy: [0, 0, 0]}}
# a parallel gripper as a box around its body and fingers (1 kg)
payload: {mass: 1.0, com: [0, 0, 0.07], shape: {box: {size: [0.08, 0.16, 0.14]}, pose: {xyz: [0, 0, 0.07], rpy: [0, 0, 0]}}}
station: {pose: {xyz: [0.30, -0.25, 0.0], rpy: [0, 0, 0]}}
start: {pose: {xyz: [0.10, 0.25, 0.35], rpy: [180deg, 0, 0]}, seed: [180deg, -90deg, 90deg, -90deg, -90deg, 0]}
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
