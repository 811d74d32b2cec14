# ur5e_around_post.yaml's move with two posts standing across the gripper's path, 9 cm
# apart (the gripper is 16 cm wide): the potential field's descent (avoid: potential) heads
# for the gap and stops in a local minimum between the two posts, where their pushes
# balance the pull toward the goal; `trajc check` exits 1 naming the TCP position, the two
# nearest obstacles and the remedy. 'avoid: graph' solves the same task (over the posts).
robot: ../../robots/ur5e.urdf
tool: {link: flange, offset: {xyz: [0, 0, 150mm], rpy: [0, 0, 0]}}
payload: {mass: 1.0, com: [0, 0, 0.07], shape: {box: {size: [0.08, 0.16, 0.14]}, pose: {xyz: [0, 0, 0.07], rpy: [0, 0, 0]}}}
start: {joints: [-0.6, -1.9, 1.9, -1.57, -1.57, 0]}
obstacles:
  - {name: inner_post, cylinder: {radius: 0.04, length: 0.5}, pose: {xyz: [-0.274, -0.103, 0.25], rpy: [0, 0, 0]}}
  - {name: outer_post, cylinder: {radius: 0.04, length: 0.5}, pose: {xyz: [-0.433, -0.163, 0.25], rpy: [0, 0, 0]}}
collision: {margin: 10mm, self: on}
controller: {rate: 500}
limits: {velocity_scale: 0.5}
defaults: {scheme: spline}
waypoints:
  - name: other_side
    joints: [0.6, -1.9, 1.9, -1.57, -1.57, 0]
    duration: 5.0
    retime: on
    avoid: potential
