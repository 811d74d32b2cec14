# schema: valid
# expect: 6:14: error: joint 'joint1' is revolute; a length does not fit it; give an angle
robot: ../../robots/planar2r.urdf
start: {joints: [0, 0]}
waypoints:
  - joints: [100mm, 0]
    duration: 1
