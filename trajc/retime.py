"""Automatic time rescaling (notes: "Rescale the time axis for all joints if necessary to
satisfy the torque limitations on the joints").

A run's shape depends on its durations, so a run is stretched uniformly: with t → k·t the path
is unchanged, velocity scales by 1/k, acceleration by 1/k², jerk by 1/k³ and torque as
static + viscous/k + inertial/k² (`dynamics.TorqueTerms`). The least k ≥ 1 that satisfies every
limit is exact for the polynomial limits and found by bisection for torque, on samples taken
more densely than the controller rate.
"""

from __future__ import annotations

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


def run_stretch(traj: Trajectory, plan: Plan, run: Run, model: dynamics.Model | None) -> Stretch:
    """The least uniform stretch of `run` that satisfies its velocity, acceleration, jerk and
    effort limits (position limits do not depend on timing)."""
    t0, t1 = float(plan.times[run.first]), float(plan.times[run.last])
    limits = plan.limits
    best = Stretch(1.0, LimitKind.VELOCITY, traj.joints[0])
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
        best = max(best, _torque_stretch(traj, t0, t1, limits, model, plan.rate), key=_factor)
    return best


def _factor(s: Stretch) -> float:
    return s.factor


def _torque_stretch(
    traj: Trajectory, t0: float, t1: float, limits: Limits, model: dynamics.Model, rate: float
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
    hi = terms.least_stretch(limits.effort * (1 - _TORQUE_MARGIN))
    if hi == 1.0:
        return Stretch(1.0, LimitKind.EFFORT, traj.joints[0])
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
