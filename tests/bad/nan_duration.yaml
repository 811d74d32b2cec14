# schema: valid (JSON has no NaN for a schema to reject; the parser does)
# expect: 6:32: error: duration: '.nan' is not a finite number
robot: ../../robots/planar2r.urdf
start: {joints: [0, 0]}
waypoints:
  - {joints: [1, 0], duration: .nan}
