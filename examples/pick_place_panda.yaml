# Pick and place on a table, written in the table's (station) frame: joint-space transfers,
# straight Cartesian approach and retreat moves. pick_place_panda.yaml is the same program
# for another arm: only `robot`, `tool`, `station` and `start` differ.
robot: ../robots/panda.urdf
tool: {link: panda_link8, offset: {xyz: [0, 0, 0.1034], rpy: [0, 0, -45deg]}}
station: {pose: {xyz: [0.30, -0.25, 0.0], rpy: [0, 0, 0]}}
start: {pose: {xyz: [0.10, 0.25, 0.35], rpy: [180deg, 0, 0]}, seed: [0, -45deg, 0, -135deg, 0, 90deg, 45deg]}
# --- the program: identical in both files from here on ---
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
