"""Linear segments with parabolic blends (notes, "Linear functions with parabolic blends";
Craig §7.3, eq. 7.24–7.31 for the multi-segment case).

A blend of constant acceleration |θ̈| joins consecutive linear segments. Interior blends are
centred on their via times, so an interior via point is approached, not passed; the run
starts and ends at rest, with its first and last blends wholly inside the end segments.

Where the joint's jerk limit J is known (`RunInput.blend_jerk`), each blend is jerk-limited
(`trajc.schemes.jerk_blends`): same Δv, trapezoidal acceleration ≤ |θ̈|, point-symmetric, so
every line stays on Craig's and only the blend times grow (by θ̈/J for a full ramp).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from trajc.piecewise import Piecewise, merge_joints
from trajc.schemes import jerk_blends
from trajc.schemes.run import RunInput

_SLACK = 1e-12  # s: a linear phase shorter than −_SLACK is infeasible, not rounding


class LspbInfeasible(ValueError):
    """The durations leave a negative blend or linear time for one joint.

    segment: index within the run; joint: joint index; acceleration: the smallest |θ̈| that
    would make this run feasible for that joint with the given durations (inf: none does,
    its jerk limit leaves too little time); stretch: the least factor on the run's durations
    that fits at the given |θ̈| and jerk limit (None: not computed, no jerk limit).
    """

    def __init__(
        self, segment: int, joint: int, acceleration: float, stretch: float | None = None
    ) -> None:
        super().__init__(f"segment {segment}, joint {joint}: needs |θ̈| ≥ {acceleration}")
        self.segment, self.joint, self.acceleration = segment, joint, acceleration
        self.stretch = stretch


@dataclass(frozen=True, slots=True)
class JointBlends:
    """One joint's LSPB run: blend durations at each point (n,), linear velocities (n−1,),
    linear-phase durations (n−1,), signed blend accelerations (n,) (the held peak of a
    jerk-limited blend), jerk phases T_j at each end of each blend (n,), 0 where parabolic."""

    blend: np.ndarray
    velocity: np.ndarray
    linear: np.ndarray
    acceleration: np.ndarray
    jerk_time: np.ndarray


def single_blend_time(delta: float, duration: float, acceleration: float) -> float:
    """t_b = t/2 − √(θ̈²t² − 4θ̈|Δ|)/(2θ̈) (notes), θ̈ the blend acceleration's magnitude.
    The notes write it for Δ > 0; with a signed θ̈ it would pick the other root (t_b > t/2)
    for downward moves, so magnitudes are used. NaN if infeasible."""
    if delta == 0.0:
        return 0.0
    a, d = acceleration, abs(delta)
    disc = _discriminant(a * a * duration * duration, 4 * a * d)
    return float("nan") if disc < 0 else duration / 2 - np.sqrt(disc) / (2 * a)


def _discriminant(square: float, subtract: float) -> float:
    """square − subtract, with a result within rounding of 0 taken as 0 (at the feasibility
    bound exactly, the linear phase vanishes instead of the segment becoming infeasible)."""
    disc = square - subtract
    return 0.0 if -1e-12 * abs(square) <= disc < 0 else disc


def min_single_acceleration(delta: float, duration: float) -> float:
    """The feasibility bound θ̈ ≥ 4|Δθ|/t² of a single LSPB segment."""
    return 4 * abs(delta) / duration**2


def joint_blends(
    times: np.ndarray, q: np.ndarray, acc: np.ndarray, jerk: float = math.inf
) -> JointBlends:
    """Craig's multi-segment formulas for one joint, acc (n,) > 0; with a finite jerk limit
    (rad/s³), jerk-limited blends (`_jerk_limited_blends`). Infeasible durations show as NaN
    blend times or negative linear times (see `infeasible_segment`)."""
    if math.isfinite(jerk):
        return _jerk_limited_blends(times, q, acc, jerk)
    n, td = len(q), np.diff(times)
    if n == 2:
        tb = single_blend_time(q[1] - q[0], td[0], acc[0])
        moving = tb > 0  # False for NaN too
        v = (q[1] - q[0]) / (td[0] - tb) if moving else 0.0
        a = np.copysign(acc[0], q[1] - q[0]) if moving else 0.0
        blend, linear, sgn_a = np.array([tb, tb]), td - 2 * tb, np.array([a, -a])
        return JointBlends(blend, np.array([v]), linear, sgn_a, np.zeros(2))
    blend, vel, sgn_a = np.zeros(n), np.zeros(n - 1), np.zeros(n)
    # First blend (eq. 7.27–7.28) and, mirrored, last blend (eq. 7.30–7.31).
    for point, seg, toward, sign in ((0, 0, q[1] - q[0], 1.0), (n - 1, n - 2, q[-2] - q[-1], -1.0)):
        if toward == 0.0:
            continue
        a = np.copysign(acc[point], toward)
        disc = _discriminant(td[seg] ** 2, 2 * toward / a)
        blend[point] = td[seg] - np.sqrt(disc) if disc >= 0 else np.nan
        vel[seg] = sign * toward / (td[seg] - blend[point] / 2)
        sgn_a[point] = a
    vel[1:-1] = np.diff(q)[1:-1] / td[1:-1]
    dv = np.diff(vel)
    sgn_a[1:-1] = np.copysign(acc[1:-1], dv) * (dv != 0)
    blend[1:-1] = np.abs(dv) / acc[1:-1]
    return JointBlends(blend, vel, _linear_times(td, blend), sgn_a, np.zeros(n))


def _linear_times(td: np.ndarray, blend: np.ndarray) -> np.ndarray:
    """Linear-phase durations (n−1,): each segment less half of each interior blend at its
    ends and the whole of an end blend (Craig eq. 7.29, 7.31)."""
    linear = td - blend[:-1] / 2 - blend[1:] / 2
    linear[0] -= blend[0] / 2
    linear[-1] -= blend[-1] / 2
    return linear


def _jerk_limited_blends(times: np.ndarray, q: np.ndarray, acc: np.ndarray, jerk: float):
    """Craig's lines with jerk-limited blends: the end lines' velocities from
    `jerk_blends.end_velocity`, the interior ones Δq/t_d as in Craig, each blend the
    shortest ramp (`jerk_blends.ramp`) between the lines it joins."""
    n, td = len(q), np.diff(times)
    if n == 2:
        vel = np.array([jerk_blends.end_velocity(q[1] - q[0], td[0], acc[0], jerk, 1.0)])
    else:
        vel = np.diff(q) / td
        vel[0] = jerk_blends.end_velocity(q[1] - q[0], td[0], acc[0], jerk, 0.5)
        vel[-1] = jerk_blends.end_velocity(q[-1] - q[-2], td[-1], acc[-1], jerk, 0.5)
    dv = np.diff(np.concatenate([[0.0], vel, [0.0]]))
    ramps = [jerk_blends.ramp(float(d), float(a), jerk) for d, a in zip(dv, acc)]
    blend = np.array([r.duration for r in ramps])
    peaks = np.array([jerk_blends.peak(float(d), r) for d, r in zip(dv, ramps)])
    jerk_time = np.array([r.jerk_time for r in ramps])
    return JointBlends(blend, vel, _linear_times(td, blend), peaks, jerk_time)


def infeasible_segment(b: JointBlends) -> int | None:
    """Index of the first segment with no room for its blends, or None when all fit."""
    bad = np.isnan(b.linear) | (b.linear < -_SLACK)
    return int(np.argmax(bad)) if np.any(bad) else None


def joint_curve(times: np.ndarray, q: np.ndarray, b: JointBlends) -> Piecewise:
    """Lower one joint's blends to parabolic (degree 2) or jerk-limited (degree 3) and linear
    pieces, absolute time."""
    n = len(q)
    # Each linear phase k lies on the line through (anchor_t, anchor_q) with slope velocity[k];
    # the first line passes through the second point (Craig), the others through their start.
    anchor = np.arange(n - 1)
    if n > 2:
        anchor[0] = 1
    else:
        anchor[0] = -1  # single segment: the line passes through the midpoint
    starts: list[tuple[float, float]] = []  # each phase's (t0, t1), s
    coeffs: list[tuple[float, ...]] = []

    def line(k: int, t: float) -> float:
        if anchor[k] < 0:
            mid_t, mid_q = (times[0] + times[1]) / 2, (q[0] + q[1]) / 2
            return mid_q + b.velocity[k] * (t - mid_t)
        return q[anchor[k]] + b.velocity[k] * (t - times[anchor[k]])

    def add(t0: float, t1: float, c: tuple[float, ...]) -> None:
        # Phases shorter than rounding (a blend of a joint that barely moves, a linear phase
        # at the feasibility bound) are dropped: the neighbour covers them, off by < 1e-12 s.
        if t1 - t0 > _SLACK * (1 + abs(t0)) and (not starts or t0 > starts[-1][0]):
            starts.append((t0, t1))
            coeffs.append(c)

    def blend(point: int, t0: float, q0: float, v0: float, v1: float) -> None:
        if b.jerk_time[point] == 0.0:  # parabolic (Craig)
            add(t0, t0 + b.blend[point], (q0, v0, b.acceleration[point] / 2))
            return
        r = jerk_blends.Ramp(float(b.blend[point]), float(b.jerk_time[point]))
        phases = jerk_blends.pieces(t0, q0, v0, v1 - v0, r)
        ends = [t for t, _ in phases[1:]] + [t0 + r.duration]
        for (start, c), end in zip(phases, ends):
            add(start, end, c)

    blend(0, times[0], q[0], 0.0, b.velocity[0])
    for k in range(n - 1):
        lin0 = times[k] + (b.blend[k] if k == 0 else b.blend[k] / 2)
        lin1 = times[k + 1] - (b.blend[k + 1] if k == n - 2 else b.blend[k + 1] / 2)
        add(lin0, lin1, (line(k, lin0), b.velocity[k], 0.0))
        if k < n - 2:
            t0 = times[k + 1] - b.blend[k + 1] / 2
            blend(k + 1, t0, line(k, t0), b.velocity[k], b.velocity[k + 1])
    t0 = times[-1] - b.blend[-1]
    blend(n - 1, t0, line(n - 2, t0), b.velocity[-1], 0.0)
    if not coeffs:  # the joint does not move
        return Piecewise(times[[0, -1]], np.array([[[q[0], 0.0, 0.0]]]))
    breaks = np.array([s for s, _ in starts] + [starts[-1][1]])
    width = max(len(c) for c in coeffs)
    padded = np.array([c + (0.0,) * (width - len(c)) for c in coeffs])
    return Piecewise(_close(breaks, times), padded[:, None, :])


def _close(breaks: np.ndarray, times: np.ndarray) -> np.ndarray:
    """Snap the first and last breaks onto the run's ends (rounding in blend sums)."""
    breaks = breaks.copy()
    breaks[0], breaks[-1] = times[0], times[-1]
    return breaks


def min_feasible_acceleration(
    times: np.ndarray, q: np.ndarray, acc: float, jerk: float = math.inf
) -> float:
    """Smallest uniform |θ̈| ≥ acc for which this joint's run is feasible (bisection; with
    a jerk limit the blends stop shortening once triangular: inf where none fits)."""

    def fits(a: float) -> bool:
        return infeasible_segment(joint_blends(times, q, np.full(len(q), a), jerk)) is None

    return _least(fits, acc, 1e15)


def min_feasible_stretch(times: np.ndarray, q: np.ndarray, acc: np.ndarray, jerk: float) -> float:
    """Least factor ≥ 1 on the run's durations for which this joint's run is feasible at its
    blend accelerations acc (n,) and jerk limit (bisection; stretching only lowers every
    velocity change, so feasibility is monotone in it)."""

    def fits(factor: float) -> bool:
        stretched = times[0] + (times - times[0]) * factor
        return infeasible_segment(joint_blends(stretched, q, acc, jerk)) is None

    return _least(fits, 1.0, 1e6)


def _least(fits, start: float, ceiling: float) -> float:
    """The least x ≥ start with fits(x), fits monotone: doubling, then 100 bisections; inf
    beyond `ceiling`."""
    lo, hi = start, start
    while not fits(hi):
        lo, hi = hi, hi * 2
        if hi > ceiling:
            return float("inf")
    for _ in range(100):
        mid = (lo + hi) / 2
        if not fits(mid):
            lo = mid
        else:
            hi = mid
    return hi


def lower_run(run: RunInput) -> Piecewise:
    """All joints of an LSPB run, merged onto common breaks. Raises LspbInfeasible."""
    curves = []
    n_joints = run.positions.shape[1]
    jerks = np.full(n_joints, np.inf) if run.blend_jerk is None else run.blend_jerk
    for j in range(n_joints):
        q, acc, jerk = run.positions[:, j], run.blend_acceleration[:, j], float(jerks[j])
        blends = joint_blends(run.times, q, acc, jerk)
        bad = infeasible_segment(blends)
        if bad is not None:
            needed = min_feasible_acceleration(run.times, q, float(np.max(acc)), jerk)
            stretch = None
            if math.isfinite(jerk):
                stretch = min_feasible_stretch(run.times, q, acc, jerk)
            raise LspbInfeasible(bad, j, needed, stretch)
        curves.append(joint_curve(run.times, q, blends))
    return merge_joints(curves)
