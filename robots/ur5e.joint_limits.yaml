# UR5e: Universal Robots publishes no joint acceleration or jerk limits (the controller limits
# torques). Acceleration: 5.0 rad/s² on every joint, the figure Universal Robots' own MoveIt
# configuration (Universal_Robots_ROS2_Driver, ur_moveit_config/config/joint_limits.yaml)
# "chose conservatively to work in most use cases". Jerk: none published anywhere; chosen as
# that acceleration reached in 20 ms (250 rad/s³), ten times gentler than Franka's figures
# (15 rad/s² in 2 ms). ros2_control / MoveIt joint_limits.yaml convention, SI.
joint_limits:
  shoulder_pan_joint:
    has_acceleration_limits: true
    max_acceleration: 5.0
    has_jerk_limits: true
    max_jerk: 250.0
  shoulder_lift_joint:
    has_acceleration_limits: true
    max_acceleration: 5.0
    has_jerk_limits: true
    max_jerk: 250.0
  elbow_joint:
    has_acceleration_limits: true
    max_acceleration: 5.0
    has_jerk_limits: true
    max_jerk: 250.0
  wrist_1_joint:
    has_acceleration_limits: true
    max_acceleration: 5.0
    has_jerk_limits: true
    max_jerk: 250.0
  wrist_2_joint:
    has_acceleration_limits: true
    max_acceleration: 5.0
    has_jerk_limits: true
    max_jerk: 250.0
  wrist_3_joint:
    has_acceleration_limits: true
    max_acceleration: 5.0
    has_jerk_limits: true
    max_jerk: 250.0
