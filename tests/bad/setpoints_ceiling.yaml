# expect: 7:44: error: way-point 'back' at t=1.7e+09 s needs 1.7e+12 set-points at 1000 Hz, more than the ceiling of 10,000,000; shorten the program, lower the rate, or split the task
# schema: valid
robot: ../../robots/planar2r.urdf
start: {joints: [0, 0]}
waypoints:
  - {name: there, joints: [1, 0], duration: 1}
  - {name: back, joints: [0, 0], duration: 1.7e9}
