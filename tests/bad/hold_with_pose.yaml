# expect: 8:11: error: give either 'hold' or 'pose', not both
robot: ../../robots/ur5e.urdf
tool: {link: flange, offset: {xyz: [0, 0, 150mm], rpy: [0, 0, 0]}}
start: {joints: [0, -150deg, 70deg, -10deg, -90deg, 0]}
waypoints:
  - name: grip
    hold: 0.5
    pose: {xyz: [0, 0, 0.1], rpy: [180deg, 0, 90deg]}
