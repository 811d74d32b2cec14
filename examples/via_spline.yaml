# The notes' two-cubic example generalised: a C2 cubic spline through via points
# (5°, 15°, 40° at 1 s spacing gives a12 = 3.75, a13 = 6.25 / a21 = 26.25 ...), on both joints.
robot: ../robots/planar2r.urdf
controller: {rate: 250}
defaults: {scheme: spline}
start: {joints: [5deg, -10deg]}
waypoints:
  - {name: via1, joints: [15deg, 20deg], duration: 1}
  - {name: via2, joints: [40deg, 35deg], duration: 1}
  - {name: via3, joints: [30deg, 60deg], duration: 1.5}
  - {name: goal, joints: [0deg, 0deg], duration: 2}
