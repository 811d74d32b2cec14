# schema: valid
# expect: 3:8: error: robot file ../../robots/nowhere.urdf not found (looked for @ROOT@/robots/nowhere.urdf)
robot: ../../robots/nowhere.urdf
start: {joints: [0, 0]}
waypoints:
  - {joints: [1, 0], duration: 1}
