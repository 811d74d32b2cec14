# expect: 6:15: error: joint 'joint1': 90 rad is outside its range [-3.142, 3.142] rad; did you mean 90deg?
# schema: valid
robot: ../../robots/planar2r.urdf
start: {joints: [0, 0]}
waypoints:
  - {joints: [90, 0], duration: 1}
