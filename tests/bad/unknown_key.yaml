# expect: 7:5: error: unknown key 'duraton'; did you mean 'duration'?
robot: ../../robots/planar2r.urdf
start: {joints: [0, 0]}
waypoints:
  - name: a
    joints: [1, 0]
    duraton: 2
