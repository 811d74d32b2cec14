# expect: 10:15: error: 'velocity' at 'a' inside a time-optimal run is set by the scheme; remove it, or change the scheme of one adjacent segment to end the run here
# schema: valid
robot: ../../robots/panda.urdf
start: {joints: [0, -45deg, 0, -135deg, 0, 90deg, 45deg]}
limits: {acceleration: 5}
defaults: {scheme: time-optimal}
waypoints:
  - name: a
    joints: [0.5, -0.5, 0.2, -2.0, 0.1, 1.2, 0.5]
    velocity: 0.1
  - name: b
    joints: [1.0, 0.0, 0.0, -1.5, 0.0, 1.8, 0.9]
