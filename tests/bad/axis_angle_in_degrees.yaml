# expect: 5:70: error: angle: -90 rad is more than a turn; did you mean -90deg?
robot: ../../robots/planar2r.urdf
start: {joints: [0, 0]}
waypoints:
  - {pose: {xyz: [1.0, 0.5, 0], axis_angle: {axis: [0, 0, 1], angle: -90}}, duration: 1}
