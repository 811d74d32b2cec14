# expect: 12:13: error: an lspb joint-space run starts and ends at rest, but next to a Cartesian segment on a moving station it must move with the station; use cubic, spline or quintic for this move
# schema: valid
robot: ../../robots/ur5e.urdf
tool: {link: flange, offset: {xyz: [0, 0, 150mm], rpy: [0, 0, 0]}}
station: {pose: {xyz: [0.45, -0.3, 0], rpy: [0, 0, 0]}, turntable: {axis: [0, 0, 1], rate: 5deg/s}}
start: {joints: [0, -150deg, 70deg, -10deg, -90deg, 0]}
limits: {acceleration: 2}
waypoints:
  - name: above
    pose: {xyz: [0, 0, 0.1], rpy: [180deg, 0, 90deg]}
    duration: 1
    scheme: lspb
  - name: grip
    hold: 0.5
  - name: away
    joints: [0, -150deg, 70deg, -10deg, -90deg, 0]
    duration: 1
