# schema: valid
# expect: 6:45: error: 'velocity' at 'wp1' inside a spline run is set by the scheme; remove it, or change the scheme of one adjacent segment to end the run here
robot: ../../robots/planar2r.urdf
start: {joints: [0, 0]}
waypoints:
  - {joints: [1, 0], duration: 1, velocity: [1, 0]}
  - {joints: [2, 0], duration: 1}
