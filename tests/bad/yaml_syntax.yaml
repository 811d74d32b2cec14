# expect: 6:3: error: invalid YAML: expected <block end>, but found '<block sequence start>'
robot: ../../robots/planar2r.urdf
start: {joints: [0, 0]}
waypoints:
    - {joints: [1, 0], duration: 1}
  - {joints: [1, 0], duration: 1}
