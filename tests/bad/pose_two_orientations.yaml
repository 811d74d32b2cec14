# expect: 5:60: error: give either 'rpy' or 'quaternion', not both
robot: ../../robots/ur5e.urdf
start: {joints: [0, 0, 0, 0, 0, 0]}
waypoints:
  - pose: {xyz: [0.4, 0, 0.3], rpy: [0, 0, 0], quaternion: {w: 1, x: 0, y: 0, z: 0}}
    duration: 1
