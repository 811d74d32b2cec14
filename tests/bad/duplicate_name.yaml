# schema: valid
# expect: 7:5: error: way-point name 'a' is used twice
robot: ../../robots/planar2r.urdf
start: {joints: [0, 0]}
waypoints:
  - {name: a, joints: [1, 0], duration: 1}
  - {name: a, joints: [2, 0], duration: 1}
