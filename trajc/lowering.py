"""Lower a Plan to a Trajectory: each run through its scheme, joined at the way-points."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from trajc import double_s, station_rules
from trajc._frozen import readonly
from trajc.cartesian import hermite, path_measure, twist_speed
from trajc.errors import Infeasibility, TaskError
from trajc.piecewise import Piecewise, concat, split_at
from trajc.plan import Plan
from trajc.runs import Run
from trajc.sampling import TIME_TOLERANCE_S
from trajc.schemes import Scheme, lower, rules, scurve
from trajc.schemes.lspb import LspbInfeasible, min_single_acceleration
from trajc.trajectory import (
    CartesianStats,
    PhaseRow,
    ScurveInfo,
    SegmentInfo,
    TimeOptimalInfo,
    Trajectory,
    path_ends,
)

if TYPE_CHECKING:  # torch: imported only where IK runs
    from trajc.ik import Solver


@dataclass(frozen=True)
class Lowered:
    """The trajectory of a plan, and where its Cartesian set-points cannot be driven (then
    the trajectory holds IK's best answers there and must not be written)."""

    trajectory: Trajectory
    infeasible: tuple[Infeasibility, ...] = ()


def build(plan: Plan) -> Lowered:
    """The trajectory of a plan; breaks at every way-point time."""
    stats: dict[int, CartesianStats] = {}
    phases: dict[int, ScurveInfo] = {}
    curves = []
    infeasible: list[Infeasibility] = []
    for run in plan.runs:
        if run.first in plan.cartesian:
            curve, run_stats = _lower_cartesian(plan, run, infeasible)
            stats.update(run_stats)
            curves.append(curve)
            phases.update(_law_phases(plan, run))
        else:  # joint space, or a time-optimal Cartesian segment on its joint path
            curves.append(_lower_run(plan, run))
            phases.update(_phases(plan, run))
            if run.first in plan.optimal and plan.optimal[run.first].cartesian is not None:
                stats[run.first] = _time_optimal_cartesian_stats(plan, run)
    curve = split_at(concat(curves), plan.times)
    optimal = _time_optimal_info(plan)
    segments = tuple(
        SegmentInfo(
            index=s.index,
            start=s.start,
            end=s.end,
            t0=float(plan.times[s.index]),
            t1=float(plan.times[s.index + 1]),
            space=s.space,
            scheme=s.scheme,
            span=s.span,
            cartesian=stats.get(s.index),
            space_auto=s.space_auto,
            stop=s.stop,
            time_optimal=optimal.get(s.index),
            scurve=phases.get(s.index),
        )
        for s in plan.segments
    )
    trajectory = Trajectory(plan.robot.name, plan.robot.actuated, curve, segments, plan.rate)
    return Lowered(trajectory, tuple(infeasible))


def _time_optimal_info(plan: Plan) -> dict[int, TimeOptimalInfo]:
    """Per time-optimal segment: its path interval, bound and binding constraints."""
    out = {}
    for first, opt in plan.optimal.items():
        prof, knots = opt.profile, opt.path.knots
        merged: list[list] = []
        for a, b, label in zip(prof.s[:-1], prof.s[1:], prof.active):
            if merged and merged[-1][2] == label:
                merged[-1][1] = b
            else:
                merged.append([a, b, label])
        for k in range(len(knots) - 1):
            lo, hi = knots[k], knots[k + 1]
            active = tuple(
                (float(max(a, lo)), float(min(b, hi)), label)
                for a, b, label in merged
                if b > lo + 1e-12 and a < hi - 1e-12
            )
            info = TimeOptimalInfo(
                float(lo), float(hi), opt.path.length, opt.bounds[k], active, prof.pieces
            )
            if opt.cartesian is not None:
                info = replace(
                    info,
                    parameterisation="Cartesian path: s is the path fraction times its length "
                    "(m; rad for a pure rotation); the joints follow the C2 spline through IK "
                    "solutions at 1001 fractions",
                )
            out[first + k] = info
    return out


def _time_optimal_cartesian_stats(plan: Plan, run: Run) -> CartesianStats:
    """What IK met along a time-optimal Cartesian segment, with the path positions of σ_min
    and manipulability turned into times by the optimal profile."""
    opt = plan.optimal[run.first]
    assert opt.cartesian is not None  # build() asks only for Cartesian segments
    where = np.array(opt.cartesian_at)
    at = float(plan.times[run.first]) + opt.profile.stretched(run.scale).time_at(where)
    return replace(opt.cartesian, sigma_time=float(at[0]), manipulability_time=float(at[1]))


def _lower_run(plan: Plan, run: Run) -> Piecewise:
    if rules(run.scheme).lower is None:  # timed by its planner (trajc.optimal)
        opt = plan.optimal[run.first]
        return opt.profile.stretched(run.scale).lower(opt.path, float(plan.times[run.first]))
    try:
        return lower(run.scheme, plan.run_input(run))
    except LspbInfeasible as exc:
        raise _lspb_error(plan, run, exc) from None
    except double_s.Infeasible as exc:  # scurve_runs checked the plan's times: a retiming
        seg = plan.segments[run.first]
        raise TaskError(seg.span, f"{seg.scheme.value} run from '{seg.start}': {exc}") from None


def _phases(plan: Plan, run: Run) -> dict[int, ScurveInfo]:
    """The profiles of a run's segments by segment, for a scheme that reports them."""
    solve = rules(run.scheme).phases
    if solve is None:
        return {}
    names = plan.robot.actuated
    out = {}
    for k, sync in enumerate(solve(plan.run_input(run))):
        if sync.line is not None:
            kinds = ("velocity", "acceleration", "jerk")
            by_kind = dict(zip(kinds, sync.binding_axis))
            binding = tuple(
                f"{b} {names[by_kind[b]]}" if b in by_kind else b for b in sync.line.binding()
            )
            rows: tuple[PhaseRow, ...] = (
                PhaseRow("line", tuple(map(float, sync.line.durations)), binding, sync.line.scale),
            )
        else:
            rows = tuple(
                PhaseRow(n, tuple(map(float, p.durations)), p.binding(), p.scale)
                for n, p, d in zip(names, sync.axes, sync.delta)
                if d != 0.0 or p.v0 != 0.0 or p.cruise != 0.0
            )
        out[run.first + k] = ScurveInfo(sync.sync, rows)
    return out


def _law_phases(plan: Plan, run: Run) -> dict[int, ScurveInfo]:
    """A Cartesian scurve segment: the seven phases of its timing law s(t) (B&M's
    preassigned proportions; the joints' limits are checked on the joint path)."""
    if run.scheme is not Scheme.SCURVE:
        return {}
    out = {}
    for k in range(run.first, run.last):
        duration = float(plan.times[k + 1] - plan.times[k])
        durations = scurve.preassigned_durations(duration)
        row = PhaseRow("path", durations, ("preassigned",) * len(durations))
        out[k] = ScurveInfo("path", (row,))
    return out


def _lspb_error(plan: Plan, run: Run, exc: LspbInfeasible) -> TaskError:
    seg = plan.segments[run.first + exc.segment]
    joint = plan.robot.actuated[exc.joint]
    unit = "rad" if plan.robot.joint(joint).is_angular else "m"  # of the joint's position
    given = float(np.max(plan.blend[run.first : run.last + 1, exc.joint]))
    message = (
        f"segment {seg.index + 1} '{seg.start}'→'{seg.end}': lspb blend acceleration "
        f"{given:.6g} {unit}/s^2 of {joint} leaves no time for the linear phase"
    )
    if exc.stretch is not None:  # jerk-limited blends (trajc.schemes.jerk_blends)
        return TaskError(seg.span, message, _jerk_limited_hint(plan, run, exc, joint, unit))
    hint = f"raise the blend acceleration of {joint} to ≥ {exc.acceleration:.6g} {unit}/s^2"
    if run.last - run.first == 1:
        delta = plan.positions[run.last, exc.joint] - plan.positions[run.first, exc.joint]
        duration = plan.times[run.last] - plan.times[run.first]
        needed = min_single_acceleration(delta, duration)
        hint = (
            f"needs θ̈ ≥ 4|Δθ|/t² = {needed:.6g} {unit}/s^2; raise the blend acceleration or "
            f"lengthen the duration to ≥ {math.sqrt(4 * abs(delta) / given):.6g} s"
        )
    return TaskError(seg.span, message, hint)


def _jerk_limited_hint(plan: Plan, run: Run, exc: LspbInfeasible, joint: str, unit: str) -> str:
    """What fits where the blends are jerk-limited: the least blend acceleration (none where
    the jerk limit alone leaves too little time) or durations longer by the least factor;
    `unit`: of the joint's position (rad or m)."""
    assert exc.stretch is not None
    jerk = float(plan.limits.jerk[exc.joint]) / run.scale**3
    durations = np.diff(plan.times[run.first : run.last + 1])
    if run.last - run.first == 1:
        longer = f"lengthen the duration to ≥ {durations[0] * exc.stretch:.6g} s"
    else:
        longer = f"lengthen the run's durations by ≥ ×{exc.stretch:.6g}"
    limit = f"the jerk limit {jerk:.6g} {unit}/s^3 of {joint}"
    if math.isfinite(exc.acceleration):
        return (
            f"with {limit}, raise its blend acceleration to ≥ {exc.acceleration:.6g} {unit}/s^2 "
            f"or {longer}"
        )
    return f"{limit} leaves its blends too little time: {longer}"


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


#: The least gap, in controller periods, between a curve break and a controller sample
#: kept as a knot beside it. A quintic Hermite piece of length δ turns the knots' IK and
#: difference errors ε into a jerk of order 60·ε/δ³: a sample 6 µs from a jerk-limited
#: blend's break made a 37000 rad/s³ spike from 1e-10 rad of IK error (Panda, 1 kHz).
#: Half a period keeps every piece between 1/2 and 3/2 periods long.
KNOT_GAP_PERIODS = 0.5


def run_knots(t0: float, t1: float, rate: float, breaks: np.ndarray) -> np.ndarray:
    """The knots of a Cartesian run over [t0, t1]: its curve's breaks (where the path's
    polynomial pieces change: blend ends, jerk phases) and the controller samples
    (`knot_times`) farther than KNOT_GAP_PERIODS from every break, so that no Hermite
    piece straddles a break and none is much shorter than a period."""
    samples = knot_times(t0, t1, rate)
    inner = np.asarray(breaks, dtype=np.float64)
    inner = inner[(inner > t0 + TIME_TOLERANCE_S) & (inner < t1 - TIME_TOLERANCE_S)]
    if len(inner):
        after = np.minimum(np.searchsorted(inner, samples), len(inner) - 1)
        before = np.maximum(after - 1, 0)
        nearest = np.minimum(np.abs(samples - inner[before]), np.abs(inner[after] - samples))
        keep = nearest >= KNOT_GAP_PERIODS / rate
        keep[[0, -1]] = True
        samples = samples[keep]
    times = np.unique(np.concatenate([samples, inner]))
    return times[np.concatenate([[True], np.diff(times) > TIME_TOLERANCE_S])]


def _lower_cartesian(
    plan: Plan, run: Run, infeasible: list[Infeasibility]
) -> tuple[Piecewise, dict[int, CartesianStats]]:
    """IK at the knots of a Cartesian run (controller samples and the curve's breaks,
    `run_knots`), joined by quintic Hermite pieces with the exact joint velocities and
    second-order IK accelerations; infeasible where IK fails, jumps or nears a singularity."""
    cart, solver = plan.cartesian[run.first], plan.solver
    assert solver is not None  # a plan with Cartesian runs has one
    times_run = plan.times[run.first : run.last + 1]
    curve = cart.spec.curve(times_run, run.scale)
    knots, tracked = _track(plan, run, curve, solver)
    times = knots.times
    q, qd = tracked.q.copy(), tracked.qd.copy()
    q[0], q[-1] = plan.positions[run.first], plan.positions[run.last]
    # the run starts and ends at rest relative to the station: the joint rates there are the
    # plan's (zero, or those carrying the tool with a moving station), shared with the
    # neighbouring joint-space runs, so the velocity is continuous across the junction
    qd[0], qd[-1] = plan.velocities[run.first], plan.velocities[run.last]
    refused = _refusal(plan, run, times, tracked, q, solver)
    if refused is not None:
        infeasible.append(refused)
    before, after = _accelerations(plan, run, curve, knots, q, qd, solver, tracked)
    # where it meets a run lowered from the plan (joint space, time-optimal), the plan's
    # acceleration as that run starts or ends with it (this run's path acceleration,
    # stretched with this run: Plan.boundary_scale); two
    # Cartesian runs meet with their own paths' (which step where their laws do), the
    # plan's where both agree with it to the differences' accuracy
    accuracy = 1e-6 * (1 + np.max(np.abs(after), axis=0))  # of the differences, per joint
    previous = next((r for r in plan.runs if r.last == run.first), None)
    following = next((r for r in plan.runs if r.first == run.last), None)
    for side, end, point, other in (
        (after, 0, run.first, previous),
        (before, -1, run.last, following),
    ):
        meets = other is not None and other.first in plan.cartesian
        shared = plan.accelerations[point] / plan.boundary_scale(point, run) ** 2
        if not meets or np.all(np.abs(side[end] - shared) <= accuracy):
            side[end] = shared
    _fade_ends(times, tracked.q, q, qd, before, after)
    joint_curve = hermite(times, q, qd, before, after)
    mid = (times[:-1] + times[1:]) / 2
    deviation = solver.errors(joint_curve.sample(mid), curve.poses(mid), cart.spec.constraint)
    passing = curve.via_passing()  # the run's, once: 201 poses per via
    stats = {
        run.first + k: _segment_stats(plan, run, k, curve, times, tracked, mid, deviation, passing)
        for k in range(run.last - run.first)
    }
    return joint_curve, stats


def _fade_ends(times, tracked_q, q, qd, before, after) -> None:
    """Carry the gap between the plan's configurations at the run's ends (q[0], q[-1], the
    neighbouring runs' own) and what IK tracked there across the run, in place: the interior
    knots move by δ₀·(1 − h) + δ₁·h, h the quintic smoothstep of the run's time, whose rate
    and acceleration vanish at both ends (so the ends keep theirs). The gap is within the
    way-point IK's tolerance (a redundant arm: ~1e-9 rad along its null space), but left in
    the first or last piece, one controller period long, it was a jerk of ~60·δ/period³
    that no stretch lowered: 84 rad/s³ on example-robot-data's Romeo arm at a 50 rad/s³
    limit, against 1.5 rad/s³ along the line ("stretch ×1.19" did nothing)."""
    delta0, delta1 = q[0] - tracked_q[0], q[-1] - tracked_q[-1]
    span = times[-1] - times[0]
    u = ((times - times[0]) / span)[1:-1, None]
    h = u**3 * (10 - 15 * u + 6 * u**2)
    dh = 30 * u**2 * (1 - u) ** 2 / span
    ddh = 60 * u * (1 - u) * (1 - 2 * u) / span**2
    q[1:-1] = tracked_q[1:-1] + delta0 + (delta1 - delta0) * h
    qd[1:-1] += (delta1 - delta0) * dh
    before[1:-1] += (delta1 - delta0) * ddh
    after[1:-1] += (delta1 - delta0) * ddh


@dataclass(frozen=True, slots=True)
class Knots:
    """A Cartesian run's knots, times (N,) s, and its curve's twists there (N, 6), base
    frame, m/s and rad/s: evaluated once for IK's rates, the path measure and second-order
    IK (which evaluates the curve's twists itself only at the times beside them)."""

    times: np.ndarray
    twists: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "times", readonly(self.times))
        object.__setattr__(self, "twists", readonly(self.twists))


def _accelerations(plan: Plan, run: Run, curve, knots: Knots, q, qd, solver: Solver, tracked):
    """Second-order IK at the knots (trajc.tracking.track_accelerations), one-sided where the
    run's scheme steps the path's acceleration (an lspb blend edge, a cubic via). pk's
    Jacobians at q are IK's own (`tracked`), but at the run's ends, where q is the plan's."""
    from trajc import tracking

    cart, times = plan.cartesian[run.first], knots.times
    steps = np.zeros(len(times), dtype=bool)
    own = getattr(curve, "acceleration_steps", None)  # a single line's law knows its own
    if own is not None:
        steps[np.searchsorted(times, own())] = True
    elif rules(cart.spec.scheme).continuity < 2:
        inner = curve.breaks[(curve.breaks > times[0]) & (curve.breaks < times[-1])]
        steps[np.searchsorted(times, inner)] = True
    at_q = None
    if tracked.jacobian is not None and tracked.pk_pose is not None:
        jac, pose = tracked.jacobian.copy(), tracked.pk_pose.copy()
        jac[[0, -1]], pose[[0, -1]] = solver.jacobian(q[[0, -1]])
        at_q = (jac, pose)
    return tracking.track_accelerations(
        solver,
        q,
        qd,
        times,
        curve.twist,
        cart.spec.constraint,
        plan.length_scale,
        steps,
        at_q,
        twists=knots.twists,
    )


def _track(plan: Plan, run: Run, curve, solver: Solver):
    """IK along the run's curve at its knots (`run_knots`): the curve's own breaks (blend
    ends, jerk phases), so that no Hermite piece straddles a change of the path's
    polynomial, and the controller samples not within KNOT_GAP_PERIODS of one."""
    from trajc import tracking  # torch: only Cartesian tasks get here

    cart = plan.cartesian[run.first]
    t0, t1 = float(plan.times[run.first]), float(plan.times[run.last])
    times = run_knots(t0, t1, plan.rate, curve.breaks)
    # the path measure at the set-points and at the continuation's samples, from one
    # integration, so the seeds at the run's ends are the continuation's own configurations
    followed_t = t0 + cart.followed_u * (t1 - t0)
    grid = np.unique(np.concatenate([times, followed_t]))
    twists = curve.twist(grid)  # the path's twists at the knots, from these, once
    speed_grid = twist_speed(twists, plan.length_scale)
    on_grid = path_measure(curve, grid, plan.length_scale, speed_grid)
    at_knots = np.searchsorted(grid, times)
    knots = Knots(times, twists[at_knots])
    measure, speed = on_grid[at_knots], speed_grid[at_knots]
    followed_m = on_grid[np.searchsorted(grid, followed_t)]
    tracked = tracking.track(
        solver,
        curve.poses(times),
        knots.twists,
        measure,
        speed,
        followed_m,
        cart.followed_q,
        cart.spec.constraint,
        plan.length_scale,
        seeds=tracking.smooth_seeds(measure, followed_m, cart.followed_q, _end_slopes(cart, speed)),
        breaks=np.searchsorted(times, curve.breaks[(curve.breaks > t0) & (curve.breaks < t1)]),
        windows=_segment_windows(plan.times[run.first : run.last + 1], times),
    )
    return knots, tracked


def _segment_windows(times_run: np.ndarray, times: np.ndarray) -> list[tuple[int, int]]:
    """The knots (first, last index) of each segment of a run, way-points included, whose
    least σ `_segment_stats` reports (times ≥ its start and ≤ its end)."""
    first = np.searchsorted(times, times_run[:-1], side="left")
    last = np.searchsorted(times, times_run[1:], side="right") - 1
    return [(int(a), int(b)) for a, b in zip(first, last, strict=True)]


def _end_slopes(cart, speed: np.ndarray) -> tuple[np.ndarray | None, np.ndarray | None]:
    """dq/dm the seeds take at the run's ends: its boundary rates over the path speed where
    the tool is moving there (a moving station), free where it starts or stops at rest."""
    return tuple(  # type: ignore[return-value]
        rates / v if v > 0 else None
        for rates, v in zip(cart.boundary_rates, speed[[0, -1]], strict=True)
    )


def _refusal(
    plan: Plan, run: Run, times, tracked, q: np.ndarray, solver: Solver
) -> Infeasibility | None:
    """Why the run's set-points cannot be driven: IK fails at one, it nears a singularity,
    or a joint would jump between neighbours, or the path leaves what the arm's joints can
    produce (a 5-DoF arm keeping a tool axis off its plane; None: they can)."""
    from trajc import ik

    times_run = plan.times[run.first : run.last + 1]
    solver_constraint = plan.cartesian[run.first].spec.constraint

    def segment_at(t: float):
        k = int(np.clip(np.searchsorted(times_run, t, side="right") - 1, 0, len(times_run) - 2))
        seg = plan.segments[run.first + k]
        return seg, f"Cartesian segment {seg.index + 1} '{seg.start}'→'{seg.end}'"

    bad = ~solver.ok(tracked.position_error, tracked.orientation_error)
    if np.any(bad):
        k = int(np.argmax(bad))
        seg, label = segment_at(times[k])
        return Infeasibility(
            seg.span,
            f"{label}: IK fails at t={times[k]:.6g} s (error {tracked.position_error[k]:.3g} m, "
            f"{tracked.orientation_error[k]:.3g} rad)",
            station_rules.hint(plan.station, seg.end, float(times[k]))
            or "add a way-point, or use 'space: joint' for this move",
        )
    k = int(np.argmax(tracked.off_range))
    if tracked.off_range[k] > ik.RANGE_TOLERANCE:
        seg, label = segment_at(times[k])
        return Infeasibility(
            seg.span,
            f"{label} at t={times[k]:.6g} s: "
            + ik.off_range_cause(solver_constraint, float(tracked.off_range[k])),
            "add way-points the arm can reach on its own (e.g. in the plane its joints move "
            "in), or use 'space: joint' for this move",
        )
    k = int(np.argmin(tracked.sigma_min))
    if tracked.sigma_min[k] < plan.singularity_threshold:
        seg, label = segment_at(times[k])
        return Infeasibility(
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
    if not np.any(jumps):
        return None
    i, j = np.argwhere(jumps)[0]
    seg, label = segment_at(times[i])
    joint = plan.robot.actuated[j]
    unit = "rad/s" if plan.robot.joint(joint).is_angular else "m/s"
    return Infeasibility(
        seg.span,
        f"{label}: {joint} would move {step[i, j]:.3g} {unit} between set-points at "
        f"t={times[i]:.6g} s, over {JUMP_FACTOR:g}× its velocity limit "
        f"{plan.limits.velocity[j]:.3g} {unit} (an IK branch change or a singularity)",
        "slow the segment, add a way-point, or use 'space: joint' for this move",
    )


def _segment_stats(
    plan: Plan, run: Run, k: int, curve, times, tracked, mid, deviation, passing
) -> CartesianStats:
    """What IK met on segment k of the run: at its knots, and between them (`deviation`
    of the Hermite pieces at the midpoints `mid`); passing: the run's `via_passing()`."""
    spec = plan.cartesian[run.first].spec
    a, b = float(plan.times[run.first + k]), float(plan.times[run.first + k + 1])
    here = (times >= a) & (times <= b)
    between = (mid >= a) & (mid <= b)
    lowest = np.nonzero(here)[0][np.argmin(tracked.sigma_min[here])]
    least = np.nonzero(here)[0][np.argmin(tracked.manipulability[here])]
    start, end = spec.points[k], spec.points[k + 1]
    half_widths = getattr(curve, "blend_half_widths", None)
    jerk_times = getattr(curve, "blend_jerk_times", None)
    radius = math.inf if spec.radii is None else float(spec.radii[k + 1])
    blend_accelerations = getattr(curve, "blend_accelerations", None)
    bounded = None  # (radius m, blend acceleration m/s²) where a radius bounds the end blend
    if blend_accelerations is not None and k < len(passing) and math.isfinite(radius):
        bounded = (radius, float(blend_accelerations[k + 1]))
    dev_p, dev_r = deviation
    return CartesianStats(
        position_error=float(np.max(tracked.position_error[here])),
        orientation_error=float(np.max(tracked.orientation_error[here])),
        sigma_min=float(tracked.sigma_min[lowest]),
        sigma_time=float(times[lowest]),
        manipulability=float(tracked.manipulability[least]),
        manipulability_time=float(times[least]),
        knot_deviation_position=float(np.max(dev_p[between])) if np.any(between) else 0.0,
        knot_deviation_orientation=float(np.max(dev_r[between])) if np.any(between) else 0.0,
        **path_ends(start, end, spec.orientation, spec.constraint),
        timing=getattr(curve, "law", None),
        blend_half_widths=(
            None if half_widths is None else (float(half_widths[k]), float(half_widths[k + 1]))
        ),
        via_passing=passing[k] if k < len(passing) else None,
        blend_radius=bounded[0] if bounded else None,
        blend_acceleration=bounded[1] if bounded else None,
        path="hold" if plan.segments[run.first + k].hold else "line",
        blend_jerk_times=(
            None if jerk_times is None else (float(jerk_times[k]), float(jerk_times[k + 1]))
        ),
    )
