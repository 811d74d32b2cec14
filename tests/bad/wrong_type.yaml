# expect: 6:15: error: duration: expected a number or a string with a unit (s, ms), got 'fast'
robot: ../../robots/planar2r.urdf
start: {joints: [0, 0]}
waypoints:
  - joints: [1, 0]
    duration: fast
