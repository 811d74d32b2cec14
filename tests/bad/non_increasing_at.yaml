# schema: valid
# expect: 7:35: error: way-point 'b' at 1.0 s is not after the previous one (2.0 s); times must increase
robot: ../../robots/planar2r.urdf
start: {joints: [0, 0]}
waypoints:
  - {name: a, joints: [1, 0], at: 2}
  - {name: b, joints: [2, 0], at: 1}
