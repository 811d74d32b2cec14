# expect: 7:26: error: way-point 'wp1' at t=1e+200 s needs inf set-points at 1e+200 Hz, more than the ceiling of 10,000,000; shorten the program, lower the rate, or split the task
# schema: valid
robot: ../../robots/planar2r.urdf
controller: {rate: 1.0e+200}
start: {joints: [0, 0]}
waypoints:
  - {joints: [1, 0], at: 1.0e+200}
