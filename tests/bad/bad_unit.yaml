# expect: 5:14: error: joints: expected a number or a string with a unit (rad, deg, m, mm, cm), got '90degs'
robot: ../../robots/planar2r.urdf
start: {joints: [0, 0]}
waypoints:
  - joints: [90degs, 0]
    duration: 1
