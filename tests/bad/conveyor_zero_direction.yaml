# expect: 5:79: error: the direction has zero length
# schema: valid
robot: ../../robots/ur5e.urdf
tool: {link: flange, offset: {xyz: [0, 0, 150mm], rpy: [0, 0, 0]}}
station: {pose: {xyz: [0.45, -0.3, 0], rpy: [0, 0, 0]}, conveyor: {direction: [0, 0, 0], speed: 0.1}}
start: {joints: [0, -150deg, 70deg, -10deg, -90deg, 0]}
waypoints:
  - {joints: [0, -150deg, 70deg, -10deg, -90deg, 0], duration: 1}
