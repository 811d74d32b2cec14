# schema: valid
# expect: 4:7: error: no link 'plinth'; links: base, link1, link2, tip
robot: ../../robots/planar2r.urdf
base: plinth
start: {joints: [0, 0]}
waypoints:
  - {joints: [1, 0], duration: 1}
