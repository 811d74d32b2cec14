# expect: 6:5: error: missing 'duration' or 'at'
# schema: valid
robot: ../../robots/planar2r.urdf
start: {joints: [0, 0]}
waypoints:
  - name: a
    joints: [1, 0]
