# expect: 5:33: error: invalid YAML: unacceptable character #x0007: special characters are not allowed
robot: ../../robots/planar2r.urdf
start: {joints: [0, 0]}
waypoints:
  - {joints: [1, 0], duration: 1}
