# expect: 5:39: error: give either 'duration' or 'at', not both
robot: ../../robots/planar2r.urdf
start: {joints: [0, 0]}
waypoints:
  - {joints: [1, 0], duration: 1, at: 1}
