# schema: valid
# expect: 6:33: error: unknown joint 'joint3'; joints: joint1, joint2
robot: ../../robots/planar2r.urdf
start: {joints: [0, 0]}
waypoints:
  - joints: {joint1: 0, joint3: 1}
    duration: 1
