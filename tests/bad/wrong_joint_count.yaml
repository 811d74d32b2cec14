# schema: valid
# expect: 6:13: error: expected 2 values (one per joint: joint1, joint2), got 3
robot: ../../robots/planar2r.urdf
start: {joints: [0, 0]}
waypoints:
  - joints: [1, 0, 3]
    duration: 1
