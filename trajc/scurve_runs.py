"""The step of `plan.resolve` that times the joint-space runs of a scheme with
`needs_jerk_limit` (scurve): their via velocities and the least durations of the segments
that give none, and which given durations no double-S fits.

Via velocities follow the cubic rule (`cubic.via_velocities`: zero where the slope changes
sign, else the mean of the adjacent slopes), the slopes taken over the given durations and,
where none is given, over the segment's least rest-to-rest duration (they are not known
before; the rule needs times). Each segment without a duration then takes the least
duration with those boundary velocities (`double_s.synchronised`), rounded up to whole
controller periods; one with a duration is checked to fit it. The lowering
(`schemes.scurve`) solves every segment again at its time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from trajc import double_s
from trajc.errors import Infeasibility, TaskError
from trajc.limits import Limits
from trajc.modes import Space
from trajc.robot import Robot
from trajc.runs import Run
from trajc.sampling import n_periods
from trajc.schemes import rules
from trajc.schemes.cubic import via_velocities
from trajc.task import Task


@dataclass(frozen=True)
class Timed:
    """durations: the computed ones by segment; velocities (n+1, n_joints): the plan's, the
    via velocities of these runs filled in; infeasible: the durations no double-S fits."""

    durations: dict[int, float]
    velocities: np.ndarray
    infeasible: tuple[Infeasibility, ...] = ()


def plan_runs(
    task: Task,
    robot: Robot,
    limits: Limits,
    runs: tuple[Run, ...],
    positions: np.ndarray,
    velocities: np.ndarray,
) -> Timed:
    velocities = velocities.copy()
    durations: dict[int, float] = {}
    infeasible: list[Infeasibility] = []
    for run in runs:
        wps = task.waypoints[run.first : run.last]
        if not rules(run.scheme).needs_jerk_limit or wps[0].space is not Space.JOINT:
            continue
        q = positions[run.first : run.last + 1]
        given = velocities[run.first : run.last + 1].copy()
        given[[0, -1]] = np.nan_to_num(given[[0, -1]], nan=0.0)
        _check_limits(run, wps, robot, limits, q, given)
        axes = [
            double_s.AxisLimits(float(v), float(a), float(j))
            for v, a, j in zip(limits.velocity, limits.acceleration, limits.jerk)
        ]
        times = [0.0]
        for k, w in enumerate(wps):
            if w.duration is not None:
                times.append(times[-1] + w.duration.value.value)
            else:
                rest = np.zeros(len(axes))
                found = _least(q[k], q[k + 1], rest, rest, axes)
                times.append(times[-1] + (found.duration if found is not None else 1.0))
        v = via_velocities(np.array(times), q, given)
        velocities[run.first : run.last + 1] = v
        for k, w in enumerate(wps):
            index = run.first + k
            try:
                given_duration = None if w.duration is None else w.duration.value.value
                sync = double_s.synchronised(q[k], q[k + 1], v[k], v[k + 1], axes, given_duration)
            except double_s.Infeasible as exc:
                infeasible.append(_infeasible(task, robot, index, w, exc))
                continue
            if w.duration is None and sync.duration == 0.0:
                raise TaskError(
                    w.span,
                    f"{run.scheme.value} segment to '{w.name}' does not move: its least "
                    "duration is 0 s",
                    "give it a 'duration' to hold the position that long",
                )
            if w.duration is None:
                durations[index] = _whole_periods(
                    q[k], q[k + 1], v[k], v[k + 1], axes, sync, task.rate
                )
    return Timed(durations, velocities, tuple(infeasible))


def _whole_periods(q0, q1, v0, v1, axes, sync: double_s.Synchronised, rate: float) -> float:
    """The least duration rounded up to whole controller periods (so the way-points after
    it stay on the controller's grid), where a double-S of that duration exists (a blocked
    interval of a time-synchronised segment can rule it out: then the least one)."""
    rounded = n_periods(sync.duration, rate) / rate
    try:
        double_s.synchronised(q0, q1, v0, v1, axes, rounded)
    except double_s.Infeasible:
        return sync.duration
    return rounded


def _least(q0, q1, v0, v1, axes):
    try:
        return double_s.synchronised(q0, q1, v0, v1, axes)
    except double_s.Infeasible:
        return None


def _check_limits(run: Run, wps, robot: Robot, limits: Limits, q, v) -> None:
    """Every joint the run moves needs finite velocity, acceleration and jerk limits."""
    moving = np.any(np.diff(q, axis=0) != 0, axis=0) | np.any(np.nan_to_num(v) != 0, axis=0)
    missing = [
        f"{kind} of {name}"
        for kind in ("velocity", "acceleration", "jerk")
        for name, m, x in zip(robot.actuated, moving, getattr(limits, kind))
        if m and not math.isfinite(x)
    ]
    if missing:
        raise TaskError(
            wps[0].scheme_span,
            f"a {run.scheme.value} segment needs velocity, acceleration and jerk limits of every "
            f"joint it moves; unknown: {', '.join(missing)}",
            "give them in 'limits:' (e.g. 'limits: {jerk: ...}') or a joint_limits.yaml "
            "('limits: {file: ...}')",
        )


def _infeasible(task: Task, robot: Robot, index: int, w, exc: double_s.Infeasible):
    start = "start" if index == 0 else task.waypoints[index - 1].name
    label = f"scurve segment {index + 1} '{start}'→'{w.name}'"
    joint = f" ({robot.actuated[exc.axis]})" if exc.axis >= 0 else ""
    if math.isfinite(exc.least) and w.duration is not None:
        given = w.duration.value.value
        hint = f"give 'duration' ≥ {exc.least:.6g} s, or none (the least duration)"
        if w.avoid_span is not None and w.duration.span == w.avoid_span:
            # a piece of an `avoid:` segment: its duration is a share of the one written
            owner = w.name.partition(".via")[0]
            hint = (
                f"the 'duration' of '{owner}' is shared among the pieces its 'avoid' vias "
                "make, by path length: give it longer, or none (each piece its least)"
            )
        return Infeasibility(
            w.duration.span,
            f"{label}: no double-S within the velocity, acceleration and jerk limits takes "
            f"{given:.6g} s; the least is {exc.least:.6g} s{joint}",
            hint,
        )
    return Infeasibility(
        w.span,
        f"{label}: {exc}{joint}",
        "lower the way-point 'velocity' or lengthen the segments around it",
    )
