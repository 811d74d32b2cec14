# expect: 5:10: error: retiming cannot be combined with a moving station: stretching time moves where the part is at every way-point (segment to 'above' asks for it); lengthen the durations the violation hints name instead
# schema: valid
robot: ../../robots/ur5e.urdf
tool: {link: flange, offset: {xyz: [0, 0, 150mm], rpy: [0, 0, 0]}}
station: {pose: {xyz: [0.45, -0.3, 0], rpy: [0, 0, 0]}, conveyor: {direction: [0, 1, 0], speed: 0.1}}
start: {joints: [0, -150deg, 70deg, -10deg, -90deg, 0]}
retime: on
waypoints:
  - name: above
    pose: {xyz: [0, 0, 0.1], rpy: [180deg, 0, 90deg]}
    duration: 1
