# expect: 10:15: error: a Cartesian run starts and ends at rest and sets its own velocity at its vias; 'velocity' at 'a' cannot be met
# schema: valid
robot: ../../robots/ur5e.urdf
start: {joints: [0, -90deg, 90deg, -90deg, -90deg, 0]}
defaults: {space: cartesian, scheme: lspb, blend: {acceleration: 1}}
waypoints:
  - name: a
    pose: {xyz: [-0.49, -0.2, 0.49], rpy: [180deg, 0, 90deg]}
    duration: 1
    velocity: 0.1
  - name: b
    pose: {xyz: [-0.49, -0.3, 0.49], rpy: [180deg, 0, 90deg]}
    duration: 1
