# planar2r: a textbook arm with no maker. Chosen values, like its other limits: 10 rad/s²
# (π rad/s reached in ~0.3 s) and that acceleration reached in 20 ms (500 rad/s³).
# ros2_control / MoveIt joint_limits.yaml convention, SI.
joint_limits:
  joint1:
    has_acceleration_limits: true
    max_acceleration: 10.0
    has_jerk_limits: true
    max_jerk: 500.0
  joint2:
    has_acceleration_limits: true
    max_acceleration: 10.0
    has_jerk_limits: true
    max_jerk: 500.0
