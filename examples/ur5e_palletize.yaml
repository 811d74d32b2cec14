# A palletizing cycle on the UR5e in joint space: pick at the conveyor, place on two pallet
# positions, return home. Smooth spline through the transit vias, quintic for the short
# vertical approach and retreat moves (rest at pick and place), at the controller's 500 Hz.
robot: ../robots/ur5e.urdf
controller: {rate: 500}
limits: {acceleration: 4, velocity_scale: 0.8}
defaults: {scheme: spline}
start: {joints: [0deg, -90deg, 90deg, -90deg, -90deg, 0deg]}
waypoints:
  - name: above_pick
    joints: [-40deg, -80deg, 100deg, -110deg, -90deg, -40deg]
    duration: 2.0
  - name: pick
    joints: [-40deg, -68deg, 104deg, -126deg, -90deg, -40deg]
    duration: 0.8
    scheme: quintic
  - name: lift
    joints: [-40deg, -80deg, 100deg, -110deg, -90deg, -40deg]
    duration: 0.8
    scheme: quintic
  - name: transit
    joints: [20deg, -85deg, 95deg, -100deg, -90deg, 20deg]
    duration: 1.6
  - name: above_place_1
    joints: [60deg, -75deg, 105deg, -120deg, -90deg, 60deg]
    duration: 1.4
  - name: place_1
    joints: [60deg, -62deg, 108deg, -136deg, -90deg, 60deg]
    duration: 0.8
    scheme: quintic
  - name: retreat
    joints: [60deg, -75deg, 105deg, -120deg, -90deg, 60deg]
    duration: 0.8
    scheme: quintic
  - name: home
    joints: [0deg, -90deg, 90deg, -90deg, -90deg, 0deg]
    duration: 2.4
