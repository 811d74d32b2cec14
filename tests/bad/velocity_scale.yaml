# expect: 3:26: error: velocity_scale: 1.5 must be ≤ 1
robot: ../../robots/planar2r.urdf
limits: {velocity_scale: 1.5}
start: {joints: [0, 0]}
waypoints:
  - {joints: [1, 0], duration: 1}
