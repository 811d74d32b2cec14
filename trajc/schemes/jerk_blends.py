"""Jerk-limited LSPB blends: the velocity ramp of a parabolic blend made trapezoidal in
acceleration, pure math.

A parabolic blend changes the velocity by Δv at constant acceleration over t_b = |Δv|/θ̈,
so its acceleration steps at both ends. The jerk-limited blend keeps Δv and makes the
acceleration ramp at ±J for T_j, hold p = Δv/(t_b − T_j) and ramp back. Its velocity is
point-symmetric about the blend's mid-time, so it covers the same distance as a linear
ramp of the same Δv and duration, (v_in + v_out)·t_b/2: the lines before and after the
blend stay where Craig's formulas (§7.3) put them. With |p| ≤ θ̈ the blend takes

    t_b = |Δv|/θ̈ + θ̈/J,   T_j = θ̈/J         where |Δv| ≥ θ̈²/J (full ramp)
    t_b = 2·√(|Δv|/J),     T_j = t_b/2        below (triangular: p = √(|Δv|·J) < θ̈)

and J = inf gives Craig's parabolic blend back (T_j = 0).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: bisection steps of the triangular end blend (the bracket halves each step; it stops
#: early once it no longer moves)
_BISECTION_STEPS = 200


@dataclass(frozen=True, slots=True)
class Ramp:
    """A blend's timing: duration t_b (s) and jerk phase T_j (s) at each end, 0 ≤ 2·T_j ≤ t_b
    (T_j = 0: parabolic)."""

    duration: float
    jerk_time: float


def ramp(dv: float, acceleration: float, jerk: float) -> Ramp:
    """The shortest blend that changes the velocity by dv with |q̈| ≤ acceleration and
    |q⃛| ≤ jerk (the module's formulas); NaN for a NaN dv."""
    d = abs(dv)
    if math.isnan(d):
        return Ramp(math.nan, math.nan)
    if d == 0.0:
        return Ramp(0.0, 0.0)
    if math.isinf(jerk):
        return Ramp(d / acceleration, 0.0)
    jerk_time = min(acceleration / jerk, math.sqrt(d / jerk))
    return Ramp(d / (jerk * jerk_time) + jerk_time, jerk_time)


def peak(dv: float, r: Ramp) -> float:
    """The signed acceleration p = Δv/(t_b − T_j) the blend holds (0 for no blend)."""
    return dv / (r.duration - r.jerk_time) if r.duration > 0 else 0.0


def end_velocity(delta: float, duration: float, acceleration: float, jerk: float, share: float):
    """Signed velocity v of the line that a run's end blend (from rest, jerk-limited) leads
    into, from Δ = v·(T − share·t_b(v)): share = 1/2 for the first or last segment of a run
    through vias (its line passes the via at the via's time, Craig eq. 7.27–7.31), 1 for a
    single segment (a blend at each end). NaN where no blend fits within t_b ≤ T/(2·share).

    Full ramp (t_b = v/θ̈ + θ̈/J, v ≥ θ̈²/J): (share/θ̈)·v² − (T − share·θ̈/J)·v + Δ = 0, the
    smaller root. Triangular (t_b = 2x, v = J·x², x ≤ θ̈/J): J·x²·(T − 2·share·x) = Δ, which
    increases in x up to T/(3·share); solved by bisection on [0, min(θ̈/J, T/(4·share))]."""
    d, a, c = abs(delta), acceleration, share
    if d == 0.0:
        return 0.0
    b = duration - c * a / jerk
    disc = _clamped(b * b - 4 * c * d / a, b * b)
    if b > 0 and disc >= 0:
        v = 2 * d / (b + math.sqrt(disc))  # the smaller root, without cancellation
        if v * jerk >= a * a:
            return math.copysign(v, delta)
    x = _triangular_half(d, duration, a, jerk, c)
    return math.copysign(jerk * x * x, delta)


def _triangular_half(d: float, duration: float, a: float, jerk: float, c: float) -> float:
    """x = t_b/2 of a triangular end blend with J·x²·(T − 2c·x) = d, NaN if none fits."""

    def covered(x: float) -> float:
        return jerk * x * x * (duration - 2 * c * x)

    hi = min(a / jerk, duration / (4 * c))
    reach = covered(hi)
    if reach < d:  # within rounding of the bound: the blend fills its room
        return hi if reach >= d * (1 - 1e-12) else math.nan
    lo = 0.0
    for _ in range(_BISECTION_STEPS):
        mid = 0.5 * (lo + hi)
        if mid in (lo, hi):
            break
        if covered(mid) < d:
            lo = mid
        else:
            hi = mid
    return hi


def _clamped(disc: float, square: float) -> float:
    """A discriminant within rounding below 0 taken as 0 (at the feasibility bound)."""
    return 0.0 if -1e-12 * abs(square) <= disc < 0 else disc


def pieces(t0: float, q0: float, v0: float, dv: float, r: Ramp) -> list[tuple[float, tuple]]:
    """The blend from (t0, q0, v0) as polynomial pieces (start time s, coefficients in local
    time, ascending): degree 3 in the jerk phases, 2 where the acceleration holds; one
    degree-2 piece for a parabolic blend (T_j = 0). Zero-length phases are left out."""
    p, tj, tb = peak(dv, r), r.jerk_time, r.duration
    if tj == 0.0:
        return [(t0, (q0, v0, p / 2))]
    s = p / tj  # the jerk of the rising phase
    qa, va = q0 + v0 * tj + s * tj**3 / 6, v0 + s * tj**2 / 2
    hold = max(tb - 2 * tj, 0.0)
    qb, vb = qa + va * hold + p * hold**2 / 2, va + p * hold
    out = [(t0, (q0, v0, 0.0, s / 6))]
    if hold > 0:
        out.append((t0 + tj, (qa, va, p / 2, 0.0)))
    out.append((t0 + tb - tj, (qb, vb, p / 2, -s / 6)))
    return out


def unit_ramp(x: np.ndarray, duration: float | np.ndarray, jerk_time: float | np.ndarray):
    """The blend of Δv = 1 from rest over [0, duration] with jerk phases jerk_time > 0, at
    x (clipped to the blend): its position f and velocity ḟ (0 → 1), arrays like x. The
    velocity is point-symmetric, ḟ(D − x) = 1 − ḟ(x), so f(D − z) = D/2 − z + f(z)."""
    d, tj = np.asarray(duration, dtype=np.float64), np.asarray(jerk_time, dtype=np.float64)
    x = np.clip(np.asarray(x, dtype=np.float64), 0.0, d)
    p = 1.0 / (d - tj)
    s = p / tj
    rising = np.minimum(x, tj)  # the first jerk phase
    f = s * rising**3 / 6
    fd = s * rising**2 / 2
    hold = np.clip(x - tj, 0.0, d - 2 * tj)  # the held acceleration
    f = f + fd * hold + p * hold**2 / 2
    fd = fd + p * hold
    z = d - x  # the last jerk phase, by symmetry
    falling = z < tj
    f = np.where(falling, d / 2 - z + s * z**3 / 6, f)
    fd = np.where(falling, 1.0 - s * z**2 / 2, fd)
    return f, fd


def window(durations: np.ndarray, parabolic: np.ndarray, ratio: float) -> np.ndarray:
    """Jerk phases (k,) of blend windows of given durations (k,) s, where the parabolic
    blends of the same accelerations would take `parabolic` (k,) s and the jerk may be
    `ratio` (1/s) times the acceleration: T_j = min(D/2, D − D_parabolic), which keeps the
    held acceleration Δv/(D − T_j) within the parabolic one's and the jerk within ratio
    times it (0 without a jerk bound)."""
    if math.isinf(ratio):
        return np.zeros(len(durations))
    return np.clip(np.minimum(durations / 2, durations - parabolic), 0.0, None)
