"""Where a Cartesian blend would break its promise: the reversals a run stops at by default.

An lspb run of Cartesian segments approaches each via by a parabolic blend. Where the next
segment goes back along the line it came (an approach and a retreat), that blend turns the
tool round short of the via, |v_out − v_in|·τ/4 from it, and the tool never reaches the
point it was sent to. So a via where the two lines meet at more than REVERSAL_DEG (the
position's directions; for two pure rotations, their rotation vectors) stops the run there,
as `stop: on` would, unless the way-point says `stop: off`. Known before IK: poses as written,
FK of joint way-points at their times, in the station frame (as `plan.choose_spaces`).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from trajc import rotations
from trajc.follow import Placement
from trajc.joint_values import Order, or_fill, waypoint_times
from trajc.robot import Robot
from trajc.runs import joins_cartesian_run
from trajc.schemes import rules
from trajc.task import Task

#: Two consecutive lines whose directions differ by more than this reverse (degrees).
REVERSAL_DEG = 170.0


def mark_reversals(task: Task, robot: Robot) -> Task:
    """The task with `stop_why` set on every via inside a blending Cartesian run where the
    path reverses; way-points that say `stop:` either way keep it."""
    wps = task.waypoints
    inside = [
        k
        for k in range(len(wps) - 1)
        if wps[k].stop is None
        and rules(wps[k].scheme).blends
        and joins_cartesian_run(wps[k], wps[k + 1])
    ]
    if not inside:
        return task
    targets = _targets(task, robot)
    out = list(wps)
    for k in inside:  # way-point k is point k + 1: lines targets[k] → [k+1] → [k+2]
        angle = turn_between(targets[k], targets[k + 1], targets[k + 2])
        if angle > REVERSAL_DEG:
            why = f"a reversal: {angle:.4g}° between its lines > {REVERSAL_DEG:g}°"
            out[k] = replace(wps[k], stop_why=why)
    return replace(task, waypoints=tuple(out))


def turn_between(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> float:
    """The angle (degrees) between the line a → b and the line b → c of TCP poses (4, 4):
    of their displacements, or of their rotation vectors (base frame) where neither moves;
    0 where one of them stands still or only one of them moves."""
    d_in, d_out = b[:3, 3] - a[:3, 3], c[:3, 3] - b[:3, 3]
    if min(np.linalg.norm(d_in), np.linalg.norm(d_out)) <= 1e-9:
        if max(np.linalg.norm(d_in), np.linalg.norm(d_out)) > 1e-9:
            return 0.0
        d_in = rotations.log(b[:3, :3] @ a[:3, :3].T)
        d_out = rotations.log(c[:3, :3] @ b[:3, :3].T)
        if min(np.linalg.norm(d_in), np.linalg.norm(d_out)) <= 1e-9:
            return 0.0
    cos = float(d_in @ d_out / (np.linalg.norm(d_in) * np.linalg.norm(d_out)))
    return math.degrees(math.acos(max(-1.0, min(1.0, cos))))


def _targets(task: Task, robot: Robot) -> list[np.ndarray]:
    """The TCP pose (station frame) of the start and of every way-point, as written."""
    at = Placement(task, robot, waypoint_times(task.waypoints))
    if task.start_pose is not None:
        out = [task.start_pose.matrix]
    else:
        out = [at.relative(or_fill(task.start, robot, Order.POSITION, 0.0), 0)]
    for point, w in enumerate(task.waypoints, start=1):
        if w.hold:
            out.append(out[-1])
        elif w.pose is not None:
            out.append(w.pose.matrix)
        else:
            out.append(at.relative(or_fill(w.joints, robot, Order.POSITION, 0.0), point))
    return out
