# expect: 4:85: error: unknown key 'orientation'; valid keys: xyz, rpy, quaternion, axis_angle
robot: ../../robots/ur5e.urdf
obstacles:
  - {name: post, cylinder: {radius: 0.04, length: 0.5}, pose: {xyz: [0.6, 0, 0.25], orientation: free}}
start: {joints: [0, -1.5, 1.5, -1.5, -1.5, 0]}
waypoints:
  - {joints: [0.3, -1.5, 1.5, -1.5, -1.5, 0], duration: 1}
