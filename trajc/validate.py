"""Check a trajectory against every joint limit.

Position, velocity, acceleration and jerk are checked exactly: every polynomial piece is examined
at its ends and at the real roots of its next derivative, so a limit exceeded between two
set-points is found as surely as one exceeded at a set-point. Torque is not a polynomial in time;
it is evaluated by inverse dynamics at every set-point, every break, and every time where a
piece's velocity or acceleration peaks (where the inertial and velocity-product terms do).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

import numpy as np

from trajc.errors import Infeasibility, Span
from trajc.extremes import Extremes, piece_extremes
from trajc.limits import Limits
from trajc.piecewise import Sampler
from trajc.sampling import grid
from trajc.trajectory import Trajectory

_REL, _ABS = 1e-9, 1e-12  # a value this close to its limit is within it (rounding)
#: samples per inverse-dynamics batch. In the compile's own process (panda_cartesian_10s, CPU,
#: median of 7): 10,000 0.22-0.29 s, 4096 0.31-0.36 s (RNEA costs ~4 ms a call whatever its
#: size), 16,384 0.35 s (~13k faults on fresh pages a check). In a bare process (torch not
#: imported) 10,000 faulted too (~20k a check) and 4096 was the faster.
_CHUNK = 10_000
_STATE = (0, 1, 2)  # the derivatives inverse dynamics takes (q, q̇, q̈), and BreakValues holds

#: (q, q̇, q̈) each (N, n_joints) → joint torques (N, n_joints), N·m or N
InverseDynamics = Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]


class LimitKind(str, Enum):
    POSITION = "position"
    VELOCITY = "velocity"
    ACCELERATION = "acceleration"
    JERK = "jerk"
    EFFORT = "effort"


#: derivative order of each kinematic limit
ORDER = {LimitKind.POSITION: 0, LimitKind.VELOCITY: 1, LimitKind.ACCELERATION: 2, LimitKind.JERK: 3}
UNITS = {
    LimitKind.POSITION: "",
    LimitKind.VELOCITY: "/s",
    LimitKind.ACCELERATION: "/s^2",
    LimitKind.JERK: "/s^3",
}


def unit(kind: LimitKind, angular: bool) -> str:
    if kind is LimitKind.EFFORT:
        return "N·m" if angular else "N"
    return ("rad" if angular else "m") + UNITS[kind]


@dataclass(frozen=True, slots=True)
class Violation:
    """The worst excess of one limit by one joint within one segment."""

    kind: LimitKind
    segment: int
    start: str
    end: str
    time: float
    joint: str
    value: float
    limit: float
    span: Span | None
    hint: str = ""

    def message(self, angular: bool) -> str:
        u = unit(self.kind, angular)
        text = (
            f"segment {self.segment + 1} '{self.start}'→'{self.end}': {self.joint} "
            f"{self.kind.value} {self.value:.6g} {u} at t={self.time:.6g} s exceeds "
            f"the limit {self.limit:.6g} {u}"
        )
        return f"{text}; {self.hint}" if self.hint else text


@dataclass(frozen=True, slots=True)
class Peak:
    """The extreme of one quantity for one joint over the whole trajectory; ratio = value /
    limit (for position: the fraction of the half-range used, 1 = at a limit)."""

    kind: LimitKind
    joint: str
    value: float
    time: float
    limit: float
    ratio: float


@dataclass(frozen=True, slots=True)
class Retiming:
    """One run stretched in time: its segments, durations before and after (s), and the
    limit that bound the stretch."""

    segments: tuple[int, ...]
    start: str
    end: str
    before: float
    after: float
    kind: LimitKind
    joint: str


@dataclass(frozen=True, slots=True)
class Report:
    """peaks: per limit and joint; violations: time order; segment_effort: per segment the
    peak |torque| of each joint (empty when torques were not computed); infeasible: what no
    timing of the task can carry out (then the limits are not checked: there is no motion)."""

    peaks: tuple[Peak, ...]
    violations: tuple[Violation, ...]
    notes: tuple[str, ...] = ()
    segment_effort: tuple[tuple[float, ...], ...] = ()
    retimed: tuple[Retiming, ...] = field(default=())
    infeasible: tuple[Infeasibility, ...] = ()
    collision: Any = None  # trajc.collision.Report where the task checks collisions

    @property
    def ok(self) -> bool:
        clear = self.collision is None or self.collision.ok
        return not self.violations and not self.infeasible and clear


@dataclass(frozen=True, slots=True)
class BreakValues:
    """Position, velocity and acceleration of a curve at its breaks, found once for the
    checks that look there: left[k] (m, n_joints) each piece's own polynomial at its end
    (the left limits, `Piecewise.at_ends(k)`), right[k] (m, n_joints) each piece at its
    start (right-continuous: `Piecewise.sample(breaks[:-1], k)`), for k = 0, 1, 2; terms[k]
    (m, n_joints) Σ |terms| that evaluating each piece's derivative k at its end adds up (the
    scale of its rounding, `break_steps`)."""

    left: tuple[np.ndarray, ...]
    right: tuple[np.ndarray, ...]
    terms: tuple[np.ndarray, ...]


def break_values(sampler: Sampler) -> BreakValues:
    """`BreakValues` from a curve's sampler of (at least) orders 0, 1 and 2."""
    durations = np.diff(sampler.breaks)
    return BreakValues(
        tuple(sampler.at_ends(k) for k in _STATE),
        tuple(sampler.at_starts(k) for k in _STATE),
        tuple(_term_sizes(sampler.columns[sampler.orders.index(k)], durations) for k in _STATE),
    )


def _owner(traj: Trajectory, t: np.ndarray) -> np.ndarray:
    """Segment index of each time (right-continuous; the end belongs to the last segment)."""
    starts = np.array([s.t0 for s in traj.segments])
    return np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(starts) - 1)


def kinematic_extremes(traj: Trajectory, order: int) -> Extremes:
    """Exact per-piece extremes of derivative `order`, in absolute time, with owners."""
    curve = traj.curve
    ext = piece_extremes(curve.coeffs, curve.durations, order)
    starts = curve.breaks[:-1, None]
    return Extremes(
        ext.lo, ext.lo_t + starts, ext.hi, ext.hi_t + starts, _owner(traj, starts[:, 0])
    )


def effort_times(
    traj: Trajectory, rate: float, known: dict[int, Extremes] | None = None
) -> np.ndarray:
    """Set-points, breaks, and the times of every piece's velocity and acceleration extremes
    (`known`: those extremes by order, where already found)."""
    extra = [traj.curve.breaks]
    for order in (1, 2):
        ext = (known or {}).get(order) or kinematic_extremes(traj, order)
        extra += [ext.lo_t.ravel(), ext.hi_t.ravel()]
    t = np.concatenate([grid(traj.duration, rate)] + extra)
    return np.unique(np.clip(t, 0.0, traj.duration))


def left_limits(
    traj: Trajectory, at_breaks: BreakValues | None = None
) -> tuple[np.ndarray, tuple[np.ndarray, ...], np.ndarray]:
    """The motion just before every inner break where the acceleration steps (`break_steps`:
    by more than the pieces' rounding) or a segment ends: samples are right-continuous, so
    torque there would otherwise be seen from one side only, and a segment's end would count
    for the next segment alone. Times, (q, q̇, q̈) of the ending piece's own polynomial, and
    the segment owning that piece. at_breaks: the curve's `BreakValues`, where already found."""
    curve = traj.curve
    if len(curve.breaks) <= 2:
        empty = np.zeros((0, curve.n_joints))
        return np.zeros(0), (empty, empty, empty), np.zeros(0, dtype=int)
    inner = curve.breaks[1:-1]
    at_breaks = at_breaks or break_values(curve.sampler(_STATE))
    ends = [left[:-1] for left in at_breaks.left]
    owner = _owner(traj, curve.breaks[:-2])  # of the piece ending at each inner break
    seen = np.any(break_steps(at_breaks, 2).stepping, axis=1)
    k = np.nonzero(seen | (owner != _owner(traj, inner)))[0]
    return inner[k], tuple(e[k] for e in ends), owner[k]


def torques(
    traj: Trajectory,
    t: np.ndarray,
    inverse_dynamics: InverseDynamics,
    sampler: Sampler | None = None,
) -> np.ndarray:
    """Joint torques (len(t), n_joints) along the trajectory, in batches; sampler: the
    curve's, of (at least) orders 0, 1 and 2, where one is at hand."""
    out = np.empty((len(t), len(traj.joints)))
    sampler = sampler or traj.curve.sampler(_STATE)
    for s in range(0, len(t), _CHUNK):
        out[s : s + _CHUNK] = inverse_dynamics(*traj.samples(t[s : s + _CHUNK], _STATE, sampler))
    return out


def _batched(inverse_dynamics: InverseDynamics, q, qd, qdd) -> np.ndarray:
    out = np.empty_like(q)
    for s in range(0, len(q), _CHUNK):
        part = slice(s, s + _CHUNK)
        out[part] = inverse_dynamics(q[part], qd[part], qdd[part])
    return out


def check(
    traj: Trajectory,
    limits: Limits,
    inverse_dynamics: InverseDynamics | None = None,
    rate: float = 1000.0,
) -> Report:
    """Every limit; one Violation per (limit, joint, segment) at its worst. Torques need
    `inverse_dynamics` and are sampled at `rate` plus the kinematic extremes."""
    bounds = {
        LimitKind.POSITION: (limits.lower, limits.upper),
        LimitKind.VELOCITY: (-limits.velocity, limits.velocity),
        LimitKind.ACCELERATION: (-limits.acceleration, limits.acceleration),
        LimitKind.JERK: (-limits.jerk, limits.jerk),
        LimitKind.EFFORT: (-limits.effort, limits.effort),
    }
    extremes = {kind: kinematic_extremes(traj, order) for kind, order in ORDER.items()}
    sampler = traj.curve.sampler(_STATE)
    at_breaks = break_values(sampler)  # the break checks' samples, shared
    segment_effort: tuple[tuple[float, ...], ...] = ()
    if inverse_dynamics is not None:
        known = {order: extremes[kind] for kind, order in ORDER.items()}
        t = effort_times(traj, rate, known)
        tau = torques(traj, t, inverse_dynamics, sampler)
        owner = _owner(traj, t)
        t_left, state, owner_left = left_limits(traj, at_breaks)
        if len(t_left):
            tau = np.vstack([tau, _batched(inverse_dynamics, *state)])
            t, owner = np.concatenate([t, t_left]), np.concatenate([owner, owner_left])
            # `_violations` slices by segment: the left limits join their own segment's
            # samples (after them, the order within a segment kept)
            by_segment = np.argsort(owner, kind="stable")
            tau, t, owner = tau[by_segment], t[by_segment], owner[by_segment]
        times = np.broadcast_to(t[:, None], tau.shape)
        extremes[LimitKind.EFFORT] = Extremes(tau, times, tau, times, owner)
        segment_effort = _segment_peaks(traj, owner, tau)
    peaks: list[Peak] = []
    violations: list[Violation] = []
    for kind, ext in extremes.items():
        lower, upper = bounds[kind]
        for j, joint in enumerate(traj.joints):
            peaks.append(_peak(kind, joint, ext, j, lower[j], upper[j]))
            violations += _violations(traj, kind, joint, ext, j, lower[j], upper[j])
    violations += _velocity_steps(traj, limits, at_breaks)
    violations += _acceleration_steps(traj, limits, at_breaks)
    violations += _steps_from_and_to_rest(traj, limits, rate, at_breaks)
    violations.sort(key=lambda v: (v.time, v.joint))
    peaks = _with_rest_steps(peaks, traj, limits, rate, at_breaks)
    return Report(tuple(peaks), tuple(violations), segment_effort=segment_effort)


def _with_rest_steps(
    peaks: list[Peak], traj: Trajectory, limits: Limits, rate: float, at_breaks: BreakValues
) -> list[Peak]:
    """The acceleration and jerk peaks with the first and last periods' steps from and to
    rest (`rest_steps`) counted: where a program starts with an acceleration, that step is
    the jerk its controller sees there, and the summary's ratio must say so."""
    out = list(peaks)
    where = {(p.kind, p.joint): k for k, p in enumerate(out)}
    for order, kind in REST_STEPS:
        limit = getattr(limits, kind.value)
        start, end = rest_steps(traj, rate, order, at_breaks)
        # the step's sign: from 0 to x(0) at the start, from x(T) to 0 at the end
        signs = (np.sign(at_breaks.right[order][0]), -np.sign(at_breaks.left[order][-1]))
        for j, joint in enumerate(traj.joints):
            k = where[kind, joint]
            for value, sign, at in (
                (start[j], signs[0][j], 0.0),
                (end[j], signs[1][j], traj.duration),
            ):
                if value > abs(out[k].value):
                    bound = float(limit[j])
                    ratio = value / bound if np.isfinite(bound) and bound > 0 else 0.0
                    out[k] = Peak(kind, joint, float(sign * value), at, bound, float(ratio))
    return out


def _velocity_steps(traj: Trajectory, limits: Limits, at_breaks: BreakValues) -> list[Violation]:
    """A step in velocity at a break (a junction whose runs disagree, e.g. a path that moves
    with a station meeting one that does not) is an unbounded acceleration: one Violation
    per joint and break, whatever the acceleration limit."""
    return _steps(
        traj,
        at_breaks,
        1,
        LimitKind.ACCELERATION,
        limits.acceleration,
        np.ones(len(traj.joints), dtype=bool),
        "velocity steps by {step:.6g} here: the runs meeting at this point disagree (a defect "
        "of trajc; do not run this trajectory)",
    )


def _acceleration_steps(
    traj: Trajectory, limits: Limits, at_breaks: BreakValues
) -> list[Violation]:
    """With a jerk limit, a step in acceleration (LSPB blends, cubic vias, a junction between
    runs) is an unbounded jerk that no retiming can remove: one Violation per joint and break."""
    return _steps(
        traj,
        at_breaks,
        2,
        LimitKind.JERK,
        limits.jerk,
        np.isfinite(limits.jerk),
        "acceleration steps by {step:.6g} here; with a jerk limit use a C² scheme (spline, "
        "quintic) across this point",
    )


#: the derivative orders whose step from (to) rest in one period `rest_steps` measures, each
#: with the limit that bounds it: velocity by the acceleration limit, acceleration by the jerk
REST_STEPS = ((1, LimitKind.ACCELERATION), (2, LimitKind.JERK))


def rest_steps(
    traj: Trajectory, rate: float, order: int, at_breaks: BreakValues | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """What derivative `order` (1 velocity, 2 acceleration) steps to at the start and from at
    the end, per joint, over one controller period: |x(0)|·rate and |x(T)|·rate. The robot is
    at rest before the program and holds its last set-point after it, so that is the next
    derivative (acceleration, jerk) the controller sees in the first and last period.
    at_breaks: the curve's `BreakValues`, where already found (its time starts at 0)."""
    if at_breaks is None:
        curve = traj.curve
        first, last = curve.sample(np.zeros(1), order)[0], curve.at_ends(order)[-1]
    else:
        first, last = at_breaks.right[order][0], at_breaks.left[order][-1]
    return np.abs(first) * rate, np.abs(last) * rate


def _steps_from_and_to_rest(
    traj: Trajectory, limits: Limits, rate: float, at_breaks: BreakValues
) -> list[Violation]:
    """A program that starts with a velocity or acceleration (a cubic from rest) steps it in
    its first period (and to rest in its last): a Violation where that exceeds the limit of
    the next derivative. Stretching time lowers it (`retime.run_stretch` counts it)."""
    out = []
    for order, kind in REST_STEPS:
        limit, what = getattr(limits, kind.value), ("velocity", "acceleration")[order - 1]
        start, end = rest_steps(traj, rate, order, at_breaks)
        ends = (
            (traj.segments[0], 0.0, start, "starts"),
            (traj.segments[-1], traj.duration, end, "ends"),
        )
        for seg, at, values, edge in ends:
            rest = "starts from rest with" if edge == "starts" else "ends at rest from"
            hint = (
                f"the program {rest} a nonzero {what}, stepped in one period (1/{rate:g} s); "
                f"use a scheme that {edge} with zero {what} (quintic, or spline, lspb, scurve "
                "or time-optimal with the jerk limit), or --retime"
            )
            for j in np.nonzero(np.isfinite(limit) & (values > limit * (1 + 1e-9)))[0]:
                joint, value, bound = traj.joints[j], float(values[j]), float(limit[j])
                out.append(
                    Violation(
                        kind, seg.index, seg.start, seg.end, at, joint, value, bound, seg.span, hint
                    )
                )
    return out


def _steps(
    traj: Trajectory,
    at_breaks: BreakValues,
    order: int,
    kind: LimitKind,
    limit: np.ndarray,
    checked,
    hint: str,
) -> list[Violation]:
    """Violations where derivative `order` jumps at a break (relative 1e-9) for the joints
    `checked`: the next derivative is unbounded there."""
    curve = traj.curve
    inner = curve.breaks[1:-1]
    if not len(inner) or not np.any(checked):
        return []
    steps = break_steps(at_breaks, order)
    step, stepping = steps.step, steps.stepping & checked
    owner = _owner(traj, inner)
    out = []
    # one Violation per segment and joint, at its largest step, however many points step
    for seg in traj.segments:
        rows = np.nonzero(owner == seg.index)[0]
        for j in np.nonzero(np.any(stepping[rows], axis=0))[0]:
            where = rows[stepping[rows, j]]
            m = where[int(np.argmax(step[where, j]))]
            text = hint.format(step=step[m, j])
            if len(where) > 1:
                text = (
                    f"{text} (the largest of {len(where)} such steps in this segment, the "
                    f"first at t={inner[where[0]]:.6g} s)"
                )
            out.append(
                Violation(
                    kind,
                    seg.index,
                    seg.start,
                    seg.end,
                    float(inner[m]),
                    traj.joints[j],
                    np.inf,
                    float(limit[j]),
                    seg.span,
                    text,
                )
            )
    return out


@dataclass(frozen=True, slots=True)
class BreakSteps:
    """How derivative `order` changes across each inner break: step (m-1, n_joints) |right −
    left|, and stepping, where that is more than the rounding of the pieces (`break_steps`)."""

    step: np.ndarray
    stepping: np.ndarray


def break_steps(at_breaks: BreakValues, order: int) -> BreakSteps:
    """Where derivative `order` (0-2) steps at the inner breaks: by more than 1e-9 of the
    larger side, or of the terms that evaluating the ending piece at its end adds up (a
    quintic's are far larger than its end value: rounding, not a step). The one criterion of
    a step, for the step violations and for the torques seen from both sides of a break."""
    left, right = at_breaks.left[order][:-1], at_breaks.right[order][1:]
    step = np.abs(right - left)
    terms = at_breaks.terms[order][:-1]
    scale = 1e-9 * (1 + np.maximum(np.maximum(np.abs(left), np.abs(right)), terms))
    return BreakSteps(step, step > scale)


def _term_sizes(columns: tuple[np.ndarray, ...], durations: np.ndarray) -> np.ndarray:
    """Σ_k |c_k|·T^k (m, n_joints) of polynomials held per power (`Sampler.columns`) at the
    ends T (m,) of their pieces."""
    total = np.abs(columns[0])
    power = durations[:, None]
    for k, column in enumerate(columns[1:], start=1):
        total = total + np.abs(column) * power
        if k + 1 < len(columns):
            power = power * durations[:, None]
    return total


def _segment_peaks(
    traj: Trajectory, owner: np.ndarray, tau: np.ndarray
) -> tuple[tuple[float, ...], ...]:
    return tuple(
        tuple(float(x) for x in np.abs(tau[owner == s.index]).max(axis=0, initial=0.0))
        for s in traj.segments
    )


def _peak(kind, joint, ext: Extremes, j, lower, upper) -> Peak:
    i_hi, i_lo = int(np.argmax(ext.hi[:, j])), int(np.argmin(ext.lo[:, j]))
    hi, lo = ext.hi[i_hi, j], ext.lo[i_lo, j]
    if kind is LimitKind.POSITION and np.isfinite(upper - lower):
        mid, half = (upper + lower) / 2, (upper - lower) / 2
        ratio = max(hi - mid, mid - lo) / half if half else 1.0
        use_hi = hi - mid >= mid - lo
        limit = upper if use_hi else lower
    elif kind is LimitKind.POSITION:  # continuous joint: no position limit
        use_hi, limit, ratio = hi >= -lo, upper, 0.0
    else:
        use_hi = hi >= -lo
        limit = upper
        ratio = max(hi, -lo) / upper if np.isfinite(upper) and upper > 0 else 0.0
    value, time = (hi, ext.hi_t[i_hi, j]) if use_hi else (lo, ext.lo_t[i_lo, j])
    return Peak(kind, joint, float(value), float(time), float(limit), float(ratio))


def _violations(traj, kind, joint, ext: Extremes, j, lower, upper) -> list[Violation]:
    over = ext.hi[:, j] - (upper + _REL * abs(upper) + _ABS)
    under = (lower - _REL * abs(lower) - _ABS) - ext.lo[:, j]
    out = []
    # owners are non-decreasing (intervals come in time order): one slice per segment
    bounds = np.searchsorted(ext.owner, np.arange(len(traj.segments) + 1))
    for seg in traj.segments:
        lo, hi = bounds[seg.index], bounds[seg.index + 1]
        if hi == lo or (over[lo:hi].max() <= 0 and under[lo:hi].max() <= 0):
            continue
        i_over = lo + int(np.argmax(over[lo:hi]))
        i_under = lo + int(np.argmax(under[lo:hi]))
        if over[i_over] <= 0 and under[i_under] <= 0:
            continue
        above = ext.hi[i_over, j] - upper if over[i_over] > 0 else -np.inf
        below = lower - ext.lo[i_under, j] if under[i_under] > 0 else -np.inf
        high = above >= below
        i = i_over if high else i_under
        value = ext.hi[i, j] if high else ext.lo[i, j]
        time = ext.hi_t[i, j] if high else ext.lo_t[i, j]
        limit = upper if high else lower
        shown = limit if kind is LimitKind.POSITION else abs(limit)
        out.append(
            Violation(
                kind,
                seg.index,
                seg.start,
                seg.end,
                float(time),
                joint,
                float(value),
                float(shown),
                seg.span,
            )
        )
    return out
