# SO-101 (TheRobotStudio SO-ARM100 project, Feetech STS3215 servos): no published joint
# acceleration or jerk limits. Chosen: 10 rad/s² on every joint and that acceleration reached
# in 20 ms (500 rad/s³), conservative for a hobby servo arm. The gripper joint is not an arm
# joint and is not listed. ros2_control / MoveIt joint_limits.yaml convention, SI.
joint_limits:
  shoulder_pan:
    has_acceleration_limits: true
    max_acceleration: 10.0
    has_jerk_limits: true
    max_jerk: 500.0
  shoulder_lift:
    has_acceleration_limits: true
    max_acceleration: 10.0
    has_jerk_limits: true
    max_jerk: 500.0
  elbow_flex:
    has_acceleration_limits: true
    max_acceleration: 10.0
    has_jerk_limits: true
    max_jerk: 500.0
  wrist_flex:
    has_acceleration_limits: true
    max_acceleration: 10.0
    has_jerk_limits: true
    max_jerk: 500.0
  wrist_roll:
    has_acceleration_limits: true
    max_acceleration: 10.0
    has_jerk_limits: true
    max_jerk: 500.0
