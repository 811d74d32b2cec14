"""Automatic time rescaling (notes: "Rescale the time axis for all joints if necessary to
satisfy the torque limitations on the joints").

A run's shape depends on its durations, so a run is stretched uniformly: with t → k·t the path
is unchanged, velocity scales by 1/k, acceleration by 1/k², jerk by 1/k³ and torque as
static + viscous/k + inertial/k² (`dynamics.TorqueTerms`). The least k ≥ 1 that satisfies every
limit is exact for the polynomial limits and found by bisection for torque, on samples taken
more densely than the controller rate.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from trajc import dynamics
from trajc.limits import Limits
from trajc.plan import Plan, stretched
from trajc.runs import Run
from trajc.sampling import n_periods
from trajc.trajectory import Trajectory
from trajc.validate import (
    REST_STEPS,
    LimitKind,
    Retiming,
    effort_times,
    kinematic_extremes,
    left_limits,
    rest_steps,
)

_TORQUE_MARGIN = 1e-7  # aim this far inside the torque limit: samples move when time stretches
_DENSITY = 4  # torque samples per controller period when computing a stretch


@dataclass(frozen=True, slots=True)
class Stretch:
    """factor ≥ 1 and the limit that requires it; static_infeasible: (joint, time) where the
    static torque alone exceeds the effort limit the most, so that no timing can satisfy
    it; static_excess: every sample where it does, (times (K,), joint indices (K,), static
    torque / limit (K,)), for a hint to name the one in a violation's own segment."""

    factor: float
    kind: LimitKind
    joint: str
    static_infeasible: tuple[str, float] | None = None
    static_excess: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None


def run_stretch(
    traj: Trajectory, plan: Plan, run: Run, model: dynamics.Model | None, floor: float = 1.0
) -> Stretch:
    """The least uniform stretch ≥ floor of `run` that satisfies its velocity, acceleration,
    jerk and effort limits (position limits do not depend on timing). A floor below 1: how
    far a run that holds its limits could shrink, were its peaks to scale exactly."""
    t0, t1 = float(plan.times[run.first]), float(plan.times[run.last])
    limits = plan.limits
    best = Stretch(floor, LimitKind.VELOCITY, traj.joints[0])
    for kind, power, limit in (
        (LimitKind.VELOCITY, 1, limits.velocity),
        (LimitKind.ACCELERATION, 2, limits.acceleration),
        (LimitKind.JERK, 3, limits.jerk),
    ):
        ext = kinematic_extremes(traj, power)
        starts = traj.curve.breaks[:-1]
        mine = (starts >= t0 - 1e-12) & (starts < t1 - 1e-12)
        peak = np.maximum(np.abs(ext.hi[mine]), np.abs(ext.lo[mine])).max(axis=0)
        ratio = np.where(np.isfinite(limit), peak / limit, 0.0)
        j = int(np.argmax(ratio))
        factor = float(ratio[j]) ** (1 / power)
        if factor > best.factor:
            best = Stretch(factor, kind, traj.joints[j])
    # the step from rest in the first period (and to rest in the last): velocity and
    # acceleration fall as 1/k and 1/k² with the stretch k, the period stays
    for order, kind in REST_STEPS:
        limit = getattr(limits, kind.value)
        start, end = rest_steps(traj, plan.rate, order)
        at_ends = [
            x for x, here in ((start, t0 <= 1e-12), (end, t1 >= traj.duration - 1e-12)) if here
        ]
        for values in at_ends:
            ratio = np.where(np.isfinite(limit), values / limit, 0.0)
            j = int(np.argmax(ratio))
            factor = float(ratio[j]) ** (1 / order)
            if factor > best.factor:
                best = Stretch(factor, kind, traj.joints[j])
    if model is not None and np.any(np.isfinite(limits.effort)):
        torque = _torque_stretch(traj, t0, t1, limits, model, plan.rate, floor)
        best = max(best, torque, key=_factor)
    return best


def _factor(s: Stretch) -> float:
    return s.factor


def _torque_stretch(
    traj: Trajectory,
    t0: float,
    t1: float,
    limits: Limits,
    model: dynamics.Model,
    rate: float,
    floor: float = 1.0,
) -> Stretch:
    t = effort_times(traj, rate * _DENSITY)
    t = t[(t >= t0) & (t <= t1)]
    states = [traj.sample(t, k) for k in range(3)]
    t_left, left, _ = left_limits(traj)  # each side of an acceleration step
    mine = (t_left > t0) & (t_left <= t1)
    t = np.concatenate([t, t_left[mine]])
    states = [np.vstack([a, b[mine]]) for a, b in zip(states, left)]
    terms = dynamics.torque_terms(model, *states)
    static = np.abs(terms.static) / limits.effort
    if np.any(static > 1):
        i, j = np.unravel_index(int(np.argmax(static)), static.shape)
        rows, cols = np.nonzero(static > 1)
        excess = (t[rows], cols, static[rows, cols])
        worst = (traj.joints[j], float(t[i]))
        return Stretch(np.inf, LimitKind.EFFORT, traj.joints[j], worst, excess)
    hi = terms.least_stretch(limits.effort * (1 - _TORQUE_MARGIN), floor)
    if hi == floor:
        return Stretch(floor, LimitKind.EFFORT, traj.joints[0])
    ratio = np.abs(terms.at_scale(hi)) / limits.effort
    binding = int(np.argmax(ratio.max(axis=0)))
    return Stretch(hi, LimitKind.EFFORT, traj.joints[binding])


def apply(
    plan: Plan, traj: Trajectory, model: dynamics.Model | None
) -> tuple[Plan, tuple[Retiming, ...]]:
    """Stretch every run that asks for it (`retime: on`) by its least sufficient factor,
    rounded up so that the run lasts a whole number of controller periods."""
    scales: dict[int, float] = {}
    records = []
    for i, run in enumerate(plan.runs):
        if not run.retime:
            continue
        s = run_stretch(traj, plan, run, model)
        if s.factor <= 1.0 + 1e-12 or not np.isfinite(s.factor):
            continue  # feasible as written, or infeasible at any speed (reported by check)
        _require_rest_at_ends(plan, run)
        before = float(plan.times[run.last] - plan.times[run.first])
        after = n_periods(before * s.factor, plan.rate) / plan.rate
        scales[i] = after / before
        first, last = plan.segments[run.first], plan.segments[run.last - 1]
        records.append(
            Retiming(
                tuple(range(run.first, run.last)),
                first.start,
                last.end,
                before,
                after,
                s.kind,
                s.joint,
            )
        )
    return (stretched(plan, scales) if scales else plan), tuple(records)


#: once every stretched run holds its limits, SHRINK_ROUNDS rounds at most bring each back
#: toward its least sufficient duration (`shrink`), while a round would save at least
#: SHRINK_GAIN of it: each round lowers the plan again (a Cartesian run is tracked again).
#: Where the peaks that bound a stretch are the tracking's own noise (a Panda line's jerk
#: under a 50 rad/s³ limit) they do not fall with the duration, and the tries of a few per
#: cent found none that held (three lowerings, +1.5× the compile): a try needs 5 %
SHRINK_ROUNDS = 2
SHRINK_GAIN = 0.05


def shrink(
    plan: Plan,
    traj: Trajectory,
    model: dynamics.Model | None,
    failing: dict[tuple[int, ...], float],
    records: tuple[Retiming, ...],
    lower: Callable[[Plan], Trajectory | None],
) -> tuple[Plan, Trajectory, tuple[Retiming, ...]]:
    """The stretched runs (`records`, each holding its limits in `traj`) brought back toward
    their least sufficient duration. A stretch is exact where a run's peaks scale as 1/kⁿ
    (its joint path fixed), but a Cartesian run is tracked again at its stretched times, and
    a peak of the tracking itself (a redundant arm's null-space motion, its kink at a break)
    need not scale so: the stretch computed from it can be far more than the limits need
    (TIAGo's Cartesian run stretched ×1.99 for its jerk held it at 0.27 of the limit, while
    its velocity, which scales exactly, needed ×1.56). Per run, between the longest duration
    known to fail (`failing`, by segments) and the shortest known to hold: the duration its
    slack there predicts (`_slack`: `run_stretch` from a floor below 1), or halfway where
    that is not above the failing one, in whole periods, lowered (`lower`: None where the
    lowering is infeasible) and checked, each run on its own. The durations returned were checked
    together: where the shortest ones found were not all in one lowered plan, that plan is
    lowered and checked once more, else the last plan whose runs all held is kept."""
    index = {tuple(range(r.first, r.last)): i for i, r in enumerate(plan.runs)}
    record = {index[r.segments]: r for r in records}
    start = {i: _duration(plan, i) for i in record}
    lo = {i: failing[r.segments] for i, r in record.items()}
    hi = dict(start)
    # each run's least stretch where it is at hi[i] (from a floor far below: whether it holds,
    # its slack, and the limit closest to binding, from one look at its lowered plan)
    slack = {i: _slack(traj, plan, i, model) for i in record}
    held = (plan, traj, dict(hi), dict(slack))  # the last plan lowered whose runs all held
    todo = set(record)
    for _ in range(SHRINK_ROUNDS):
        tries = {}
        for i in sorted(todo):
            guess = hi[i] * slack[i].factor
            if guess <= lo[i]:
                guess = (lo[i] + hi[i]) / 2
            duration = n_periods(guess, plan.rate) / plan.rate
            if duration > hi[i] * (1 - SHRINK_GAIN) or duration <= lo[i]:
                todo.discard(i)
            else:
                tries[i] = duration
        if not tries:
            break
        p_try = stretched(plan, {i: {**hi, **tries}[i] / start[i] for i in record})
        traj_try = lower(p_try)
        for i, duration in tries.items():
            found = _slack(traj_try, p_try, i, model) if traj_try is not None else None
            if found is not None and _holds(found):
                hi[i], slack[i] = duration, found
            else:
                lo[i] = duration
        if traj_try is not None and all(hi[i] == d for i, d in tries.items()):
            held = (p_try, traj_try, dict(hi), dict(slack))  # every run tried held
    if held[2] != hi:  # each run's shortest found, not yet checked together
        p_all = stretched(plan, {i: hi[i] / start[i] for i in record})
        traj_all = lower(p_all)
        if traj_all is not None:
            found_all = {i: _slack(traj_all, p_all, i, model) for i in record}
            if all(_holds(f) for f in found_all.values()):
                held = (p_all, traj_all, dict(hi), found_all)
    p_out, traj_out, durations, at_out = held
    out = tuple(
        record[i]
        if durations[i] == record[i].after
        else replace(record[i], after=durations[i], kind=at_out[i].kind, joint=at_out[i].joint)
        for i in sorted(record)
    )
    return p_out, traj_out, out


def _duration(plan: Plan, i: int) -> float:
    run = plan.runs[i]
    return float(plan.times[run.last] - plan.times[run.first])


#: the floor of `_slack`'s least stretch: far below any shrink (a run's failing duration
#: bounds the tries from below), so the factor is the limits' own
_SLACK_FLOOR = 1e-3


def _slack(traj: Trajectory, plan: Plan, i: int, model: dynamics.Model | None) -> Stretch:
    """Run i's least uniform stretch in `traj`, from a floor far below 1: ≤ 1 where it holds
    its limits (how far it could shrink, were its peaks to scale exactly), and the limit
    closest to binding."""
    return run_stretch(traj, plan, plan.runs[i], model, _SLACK_FLOOR)


def _holds(slack: Stretch) -> bool:
    return slack.factor <= 1.0 + 1e-12


def merged(first: tuple[Retiming, ...], then: tuple[Retiming, ...]) -> tuple[Retiming, ...]:
    """The records of two rounds of `apply` as one per run: its duration before the first
    round, after the last, and the limit that bound the last stretch."""
    by_run = {r.segments: r for r in first}
    for r in then:
        was = by_run.get(r.segments)
        by_run[r.segments] = r if was is None else replace(r, before=was.before)
    return tuple(sorted(by_run.values(), key=lambda r: r.segments))


def _require_rest_at_ends(plan: Plan, run: Run) -> None:
    from trajc.errors import TaskError

    for point in (run.first, run.last):
        v = plan.velocities[point]
        if np.any(np.nan_to_num(v) != 0):
            seg = plan.segments[max(point - 1, 0)]
            raise TaskError(
                seg.span,
                f"cannot retime the run through '{plan.names[point]}': its velocity there is "
                "shared with the neighbouring run, and stretching would break its continuity",
                "set that way-point's velocity to 0, or 'retime: off' for this run",
            )
