# expect: 7:32: error: way-point 'wp1' at t=1.7 s needs 1.7e+12 set-points at 1e+12 Hz, more than the ceiling of 10,000,000; shorten the program, lower the rate, or split the task
# schema: valid
robot: ../../robots/planar2r.urdf
controller: {rate: 1.0e+12}
start: {joints: [0, 0]}
waypoints:
  - {joints: [1, 0], duration: 1.7}
