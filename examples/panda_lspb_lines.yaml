# Five straight Cartesian segments through four vias on the 7-DoF arm, as one lspb run: lines
# at constant speed and angular velocity, joined by parabolic blends (slerp orientation).
robot: ../robots/panda.urdf
start: {pose: {xyz: [0.45, -0.15, 0.35], rpy: [180deg, 0, 0]}, seed: [0, -45deg, 0, -135deg, 0, 90deg, 45deg]}
controller: {rate: 1000}
defaults: {space: cartesian, scheme: lspb, blend: {acceleration: 0.5}}
waypoints:
  - name: p1
    pose: {xyz: [0.45, 0.15, 0.35], rpy: [180deg, 0, 30deg]}
    duration: 2
  - name: p2
    pose: {xyz: [0.45, 0.15, 0.15], rpy: [180deg, 15deg, 30deg]}
    duration: 2
  - name: p3
    pose: {xyz: [0.35, 0.0, 0.20], rpy: [180deg, 0, 0]}
    duration: 2
  - name: p4
    pose: {xyz: [0.45, -0.15, 0.15], rpy: [180deg, -15deg, -30deg]}
    duration: 2
  - name: p5
    pose: {xyz: [0.45, -0.15, 0.35], rpy: [180deg, 0, 0]}
    duration: 2
