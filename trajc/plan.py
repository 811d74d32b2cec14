"""Resolve a Task against a Robot: joint values in SI, way-point times, segments and runs.

Continuous joints are unwrapped: each way-point value is moved by whole turns to the
equivalent nearest the previous way-point, so the joint takes the short way round and the
output never jumps by 2π.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from trajc._frozen import readonly
from trajc.errors import Span, TaskError
from trajc.grammar import Node, Quantity
from trajc.robot import Robot
from trajc.sampling import TIME_TOLERANCE_S
from trajc.schemes import RunInput, Scheme
from trajc.task import Task, Waypoint

_FAMILY = {  # unit family of a joint value by (angular?, derivative order)
    True: ("angle", "angular_velocity", "angular_acceleration", "angular_jerk"),
    False: ("length", "linear_velocity", "linear_acceleration", "linear_jerk"),
}


@dataclass(frozen=True, slots=True)
class Limits:
    """Per actuated joint, chain order, SI; inf = unchecked. velocity already scaled."""

    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    jerk: np.ndarray
    effort: np.ndarray

    def __post_init__(self) -> None:
        for name in ("lower", "upper", "velocity", "acceleration", "jerk", "effort"):
            object.__setattr__(self, name, readonly(getattr(self, name)))


@dataclass(frozen=True, slots=True)
class PlannedSegment:
    """Segment `index` from point index to index + 1; span: its target way-point."""

    index: int
    start: str
    end: str
    space: str
    scheme: Scheme
    span: Span
    at_span: Span | None = None  # set when the target way-point's time is absolute (`at:`)
    retime: bool = False


@dataclass(frozen=True, slots=True)
class Run:
    """Consecutive segments with one scheme: points first..last (inclusive).

    scale: the run's time is stretched by this factor (retiming); velocities at its points
    scale by 1/scale, accelerations (and LSPB blends) by 1/scale², so the path is the same."""

    scheme: Scheme
    first: int
    last: int
    retime: bool = False
    scale: float = 1.0


@dataclass(frozen=True, slots=True)
class Plan:
    """names (n+1,) way-points with the start first; times (n+1,) s; positions, velocities,
    accelerations, blend (n+1, n_joints): SI, NaN where not given."""

    robot: Robot
    rate: float
    names: tuple[str, ...]
    times: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray
    accelerations: np.ndarray
    blend: np.ndarray
    segments: tuple[PlannedSegment, ...]
    runs: tuple[Run, ...]
    limits: Limits

    def run_input(self, run: Run) -> RunInput:
        s = slice(run.first, run.last + 1)
        k = run.scale
        return RunInput(
            self.times[s],
            self.positions[s],
            self.velocities[s] / k,
            self.accelerations[s] / k**2,
            self.blend[s] / k**2,
        )

    def run_of(self, segment: int) -> Run:
        return next(r for r in self.runs if r.first <= segment < r.last)


def stretched(plan: Plan, scales: dict[int, float]) -> Plan:
    """The plan with run i's durations multiplied by scales[i]; later way-points shift.
    A way-point given an absolute time (`at:`) that would move is an error naming it."""
    runs = tuple(replace(r, scale=r.scale * scales.get(i, 1.0)) for i, r in enumerate(plan.runs))
    durations = np.diff(plan.times)
    for i, run in enumerate(plan.runs):
        durations[run.first : run.last] *= scales.get(i, 1.0)
    times = np.concatenate([[0.0], np.cumsum(durations)])
    for seg in plan.segments:
        old, new = plan.times[seg.index + 1], times[seg.index + 1]
        if seg.at_span is not None and abs(new - old) > TIME_TOLERANCE_S:
            raise TaskError(
                seg.at_span,
                f"retiming moves way-point '{seg.end}' from its 'at' time {old:.6g} s "
                f"to {new:.6g} s",
                "give it a 'duration' instead, or lengthen the segments before it",
            )
    return replace(plan, times=readonly(times), runs=runs)


def resolve(task: Task, robot: Robot) -> Plan:
    """Resolve every way-point and segment of the task for this robot."""
    n_joints = robot.n_joints
    angular = [robot.joint(n).is_angular for n in robot.actuated]
    wps = task.waypoints

    def values(node: Node | None, kind: int, fill: float) -> np.ndarray:
        if node is None:
            return np.full(n_joints, fill)
        return per_joint(node, robot, angular, kind)

    positions = np.array([values(task.start, 0, 0.0)] + [values(w.joints, 0, 0.0) for w in wps])
    _unwrap_continuous(positions, robot)
    velocities = np.array([np.zeros(n_joints)] + [values(w.velocity, 1, np.nan) for w in wps])
    accels = np.array([np.zeros(n_joints)] + [values(w.acceleration, 2, np.nan) for w in wps])
    limits = _limits(task, robot, angular)
    blend = np.array([values(w.blend_acceleration, 2, np.nan) for w in wps])
    blend = np.where(np.isnan(blend), limits.acceleration, blend)
    blend = np.vstack([blend[:1], blend])  # the run's first point uses its first segment's
    names = ("start",) + tuple(w.name for w in wps)
    segments = tuple(
        PlannedSegment(
            i,
            names[i],
            names[i + 1],
            w.space,
            w.scheme,
            w.span,
            w.at.span if w.at is not None else None,
            w.retime,
        )
        for i, w in enumerate(wps)
    )
    runs = _runs(segments)
    for run in runs:
        _check_run(run, wps, velocities, accels, blend)
    return Plan(
        robot,
        task.rate,
        names,
        readonly(_times(wps)),
        readonly(positions),
        readonly(velocities),
        readonly(accels),
        readonly(blend),
        segments,
        runs,
        limits,
    )


def per_joint(node: Node, robot: Robot, angular: list[bool], kind: int) -> np.ndarray:
    """A PerJoint node → (n_joints,) SI array; kind 0/1/2 = position/velocity/acceleration."""
    names, value = robot.actuated, node.value
    if isinstance(value, Node):
        items = [value] * len(names)
    elif isinstance(value, list):
        if len(value) != len(names):
            raise TaskError(
                node.span,
                f"expected {len(names)} values (one per joint: {', '.join(names)}), "
                f"got {len(value)}",
            )
        items = value
    else:
        unknown = [k for k in value if k not in names]
        if unknown:
            raise TaskError(
                value[unknown[0]].span,
                f"unknown joint {unknown[0]!r}",
                "joints: " + ", ".join(names),
            )
        missing = [n for n in names if n not in value]
        if missing:
            raise TaskError(node.span, f"no value for joint(s) {', '.join(missing)}")
        items = [value[n] for n in names]
    return np.array([_si(item, angular[i], kind, names[i]) for i, item in enumerate(items)])


def _si(item: Node, angular: bool, kind: int, joint: str) -> float:
    q: Quantity = item.value
    if q.family is not None and q.family != _FAMILY[angular][kind]:
        what = "revolute" if angular else "prismatic"
        raise TaskError(item.span, f"joint '{joint}' is {what}; a {q.family} does not fit it")
    return q.value


def _unwrap_continuous(positions: np.ndarray, robot: Robot) -> None:
    for j, name in enumerate(robot.actuated):
        if robot.joint(name).kind == "continuous":
            for k in range(1, len(positions)):
                turns = np.round((positions[k, j] - positions[k - 1, j]) / (2 * math.pi))
                positions[k, j] -= turns * 2 * math.pi


def _times(wps: tuple[Waypoint, ...]) -> np.ndarray:
    times = [0.0]
    for wp in wps:
        if wp.at is not None:
            t = wp.at.value.value
            if t <= times[-1]:
                raise TaskError(
                    wp.at.span,
                    f"way-point '{wp.name}' at {t} s is not after the previous one ({times[-1]} s)",
                    "times must increase",
                )
        else:
            t = times[-1] + wp.duration.value.value
        times.append(t)
    return np.array(times)


def _limits(task: Task, robot: Robot, angular: list[bool]) -> Limits:
    acc = (
        per_joint(task.acceleration_limit, robot, angular, 2)
        if task.acceleration_limit is not None
        else np.full(robot.n_joints, np.inf)
    )
    jerk = (
        per_joint(task.jerk_limit, robot, angular, 3)
        if task.jerk_limit is not None
        else np.full(robot.n_joints, np.inf)
    )
    return Limits(
        robot.limit_array("lower"),
        robot.limit_array("upper"),
        robot.limit_array("velocity") * task.velocity_scale,
        acc,
        jerk,
        robot.limit_array("effort"),
    )


def _runs(segments: tuple[PlannedSegment, ...]) -> tuple[Run, ...]:
    runs: list[Run] = []
    for seg in segments:
        if runs and runs[-1].scheme == seg.scheme and seg.space == segments[runs[-1].first].space:
            first = segments[runs[-1].first]
            if seg.retime != first.retime:
                raise TaskError(
                    seg.span,
                    f"'retime' of segment '{seg.start}'→'{seg.end}' differs from the rest of "
                    f"its {seg.scheme.value} run, which is stretched as one curve",
                    "give every segment of the run the same 'retime'",
                )
            runs[-1] = replace(runs[-1], last=seg.index + 1)
        else:
            runs.append(Run(seg.scheme, seg.index, seg.index + 1, seg.retime))
    return tuple(runs)


def _check_run(run: Run, wps, velocities, accels, blend) -> None:
    """Reject options a scheme would otherwise have to ignore."""
    for point in range(max(run.first, 1), run.last + 1):
        wp = wps[point - 1]
        interior = run.first < point < run.last
        if wp.velocity is not None and interior and run.scheme in (Scheme.SPLINE, Scheme.LSPB):
            raise TaskError(
                wp.velocity.span,
                f"'velocity' at '{wp.name}' inside a {run.scheme.value} run is set by the scheme",
                "remove it, or change the scheme of one adjacent segment to end the run here",
            )
        at_run_end = wp.velocity is not None and not interior
        if at_run_end and run.scheme is Scheme.LSPB and np.any(velocities[point] != 0):
            raise TaskError(
                wp.velocity.span,
                "an lspb run starts and ends at rest; a non-zero 'velocity' cannot be met",
            )
        if wp.acceleration is not None and run.scheme is not Scheme.QUINTIC:
            raise TaskError(
                wp.acceleration.span, "'acceleration' at a way-point needs scheme 'quintic'"
            )
    if run.scheme is Scheme.LSPB:
        for point in range(run.first, run.last + 1):
            if np.any(np.isinf(blend[point])):
                wp = wps[max(point, 1) - 1]
                raise TaskError(
                    wp.scheme_span,
                    f"lspb segment to '{wp.name}' needs a blend acceleration",
                    "give 'blend: {acceleration: ...}' or 'limits: {acceleration: ...}'",
                )
