# expect: 5:43: error: scheme: 'splin' is not one of cubic, spline, lspb, quintic, time-optimal, scurve; did you mean 'spline'?
robot: ../../robots/planar2r.urdf
start: {joints: [0, 0]}
waypoints:
  - {joints: [1, 0], duration: 1, scheme: splin}
