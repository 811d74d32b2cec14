# expect: 6:44: error: the quaternion has zero length
# schema: valid
robot: ../../robots/ur5e.urdf
start: {joints: [0, 0, 0, 0, 0, 0]}
waypoints:
  - pose: {xyz: [0.4, 0, 0.3], quaternion: {w: 0, x: 0, y: 0, z: 0}}
    duration: 1
