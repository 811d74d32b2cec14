# expect: 3:20: error: profile: a file path cannot hold a NUL byte (\0)
robot: ../../robots/planar2r.urdf
station: {profile: "belt\0.csv"}
start: {joints: [0, 0]}
waypoints:
  - {joints: [1, 0], duration: 1}
