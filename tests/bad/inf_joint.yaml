# expect: 5:14: error: joints: '.inf' is not a finite number
robot: ../../robots/planar2r.urdf
start: {joints: [0, 0]}
waypoints:
  - joints: [.inf, 0]
    duration: 1
