# expect: 5:11: error: missing 'rpy' or 'quaternion' or 'axis_angle' or 'orientation' or 'tool_axis'
robot: ../../robots/ur5e.urdf
start: {joints: [0, 0, 0, 0, 0, 0]}
waypoints:
  - pose: {xyz: [0.4, 0, 0.3]}
    duration: 1
