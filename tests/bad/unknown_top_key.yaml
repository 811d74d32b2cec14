# expect: 3:1: error: unknown key 'waypionts'; did you mean 'waypoints'?
robot: ../../robots/planar2r.urdf
waypionts: []
start: {joints: [0, 0]}
