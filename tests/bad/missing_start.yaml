# expect: 2:1: error: missing required key 'start'
robot: ../../robots/planar2r.urdf
waypoints:
  - {joints: [1, 0], duration: 1}
