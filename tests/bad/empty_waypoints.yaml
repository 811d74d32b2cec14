# expect: 4:12: error: expected at least 1 entries
robot: ../../robots/planar2r.urdf
start: {joints: [0, 0]}
waypoints: []
