# expect: 3:36: error: unknown key 'tool_axis'; valid keys: xyz, rpy, quaternion, axis_angle
robot: ../../robots/ur5e.urdf
station: {pose: {xyz: [0.5, 0, 0], tool_axis: [0, 0, 1]}}
start: {joints: [0, -1.5, 1.5, -1.5, -1.5, 0]}
waypoints:
  - {joints: [0.3, -1.5, 1.5, -1.5, -1.5, 0], duration: 1}
