# expect: 2:8: error: robot: a file path cannot hold a NUL byte (\0)
robot: "../../robots/planar2r\0.urdf"
start: {joints: [0, 0]}
waypoints:
  - {joints: [1, 0], duration: 1}
