# Benchmark program (benchmarks/bench_cartesian_ik.py): 10 s at 1 kHz on the 7-DoF arm, five
# straight Cartesian segments with lspb timing and slerp orientation, 10,001 set-points.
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
