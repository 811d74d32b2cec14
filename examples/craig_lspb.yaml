# Craig §7.3, linear segments with parabolic blends through via points: 10°, 35°, 25°, 10°
# with durations 2, 1, 3 s and |θ̈| = 50°/s² (blend times 0.2679, 0.4679, 0.0983, 0.1017 s).
# The via points are approached, not passed.
robot: ../robots/planar2r.urdf
controller: {rate: 500}
defaults: {scheme: lspb, blend: {acceleration: 50deg/s^2}}
start: {joints: [10deg, 0deg]}
waypoints:
  - {name: via1, joints: [35deg, 20deg], duration: 2}
  - {name: via2, joints: [25deg, 30deg], duration: 1}
  - {name: goal, joints: [10deg, 0deg], duration: 3}
