# Position-only way-points on the 2-link planar arm: it has two joints, so it can place its tip
# but not orient it (`orientation: free`). The middle move is a straight line of the tip.
robot: ../robots/planar2r.urdf
start: {joints: [30deg, 60deg]}
defaults: {scheme: quintic}  # C² at every junction: the robot has a jerk limit
waypoints:
  - name: left
    pose: {xyz: [0.2, 0.6, 0], orientation: free}
    duration: 1.5
  - name: right
    pose: {xyz: [0.6, 0.2, 0], orientation: free}
    duration: 2.0
    space: cartesian
    scheme: quintic
  - name: home
    joints: [0, 90deg]
    duration: 1.5
