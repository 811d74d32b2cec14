"""IK continuation along a run of Cartesian segments: the step of `plan.resolve` that gives
the joint values a Cartesian run passes at its way-point times, and the record
(`CartesianRun`) from which lowering solves IK at every set-point.

The path is defined in the station frame, from the exact pose the previous way-point asked for
(not FK of its IK solution), and followed in the base frame, S(t)·P(t). A blended run
approaches its vias, so the configurations at the via times are those it passes then, not IK
of the via poses.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from trajc import rotations, station_rules
from trajc import station as stations
from trajc._frozen import readonly
from trajc.cartesian import follow_times, path_measure, path_speed
from trajc.curves import BlendInfeasible, CartesianRunSpec
from trajc.errors import Infeasibility, TaskError
from trajc.joint_values import Order, or_fill, unwrapped
from trajc.modes import Constraint
from trajc.robot import Robot
from trajc.runs import Run, blend_ceiling, blend_radii, tool_blend
from trajc.task import Task, Waypoint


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
    # (2, n) joint accelerations at its ends: the path's own there (zero for a quintic or
    # spline law on a fixed station, an lspb blend's, a moving station's carrying)
    boundary_accelerations: np.ndarray

    def __post_init__(self) -> None:
        names = ("followed_u", "followed_q", "followed_slopes", "boundary_rates")
        for name in (*names, "boundary_accelerations"):
            object.__setattr__(self, name, readonly(getattr(self, name)))


@dataclass(frozen=True)
class Placement:
    """Where station-frame poses lie in the base frame at the way-point times (s, (n+1,))."""

    task: Task
    robot: Robot
    times: np.ndarray

    def tcp(self, q: np.ndarray) -> np.ndarray:
        """TCP poses (N, 4, 4) in the base frame of joint values q, by trajc's numpy FK."""
        return self.robot.fk(np.atleast_2d(q)) @ self.task.tool_offset

    def placed(self, pose: np.ndarray, point: int) -> np.ndarray:
        """A station-frame pose in the base frame at way-point `point`'s time."""
        return stations.at(self.task.station, self.times[point]) @ pose

    def relative(self, q: np.ndarray, point: int) -> np.ndarray:
        """The TCP pose of joint values q in the station frame at way-point `point`'s time."""
        frame = stations.at(self.task.station, self.times[point])
        return rotations.inverse(frame) @ self.tcp(q)[0]

    def joints(self, node, previous: np.ndarray) -> np.ndarray:
        """A `joints:` node in SI, continuous joints unwrapped next to `previous`."""
        return unwrapped(or_fill(node, self.robot, Order.POSITION, 0.0), previous, self.robot)


@dataclass(frozen=True)
class Followed:
    """A followed run: the joint values at its later way-point times (one per segment), its
    record, and the pose (station frame) and constraint its last way-point leaves behind.
    Where the continuation stopped short, `failure` says where and why; the joint values are
    then the last configuration it reached, a seed for the way-points after the run."""

    at_vias: list[np.ndarray]
    run: CartesianRun | None
    end_pose: np.ndarray
    constraint: Constraint
    failure: Infeasibility | None = None


def follow(
    at: Placement,
    solver,
    length_scale: float,
    run: Run,
    previous: np.ndarray,
    start_pose: np.ndarray,
    start_constraint: Constraint,
    jerk_ratio: float = math.inf,
) -> Followed:
    """IK continuation along `run` from joint values `previous` at the pose `start_pose`
    (station frame) that the previous way-point asked for (`start_constraint`: what it
    constrained, which a hold keeps); jerk_ratio: the lspb law's jerk bound per unit of its
    blend acceleration (`CartesianRunSpec.jerk_ratio`)."""
    from trajc import continuation, tracking  # torch: only tasks that need IK get here

    wps = at.task.waypoints[run.first : run.last]
    first = wps[0]
    if first.hold:
        constraint = start_constraint
    else:
        constraint = first.pose.constraint if first.pose is not None else Constraint.FULL
    points = _points(at, wps, run, previous, start_pose, constraint)
    spec = CartesianRunSpec(
        points,
        first.scheme,
        first.orientation,
        constraint,
        *tool_blend(wps),
        at.task.station,
        blend_radii(wps),
        blend_ceiling(wps),
        jerk_ratio,
    )
    times = at.times[run.first : run.last + 1]
    curve = _curve(spec, times, wps)
    result = continuation.follow(
        solver, curve.poses, previous, follow_times(curve), constraint, length_scale
    )
    if result.failure is not None:
        reached = result.q[-1]
        full = constraint is Constraint.FULL
        end_pose = points[-1] if full else at.relative(reached, run.last)
        stopped = [reached] * (run.last - run.first)
        failure = _failure(at, run, result.failure, points, curve)
        return Followed(stopped, None, end_pose, constraint, failure)
    # null-space rates by progress along the path, not time: they stop where the tool does
    measure = path_measure(curve, result.s, length_scale)
    fd = tracking.sample_rates(result.q, measure, path_speed(curve, result.s, length_scale))
    rates = tracking.joint_rates(solver, result.q, curve.twist(result.s), fd, constraint)
    duration = times[-1] - times[0]
    ends = result.q[[0, -1]]
    boundary = _boundary_rates(at, solver, spec, times, ends)
    accelerations = tracking.track_accelerations(
        solver,
        ends,
        boundary,
        times[[0, -1]],
        curve.twist,
        constraint,
        length_scale,
        np.zeros(2, dtype=bool),
    )
    record = CartesianRun(
        spec,
        (result.s - times[0]) / duration,
        result.q,
        rates * duration,
        boundary,
        np.array([accelerations[1][0], accelerations[0][1]]),
    )
    at_vias = tracking.interpolate(times[1:], result.s, result.q)
    at_vias[-1] = result.q[-1]
    _check_arrival(at, wps[-1], at_vias[-1])
    full = constraint is Constraint.FULL
    end_pose = points[-1] if full else at.relative(at_vias[-1], run.last)
    return Followed(list(at_vias), record, end_pose, constraint)


def _points(at: Placement, wps, run: Run, previous, start_pose, constraint) -> np.ndarray:
    """The TCP poses (m+1, 4, 4), station frame, the run passes or approaches."""
    points = [start_pose]
    for point, w in enumerate(wps, start=run.first + 1):
        pose = _target(at, w, previous, point, points[-1])
        if constraint is Constraint.AXIS:  # turn the tool axis the shortest way, nothing more
            turn = rotations.rotation_between(points[-1][:3, 2], pose[:3, 2])
            pose = rotations.pose(turn @ points[-1][:3, :3], pose[:3, 3])
        points.append(pose)
    return np.array(points)


def _target(at: Placement, wp: Waypoint, previous, point: int, start: np.ndarray) -> np.ndarray:
    """The TCP pose (station frame) a way-point of a Cartesian run asks for: its pose, FK
    of its joints at its time, or for a hold the pose the run is at (`start`)."""
    if wp.hold:
        return start
    if wp.pose is not None:
        return wp.pose.matrix
    return at.relative(at.joints(wp.joints, previous), point)


def _curve(spec: CartesianRunSpec, times: np.ndarray, wps):
    """The run's path in time; a blend or an orientation it cannot have is bad input."""
    first = wps[0]
    try:
        return spec.curve(times)
    except BlendInfeasible as exc:
        wp = wps[exc.segment]
        hint = exc.hint
        if wps[-1].stop_why:  # the run ends at a stop trajc chose (a reversal, trajc.stops)
            hint += f"; or give '{wps[-1].name}' 'stop: off' to blend past it ({wps[-1].stop_why})"
        raise TaskError(
            wp.scheme_span, f"Cartesian {wp.scheme.value} segment to '{wp.name}' {exc}", hint
        ) from None
    except ValueError:  # Euler angles singular for this rotation
        raise TaskError(
            first.span,
            f"the rotation to '{first.name}' has a pitch of ±90° about the start "
            "orientation, where roll-pitch-yaw angles are singular",
            "use 'orientation: slerp' for this segment",
        ) from None


def _boundary_rates(at: Placement, solver, spec, times, ends: np.ndarray) -> np.ndarray:
    """Joint rates at the run's ends (2, n): zero, or on a moving station those that carry
    the tool with it (at rest relative to the station)."""
    from trajc import tracking

    if not at.task.station.moving:
        return np.zeros_like(ends)
    _, carried = stations.compose(
        at.task.station, times[[0, -1]], spec.points[[0, -1]], np.zeros((2, 6))
    )
    return tracking.joint_rates(solver, ends, carried, np.zeros_like(ends), spec.constraint)


def _check_arrival(at: Placement, last: Waypoint, arrived: np.ndarray) -> None:
    """A run that ends at a joint way-point must arrive in that configuration."""
    if last.joints is None:
        return
    given = at.joints(last.joints, arrived)
    if np.max(np.abs(arrived - given)) > 1e-6:
        raise TaskError(
            last.space_span,
            f"the Cartesian path to '{last.name}' arrives in another configuration "
            f"than its joints (by {np.max(np.abs(arrived - given)):.3g})",
            "give the way-point as a 'pose', or move there in joint space",
        )


def _failure(at: Placement, run: Run, result, points, curve) -> Infeasibility:
    """Where and why the continuation stopped (a `continuation.FollowFailure`) on `curve`
    through the poses `points`."""
    times, wps = at.times, at.task.waypoints
    k = int(np.clip(np.searchsorted(times, result.s, side="right") - 1, run.first, run.last - 1))
    wp = wps[k]
    start = "start" if k == 0 else wps[k - 1].name
    share = (result.s - times[k]) / (times[k + 1] - times[k])
    threshold = at.task.ik.singularity_threshold
    hint = ""
    if result.cause:  # the path leaves what the arm can do (trajc.ik.off_range)
        cause = result.cause
    elif result.sigma_min < threshold:
        cause = (
            f"the smallest singular value of the reach-scaled Jacobian falls to "
            f"{result.sigma_min:.3g} there (threshold {threshold:.3g}): a singularity"
        )
    elif result.branch_jump and (turn := _turn_near(at, run, result.s, points, curve)):
        cause = (
            f"the path turns back by {turn[1]:.4g}° at '{turn[0]}' without stopping, and "
            f"the joints would jump by {result.jump:.3g} to follow its blend"
        )
        hint = f"give '{turn[0]}' 'stop: on': the tool stops there and turns back at rest"
    elif result.branch_jump:
        cause = f"the joints would jump by {result.jump:.3g} (an IK branch change)"
    else:
        cause = (
            f"IK reaches only {result.position_error:.3g} m, "
            f"{result.orientation_error:.3g} rad: the path leaves the workspace or "
            "the joint limits"
        )
    return Infeasibility(
        wp.space_span,
        f"Cartesian segment '{start}'→'{wp.name}' cannot be followed at t={result.s:.6g} s "
        f"({100 * share:.3g}% of the segment): {cause}",
        hint
        or station_rules.hint(at.task.station, wp.name, result.s)
        or "add a way-point to go around, or use 'space: joint' for this move",
    )


#: A blend whose lines meet at more than this (degrees) turns the tool back: its path speed
#: falls through zero and its direction flips inside the blend (trajc.stops stops such vias
#: by default; `stop: off` keeps them)
TURN_BACK_DEG = 90.0


def _turn_near(at: Placement, run: Run, s: float, points, curve) -> tuple[str, float] | None:
    """The via (name, angle between its lines in degrees) whose blend window on `curve` holds
    time s, where the path (poses `points` (m+1, 4, 4)) turns back there; None where s is on
    a line, or the blend there is gentle."""
    from trajc.stops import turn_between

    widths = getattr(curve, "blend_half_widths", None)
    if widths is None:
        return None
    times = at.times[run.first : run.last + 1]
    for k in range(1, len(times) - 1):
        if abs(s - times[k]) > widths[k] + 1e-9:
            continue
        angle = turn_between(points[k - 1], points[k], points[k + 1])
        if angle > TURN_BACK_DEG:
            return at.task.waypoints[run.first + k - 1].name, angle
    return None
