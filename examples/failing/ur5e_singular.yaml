# Fails on purpose (exit 1): the straight line from above the base to the side passes the
# UR5e's shoulder singularity, where the wrist centre crosses the axis of the first joint.
# `trajc check` names the segment, the time and the remedy; make does not build this folder.
robot: ../../robots/ur5e.urdf
start: {joints: [0, -90deg, 90deg, -90deg, -90deg, 0]}
waypoints:
  - name: near_axis
    pose: {xyz: [0.10, 0.13, 0.5], rpy: [180deg, 0, 0]}
    duration: 2.0
  - name: across
    pose: {xyz: [-0.10, 0.13, 0.5], rpy: [180deg, 0, 0]}
    duration: 2.0
    space: cartesian
    scheme: quintic
