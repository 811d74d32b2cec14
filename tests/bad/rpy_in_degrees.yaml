# expect: 5:39: error: rpy: 180 rad is more than a turn; did you mean 180deg?
robot: ../../robots/planar2r.urdf
start: {joints: [0, 0]}
waypoints:
  - {pose: {xyz: [1.0, 0.5, 0], rpy: [180, 0, 0]}, duration: 1}
