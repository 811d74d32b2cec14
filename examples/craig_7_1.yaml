# Craig, Introduction to Robotics, Example 7.1: a single joint from 15° to 75° in 3 s,
# rest to rest, with one cubic (a0 = 15, a1 = 0, a2 = 20, a3 = -40/9, in degrees).
robot: ../robots/planar2r.urdf
controller: {rate: 100}
defaults: {scheme: cubic}
start: {joints: [15deg, 0deg]}
waypoints:
  - name: goal
    joints: [75deg, 0deg]
    duration: 3
