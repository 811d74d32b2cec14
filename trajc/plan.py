"""Resolve a Task against a Robot: the Plan, and the orchestration of the steps that make it.

    values and times (joint_values) → segments and runs (runs) → moving-station rules
    (station_rules) → way-point configurations by IK (configurations, follow) → time-optimal
    runs (optimal, joint_path) → Plan

Every step is a module with one typed entry; this one holds the Plan, the `space: auto`
choice (known before IK) and retiming's `stretched`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

import numpy as np

from trajc import configurations, limits, optimal, rotations, scurve_runs, station_rules, stops
from trajc import runs as run_rules
from trajc import station as stations
from trajc._frozen import readonly
from trajc.configurations import WaypointIk
from trajc.errors import Infeasibility, TaskError
from trajc.follow import CartesianRun, Placement
from trajc.joint_path import IkContext
from trajc.joint_values import Order, or_fill, waypoint_times
from trajc.limits import Limits
from trajc.modes import Constraint, Space
from trajc.optimal import TimeOptimalRun
from trajc.robot import Robot
from trajc.runs import PlannedSegment, Run
from trajc.sampling import TIME_TOLERANCE_S
from trajc.schemes import RunInput, rules
from trajc.task import Task

if TYPE_CHECKING:  # torch: imported only where IK runs
    from trajc.ik import Solver

__all__ = ["CartesianRun", "Limits", "Plan", "PlannedSegment", "Run", "TimeOptimalRun"]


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
    cartesian: dict[int, CartesianRun] = field(default_factory=dict)  # by first segment
    ik: tuple[WaypointIk, ...] = ()
    solver: Solver | None = None  # where the task needs IK
    length_scale: float = 1.0  # the arm's reach, m: scales angular rows of the Jacobian
    singularity_threshold: float = 1e-2
    station: stations.Station = field(default_factory=lambda: stations.Fixed(np.eye(4)))
    optimal: dict[int, TimeOptimalRun] = field(default_factory=dict)  # by first segment
    infeasible: tuple[Infeasibility, ...] = ()  # what IK or the time-optimal solver cannot meet

    def __post_init__(self) -> None:
        for name in ("times", "positions", "velocities", "accelerations", "blend"):
            object.__setattr__(self, name, readonly(getattr(self, name)))

    def run_input(self, run: Run) -> RunInput:
        s = slice(run.first, run.last + 1)
        k = run.scale
        accelerations = self.accelerations[s] / k**2
        for end, point in ((0, run.first), (-1, run.last)):
            accelerations[end] = self.accelerations[point] / self.boundary_scale(point, run) ** 2
        return RunInput(
            self.times[s],
            self.positions[s],
            self.velocities[s] / k,
            accelerations,
            self.blend[s] / k**2,
            (self.limits.velocity, self.limits.acceleration, self.limits.jerk),
            self.limits.jerk / k**3,  # blends stretched with the run, like its accelerations
        )

    def boundary_scale(self, point: int, run: Run) -> float:
        """The stretch that divides the acceleration at way-point `point` where `run` meets
        it: at a Cartesian run's end it is that run's path acceleration (resolve sets it from
        `boundary_accelerations`, for its neighbours to meet), so it stretches with that run,
        the one starting there where two meet; elsewhere it is `run`'s own. Divided by the
        neighbour's stretch instead, a Cartesian run retimed alone kept its unstretched
        acceleration at its first and last knot, a spike within one period that no stretch
        shrank."""
        ends = [r for r in self.runs if r.first in self.cartesian and point in (r.first, r.last)]
        owner = next((r for r in ends if r.first == point), ends[0] if ends else run)
        return owner.scale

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
    return replace(plan, times=times, runs=runs)


def resolve(
    task: Task,
    robot: Robot,
    solver_factory: Callable[[], Solver] | None = None,
    model=None,
) -> Plan:
    """Resolve every way-point and segment of the task for this robot. Pose way-points and
    Cartesian segments need IK: `solver_factory()` builds the solver (trajc.ik.Solver) then,
    so that tasks in joint space never import torch. `model` (trajc.dynamics.Model): the
    torque limits of time-optimal runs need it."""
    task = stops.mark_reversals(choose_spaces(task, robot), robot)
    wps = task.waypoints
    solver = _solver(task, solver_factory)
    task_limits = limits.of_task(task, robot)
    blend = _blend_accelerations(task, robot, task_limits)
    velocities = _given(wps, robot, Order.VELOCITY)
    accels = _given(wps, robot, Order.ACCELERATION)
    times = waypoint_times(wps)
    segments = run_rules.segments_of(wps)
    runs = run_rules.group(segments, wps)
    blend = _run_start_blends(blend, runs, segments)
    for run in runs:
        run_rules.check(run, wps, velocities, blend)
    if task.station.moving:
        station_rules.check(task, runs, times)
    found = configurations.solve(task, robot, solver, runs, times, limits.jerk_ratio(task_limits))
    cartesian = dict(found.cartesian)
    for first, cart in cartesian.items():  # at rest relative to the station
        last = next(r.last for r in runs if r.first == first)
        velocities[first], velocities[last] = cart.boundary_rates
    context = optimal.RunContext(
        task=task,
        robot=robot,
        limits=task_limits,
        model=model,
        cartesian=cartesian,
        ik=IkContext(solver, found.length_scale, task.ik.singularity_threshold),
        positions=found.positions,
        velocities=velocities,
    )
    timed = optimal.plan_runs(context, runs)
    for first in timed.runs:  # its joint path is the time-optimal run's, not a Cartesian one's
        cartesian.pop(first, None)
    for first, cart in cartesian.items():  # the path's accelerations, met by its neighbours
        last = next(r.last for r in runs if r.first == first)
        accels[first], accels[last] = cart.boundary_accelerations
    for first, opt in timed.runs.items():  # a jerk-limited run's moving ends, likewise
        last = next(r.last for r in runs if r.first == first)
        for end, acceleration in opt.moving_end_accelerations().items():
            accels[first if end == 0 else last] = acceleration
    jerk_limited = scurve_runs.plan_runs(
        task, robot, task_limits, runs, found.positions, velocities
    )
    velocities = jerk_limited.velocities
    if timed.runs or jerk_limited.durations:
        times = waypoint_times(wps, {**_computed_durations(timed.runs), **jerk_limited.durations})
    return Plan(
        robot=robot,
        rate=task.rate,
        names=("start",) + tuple(w.name for w in wps),
        times=times,
        positions=found.positions,
        velocities=velocities,
        accelerations=accels,
        blend=blend,
        segments=segments,
        runs=runs,
        limits=task_limits,
        cartesian=cartesian,
        ik=found.ik,
        solver=solver,
        length_scale=found.length_scale,
        singularity_threshold=task.ik.singularity_threshold,
        station=task.station,
        optimal=timed.runs,
        infeasible=found.infeasible + timed.infeasible + jerk_limited.infeasible,
    )


def _solver(task: Task, solver_factory):
    """The IK solver, built only for a task with poses or Cartesian segments."""
    wps = task.waypoints
    needs_ik = task.start_pose is not None or any(
        w.pose is not None or w.space is Space.CARTESIAN for w in wps
    )
    if not needs_ik:
        return None
    if solver_factory is None:
        raise TaskError(wps[0].span, "this task needs inverse kinematics, which is not available")
    return solver_factory()


def _given(wps, robot: Robot, order: Order) -> np.ndarray:
    """(n+1, n_joints) way-point velocities or accelerations as given, NaN where not; the
    program starts at rest."""
    node = "velocity" if order is Order.VELOCITY else "acceleration"
    given = [or_fill(getattr(w, node), robot, order, np.nan) for w in wps]
    return np.array([np.zeros(robot.n_joints), *given])


def _blend_accelerations(task: Task, robot: Robot, task_limits: Limits) -> np.ndarray:
    """(n+1, n_joints) blend accelerations of joint-space lspb segments: as given, else the
    acceleration limit; the run's first point uses its first segment's."""
    blend = np.array(
        [
            or_fill(
                w.blend_acceleration if w.space is Space.JOINT else None,
                robot,
                Order.ACCELERATION,
                np.nan,
            )
            for w in task.waypoints
        ]
    )
    blend = np.where(np.isnan(blend), task_limits.acceleration, blend)
    return np.vstack([blend[:1], blend])


def _run_start_blends(
    blend: np.ndarray, runs: tuple[Run, ...], segments: tuple[PlannedSegment, ...]
) -> np.ndarray:
    """A joint-space blending run that starts after a segment that does not blend (a quintic
    move, a Cartesian line) starts with its first segment's blend acceleration, as a run at
    the program's start does: the point's own row is the segment's that ends there, which
    blends nothing (its `blend:` unset, so the acceleration limit took its place)."""
    out = blend.copy()
    for run in runs:
        if run.first == 0 or not rules(run.scheme).blends:
            continue
        first, before = segments[run.first], segments[run.first - 1]
        if first.space is Space.JOINT and not (
            rules(before.scheme).blends and before.space is Space.JOINT
        ):
            out[run.first] = blend[run.first + 1]
    return out


def _computed_durations(timed: dict[int, TimeOptimalRun]) -> dict[int, float]:
    durations: dict[int, float] = {}
    for first, opt in timed.items():
        indices = range(first, first + len(opt.segment_durations))
        durations.update(zip(indices, opt.segment_durations))
    return durations


def choose_spaces(task: Task, robot: Robot) -> Task:
    """Decide every `space: auto` segment from the TCP travel and rotation between its
    way-points relative to the station (known without IK: poses as written, FK of joint
    way-points placed in the station frame at their times)."""
    if not any(w.space is Space.AUTO for w in task.waypoints):
        return task
    at = Placement(task, robot, waypoint_times(task.waypoints))
    if task.start_pose is not None:
        previous = task.start_pose.matrix
    else:
        previous = at.relative(or_fill(task.start, robot, Order.POSITION, 0.0), 0)
    out = []
    for point, w in enumerate(task.waypoints, start=1):
        if w.hold:
            out.append(w)
            continue
        if w.pose is not None:
            target = w.pose.matrix
        else:
            target = at.relative(or_fill(w.joints, robot, Order.POSITION, 0.0), point)
        if w.space is Space.AUTO:
            w = _auto_space(task, w, previous, target)
        out.append(w)
        previous = target
    return replace(task, waypoints=tuple(out))


def _auto_space(task: Task, w, previous: np.ndarray, target: np.ndarray):
    """Cartesian for a short move (TCP travel and rotation within the task's `auto`), else
    joint space; the way-point remembers why."""
    distance = float(np.linalg.norm(target[:3, 3] - previous[:3, 3]))
    constraint = w.pose.constraint if w.pose is not None else Constraint.FULL
    angle = float(rotations.turn(previous[None], target[None], constraint)[0])
    short = distance <= task.auto_distance and angle <= task.auto_angle
    why = (
        f"TCP travel {distance:.4g} m {'≤' if distance <= task.auto_distance else '>'} "
        f"{task.auto_distance:.4g} m, rotation {math.degrees(angle):.4g}° "
        f"{'≤' if angle <= task.auto_angle else '>'} {math.degrees(task.auto_angle):.4g}°"
    )
    return replace(w, space=Space.CARTESIAN if short else Space.JOINT, space_auto=why)
