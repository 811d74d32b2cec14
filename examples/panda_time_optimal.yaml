# The fastest motion along a joint-space path: a time-optimal run through two vias (the C²
# spline through them in chord length), timed as fast as the velocity limits (80 %) and the
# acceleration limits allow, then a quintic back home in a time given by hand. The report
# (`trajc check`) lists which limit binds where and the speed-up against the bound given.
robot: ../robots/panda.urdf
start: {joints: [0, -45deg, 0, -135deg, 0, 90deg, 45deg]}
limits: {acceleration: [6, 4, 6, 5, 8, 8, 8], velocity_scale: 0.8}
waypoints:
  - name: reach
    joints: [0.5, -0.5, 0.2, -2.0, 0.1, 1.2, 0.5]
    scheme: time-optimal
    duration: 1.5  # a bound: the optimum must not need more
  - name: over
    joints: [1.0, 0.0, 0.0, -1.5, 0.0, 1.8, 0.9]
    scheme: time-optimal
  - name: home
    joints: [0, -45deg, 0, -135deg, 0, 90deg, 45deg]
    scheme: quintic
    duration: 2.5
