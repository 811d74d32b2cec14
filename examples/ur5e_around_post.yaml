# The UR5e carries its gripper from one side of a post to the other: 'avoid: potential'
# asks trajc for the via points by gradient descent on an attractive potential toward the
# goal and repulsive ones from the post and the arm itself (trajc.potential); the straight
# joint-space move would sweep the gripper through the post.
robot: ../robots/ur5e.urdf
tool: {link: flange, offset: {xyz: [0, 0, 150mm], rpy: [0, 0, 0]}}
payload: {mass: 1.0, com: [0, 0, 0.07], shape: {box: {size: [0.08, 0.16, 0.14]}, pose: {xyz: [0, 0, 0.07], rpy: [0, 0, 0]}}}
start: {joints: [-0.6, -1.9, 1.9, -1.57, -1.57, 0]}
obstacles:
  - {name: post, cylinder: {radius: 0.04, length: 0.5}, pose: {xyz: [-0.234, -0.088, 0.25], rpy: [0, 0, 0]}}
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
