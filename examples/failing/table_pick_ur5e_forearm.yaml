# Fails on purpose (exit 1): table_pick_ur5e.yaml with the way-point `above_place` moved
# low beside the fixture with the gripper tilted (xyz [0.34, 0.47, 0.08], rpy [0, 113°, 45°]
# instead of [0.10, 0.45, 0.20], [180°, 0, 90°]; 3.6 s and 3.0 s to it and on to `place`
# instead of 2 s and 1 s, so that only the geometry fails): the joint move there from `lift`
# and the line down to `place` swing the forearm (elbow_link) and the wrist through the
# fixture. `trajc check` names the segments, the times, the links, the obstacle and the
# penetration depths; make does not build this folder.
robot: ../../robots/ur5e.urdf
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
    pose: {xyz: [0.34, 0.47, 0.08], rpy: [0, 113deg, 45deg]}
    duration: 3.6
  - name: place
    pose: {xyz: [0.10, 0.45, 0.05], rpy: [180deg, 0, 90deg]}
    duration: 3.0
    space: cartesian
  - name: retreat
    pose: {xyz: [0.10, 0.45, 0.20], rpy: [180deg, 0, 90deg]}
    duration: 1.0
    space: cartesian
