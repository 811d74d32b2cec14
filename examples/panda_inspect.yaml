# An inspection sweep on the Panda (7 DoF) in joint space: from the ready pose through four
# camera stations with linear moves and parabolic blends, then back. Joint names as a map for
# one way-point, to show that form.
robot: ../robots/panda.urdf
controller: {rate: 1000}
limits:
  acceleration: [7.5, 3.75, 5, 6.25, 7.5, 10, 10]   # half of Franka's published limits
  velocity_scale: 0.5
defaults: {scheme: lspb}
start: {joints: [0, -45deg, 0, -135deg, 0, 90deg, 45deg]}
waypoints:
  - name: station_1
    joints: [-30deg, -20deg, 10deg, -120deg, 0, 100deg, 20deg]
    duration: 2.0
  - name: station_2
    joints: [-10deg, 5deg, 0, -95deg, 10deg, 100deg, 40deg]
    duration: 1.5
  - name: station_3
    joints:
      panda_joint1: 15deg
      panda_joint2: 5deg
      panda_joint3: 0
      panda_joint4: -95deg
      panda_joint5: -10deg
      panda_joint6: 100deg
      panda_joint7: 60deg
    duration: 1.5
  - name: station_4
    joints: [35deg, -20deg, -10deg, -120deg, 0, 100deg, 70deg]
    duration: 1.5
  - name: ready
    joints: [0, -45deg, 0, -135deg, 0, 90deg, 45deg]
    duration: 2.5
    scheme: quintic
