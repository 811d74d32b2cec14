# expect: 5:32: error: duration: -1 must be > 0
robot: ../../robots/planar2r.urdf
start: {joints: [0, 0]}
waypoints:
  - {joints: [1, 0], duration: -1}
