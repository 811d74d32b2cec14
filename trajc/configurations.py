"""Way-point configurations: the joint values of every way-point, the step of `plan.resolve`
that needs IK.

In program order, each way-point's joint values are as written, or the IK solution of its
pose closest to the previous way-point's configuration (among Newton from there and a
multi-start batch, on the `branch:` asked for), or — along a Cartesian run — those the IK
continuation passes (`trajc.follow`). Poses are kept in the station frame and placed in the
base frame at the way-point's time, S(t)·P: on a moving station a way-point reached at t is
at its pose relative to the station as it is at t. An unreachable pose is reported with how
far IK got, and why (beyond the reach, or excluded by orientation or joint limits).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from trajc import rotations
from trajc import station as stations
from trajc._frozen import readonly
from trajc.errors import Infeasibility, Span, TaskError
from trajc.follow import CartesianRun, Placement, follow
from trajc.grammar import Node
from trajc.joint_values import Order, or_fill, unwrapped
from trajc.modes import Constraint, Space
from trajc.robot import Robot
from trajc.runs import Run
from trajc.task import Task

#: A target farther than this many reaches is no slip of a few centimetres: where its xyz read
#: as millimetres is within reach, the unreachable way-point's hint says so.
MM_SLIP = 10.0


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
    tolerances out of those tried, and what the pose constrained."""

    name: str
    position_error: float
    orientation_error: float
    solutions: int
    starts: int
    constraint: Constraint


@dataclass(frozen=True)
class Configurations:
    """positions (n+1, n_joints) at every way-point, the start first; the Cartesian runs'
    records by their first segment; how each pose way-point was solved; the arm's reach to
    the TCP (m), which scales the angular rows of the Jacobian; what IK could not meet (the
    walk goes on past it, from IK's best answer, so that every such way-point is found)."""

    positions: np.ndarray
    cartesian: dict[int, CartesianRun] = field(default_factory=dict)
    ik: tuple[WaypointIk, ...] = ()
    length_scale: float = 1.0
    infeasible: tuple[Infeasibility, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "positions", readonly(self.positions))


def solve(
    task: Task, robot: Robot, solver, runs: tuple[Run, ...], times, jerk_ratio: float = math.inf
) -> Configurations:
    """The joint values of every way-point (see the module docstring). `solver`
    (trajc.ik.Solver) is None for a task without poses or Cartesian segments; jerk_ratio:
    what bounds the jerk of Cartesian lspb timing laws (`trajc.limits.jerk_ratio`)."""
    walk = _Walk(task, robot, solver, runs, times, jerk_ratio)
    positions = walk.all()
    return Configurations(
        positions=positions,
        cartesian=walk.cartesian,
        ik=tuple(walk.ik),
        length_scale=walk.length_scale,
        infeasible=tuple(walk.infeasible),
    )


def length_scale(robot: Robot, task: Task) -> float:
    """The characteristic length of the Jacobian's scaling: the reach to the TCP, m."""
    return robot.reach()[1] + float(np.linalg.norm(task.tool_offset[:3, 3]))


class _Walk:
    """The way-points in program order. Tracks the previous way-point's pose in the station
    frame (`pose`: as asked for where the pose is full, else FK of its solution) and what it
    constrained, from which Cartesian runs and holds start."""

    def __init__(self, task: Task, robot: Robot, solver, runs, times, jerk_ratio: float) -> None:
        self.task, self.robot, self.solver = task, robot, solver
        self.jerk_ratio = jerk_ratio
        self.at = Placement(task, robot, times)
        self.runs = {run.first: run for run in runs}
        self.times = times
        self.cartesian: dict[int, CartesianRun] = {}
        self.ik: list[WaypointIk] = []
        self.infeasible: list[Infeasibility] = []
        self.length_scale = length_scale(robot, task)
        self.prepared: dict[str, tuple] = {}
        self.pose = np.eye(4)
        self.constraint = Constraint.FULL

    def all(self) -> np.ndarray:
        """Joint values at every way-point, the start first."""
        if self.solver is not None:
            self.prepared = _multi_start(self.task, self.robot, self.solver, self.at)
        out = [self.start()]
        wps = self.task.waypoints
        index = 0
        while index < len(wps):
            if wps[index].space is Space.CARTESIAN:
                run = self.runs[index]
                followed = follow(
                    self.at,
                    self.solver,
                    self.length_scale,
                    run,
                    out[-1],
                    self.pose,
                    self.constraint,
                    self.jerk_ratio,
                )
                if followed.run is not None:
                    self.cartesian[run.first] = followed.run
                if followed.failure is not None:
                    self.infeasible.append(followed.failure)
                out.extend(followed.at_vias)
                self.pose, self.constraint = followed.end_pose, followed.constraint
                index = run.last
                continue
            out.append(self.joint_space(index, out[-1]))
            index += 1
        return np.array(out)

    def start(self) -> np.ndarray:
        task = self.task
        if task.start_pose is None:
            q = or_fill(task.start, self.robot, Order.POSITION, 0.0)
            self.constraint, self.pose = Constraint.FULL, self.at.relative(q, 0)
            return q
        seed = or_fill(task.start_seed, self.robot, Order.POSITION, 0.0)
        pose = task.start_pose
        target = self.at.placed(pose.matrix, 0)
        q = self.closest("start", pose.span, seed, target, pose.constraint, task.start_branch, 0)
        self.constraint = pose.constraint
        self.pose = pose.matrix if pose.constraint is Constraint.FULL else self.at.relative(q, 0)
        return q

    def joint_space(self, index: int, previous: np.ndarray) -> np.ndarray:
        """Way-point `index` reached by a joint-space segment."""
        wp, point = self.task.waypoints[index], index + 1
        if wp.pose is None:
            q = self.at.joints(wp.joints, previous)
            self.constraint, self.pose = Constraint.FULL, self.at.relative(q, point)
            return q
        target = self.at.placed(wp.pose.matrix, point)
        constraint = wp.pose.constraint
        q = self.closest(wp.name, wp.pose.span, previous, target, constraint, wp.branch, point)
        self.constraint = constraint
        full = constraint is Constraint.FULL
        self.pose = wp.pose.matrix if full else self.at.relative(q, point)
        return q

    def closest(self, name: str, span: Span, previous, target, constraint, branch, point: int):
        """The IK solution closest to `previous` that lies on the `branch` asked for, among
        Newton from `previous` itself and the prepared multi-start candidates (way-point
        `point`: its time places a moving station)."""
        found = self.candidates(name, target, previous, constraint)
        ok = found.ok[0]
        if not np.any(ok):  # go on from the best answer, to find what else fails
            self.infeasible.append(self.unreachable(name, span, target, found, point, constraint))
            ok = np.arange(len(ok)) == self.best(found)
        elif branch is not None:
            ok = ok & self.on_branch(name, branch, found.q[0], ok)
        candidates = np.array([unwrapped(q, previous, self.robot) for q in found.q[0][ok]])
        distance = np.linalg.norm(candidates - previous, axis=1)
        best = int(np.argmin(distance))  # ties: the first, i.e. Newton from `previous`
        index = np.nonzero(ok)[0][best]
        self.ik.append(
            WaypointIk(
                name=name,
                position_error=float(found.position_error[0, index]),
                orientation_error=float(found.orientation_error[0, index]),
                solutions=int(np.count_nonzero(ok)),
                starts=len(ok),
                constraint=constraint,
            )
        )
        return candidates[best]

    def candidates(self, name: str, target, previous, constraint) -> IkCandidates:
        """Newton from `previous` first, then the way-point's multi-start answers."""
        q0, pos0, rot0, ok0 = self.prepared[name]
        near = self.solver.refine(target[None], previous[None], constraint)
        return IkCandidates(
            q=np.vstack([near.q[0], q0])[None],
            position_error=np.concatenate([near.position_error[0], pos0])[None],
            orientation_error=np.concatenate([near.orientation_error[0], rot0])[None],
            ok=np.concatenate([near.ok[0], ok0])[None],
        )

    def on_branch(self, name: str, branch: Node, q: np.ndarray, ok: np.ndarray) -> np.ndarray:
        """Which candidates q (c, n) lie on the `branch:` asked for; where none does, that
        is infeasible, and the walk goes on from those that met the tolerances."""
        signs = branch_signs(branch, self.robot)
        on = np.all((signs == 0) | (np.sign(self.wrapped(q)) == signs), axis=1)
        if not np.any(ok & on):
            asked = ", ".join(
                f"{n} {'positive' if g > 0 else 'negative'}"
                for n, g in zip(self.robot.actuated, signs)
                if g != 0
            )
            self.infeasible.append(
                Infeasibility(
                    branch.span,
                    f"no IK solution of '{name}' found among {len(ok)} starts has {asked}",
                    "drop or change 'branch', or give a 'seed' on that branch",
                )
            )
            return ok
        return on

    def wrapped(self, q: np.ndarray) -> np.ndarray:
        """Angular joint values wrapped into [−π, π): the branch a value lies on does not
        change by whole turns (a UR elbow at −270° is the elbow at +90°)."""
        angular = np.array([self.robot.joint(n).is_angular for n in self.robot.actuated])
        return np.where(angular, (q + math.pi) % (2 * math.pi) - math.pi, q)

    def best(self, found: IkCandidates) -> int:
        """The candidate nearest its target, rotation errors weighed by the reach."""
        score = found.position_error[0] + found.orientation_error[0] * self.length_scale
        return int(np.argmin(score))

    def unreachable(
        self,
        name: str,
        span: Span,
        target: np.ndarray,
        found: IkCandidates,
        point: int,
        constraint: Constraint,
    ) -> Infeasibility:
        origin, reach = self.robot.reach()[0], self.length_scale
        distance = float(np.linalg.norm(target[:3, 3] - origin))
        best = self.best(found)
        pos, rot = found.position_error[0, best], found.orientation_error[0, best]
        where = (
            f"the target is {distance:.4g} m from the first joint, beyond the arm's reach of "
            f"{reach:.4g} m"
            if distance > reach
            else f"the target is {distance:.4g} m from the first joint, within the reach of "
            f"{reach:.4g} m, so the orientation or the joint limits exclude it"
        )
        hint = "move the way-point (or the station), change its orientation, or give a 'seed'"
        if distance > MM_SLIP * reach:
            hint = self.millimetres(target, point, origin, reach) or hint
        advice = self.solver.tolerance_advice(pos, rot, constraint)
        if advice[0]:  # missed by a hair: say which constraint, and what tolerance passes
            where, hint = advice
        when = ""
        if self.task.station.moving:
            t = float(self.times[point])
            when = f" at t={t:.6g} s, where the moving station has taken it"
            hint = self.earlier(target, t, constraint, name)
        return Infeasibility(
            span,
            f"way-point '{name}' is unreachable{when}: best error {pos:.3g} m, {rot:.3g} rad "
            f"from {found.q.shape[1]} starts; {where}",
            hint,
        )

    def millimetres(
        self, target: np.ndarray, point: int, origin: np.ndarray, reach: float
    ) -> str | None:
        """A way-point written in millimetres as plain numbers (SI: metres, 1000× too far):
        where its position in the station frame, read as millimetres, is within reach, the
        hint that says so; else None."""
        station = stations.at(self.task.station, float(self.times[point]))
        written = (rotations.inverse(station) @ target)[:3, 3]
        meant = station[:3, :3] @ (written / 1000) + station[:3, 3]
        if np.linalg.norm(meant - origin) > reach:
            return None
        xyz = ", ".join(f"{x:.6g}mm" for x in written)  # the numbers as written
        return f"plain numbers are metres: did you mean millimetres, 'xyz: [{xyz}]'?"

    def earlier(self, target: np.ndarray, t: float, constraint: Constraint, name: str) -> str:
        """On a moving station: the latest time before t (of 32 tried from 0) at which the
        way-point's pose would be reachable, as a suggestion."""
        station = self.task.station
        relative = rotations.inverse(stations.at(station, t)) @ target
        tries = np.linspace(0.0, t, 33)[:-1]
        targets = station.poses(tries) @ relative
        seeds = np.zeros((len(tries), 1, self.robot.n_joints))
        found = self.solver.solve(targets, seeds, constraint, np.full(len(tries), key(name)))
        reachable = np.nonzero(found.ok.any(axis=1))[0]
        if not len(reachable):
            return "it is out of reach at every earlier time too: move the way-point or the station"
        return (
            f"the part is within reach at t={tries[reachable[-1]]:.4g} s: reach '{name}' "
            "earlier ('at' or shorter durations before it), or shift the station's 'time'"
        )


def _multi_start(task: Task, robot: Robot, solver, at: Placement) -> dict[str, tuple]:
    """Multi-start IK of every pose way-point solved in joint space (and a start pose),
    all in one batch per kind of constraint: the per-iteration overhead is shared, and
    each target's answers stay independent of the batch (seeded by name). By name:
    (q, position error, orientation error, ok) per candidate."""
    default = or_fill(task.start, robot, Order.POSITION, 0.0) if task.start is not None else None
    jobs = []  # (name, target, constraint, seed)
    if task.start_pose is not None:
        seed = or_fill(task.start_seed, robot, Order.POSITION, 0.0)
        target = at.placed(task.start_pose.matrix, 0)
        jobs.append(("start", target, task.start_pose.constraint, seed))
    for point, wp in enumerate(task.waypoints, start=1):
        if wp.pose is not None and wp.space is not Space.CARTESIAN:
            if wp.seed is not None:
                seed = or_fill(wp.seed, robot, Order.POSITION, 0.0)
            else:
                seed = default if default is not None else np.zeros(robot.n_joints)
            jobs.append((wp.name, at.placed(wp.pose.matrix, point), wp.pose.constraint, seed))
    prepared = {}
    for constraint in Constraint:
        group = [j for j in jobs if j[2] == constraint]
        if not group:
            continue
        found = solver.solve(
            np.array([j[1] for j in group]),
            np.array([j[3] for j in group])[:, None],
            constraint,
            np.array([key(j[0]) for j in group]),
        )
        for k, job in enumerate(group):
            prepared[job[0]] = (
                found.q[k],
                found.position_error[k],
                found.orientation_error[k],
                found.ok[k],
            )
    return prepared


def branch_signs(node: Node, robot: Robot) -> np.ndarray:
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


def key(name: str) -> int:
    """A stable integer of a way-point name: seeds its random IK starts, so the answer does
    not depend on where the way-point stands in the program or on Python's hash seed."""
    return int.from_bytes(name.encode("utf-8")[:16].ljust(16, b"\0"), "little") % (2**63)
