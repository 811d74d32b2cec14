"""Resolve a Task against a Robot: joint values in SI, way-point times, segments and runs.

Continuous joints are unwrapped: each way-point value is moved by whole turns to the
equivalent nearest the previous way-point, so the joint takes the short way round and the
output never jumps by 2π.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from trajc import rotations, timeopt
from trajc import station as stations
from trajc._frozen import readonly
from trajc.cartesian import BlendInfeasible, CartesianRunSpec, follow_times
from trajc.errors import InfeasibleError, Span, TaskError
from trajc.grammar import Node, Quantity
from trajc.robot import Robot
from trajc.sampling import TIME_TOLERANCE_S, n_periods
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
    space_auto: str = ""  # with `space: auto`: why `space` was chosen
    hold: bool = False  # the tool stays at the previous pose relative to the station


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


@dataclass(frozen=True)
class CartesianRun:
    """A run of Cartesian segments: what defines its path, and the geometric IK continuation
    along it at normalised times u = (t − t_first)/(t_last − t_first) (k,), joint values
    (k, n) — invariant under retiming, which stretches the run uniformly."""

    spec: CartesianRunSpec
    followed_u: np.ndarray
    followed_q: np.ndarray
    followed_slopes: np.ndarray  # dq/du there (k, n): the exact rates the path demands
    boundary_rates: np.ndarray  # (2, n) joint rates at its ends, at rest on the station


@dataclass(frozen=True)
class TimeOptimalRun:
    """A time-optimal run: its chord-length path, the optimal profile (rounded up to whole
    controller periods), the durations of its segments, the user's bounds (s, NaN where none)
    and the limit shrink that made the result hold between grid points (≥ 1)."""

    path: timeopt.ChordPath
    profile: timeopt.Profile
    segment_durations: tuple[float, ...]
    bounds: tuple[float, ...]
    margin: float
    cartesian: CartesianAlong | None = None  # a Cartesian segment's: its path through IK


@dataclass(frozen=True, slots=True)
class IkCandidates:
    """IK answers per target (n,) and candidate (c,): q (n, c, n_joints), errors (n, c) m and
    rad by numpy FK, ok (n, c): within the tolerances (the shape of trajc.ik.IkSolutions)."""

    q: np.ndarray
    position_error: np.ndarray
    orientation_error: np.ndarray
    ok: np.ndarray


@dataclass(frozen=True, slots=True)
class WaypointIk:
    """How a pose way-point was solved: errors by numpy FK (m, rad), candidates that met the
    tolerances out of those tried, and what the pose constrained ("full", "axis",
    "position")."""

    name: str
    position_error: float
    orientation_error: float
    solutions: int
    starts: int
    constraint: str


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
    solver: object | None = None  # trajc.ik.Solver where the task needs IK
    length_scale: float = 1.0  # the arm's reach, m: scales angular rows of the Jacobian
    singularity_threshold: float = 1e-2
    station: stations.Station = field(default_factory=lambda: stations.Fixed(np.eye(4)))
    optimal: dict[int, TimeOptimalRun] = field(default_factory=dict)  # by first segment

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


def resolve(
    task: Task,
    robot: Robot,
    solver_factory: Callable[[], object] | None = None,
    model=None,
) -> Plan:
    """Resolve every way-point and segment of the task for this robot. Pose way-points and
    Cartesian segments need IK: `solver_factory()` builds the solver (trajc.ik.Solver) then,
    so that tasks in joint space never import torch. `model` (trajc.dynamics.Model): the
    torque limits of time-optimal runs need it."""
    n_joints = robot.n_joints
    angular = [robot.joint(n).is_angular for n in robot.actuated]

    def values(node: Node | None, kind: int, fill: float) -> np.ndarray:
        if node is None:
            return np.full(n_joints, fill)
        return per_joint(node, robot, angular, kind)

    task = _choose_spaces(task, robot, values)
    wps = task.waypoints
    needs_ik = task.start_pose is not None or any(
        w.pose is not None or w.space == "cartesian" for w in wps
    )
    if needs_ik and solver_factory is None:
        raise TaskError(wps[0].span, "this task needs inverse kinematics, which is not available")
    solver = solver_factory() if needs_ik else None
    limits = _limits(task, robot, angular)
    blend = np.array(
        [values(w.blend_acceleration if w.space == "joint" else None, 2, np.nan) for w in wps]
    )
    blend = np.where(np.isnan(blend), limits.acceleration, blend)
    blend = np.vstack([blend[:1], blend])  # the run's first point uses its first segment's
    velocities = np.array([np.zeros(n_joints)] + [values(w.velocity, 1, np.nan) for w in wps])
    accels = np.array([np.zeros(n_joints)] + [values(w.acceleration, 2, np.nan) for w in wps])
    names = ("start",) + tuple(w.name for w in wps)
    times = _times(wps)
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
            w.space_auto,
            w.hold,
        )
        for i, w in enumerate(wps)
    )
    runs = _runs(segments, wps)
    for run in runs:
        _check_run(run, wps, velocities, accels, blend)
    if task.station.moving:
        _check_moving(task, runs, times)
    configurations = _Configurations(task, robot, solver, values, runs, times)
    positions = configurations.solve()
    for first, cart in configurations.cartesian.items():  # at rest relative to the station
        last = next(r.last for r in runs if r.first == first)
        velocities[first], velocities[last] = cart.boundary_rates
    ik_context = (solver, configurations.length_scale, task.ik.singularity_threshold)
    optimal = _time_optimal(
        task,
        robot,
        runs,
        positions,
        limits,
        model,
        configurations.cartesian,
        ik_context,
        velocities,
    )
    for first in optimal:  # its joint path is the time-optimal run's, not a Cartesian one's
        configurations.cartesian.pop(first, None)
    if optimal:
        durations = {}
        for first, opt in optimal.items():
            durations.update(
                zip(range(first, first + len(opt.segment_durations)), opt.segment_durations)
            )
        times = _times(wps, durations)
    return Plan(
        robot,
        task.rate,
        names,
        readonly(times),
        readonly(positions),
        readonly(velocities),
        readonly(accels),
        readonly(blend),
        segments,
        runs,
        limits,
        configurations.cartesian,
        tuple(configurations.ik),
        solver,
        configurations.length_scale,
        task.ik.singularity_threshold,
        task.station,
        optimal,
    )


class _Configurations:
    """Joint values of every way-point in program order: as written, or by IK from the
    previous way-point's configuration (closest solution; along the path for Cartesian
    segments). Poses are kept in the station frame and placed in the base frame at the
    way-point's time, S(t)·P: on a moving station a way-point reached at t is at its pose
    relative to the station as it is at t."""

    def __init__(self, task: Task, robot: Robot, solver, values, runs, times) -> None:
        self.task, self.robot, self.solver, self.values = task, robot, solver, values
        self.runs = {run.first: run for run in runs}
        self.times = times
        self.cartesian: dict[int, CartesianRun] = {}
        self.ik: list[WaypointIk] = []
        self.length_scale = length_scale(robot, task)
        self.station = task.station

    def tcp(self, q: np.ndarray) -> np.ndarray:
        return _tcp(self.task, self.robot, q)

    def placed(self, pose: np.ndarray, point: int) -> np.ndarray:
        """A station-frame pose in the base frame at way-point `point`'s time."""
        return stations.at(self.station, self.times[point]) @ pose

    def relative(self, q: np.ndarray, point: int) -> np.ndarray:
        """The TCP pose of joint values q in the station frame at way-point `point`'s time."""
        return rotations.inverse(stations.at(self.station, self.times[point])) @ self.tcp(q)[0]

    def prepare(self) -> None:
        """Multi-start IK of every pose way-point solved in joint space (and a start pose),
        all in one batch per kind of constraint: the per-iteration overhead is shared, and
        each target's answers stay independent of the batch (seeded by name)."""
        task = self.task
        default = self.values(task.start, 0, 0.0) if task.start is not None else None
        jobs = []  # (name, target, constraint, seed)
        if task.start_pose is not None:
            seed = self.values(task.start_seed, 0, 0.0)
            target = self.placed(task.start_pose.matrix, 0)
            jobs.append(("start", target, task.start_pose.constraint, seed))
        for point, wp in enumerate(task.waypoints, start=1):
            if wp.pose is not None and wp.space != "cartesian":
                seed = self.values(wp.seed, 0, 0.0) if wp.seed is not None else default
                if seed is None:
                    seed = np.zeros(self.robot.n_joints)
                target = self.placed(wp.pose.matrix, point)
                jobs.append((wp.name, target, wp.pose.constraint, seed))
        self.prepared = {}
        for constraint in ("full", "axis", "position"):
            group = [j for j in jobs if j[2] == constraint]
            if not group:
                continue
            found = self.solver.solve(
                np.array([j[1] for j in group]),
                np.array([j[3] for j in group])[:, None],
                constraint,
                np.array([_key(j[0]) for j in group]),
            )
            for k, job in enumerate(group):
                self.prepared[job[0]] = (
                    found.q[k],
                    found.position_error[k],
                    found.orientation_error[k],
                    found.ok[k],
                )

    def solve(self) -> np.ndarray:
        """Joint values at every way-point. Tracks the previous way-point's pose in the
        station frame (`self.previous_pose`: as asked for where the pose is full, else FK of
        its solution) and what it constrained, from which Cartesian runs and holds start."""
        task = self.task
        if self.solver is not None:
            self.prepare()
        if task.start_pose is not None:
            seed = self.values(task.start_seed, 0, 0.0)
            constraint = task.start_pose.constraint
            previous = self.closest(
                "start",
                task.start_pose.span,
                seed,
                self.placed(task.start_pose.matrix, 0),
                constraint,
                task.start_branch,
                0,
            )
            self.previous_constraint = constraint
            self.previous_pose = (
                task.start_pose.matrix if constraint == "full" else self.relative(previous, 0)
            )
        else:
            previous = self.values(task.start, 0, 0.0)
            self.previous_constraint = "full"
            self.previous_pose = self.relative(previous, 0)
        out = [previous]
        wps = self.task.waypoints
        index = 0
        while index < len(wps):
            wp = wps[index]
            if wp.space == "cartesian":
                run = self.runs[index]
                configurations = self.follow(run, previous)
                out.extend(configurations)
                previous = configurations[-1]
                index = run.last
                continue
            point = index + 1
            if wp.pose is not None:
                constraint = wp.pose.constraint
                target = self.placed(wp.pose.matrix, point)
                q = self.closest(
                    wp.name, wp.pose.span, previous, target, constraint, wp.branch, point
                )
            else:
                q = _unwrapped(self.values(wp.joints, 0, 0.0), previous, self.robot)
                constraint = "full"
            out.append(q)
            previous = q
            self.previous_constraint = constraint
            full_pose = wp.pose is not None and constraint == "full"
            self.previous_pose = wp.pose.matrix if full_pose else self.relative(q, point)
            index += 1
        return np.array(out)

    def target(self, wp: Waypoint, previous: np.ndarray, point: int, start: np.ndarray):
        """The TCP pose (station frame) a way-point of a Cartesian run asks for: its pose, FK
        of its joints at its time, or for a hold the pose the run is at (`start`)."""
        if wp.hold:
            return start
        if wp.pose is not None:
            return wp.pose.matrix
        return self.relative(
            _unwrapped(self.values(wp.joints, 0, 0.0), previous, self.robot), point
        )

    def closest(self, name: str, span: Span, previous, target, constraint: str, branch, point: int):
        """The IK solution closest to `previous` that lies on the `branch` asked for, among
        Newton from `previous` itself and the prepared multi-start candidates (way-point
        `point`: its time places a moving station)."""
        q0, pos0, rot0, ok0 = self.prepared[name]
        near = self.solver.refine(target[None], previous[None], constraint)
        found = IkCandidates(
            np.vstack([near.q[0], q0])[None],
            np.concatenate([near.position_error[0], pos0])[None],
            np.concatenate([near.orientation_error[0], rot0])[None],
            np.concatenate([near.ok[0], ok0])[None],
        )
        ok = found.ok[0]
        if not np.any(ok):
            raise self.unreachable(name, span, target, found, point, constraint)
        if branch is not None:
            signs = _branch_signs(branch, self.robot)
            on_branch = np.all((signs == 0) | (np.sign(self.wrapped(found.q[0])) == signs), axis=1)
            if not np.any(ok & on_branch):
                asked = ", ".join(
                    f"{n} {'positive' if g > 0 else 'negative'}"
                    for n, g in zip(self.robot.actuated, signs)
                    if g != 0
                )
                raise InfeasibleError(
                    branch.span,
                    f"no IK solution of '{name}' found among {len(ok)} starts has {asked}",
                    "drop or change 'branch', or give a 'seed' on that branch",
                )
            ok = ok & on_branch
        candidates = np.array([_unwrapped(q, previous, self.robot) for q in found.q[0][ok]])
        distance = np.linalg.norm(candidates - previous, axis=1)
        best = int(np.argmin(distance))  # ties: the first, i.e. Newton from `previous`
        index = np.nonzero(ok)[0][best]
        self.ik.append(
            WaypointIk(
                name,
                float(found.position_error[0, index]),
                float(found.orientation_error[0, index]),
                int(np.count_nonzero(ok)),
                len(ok),
                constraint,
            )
        )
        return candidates[best]

    def wrapped(self, q: np.ndarray) -> np.ndarray:
        """Angular joint values wrapped into [−π, π): the branch a value lies on does not
        change by whole turns (a UR elbow at −270° is the elbow at +90°)."""
        angular = np.array([self.robot.joint(n).is_angular for n in self.robot.actuated])
        return np.where(angular, (q + math.pi) % (2 * math.pi) - math.pi, q)

    def unreachable(
        self, name: str, span: Span, target: np.ndarray, found, point: int, constraint: str
    ) -> InfeasibleError:
        origin, reach = self.robot.reach()[0], self.length_scale
        distance = float(np.linalg.norm(target[:3, 3] - origin))
        score = found.position_error[0] + found.orientation_error[0] * reach
        best = int(np.argmin(score))
        pos, rot = found.position_error[0, best], found.orientation_error[0, best]
        where = (
            f"the target is {distance:.4g} m from the first joint, beyond the arm's reach of "
            f"{reach:.4g} m"
            if distance > reach
            else f"the target is {distance:.4g} m from the first joint, within the reach of "
            f"{reach:.4g} m, so the orientation or the joint limits exclude it"
        )
        hint = "move the way-point (or the station), change its orientation, or give a 'seed'"
        if self.solver.tolerance_advice(pos, rot, constraint)[0]:  # missed by a hair
            where, hint = self.solver.tolerance_advice(pos, rot, constraint)
        when = ""
        if self.station.moving:
            t = float(self.times[point])
            when = f" at t={t:.6g} s, where the moving station has taken it"
            hint = self.earlier(target, t, constraint, name)
        return InfeasibleError(
            span,
            f"way-point '{name}' is unreachable{when}: best error {pos:.3g} m, {rot:.3g} rad "
            f"from {found.q.shape[1]} starts; {where}",
            hint,
        )

    def earlier(self, target: np.ndarray, t: float, constraint: str, name: str) -> str:
        """On a moving station: the latest time before t (of 32 tried from 0) at which the
        way-point's pose would be reachable, as a suggestion."""
        relative = rotations.inverse(stations.at(self.station, t)) @ target
        tries = np.linspace(0.0, t, 33)[:-1]
        targets = self.station.poses(tries) @ relative
        seeds = np.zeros((len(tries), 1, self.robot.n_joints))
        found = self.solver.solve(targets, seeds, constraint, np.full(len(tries), _key(name)))
        reachable = np.nonzero(found.ok.any(axis=1))[0]
        if not len(reachable):
            return "it is out of reach at every earlier time too: move the way-point or the station"
        return (
            f"the part is within reach at t={tries[reachable[-1]]:.4g} s: reach '{name}' "
            "earlier ('at' or shorter durations before it), or shift the station's 'time'"
        )

    def follow(self, run: Run, previous: np.ndarray) -> list[np.ndarray]:
        """IK continuation along a run of Cartesian segments from `previous`: the joint values
        at each of its later way-point times (a blended run approaches its vias, so those are
        the configurations it passes then, not IK of the via poses). The path is defined in
        the station frame and followed in the base frame, S(t)·P(t)."""
        from trajc import ik  # torch: only tasks that need IK get here

        wps = self.task.waypoints[run.first : run.last]
        first = wps[0]
        if first.hold:
            constraint = self.previous_constraint
        else:
            constraint = first.pose.constraint if first.pose is not None else "full"
        # from the exact pose the previous way-point asked for, not FK of its IK solution
        points = [self.previous_pose]
        for point, w in enumerate(wps, start=run.first + 1):
            pose = self.target(w, previous, point, points[-1])
            if constraint == "axis":  # turn the tool axis the shortest way, nothing more
                turn = rotations.rotation_between(points[-1][:3, 2], pose[:3, 2])
                pose = rotations.pose(turn @ points[-1][:3, :3], pose[:3, 3])
            points.append(pose)
        points = np.array(points)
        spec = CartesianRunSpec(
            points,
            first.scheme,
            first.orientation,
            constraint,
            *_run_blend(wps),
            station=self.station,
        )
        times = self.times[run.first : run.last + 1]
        try:
            curve = spec.curve(times)
        except BlendInfeasible as exc:
            wp = wps[exc.segment]
            raise TaskError(
                wp.scheme_span,
                f"Cartesian lspb segment to '{wp.name}' {exc}",
                "raise 'blend: {acceleration: ...}' or lengthen the segment",
            ) from None
        except ValueError:  # Euler angles singular for this rotation
            raise TaskError(
                first.span,
                f"the rotation to '{first.name}' has a pitch of ±90° about the start "
                "orientation, where roll-pitch-yaw angles are singular",
                "use 'orientation: slerp' for this segment",
            ) from None
        result = ik.follow(
            self.solver,
            curve.poses,
            previous,
            follow_times(curve),
            constraint,
            self.length_scale,
        )
        if not isinstance(result, tuple):
            raise self.follow_failure(run, result)
        followed_t, followed_q = result
        duration = times[-1] - times[0]
        fd = np.gradient(followed_q, followed_t, axis=0)
        rates = ik.joint_rates(self.solver, followed_q, curve.twist(followed_t), fd, constraint)
        ends = followed_q[[0, -1]]
        if self.station.moving:  # at rest on the station: the tool moves with it
            _, carried = stations.compose(
                self.station, times[[0, -1]], points[[0, -1]], np.zeros((2, 6))
            )
            boundary = ik.joint_rates(self.solver, ends, carried, np.zeros_like(ends), constraint)
        else:
            boundary = np.zeros_like(ends)
        self.cartesian[run.first] = CartesianRun(
            spec,
            readonly((followed_t - times[0]) / duration),
            readonly(followed_q),
            readonly(rates * duration),
            readonly(boundary),
        )
        at_vias = ik.interpolate(times[1:], followed_t, followed_q)
        at_vias[-1] = followed_q[-1]
        last = wps[-1]
        if last.joints is not None:
            given = _unwrapped(self.values(last.joints, 0, 0.0), at_vias[-1], self.robot)
            if np.max(np.abs(at_vias[-1] - given)) > 1e-6:
                raise TaskError(
                    last.space_span,
                    f"the Cartesian path to '{last.name}' arrives in another configuration "
                    f"than its joints (by {np.max(np.abs(at_vias[-1] - given)):.3g})",
                    "give the way-point as a 'pose', or move there in joint space",
                )
        self.previous_constraint = constraint
        self.previous_pose = (
            points[-1] if constraint == "full" else self.relative(at_vias[-1], run.last)
        )
        return list(at_vias)

    def follow_failure(self, run: Run, result) -> InfeasibleError:
        times = self.times
        k = int(
            np.clip(np.searchsorted(times, result.s, side="right") - 1, run.first, run.last - 1)
        )
        wp = self.task.waypoints[k]
        start = "start" if k == 0 else self.task.waypoints[k - 1].name
        share = (result.s - times[k]) / (times[k + 1] - times[k])
        if result.cause:  # the path leaves what the arm can do (trajc.ik.off_range)
            cause = result.cause
        elif result.sigma_min < self.task.ik.singularity_threshold:
            cause = (
                f"the smallest singular value of the reach-scaled Jacobian falls to "
                f"{result.sigma_min:.3g} there (threshold "
                f"{self.task.ik.singularity_threshold:.3g}): a singularity"
            )
        elif result.branch_jump:
            cause = f"the joints would jump by {result.jump:.3g} (an IK branch change)"
        else:
            cause = (
                f"IK reaches only {result.position_error:.3g} m, "
                f"{result.orientation_error:.3g} rad: the path leaves the workspace or "
                "the joint limits"
            )
        return InfeasibleError(
            wp.space_span,
            f"Cartesian segment '{start}'→'{wp.name}' cannot be followed at t={result.s:.6g} s "
            f"({100 * share:.3g}% of the segment): {cause}",
            moving_hint(self.station, wp.name, result.s)
            or "add a way-point to go around, or use 'space: joint' for this move",
        )


def moving_hint(station: stations.Station, name: str, t: float) -> str:
    """What to do when a path on a moving station fails at time t: be done before then."""
    if not station.moving:
        return ""
    return (
        f"the station carries the path out of the arm's reach or dexterity by t={t:.6g} s: "
        f"reach '{name}' before then (shorter durations or an earlier 'at'), or shift the "
        "station's 'time' so the part arrives earlier"
    )


def _check_moving(task: Task, runs: tuple[Run, ...], times: np.ndarray) -> None:
    """What a moving station rules out. Joint-space runs next to a Cartesian run start or end
    at the joint rates that carry the tool with the station, which lspb and time-optimal
    runs (at rest at their ends) cannot; the program starts and ends at rest, so it cannot
    begin or end on the moving station; retiming would move every way-point on it."""
    wps, span = task.waypoints, task.station_span
    cartesian = [wps[r.first].space == "cartesian" for r in runs]
    if cartesian[0] or cartesian[-1]:
        w = wps[runs[0].first] if cartesian[0] else wps[runs[-1].first]
        raise TaskError(
            w.space_span,
            f"the program {'starts' if cartesian[0] else 'ends'} with a Cartesian segment on a "
            "moving station: the tool would have to jump to (or from) the station's speed",
            "add a joint-space move at the start and at the end",
        )
    for i, run in enumerate(runs):
        w = wps[run.first]
        if run.retime:
            raise TaskError(
                span,
                "retiming cannot be combined with a moving station: stretching time moves "
                f"where the part is at every way-point (segment to '{w.name}' asks for it)",
                "lengthen the durations the violation hints name instead",
            )
        if run.scheme is Scheme.TIME_OPTIMAL:
            raise TaskError(
                w.scheme_span,
                "time-optimal segments cannot be combined with a moving station: the times "
                "of the way-points on it must be known before IK",
                "give this segment a scheme and a duration",
            )
        next_to = (i > 0 and cartesian[i - 1]) or (i + 1 < len(runs) and cartesian[i + 1])
        if run.scheme is Scheme.LSPB and not cartesian[i] and next_to:
            raise TaskError(
                w.scheme_span,
                "an lspb joint-space run starts and ends at rest, but next to a Cartesian "
                "segment on a moving station it must move with the station",
                "use cubic, spline or quintic for this move",
            )
        if cartesian[i]:
            for point in (run.first, run.last):
                given = wps[point - 1].velocity if point > 0 else None
                if given is not None:
                    raise TaskError(
                        given.span,
                        "on a moving station a Cartesian run starts and ends at rest relative "
                        "to the station, so its joint velocity there is set by the station",
                        "remove 'velocity'",
                    )
    if isinstance(task.station, stations.Profile):
        lo, hi = task.station.window
        if lo > TIME_TOLERANCE_S or hi < times[-1] - TIME_TOLERANCE_S:
            raise TaskError(
                task.station.span,
                f"the program runs from t=0 to {times[-1]:.6g} s but the station profile "
                f"covers t={lo:.6g}–{hi:.6g} s",
                "extend the profile, or shift it with the station's 'time'",
            )


def _run_blend(wps) -> tuple[float, float]:
    """The tool's blend accelerations of an lspb run (m/s², rad/s²): one value for the run."""
    first = wps[0]
    if first.scheme is not Scheme.LSPB:
        return math.nan, math.inf
    found = []
    for wp in wps:
        node = wp.blend_acceleration
        if node is None or not isinstance(node.value, Node):
            raise TaskError(
                node.span if node is not None else wp.scheme_span,
                f"Cartesian lspb segment to '{wp.name}' needs one blend acceleration of the tool",
                "give 'blend: {acceleration: ...}' in m/s² (rad/s² for a pure rotation)",
            )
        angular = wp.blend_angular.value.value if wp.blend_angular is not None else math.inf
        found.append((node.value.value.value, angular, node.span))
    for a, alpha, span in found[1:]:
        if (a, alpha) != found[0][:2]:
            raise TaskError(
                span,
                "the segments of a Cartesian lspb run share one blend",
                "give every segment of the run the same 'blend'",
            )
    return found[0][0], found[0][1]


def _time_optimal(
    task: Task,
    robot: Robot,
    runs,
    positions,
    limits: Limits,
    model=None,
    cartesian: dict | None = None,
    ik_context=None,
    velocities: np.ndarray | None = None,
) -> dict:
    """Solve every time-optimal run (joint space, rest to rest) for its fastest timing, under
    the velocity and acceleration limits and, with a dynamic `model` and effort limits, the
    torque limits."""
    out = {}
    wps = task.waypoints
    times = _times(wps)
    for run in runs:
        if run.scheme is not Scheme.TIME_OPTIMAL:
            continue
        seg_wps = wps[run.first : run.last]
        first = seg_wps[0]
        if not np.all(np.isfinite(limits.acceleration)):
            raise TaskError(
                first.scheme_span,
                "a time-optimal segment needs acceleration limits for every joint",
                "give 'limits: {acceleration: ...}'",
            )
        points = positions[run.first : run.last + 1]
        # the joint velocities it starts and ends with (rest unless given): along the path
        ends = [np.nan_to_num(velocities[k], nan=0.0) for k in (run.first, run.last)]
        speeds = tuple(float(np.linalg.norm(e)) for e in ends)
        along = None
        if first.space == "cartesian":
            path, along = _cartesian_joint_path(cartesian[run.first], ik_context, first)
        else:
            try:
                path = timeopt.chord_path(points, ends[0], ends[1])
            except ValueError:
                raise TaskError(
                    first.scheme_span,
                    "consecutive way-points of a time-optimal run coincide: there is no path "
                    "to time",
                ) from None
        torque = model if model is not None and np.any(np.isfinite(limits.effort)) else None
        try:
            profile, margin = _verified_profile(path, limits, robot.actuated, torque, speeds)
        except timeopt.ToppInfeasible as exc:
            k = int(
                np.clip(np.searchsorted(path.knots, exc.s, side="right") - 1, 0, len(seg_wps) - 1)
            )
            w = seg_wps[k]
            start = "start" if run.first + k == 0 else wps[run.first + k - 1].name
            share = (exc.s - path.knots[k]) / (path.knots[k + 1] - path.knots[k])
            raise InfeasibleError(
                w.scheme_span,
                f"time-optimal segment '{start}'→'{w.name}' is infeasible at path position "
                f"s={exc.s:.6g} of {path.length:.6g} ({100 * share:.3g}% of the segment; the "
                f"run starts at t={times[run.first]:.6g} s), joint {robot.actuated[exc.joint]}: "
                f"{exc}",
                "no timing can pass this point: reduce the payload, move the way-points, or "
                "raise 'effort_scale'",
            ) from None
        if not any(speeds):  # a whole number of periods; a moving end keeps its speed
            total = profile.duration
            profile = profile.stretched(n_periods(total, task.rate) / task.rate / total)
        at_knots = profile.time_at(path.knots)
        durations = tuple(float(d) for d in np.diff(at_knots))
        bounds = tuple(
            w.duration.value.value if w.duration is not None else math.nan for w in seg_wps
        )
        for w, d, b in zip(seg_wps, durations, bounds):
            if d > b + TIME_TOLERANCE_S:
                raise InfeasibleError(
                    w.duration.span,
                    f"time-optimal segment to '{w.name}' needs {d:.6g} s under the limits, "
                    f"more than its bound of {b:.6g} s",
                    "raise the bound, or relax the velocity, acceleration or effort limits",
                )
        out[run.first] = TimeOptimalRun(path, profile, durations, bounds, margin, along)
    return out


@dataclass(frozen=True)
class CartesianAlong:
    """A time-optimal Cartesian segment's joint path: the IK solutions at its grid of path
    fractions σ (s = σ·measure, measure: its length in m, or its angle in rad for a pure
    rotation), and what IK met there and between (largest errors at the samples and at the
    midpoints of the spline through them; σ_min and manipulability with their σ)."""

    measure: float
    position_error: float
    orientation_error: float
    between_position: float
    between_orientation: float
    sigma_min: float
    sigma_at: float
    manipulability: float
    manipulability_at: float
    start: np.ndarray  # (4, 4) TCP poses at its ends, station frame
    end: np.ndarray
    orientation: str
    constraint: str


def _cartesian_joint_path(cart: CartesianRun, context, wp: Waypoint):
    """The joint path a time-optimal Cartesian segment fixes: IK at 1001 path fractions σ
    (one batch, seeded by the continuation), joined by the C² spline through them in
    s = σ·measure with the exact end slopes J⁺·dX/ds. The spline is checked against the
    path at every midpoint, where it strays most; so the time-optimal timing of this joint
    path keeps the tool on the Cartesian path to the IK tolerances."""
    from trajc import ik

    solver, length_scale, threshold = context
    spec = cart.spec
    curve = spec.curve(np.array([0.0, 1.0]))  # geometric: time is the path fraction σ
    measure = curve.path.length if curve.path.length > 1e-12 else curve.path.angle
    if not measure > 1e-12:
        raise TaskError(wp.scheme_span, "a time-optimal Cartesian segment needs a path to time")
    sigma = np.linspace(0.0, 1.0, timeopt.GRID_POINTS + 1)
    tracked = ik.track(
        solver,
        curve.poses(sigma),
        curve.twist(sigma),
        sigma,
        np.ones_like(sigma),
        cart.followed_u,
        cart.followed_q,
        spec.constraint,
        length_scale,
        cart.followed_slopes,
    )
    bad = ~solver.ok(tracked.position_error, tracked.orientation_error)
    low = tracked.sigma_min < threshold
    if np.any(bad) or np.any(low):
        k = int(np.argmax(bad | low))
        cause = (
            f"IK fails there (error {tracked.position_error[k]:.3g} m, "
            f"{tracked.orientation_error[k]:.3g} rad)"
            if bad[k]
            else f"it passes a singularity (σ_min {tracked.sigma_min[k]:.3g}, threshold "
            f"{threshold:.3g})"
        )
        raise InfeasibleError(
            wp.space_span,
            f"time-optimal Cartesian segment to '{wp.name}' at {100 * sigma[k]:.3g}% of its "
            f"path: {cause}",
            "add a way-point, or use 'space: joint' for this move",
        )
    ends = tracked.qd[[0, -1]] / measure  # dq/ds = J⁺·dX/dσ / measure
    joints = timeopt.spline_through(sigma * measure, tracked.q, ends[0], ends[1])
    mid = (sigma[:-1] + sigma[1:]) / 2
    dev_p, dev_r = solver.errors(joints.sample(mid * measure), curve.poses(mid), spec.constraint)
    if not np.all(solver.ok(dev_p, dev_r)):
        k = int(np.argmax(dev_p))
        raise InfeasibleError(
            wp.space_span,
            f"time-optimal Cartesian segment to '{wp.name}': the joint path through its IK "
            f"samples strays {dev_p[k]:.3g} m, {dev_r[k]:.3g} rad from the line at "
            f"{100 * mid[k]:.3g}% of it",
            "use a scheme with a duration, or 'space: joint', for this move",
        )
    lowest, least = int(np.argmin(tracked.sigma_min)), int(np.argmin(tracked.manipulability))
    along = CartesianAlong(
        float(measure),
        float(tracked.position_error.max()),
        float(tracked.orientation_error.max()),
        float(dev_p.max()),
        float(dev_r.max()),
        float(tracked.sigma_min[lowest]),
        float(sigma[lowest]),
        float(tracked.manipulability[least]),
        float(sigma[least]),
        spec.points[0],
        spec.points[-1],
        spec.orientation,
        spec.constraint,
    )
    return timeopt.ChordPath(np.array([0.0, measure]), joints), along


#: torque samples per step of the lowered profile when checking it between grid points
_TORQUE_SAMPLES = 8
#: the torque limits the solver aims at, inside the URDF's: samples between grid points move
_TORQUE_AIM = 1 - 1e-7
#: an overshoot between grid points that a uniform stretch of time by at most 1 + _SETTLE
#: removes is removed so (costing at most that fraction of the duration) rather than by
#: another solve, which costs as much time again (the solver's steps keep velocity and
#: acceleration between grid points themselves; what is left is rounding, or torque)
_SETTLE = 2.5e-3
#: with torque limits, the overshoot itself: a stretch by k divides only the inertial part
#: of the torque by k² (gravity stays), so it removes less than it does of accelerations
_SETTLE_TORQUE = 2e-4


def _effort(path: timeopt.ChordPath, s: np.ndarray, model, limit: np.ndarray) -> timeopt.Effort:
    """Torque along the path at grid s as inertia·s̈ + velocity·ṡ² + static (timeopt.Effort),
    from three batched RNEA calls: M·q' = RNEA(q, 0, q'), M·q'' + C(q, q')·q' = RNEA(q, q', q'')
    without gravity (the velocity terms are quadratic in ṡ), and gravity + Coulomb friction
    in the direction the path moves each joint."""
    from trajc import dynamics

    q, d1, d2 = (path.curve.sample(s, k) for k in range(3))
    zero = np.zeros_like(q)
    inertia = dynamics.rnea(model, q, zero, d1, gravity=False, friction=False)
    velocity = dynamics.rnea(model, q, d1, d2, gravity=False, friction=False)
    gravity = dynamics.rnea(model, q, zero, zero, gravity=True, friction=False)
    coulomb = np.array([model.robot.joint(n).friction for n in model.robot.actuated])
    return timeopt.Effort(inertia, velocity, gravity + coulomb * np.sign(d1), limit)


def _torque_ratios(curve, model, limit: np.ndarray):
    """|τ|/limit of the lowered curve (with viscous friction) at _TORQUE_SAMPLES + 1 points of
    every piece: (pieces, n), and the torque terms there for a stretch."""
    from trajc import dynamics
    from trajc.piecewise import derivative, horner

    fractions = np.linspace(0.0, 1.0, _TORQUE_SAMPLES + 1)
    # each piece's own polynomial, its end included: s̈ steps between pieces, so does torque
    piece = np.repeat(np.arange(len(curve.durations)), len(fractions))
    tau = np.tile(fractions, len(curve.durations)) * curve.durations[piece]
    states = [horner(derivative(curve.coeffs, k)[piece], tau) for k in range(3)]
    terms = dynamics.torque_terms(model, *states)
    tau = terms.at_scale(1.0)
    ratio = np.abs(tau) / limit
    return ratio.reshape(len(curve.durations), len(fractions), -1).max(axis=1), terms


def _verified_profile(
    path: timeopt.ChordPath, limits: Limits, names, model=None, speeds=(0.0, 0.0)
):
    """The optimal profile on the grid, then checked between grid points: the exact peaks of
    every step (velocity, acceleration; `timeopt.peaks`) and dense torque samples of the
    lowered curve shrink the limits that overshoot at the grid points around them (up to four
    passes, until a stretch of 1 + _SETTLE at most removes the overshoot, or with torque
    until it is below _SETTLE_TORQUE), and that stretch follows. A run
    that starts or ends moving (path `speeds` ṡ) cannot be stretched without changing them:
    there the limits are shrunk uniformly and solved again instead, until they hold.
    Returns the profile and the largest limit shrink applied (1 = none)."""
    points = timeopt.grid(path)
    n = len(limits.velocity)
    v = np.tile(limits.velocity, (len(points), 1))
    a = np.tile(limits.acceleration, (len(points), 1))
    f = np.tile(limits.effort * _TORQUE_AIM, (len(points), 1))
    base = _effort(path, points, model, f) if model is not None else None
    moving = any(x > 0 for x in speeds)
    for attempt in range(8 if moving else 4):
        effort = None if base is None else replace(base, limit=f)
        profile = timeopt.solve(path, v, a, names, effort=effort, speeds=speeds)
        peak_v, peak_a = timeopt.peaks(path, profile)  # (steps, n)
        rv, ra = peak_v / limits.velocity, peak_a / limits.acceleration
        rt = np.zeros_like(rv)
        if model is not None:
            curve = timeopt.lower(path, profile, 0.0)
            rt, terms = _torque_ratios(curve, model, limits.effort * _TORQUE_AIM)
        worst = max(rv.max(), ra.max(), rt.max())
        stretch = max(float(rv.max()), float(np.sqrt(ra.max())), float(np.sqrt(rt.max())))
        settled = worst <= 1 + _SETTLE_TORQUE if model is not None else stretch <= 1 + _SETTLE
        if worst <= 1 + 1e-9 or (not moving and settled):
            break  # what is left goes by the uniform stretch below
        if attempt >= 3:  # moving ends: shrink every limit by the overshoot, solve again
            k = stretch * (1 + 1e-6)
            v, a, f = v / k, a / k**2, f / k**2
            continue
        # tighten the limits only where a step overshoots: at the grid points bounding it
        first = np.clip(np.searchsorted(points, profile.s[:-1], side="right") - 1, 0, None)
        last = np.minimum(np.searchsorted(points, profile.s[1:], side="left"), len(points) - 1)
        shrink = [np.ones((len(points), n)) for _ in range(3)]
        over = np.nonzero((rv > 1).any(axis=1) | (ra > 1).any(axis=1) | (rt > 1).any(axis=1))[0]
        # a step spans grid points first..last (one or two: splits lie inside grid steps)
        for end in (first[over], last[over]):
            for sh, r in zip(shrink, (rv, ra, rt)):
                np.maximum.at(sh, end, r[over])
        v, a, f = v / shrink[0], a / shrink[1], f / shrink[2]
    else:
        if moving:
            raise timeopt.ToppInfeasible(
                0.0, 0, "the limits cannot be kept between grid points at the given end speeds"
            )
    stretch = max(1.0, float(rv.max()), float(np.sqrt(ra.max())))
    if model is not None and rt.max() > 1 + 1e-9:
        stretch = max(stretch, _torque_stretch(terms, limits.effort * _TORQUE_AIM))
    if stretch > 1.0 and not moving:
        profile = profile.stretched(stretch * (1 + 1e-12))
    shrinks = [(limits.velocity / v).max(), (limits.acceleration / a).max()]
    if model is not None:
        shrinks.append((limits.effort * _TORQUE_AIM / f).max())
    return profile, float(max(shrinks))


def _torque_stretch(terms, limit: np.ndarray) -> float:
    """The least uniform stretch k at which static + viscous/k + inertial/k² holds the limit
    at every sample (bisection; the static part is within it, or the solver had refused)."""

    def fits(k: float) -> bool:
        return bool(np.all(np.abs(terms.at_scale(k)) <= limit))

    lo, hi = 1.0, 2.0
    while not fits(hi):
        lo, hi = hi, hi * 2
    for _ in range(60):
        mid = (lo + hi) / 2
        lo, hi = (lo, mid) if fits(mid) else (mid, hi)
    return hi


def _choose_spaces(task: Task, robot: Robot, values) -> Task:
    """Decide every `space: auto` segment from the TCP travel and rotation between its
    way-points relative to the station (known without IK: poses as written, FK of joint
    way-points placed in the station frame at their times)."""
    if not any(w.space == "auto" for w in task.waypoints):
        return task
    times = _times(task.waypoints)

    def relative(q: np.ndarray, point: int) -> np.ndarray:
        frame = stations.at(task.station, times[point])
        return rotations.inverse(frame) @ _tcp(task, robot, q)[0]

    if task.start_pose is not None:
        previous = task.start_pose.matrix
    else:
        previous = relative(values(task.start, 0, 0.0), 0)
    out = []
    for point, w in enumerate(task.waypoints, start=1):
        if w.hold:
            out.append(w)
            continue
        target = w.pose.matrix if w.pose is not None else relative(values(w.joints, 0, 0.0), point)
        if w.space == "auto":
            distance = float(np.linalg.norm(target[:3, 3] - previous[:3, 3]))
            constraint = w.pose.constraint if w.pose is not None else "full"
            angle = float(rotations.turn(previous[None], target[None], constraint)[0])
            short = distance <= task.auto_distance and angle <= task.auto_angle
            why = (
                f"TCP travel {distance:.4g} m {'≤' if distance <= task.auto_distance else '>'} "
                f"{task.auto_distance:.4g} m, rotation {math.degrees(angle):.4g}° "
                f"{'≤' if angle <= task.auto_angle else '>'} {math.degrees(task.auto_angle):.4g}°"
            )
            w = replace(w, space="cartesian" if short else "joint", space_auto=why)
        out.append(w)
        previous = target
    return replace(task, waypoints=tuple(out))


def _tcp(task: Task, robot: Robot, q: np.ndarray) -> np.ndarray:
    """TCP poses (N, 4, 4) in the base frame of joint values q, by trajc's numpy FK."""
    return robot.fk(np.atleast_2d(q)) @ task.tool_offset


def length_scale(robot: Robot, task: Task) -> float:
    """The characteristic length of the Jacobian's scaling: the reach to the TCP, m."""
    return robot.reach()[1] + float(np.linalg.norm(task.tool_offset[:3, 3]))


def _branch_signs(node: Node, robot: Robot) -> np.ndarray:
    """A `branch:` node → (n_joints,) required signs: +1, −1, 0 for any."""
    names, value = robot.actuated, node.value
    sign = {"positive": 1.0, "negative": -1.0, "any": 0.0}
    if isinstance(value, list):
        if len(value) != len(names):
            raise TaskError(
                node.span, f"expected {len(names)} values, one per joint, got {len(value)}"
            )
        return np.array([sign[v.value] for v in value])
    unknown = [k for k in value if k not in names]
    if unknown:
        raise TaskError(
            value[unknown[0]].span, f"unknown joint {unknown[0]!r}", "joints: " + ", ".join(names)
        )
    return np.array([sign[value[n].value] if n in value else 0.0 for n in names])


def _key(name: str) -> int:
    """A stable integer of a way-point name: seeds its random IK starts, so the answer does
    not depend on where the way-point stands in the program or on Python's hash seed."""
    return int.from_bytes(name.encode("utf-8")[:16].ljust(16, b"\0"), "little") % (2**63)


def _unwrapped(q: np.ndarray, previous: np.ndarray, robot: Robot) -> np.ndarray:
    """q with each continuous joint moved by whole turns to the value nearest `previous`."""
    q = np.array(q, dtype=np.float64)
    for j, name in enumerate(robot.actuated):
        if robot.joint(name).kind == "continuous":
            q[j] -= np.round((q[j] - previous[j]) / (2 * math.pi)) * 2 * math.pi
    return q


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


def _times(wps: tuple[Waypoint, ...], computed: dict[int, float] | None = None) -> np.ndarray:
    """Way-point times: `computed` durations by segment (time-optimal), else as written; a
    time-optimal segment not computed yet counts 1 s (only Cartesian runs, whose own
    durations are written, use the times before then)."""
    computed = computed or {}
    times = [0.0]
    for i, wp in enumerate(wps):
        if i in computed:
            t = times[-1] + computed[i]
        elif wp.duration is None and wp.at is None:
            t = times[-1] + 1.0
        elif wp.at is not None:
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
        robot.limit_array("effort") * task.effort_scale,
    )


def _joins_cartesian_run(a: Waypoint, b: Waypoint) -> bool:
    """Consecutive Cartesian lspb segments with slerp form one run of lines and blends;
    cubic, spline or quintic segments with euler orientation one run through their vias.
    A hold is a run of its own."""
    if a.hold or b.hold:
        return False
    kinds = [w.pose.constraint if w.pose is not None else "full" for w in (a, b)]
    if not (a.space == b.space == "cartesian" and a.scheme is b.scheme and kinds[0] == kinds[1]):
        return False
    if a.scheme is Scheme.LSPB:  # lines and blends: slerp on every line
        return a.orientation == b.orientation == "slerp"
    # through the vias: the position curve of the scheme, orientation by Euler-angle cubics
    return a.orientation == b.orientation == "euler"


def _runs(segments: tuple[PlannedSegment, ...], wps: tuple[Waypoint, ...]) -> tuple[Run, ...]:
    runs: list[Run] = []
    for seg in segments:
        same = (
            runs and runs[-1].scheme == seg.scheme and segments[runs[-1].first].space == seg.space
        )
        cartesian = seg.index > 0 and _joins_cartesian_run(wps[seg.index - 1], wps[seg.index])
        if same and (seg.space == "joint" or cartesian):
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
    wp = wps[run.first]
    if wp.space == "cartesian":
        for point in range(run.first, run.last + 1):
            given = wps[point - 1].velocity if point > 0 else None
            interior = run.first < point < run.last
            if given is not None and (interior or np.any(velocities[point] != 0)):
                raise TaskError(
                    given.span,
                    "a Cartesian run starts and ends at rest and sets its own velocity at "
                    f"its vias; 'velocity' at '{wps[point - 1].name}' cannot be met",
                )
        for w in wps[run.first : run.last]:
            if w.acceleration is not None:
                raise TaskError(w.acceleration.span, "'acceleration' needs a joint-space quintic")
        return
    for w in wps[run.first : run.last]:
        if w.blend_angular is not None:
            raise TaskError(
                w.blend_angular.span, "'angular_acceleration' blends Cartesian segments only"
            )
    for point in range(max(run.first, 1), run.last + 1):
        wp = wps[point - 1]
        interior = run.first < point < run.last
        set_inside = (Scheme.SPLINE, Scheme.LSPB, Scheme.TIME_OPTIMAL)
        if wp.velocity is not None and interior and run.scheme in set_inside:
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
