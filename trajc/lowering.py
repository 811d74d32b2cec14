"""Lower a Plan to a Trajectory: each run through its scheme, joined at the way-points."""

from __future__ import annotations

import math

import numpy as np

from trajc import rotations
from trajc.cartesian import hermite, timing
from trajc.errors import InfeasibleError, TaskError
from trajc.piecewise import Piecewise, concat, split_at
from trajc.plan import Plan, Run
from trajc.sampling import TIME_TOLERANCE_S
from trajc.schemes import lower
from trajc.schemes.lspb import LspbInfeasible, min_single_acceleration
from trajc.trajectory import CartesianStats, SegmentInfo, Trajectory


def build(plan: Plan) -> Trajectory:
    """The trajectory of a plan; breaks at every way-point time."""
    stats: dict[int, CartesianStats] = {}
    curves = []
    for run in plan.runs:
        if plan.segments[run.first].space == "cartesian":
            curve, stats[run.first] = _lower_cartesian(plan, run)
            curves.append(curve)
        else:
            curves.append(_lower_run(plan, run))
    curve = split_at(concat(curves), plan.times)
    segments = tuple(
        SegmentInfo(
            s.index,
            s.start,
            s.end,
            float(plan.times[s.index]),
            float(plan.times[s.index + 1]),
            s.space,
            s.scheme,
            s.span,
            stats.get(s.index),
            s.space_auto,
        )
        for s in plan.segments
    )
    return Trajectory(plan.robot.name, plan.robot.actuated, curve, segments)


def _lower_run(plan: Plan, run: Run) -> Piecewise:
    try:
        return lower(run.scheme, plan.run_input(run))
    except LspbInfeasible as exc:
        raise _lspb_error(plan, run, exc) from None


def _lspb_error(plan: Plan, run: Run, exc: LspbInfeasible) -> TaskError:
    seg = plan.segments[run.first + exc.segment]
    joint = plan.robot.actuated[exc.joint]
    given = float(np.max(plan.blend[run.first : run.last + 1, exc.joint]))
    hint = f"raise the blend acceleration of {joint} to ≥ {exc.acceleration:.6g}"
    if run.last - run.first == 1:
        delta = plan.positions[run.last, exc.joint] - plan.positions[run.first, exc.joint]
        duration = plan.times[run.last] - plan.times[run.first]
        needed = min_single_acceleration(delta, duration)
        hint = (
            f"needs θ̈ ≥ 4|Δθ|/t² = {needed:.6g}; raise the blend acceleration or lengthen "
            f"the duration to ≥ {math.sqrt(4 * abs(delta) / given):.6g} s"
        )
    return TaskError(
        seg.span,
        f"segment {seg.index + 1} '{seg.start}'→'{seg.end}': lspb blend acceleration {given:.6g} "
        f"of {joint} leaves no time for the linear phase",
        hint,
    )


#: A joint step between neighbouring set-points this many times what the velocity limit
#: allows is not motion but a jump to another IK branch.
JUMP_FACTOR = 4.0


def knot_times(t0: float, t1: float, rate: float) -> np.ndarray:
    """The segment's ends and every controller sample k / rate strictly between them."""
    first = math.floor(t0 * rate + TIME_TOLERANCE_S * rate) + 1
    last = math.ceil(t1 * rate - TIME_TOLERANCE_S * rate) - 1
    inner = np.arange(first, last + 1, dtype=np.float64) / rate
    inner = inner[(inner > t0 + TIME_TOLERANCE_S) & (inner < t1 - TIME_TOLERANCE_S)]
    return np.concatenate([[t0], inner, [t1]])


def _lower_cartesian(plan: Plan, run: Run) -> tuple[Piecewise, CartesianStats]:
    """IK at every controller sample of a Cartesian segment, joined by cubic Hermite pieces
    with the exact joint velocities; refused where IK fails, jumps or nears a singularity."""
    from trajc import ik  # torch: only Cartesian tasks get here

    seg = plan.segments[run.first]
    cart = plan.cartesian[run.first]
    path, solver = cart.path, plan.solver
    t0, t1 = float(plan.times[run.first]), float(plan.times[run.last])
    law = timing(seg.scheme, t0, t1, cart.path_blend / run.scale**2)
    # knots at every sample and at the timing law's own breaks (LSPB blend ends), so that no
    # Hermite piece straddles a jump of the path acceleration
    times = knot_times(t0, t1, plan.rate)
    times = np.unique(np.concatenate([times, law.breaks]))
    times = times[np.concatenate([[True], np.diff(times) > TIME_TOLERANCE_S])]
    s, s_dot = law.sample(times)[:, 0], law.sample(times, 1)[:, 0]
    s[0], s[-1] = 0.0, 1.0
    free = path.free_orientation
    poses = path.poses(s)
    tracked = ik.track(
        solver,
        poses,
        path.twist(s, s_dot),
        s,
        s_dot,
        cart.followed_s,
        cart.followed_q,
        free,
        plan.length_scale,
    )
    q, qd = tracked.q.copy(), tracked.qd
    q[0], q[-1] = plan.positions[run.first], plan.positions[run.last]
    label = f"Cartesian segment {seg.index + 1} '{seg.start}'→'{seg.end}'"
    options = solver.options
    bad = (tracked.position_error > options.position_tolerance) | (
        ~np.asarray(free) & (tracked.orientation_error > options.orientation_tolerance)
    )
    if np.any(bad):
        k = int(np.argmax(bad))
        raise InfeasibleError(
            seg.span,
            f"{label}: IK fails at t={times[k]:.6g} s (error {tracked.position_error[k]:.3g} m, "
            f"{tracked.orientation_error[k]:.3g} rad)",
            "add a way-point, or use 'space: joint' for this move",
        )
    k = int(np.argmin(tracked.sigma_min))
    if tracked.sigma_min[k] < plan.singularity_threshold:
        raise InfeasibleError(
            seg.span,
            f"{label} passes a singularity: the smallest singular value of the reach-scaled "
            f"Jacobian falls to {tracked.sigma_min[k]:.3g} (threshold "
            f"{plan.singularity_threshold:.3g}) at t={times[k]:.6g} s",
            "add a way-point to go around it, slow the segment, or use 'space: joint' for "
            "this move",
        )
    step = np.abs(np.diff(q, axis=0)) / np.diff(times)[:, None]
    allowed = JUMP_FACTOR * plan.limits.velocity
    jumps = step > np.where(np.isfinite(allowed), allowed, np.inf)
    if np.any(jumps):
        i, j = np.argwhere(jumps)[0]
        raise InfeasibleError(
            seg.span,
            f"{label}: {plan.robot.actuated[j]} would move {step[i, j]:.3g}/s between "
            f"set-points at t={times[i]:.6g} s, over {JUMP_FACTOR:g}× its velocity limit "
            "(an IK branch change or a singularity)",
            "slow the segment, add a way-point, or use 'space: joint' for this move",
        )
    curve = hermite(times, q, qd)
    deviation = _knot_deviation(solver, path, law, curve, times, free)
    station_inverse = rotations.inverse(plan.station)
    stats = CartesianStats(
        float(np.max(tracked.position_error)),
        float(np.max(tracked.orientation_error)),
        float(tracked.sigma_min[k]),
        float(times[k]),
        float(np.min(tracked.manipulability)),
        float(times[int(np.argmin(tracked.manipulability))]),
        deviation[0],
        deviation[1],
        path.length,
        path.angle,
        _pose_tuple(station_inverse @ path.start),
        _pose_tuple(station_inverse @ path.end),
        path.orientation,
        free,
        law,
    )
    return curve, stats


def _knot_deviation(solver, path, law, curve, times, free) -> tuple[float, float]:
    """How far the TCP of the Hermite pieces strays from the path between knots (at each
    piece's midpoint, the farthest a cubic's error gets from its two exact ends)."""
    mid = (times[:-1] + times[1:]) / 2
    got = solver.tcp(curve.sample(mid))
    want = path.poses(law.sample(mid)[:, 0])
    error = rotations.pose_error(got, want)
    rot = 0.0 if free else float(np.max(np.linalg.norm(error[:, 3:], axis=1)))
    return float(np.max(np.linalg.norm(error[:, :3], axis=1))), rot


def _pose_tuple(t: np.ndarray) -> tuple[float, ...]:
    return tuple(
        float(x) for x in np.concatenate([t[:3, 3], rotations.matrix_quaternion(t[:3, :3])])
    )
