# schema: valid
# expect: 7:5: error: segment 1 'start'→'wp1': lspb blend acceleration 1 rad/s^2 of joint1 leaves no time for the linear phase; with the jerk limit 500 rad/s^3 of joint1, raise its blend acceleration to ≥ 4.06613 rad/s^2 or lengthen the duration to ≥ 2.002 s
robot: ../../robots/planar2r.urdf
defaults: {scheme: lspb, blend: {acceleration: 1}}
start: {joints: [0, 0]}
waypoints:
  - {joints: [1, 0], duration: 1}
