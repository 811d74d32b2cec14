# schema: valid
# expect: 6:43: error: lspb segment to 'wp1' needs a blend acceleration; give 'blend: {acceleration: ...}' or 'limits: {acceleration: ...}'
robot: ../data/double_pendulum.urdf  # no acceleration limit: its URDF gives none
start: {joints: [0, 0]}
waypoints:
  - {joints: [1, 0], duration: 1, scheme: lspb}
