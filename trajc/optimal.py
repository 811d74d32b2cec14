"""Time-optimal planning: the step of `plan.resolve` that times every run of a scheme
without `timed` rules (time-optimal), and the verification of that timing between the
solver's grid points.

The path is fixed first — the C² spline through the run's points in chord length
(`timeopt.chord_path`), or a Cartesian segment's path through IK (`trajc.joint_path`) — then
`timeopt.solve` finds the fastest timing under the velocity, acceleration and torque limits
on a grid. `verified_profile` checks the result between grid points (exact peaks of every
step, dense torque samples) and tightens the limits where it overshoots, solving again,
before a final uniform stretch (`dynamics.TorqueTerms.least_stretch` for torque, shared with
`trajc.retime`) removes what is left.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from trajc import jerk_programme, joint_path, timeopt, timeopt_jerk
from trajc.dynamics import TorqueTerms
from trajc.errors import Infeasibility, TaskError
from trajc.follow import CartesianRun
from trajc.joint_values import waypoint_times
from trajc.limits import Limits
from trajc.modes import Space
from trajc.robot import Robot
from trajc.runs import Run
from trajc.sampling import TIME_TOLERANCE_S, n_periods
from trajc.schemes import rules
from trajc.task import Task
from trajc.trajectory import CartesianStats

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


@dataclass(frozen=True)
class TimeOptimalRun:
    """A time-optimal run: its chord-length path, the optimal profile (rounded up to whole
    controller periods), the durations of its segments, the user's bounds (s, NaN where none)
    and the limit shrink that made the result hold between grid points (≥ 1)."""

    path: timeopt.ChordPath
    profile: timeopt.Profile | timeopt_jerk.JerkProfile
    segment_durations: tuple[float, ...]
    bounds: tuple[float, ...]
    margin: float
    cartesian: CartesianStats | None = None  # a Cartesian segment's: IK along its path
    cartesian_at: tuple[float, float] = (math.nan, math.nan)  # s of its σ_min, manipulability

    def moving_end_accelerations(self) -> dict[int, np.ndarray]:
        """A jerk-limited run's joint accelerations q''·ṡ² at the ends where it moves (0:
        start, −1: end), which its neighbours must meet for the acceleration to stay
        continuous (s̈ = 0 there, but a curved path accelerates the joints); none for a
        bang-bang run (its acceleration steps anyway) or at rest."""
        if not isinstance(self.profile, timeopt_jerk.JerkProfile):
            return {}
        curve, ends = self.path.curve, np.array([0.0, self.path.length])
        accelerations = curve.sample(ends, 2) * self.profile.x[[0, -1], None]
        return {k: accelerations[k] for k in (0, -1) if self.profile.x[k] > 0}


@dataclass(frozen=True)
class RunContext:
    """What the time-optimal runs of one task share."""

    task: Task
    robot: Robot
    limits: Limits
    model: object | None  # trajc.dynamics.Model: torque limits need it
    cartesian: dict[int, CartesianRun]
    ik: joint_path.IkContext
    positions: np.ndarray  # (n+1, n_joints) at the way-points
    velocities: np.ndarray  # (n+1, n_joints), NaN where not given


@dataclass(frozen=True)
class TimedRuns:
    """The solved runs by their first segment, and what no timing can carry out (a run
    whose path cannot be timed is left out; one over its bound is kept)."""

    runs: dict[int, TimeOptimalRun]
    infeasible: tuple[Infeasibility, ...] = ()


def plan_runs(context: RunContext, runs: tuple[Run, ...]) -> TimedRuns:
    """Solve every run whose scheme its planner times: rest to rest or with the velocities
    given at its ends, under the velocity and acceleration limits and, with a dynamic model
    and effort limits, the torque limits."""
    solved: dict[int, TimeOptimalRun] = {}
    infeasible: list[Infeasibility] = []
    for run in runs:
        if rules(run.scheme).lower is None:
            found = _plan_run(context, run, infeasible)
            if found is not None:
                solved[run.first] = found
    return TimedRuns(solved, tuple(infeasible))


def _plan_run(
    context: RunContext, run: Run, infeasible: list[Infeasibility]
) -> TimeOptimalRun | None:
    task, limits = context.task, context.limits
    seg_wps = task.waypoints[run.first : run.last]
    first = seg_wps[0]
    if not np.all(np.isfinite(limits.acceleration)):
        raise TaskError(
            first.scheme_span,
            f"a {run.scheme.value} segment needs acceleration limits for every joint",
            "give 'limits: {acceleration: ...}'",
        )
    # the joint velocities it starts and ends with (rest unless given): along the path
    ends = [np.nan_to_num(context.velocities[k], nan=0.0) for k in (run.first, run.last)]
    speeds = tuple(float(np.linalg.norm(e)) for e in ends)
    path, along = _path(context, run, ends, infeasible)
    if path is None:
        return None
    with_torque = context.model is not None and np.any(np.isfinite(limits.effort))
    torque = context.model if with_torque else None
    # with a jerk limit, the timing keeps it too (and the acceleration continuous)
    timing = verified_jerk_profile if np.any(np.isfinite(limits.jerk)) else verified_profile
    try:
        profile, margin = timing(path, limits, context.robot.actuated, torque, speeds)
    except timeopt.ToppInfeasible as exc:
        infeasible.append(_infeasible(context, run, path, exc))
        return None
    if not any(speeds):  # a whole number of periods; a moving end keeps its speed
        total = profile.duration
        profile = profile.stretched(n_periods(total, task.rate) / task.rate / total)
    durations = tuple(float(d) for d in np.diff(profile.time_at(path.knots)))
    bounds = tuple(w.duration.value.value if w.duration is not None else math.nan for w in seg_wps)
    for w, d, b in zip(seg_wps, durations, bounds):
        if d > b + TIME_TOLERANCE_S:
            infeasible.append(
                Infeasibility(
                    w.duration.span if w.duration is not None else w.span,
                    f"time-optimal segment to '{w.name}' needs {d:.6g} s under the limits, "
                    f"more than its bound of {b:.6g} s",
                    "raise the bound, or relax the velocity, acceleration or effort limits",
                )
            )
    return TimeOptimalRun(
        path=path,
        profile=profile,
        segment_durations=durations,
        bounds=bounds,
        margin=margin,
        cartesian=None if along is None else along.stats,
        cartesian_at=(math.nan, math.nan) if along is None else along.stats_at,
    )


def _path(context: RunContext, run: Run, ends, infeasible: list[Infeasibility]):
    """The run's path to time, and (a Cartesian segment) what IK met along it; (None, None)
    where a Cartesian segment's path cannot be mapped through IK."""
    first = context.task.waypoints[run.first]
    if first.space is Space.CARTESIAN:
        if run.first not in context.cartesian:  # its continuation failed: reported there
            return None, None
        found = joint_path.of_cartesian(context.cartesian[run.first], context.ik, first)
        if found.infeasible is not None:
            infeasible.append(found.infeasible)
            return None, None
        return found.path, found
    points = context.positions[run.first : run.last + 1]
    try:
        return timeopt.chord_path(points, ends[0], ends[1]), None
    except ValueError:
        raise TaskError(
            first.scheme_span,
            "consecutive way-points of a time-optimal run coincide: there is no path to time",
        ) from None


def _infeasible(context: RunContext, run: Run, path, exc: timeopt.ToppInfeasible):
    """No timing passes path position exc.s: name the segment, the position and the joint."""
    wps = context.task.waypoints
    seg_wps = wps[run.first : run.last]
    k = int(np.clip(np.searchsorted(path.knots, exc.s, side="right") - 1, 0, len(seg_wps) - 1))
    w = seg_wps[k]
    start = "start" if run.first + k == 0 else wps[run.first + k - 1].name
    share = (exc.s - path.knots[k]) / (path.knots[k + 1] - path.knots[k])
    t0 = waypoint_times(wps)[run.first]
    return Infeasibility(
        w.scheme_span,
        f"time-optimal segment '{start}'→'{w.name}' is infeasible at path position "
        f"s={exc.s:.6g} of {path.length:.6g} ({100 * share:.3g}% of the segment; the "
        f"run starts at t={t0:.6g} s), joint {context.robot.actuated[exc.joint]}: {exc}",
        "no timing can pass this point: reduce the payload, move the way-points, or "
        "raise 'effort_scale'",
    )


def effort_along(
    path: timeopt.ChordPath, s: np.ndarray, model, limit: np.ndarray
) -> timeopt.Effort:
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
    ratio = np.abs(terms.at_scale(1.0)) / limit
    return ratio.reshape(len(curve.durations), len(fractions), -1).max(axis=1), terms


@dataclass(frozen=True)
class _Check:
    """Peaks of one solve between grid points, per step (steps, n), against the limits."""

    velocity: np.ndarray
    acceleration: np.ndarray
    torque: np.ndarray
    terms: TorqueTerms | None  # the torque terms at the samples, for a final stretch
    jerk: np.ndarray | None = None  # with jerk limits (`verified_jerk_profile`)

    @property
    def ratios(self) -> tuple[np.ndarray, ...]:
        """velocity, acceleration, torque (and jerk) ratios, (steps, n) each."""
        kinds = (self.velocity, self.acceleration, self.torque)
        return kinds if self.jerk is None else (*kinds, self.jerk)

    @property
    def worst(self) -> float:
        return max(float(r.max()) for r in self.ratios)

    @property
    def stretch(self) -> float:
        """The uniform stretch that would remove the kinematic overshoot."""
        jerk = 0.0 if self.jerk is None else float(np.cbrt(self.jerk.max()))
        return max(
            float(self.velocity.max()),
            float(np.sqrt(self.acceleration.max())),
            float(np.sqrt(self.torque.max())),
            jerk,
        )


def _check(path, profile, limits: Limits, model) -> _Check:
    peak_v, peak_a = timeopt.peaks(path, profile)  # (steps, n)
    rv, ra = peak_v / limits.velocity, peak_a / limits.acceleration
    if model is None:
        return _Check(rv, ra, np.zeros_like(rv), None)
    curve = timeopt.lower(path, profile, 0.0)
    rt, terms = _torque_ratios(curve, model, limits.effort * _TORQUE_AIM)
    return _Check(rv, ra, rt, terms)


def verified_profile(
    path: timeopt.ChordPath, limits: Limits, names, model=None, speeds=(0.0, 0.0)
) -> tuple[timeopt.Profile, float]:
    """The optimal profile on the grid, then checked between grid points: the exact peaks of
    every step (velocity, acceleration; `timeopt.peaks`) and dense torque samples of the
    lowered curve shrink the limits that overshoot at the grid points around them (up to four
    passes, until a stretch of 1 + _SETTLE at most removes the overshoot, or with torque
    until it is below _SETTLE_TORQUE), and that stretch follows. A run that starts or ends
    moving (path `speeds` ṡ) cannot be stretched without changing them: there the limits are
    shrunk uniformly and solved again instead, until they hold.
    Returns the profile and the largest limit shrink applied (1 = none)."""
    points = timeopt.grid(path)
    v = np.tile(limits.velocity, (len(points), 1))
    a = np.tile(limits.acceleration, (len(points), 1))
    f = np.tile(limits.effort * _TORQUE_AIM, (len(points), 1))
    base = effort_along(path, points, model, f) if model is not None else None
    moving = any(x > 0 for x in speeds)
    for attempt in range(8 if moving else 4):
        effort = None if base is None else replace(base, limit=f)
        profile = timeopt.solve(path, v, a, names, effort=effort, speeds=speeds)
        found = _check(path, profile, limits, model)
        if model is not None:
            settled = found.worst <= 1 + _SETTLE_TORQUE
        else:
            settled = found.stretch <= 1 + _SETTLE
        if found.worst <= 1 + 1e-9 or (not moving and settled):
            break  # what is left goes by the uniform stretch below
        if attempt >= 3:  # moving ends: shrink every limit by the overshoot, solve again
            k = found.stretch * (1 + 1e-6)
            v, a, f = v / k, a / k**2, f / k**2
            continue
        shrink = _local_shrink(points, profile, found)
        v, a, f = v / shrink[0], a / shrink[1], _shrunk_torque(f, shrink[2], base)
    else:
        if moving:
            raise timeopt.ToppInfeasible(
                0.0, 0, "the limits cannot be kept between grid points at the given end speeds"
            )
    stretch = max(1.0, float(found.velocity.max()), float(np.sqrt(found.acceleration.max())))
    if found.terms is not None and found.torque.max() > 1 + 1e-9:
        stretch = max(stretch, found.terms.least_stretch(limits.effort * _TORQUE_AIM))
    if stretch > 1.0 and not moving:
        profile = profile.stretched(stretch * (1 + 1e-12))
    shrinks = [(limits.velocity / v).max(), (limits.acceleration / a).max()]
    if model is not None:
        shrinks.append((limits.effort * _TORQUE_AIM / f).max())
    return profile, float(max(shrinks))


def _shrunk_torque(f: np.ndarray, shrink: np.ndarray, base) -> np.ndarray:
    """The torque limits (grid points, n) shrunk by `shrink`, but never onto the static
    torque (gravity and Coulomb friction, `base.static`) below them: where f/shrink would
    leave no headroom above it, the headroom f − |static| is shrunk instead. An overshoot
    between grid points comes from the motion's terms (inertia, and viscous friction, which
    the solver's rows leave out), which a slower motion lowers; shrunk onto the static
    torque the limit refused the path as 'no timing can pass' (example-robot-data's Allegro
    finger, Coulomb 12 N·m and damping 10 N·m·s/rad under a 15 N·m limit: tightened to
    11.98 N·m below its 12 N·m, where moving slower than 0.3 rad/s passes)."""
    shrunk = f / shrink
    if base is None:
        return shrunk
    static = np.abs(base.static)
    onto = (shrunk <= static) & (f > static)
    return np.where(onto, static + (f - static) / shrink, shrunk)


def _local_shrink(points: np.ndarray, profile, found: _Check) -> list[np.ndarray]:
    """Factors (grid points, n) for the velocity, acceleration, torque (and jerk) limits: a step
    that overshoots tightens them at the grid points bounding it (one or two: the solver's
    splits lie inside grid steps) by its overshoot."""
    first = np.clip(np.searchsorted(points, profile.s[:-1], side="right") - 1, 0, None)
    last = np.minimum(np.searchsorted(points, profile.s[1:], side="left"), len(points) - 1)
    ratios = found.ratios
    shrink = [np.ones((len(points), found.velocity.shape[1])) for _ in ratios]
    over = np.nonzero(np.any([(r > 1).any(axis=1) for r in ratios], axis=0))[0]
    for end in (first[over], last[over]):
        for sh, r in zip(shrink, ratios):
            np.maximum.at(sh, end, r[over])
    return shrink


def _jerk_check(path, profile: timeopt_jerk.JerkProfile, limits: Limits, model) -> _Check:
    """Exact peaks of the lowered quintic pieces (velocity, acceleration, jerk) and dense
    torque samples, as ratios to the limits per step (steps, n)."""
    from trajc.extremes import piece_extremes

    curve = profile.lower(path, 0.0)
    ratio = []
    for order, limit in ((1, limits.velocity), (2, limits.acceleration), (3, limits.jerk)):
        ext = piece_extremes(curve.coeffs, curve.durations, order)
        ratio.append(np.maximum(np.abs(ext.lo), np.abs(ext.hi)) / limit)
    if model is None:
        return _Check(ratio[0], ratio[1], np.zeros_like(ratio[0]), None, ratio[2])
    rt, terms = _torque_ratios(curve, model, limits.effort * _TORQUE_AIM)
    return _Check(ratio[0], ratio[1], rt, terms, ratio[2])


def verified_jerk_profile(
    path: timeopt.ChordPath, limits: Limits, names, model=None, speeds=(0.0, 0.0)
) -> tuple[timeopt_jerk.JerkProfile, float]:
    """The jerk-limited timing (`timeopt_jerk.solve`, linearised first at the velocity/
    acceleration optimum), checked as emitted: the exact extremes of every lowered piece's
    velocity, acceleration and jerk and dense torque samples. Steps that exceed tighten their
    limits by the excess at their two nodes and the programme is solved again (re-linearised
    at the last answer), as in `verified_profile`; what is left goes by a uniform stretch
    (velocity, acceleration, jerk scale by 1/k, 1/k², 1/k³). A run with moving ends cannot
    be stretched: there every limit shrinks uniformly by the excess and it is solved again.
    Returns the profile and the largest limit shrink applied (1 = none)."""
    points = timeopt_jerk.grid(path, rest=(speeds[0] == 0, speeds[1] == 0))
    if model is None:
        base = timeopt.solve(path, limits.velocity, limits.acceleration, names, speeds=speeds)
    else:  # with torque, the velocity/acceleration/torque optimum: where no timing passes,
        # its ToppInfeasible names the path position, joint and cause (static torque …)
        base, _ = verified_profile(path, limits, names, model, speeds)
    start = np.interp(points, base.s, base.x)
    v, a, j = (
        np.tile(x, (len(points), 1)) for x in (limits.velocity, limits.acceleration, limits.jerk)
    )
    f = np.tile(limits.effort * _TORQUE_AIM, (len(points), 1))
    torque = effort_along(path, points, model, f) if model is not None else None
    moving = any(x > 0 for x in speeds)
    for attempt in range(8 if moving else 4):
        effort = None if torque is None else replace(torque, limit=f)
        bounds = jerk_programme.Bounds(v, a, j, effort)
        profile = timeopt_jerk.solve(path, bounds, names, points, start, speeds)
        found = _jerk_check(path, profile, limits, model)
        settled = found.worst <= 1 + (_SETTLE_TORQUE if model is not None else _SETTLE)
        if found.worst <= 1 + 1e-9 or (not moving and settled):
            break
        start = profile.x
        if attempt >= 3:  # moving ends: shrink every limit by the overshoot, solve again
            k = found.stretch * (1 + 1e-6)
            v, a, j, f = v / k, a / k**2, j / k**3, f / k**2
            continue
        shrink = [_widened(x) for x in _local_shrink(points, profile, found)]
        v, a, j = v / shrink[0], a / shrink[1], j / shrink[3]
        f = _shrunk_torque(f, shrink[2], torque)
    else:
        if moving:
            raise timeopt.ToppInfeasible(
                0.0, 0, "the limits cannot be kept between grid points at the given end speeds"
            )
    stretch = max(1.0, found.stretch)
    if found.terms is not None and found.torque.max() > 1 + 1e-9:
        stretch = max(stretch, found.terms.least_stretch(limits.effort * _TORQUE_AIM))
    if stretch > 1.0 and not moving:
        profile = profile.stretched(stretch * (1 + 1e-12))
        # the lowered pieces keep 1/k, 1/k², 1/k³ only to rounding, which the short steps
        # next to a rest amplify (seen: jerk at 1 + 1.3e-9 of its limit after the stretch):
        # what is left over goes by a further stretch
        for _ in range(3):
            left = _jerk_check(path, profile, limits, None)
            if max(float(r.max()) for r in left.ratios) <= 1.0:
                break
            profile = profile.stretched(max(left.stretch, 1 + 1e-9) * (1 + 1e-12))
    shrinks = [(limits.velocity / v).max(), (limits.acceleration / a).max()]
    known = np.isfinite(limits.jerk)  # (an unknown jerk limit stays inf: no shrink)
    shrinks.append(np.max(limits.jerk[known] / j[:, known], initial=1.0))
    if model is not None:
        shrinks.append((limits.effort * _TORQUE_AIM / f).max())
    return profile, float(max(shrinks))


#: nodes either side of an overshooting step whose limits `verified_jerk_profile` tightens too:
#: a switch of the jerk inside a step overshoots there, and the re-solve moves the switch to
#: a neighbouring step, which would overshoot in turn
_WIDEN = 2


def _widened(shrink: np.ndarray) -> np.ndarray:
    """The largest factor (grid points, n) within _WIDEN points of each point."""
    padded = np.pad(shrink, ((_WIDEN, _WIDEN), (0, 0)), constant_values=1.0)
    windows = [padded[k : k + len(shrink)] for k in range(2 * _WIDEN + 1)]
    return np.max(windows, axis=0)
