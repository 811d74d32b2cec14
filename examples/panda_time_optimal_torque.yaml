# panda_time_optimal.yaml with the motors derated to 40 % of their URDF torque and generous
# acceleration limits: now the joint torques (through the inverse dynamics, gravity included)
# bind where the path accelerates and brakes hardest, and the velocity limits elsewhere. The
# report lists which torque binds where.
robot: ../robots/panda.urdf
start: {joints: [0, -45deg, 0, -135deg, 0, 90deg, 45deg]}
limits: {acceleration: 40, velocity_scale: 0.8, effort_scale: 0.4}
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
