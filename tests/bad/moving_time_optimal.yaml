# expect: 11:13: error: time-optimal segments cannot be combined with a moving station: the times of the way-points on it must be known before IK; give this segment a scheme and a duration
# schema: valid
robot: ../../robots/ur5e.urdf
tool: {link: flange, offset: {xyz: [0, 0, 150mm], rpy: [0, 0, 0]}}
station: {pose: {xyz: [0.45, -0.3, 0], rpy: [0, 0, 0]}, conveyor: {direction: [0, 1, 0], speed: 0.1}}
start: {joints: [0, -150deg, 70deg, -10deg, -90deg, 0]}
limits: {acceleration: 2}
waypoints:
  - name: above
    pose: {xyz: [0, 0, 0.1], rpy: [180deg, 0, 90deg]}
    scheme: time-optimal
