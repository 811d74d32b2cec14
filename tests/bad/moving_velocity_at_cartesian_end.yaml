# expect: 11:15: error: on a moving station a Cartesian run starts and ends at rest relative to the station, so its joint velocity there is set by the station; remove 'velocity'
# schema: valid
robot: ../../robots/ur5e.urdf
tool: {link: flange, offset: {xyz: [0, 0, 150mm], rpy: [0, 0, 0]}}
station: {pose: {xyz: [0.45, -0.3, 0], rpy: [0, 0, 0]}, conveyor: {direction: [0, 1, 0], speed: 0.1}}
start: {joints: [0, -150deg, 70deg, -10deg, -90deg, 0]}
waypoints:
  - name: above
    pose: {xyz: [0, 0, 0.1], rpy: [180deg, 0, 90deg]}
    duration: 1
    velocity: 0
  - name: grip
    hold: 0.5
  - name: away
    joints: [0, -150deg, 70deg, -10deg, -90deg, 0]
    duration: 1
