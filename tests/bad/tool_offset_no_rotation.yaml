# expect: 3:30: error: missing 'rpy' or 'quaternion' or 'axis_angle'
robot: ../../robots/ur5e.urdf
tool: {link: flange, offset: {xyz: [0, 0, 150mm]}}
start: {joints: [0, -1.5, 1.5, -1.5, -1.5, 0]}
waypoints:
  - {joints: [0.3, -1.5, 1.5, -1.5, -1.5, 0], duration: 1}
