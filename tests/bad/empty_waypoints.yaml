# expect: 4:12: error: waypoints: expected at least 1 entry
robot: ../../robots/planar2r.urdf
start: {joints: [0, 0]}
waypoints: []
