# Approach and retreat as Cartesian lspb lines on the 7-DoF arm: the tool stops exactly at
# the pick (`stop: on`, RAPID `fine`; an lspb reversal stops there by default too), and the
# corner above the pick on the way out is blended within 10 mm of its via (`blend: {radius: 10mm}`, RAPID
# z10), the blend shortened and its acceleration raised to keep it.
robot: ../robots/panda.urdf
tool: {link: panda_link8, offset: {xyz: [0, 0, 0.1034], rpy: [0, 0, -45deg]}}
station: {pose: {xyz: [0.30, -0.25, 0.0], rpy: [0, 0, 0]}}
start: {pose: {xyz: [0.10, 0.25, 0.30], rpy: [180deg, 0, 0]}, seed: [0, -45deg, 0, -135deg, 0, 90deg, 45deg]}
controller: {rate: 1000}
limits: {velocity_scale: 0.5}
defaults: {space: cartesian, scheme: lspb, blend: {acceleration: 0.3, max_acceleration: 2.0}}
waypoints:
  - name: above_pick
    pose: {xyz: [0.10, 0.10, 0.15], rpy: [180deg, 0, 0]}
    duration: 1.5
  - name: pick
    pose: {xyz: [0.10, 0.10, 0.05], rpy: [180deg, 0, 0]}
    duration: 1.0
    stop: on
  - name: lift
    pose: {xyz: [0.10, 0.10, 0.15], rpy: [180deg, 0, 0]}
    duration: 1.0
    blend: {radius: 10mm}
  - name: above_place
    pose: {xyz: [0.10, 0.40, 0.25], rpy: [180deg, 0, 0]}
    duration: 1.5
