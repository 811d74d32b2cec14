# expect: 11:12: error: the program starts with a Cartesian segment on a moving station: the tool would have to jump to (or from) the station's speed; add a joint-space move at the start and at the end
# schema: valid
robot: ../../robots/ur5e.urdf
tool: {link: flange, offset: {xyz: [0, 0, 150mm], rpy: [0, 0, 0]}}
station: {pose: {xyz: [0.45, -0.3, 0], rpy: [0, 0, 0]}, conveyor: {direction: [0, 1, 0], speed: 0.1}}
start: {joints: [0, -150deg, 70deg, -10deg, -90deg, 0]}
waypoints:
  - name: down
    pose: {xyz: [0, 0, 0.1], rpy: [180deg, 0, 90deg]}
    duration: 1
    space: cartesian
  - name: away
    joints: [0, -150deg, 70deg, -10deg, -90deg, 0]
    duration: 1
