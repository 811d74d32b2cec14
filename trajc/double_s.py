"""Jerk-limited double-S motion (Biagiotti & Melchiorri, *Trajectory Planning for Automatic
Machines and Robots*, §3.4), pure numpy.

One axis moves by Δ from velocity v0 to velocity v1, both with zero acceleration, under
|v| ≤ V, |a| ≤ A, |j| ≤ J, in seven phases:

    1–3: a jerk-limited velocity change v0 → vc (jerk ±J, a constant-acceleration middle
         phase 2 at ±A where |vc − v0| ≥ A²/J, else a triangular acceleration of peak
         √(J·|vc − v0|) and no phase 2),
    4:   cruise at vc (phase 4, zero acceleration),
    5–7: the velocity change vc → v1 likewise.

Each change is the fastest one between its velocities, symmetric in time, so it covers
(v_from + v_to)/2 times its duration τ(|Δv|) = 2·A/J + (|Δv|/A − A/J) or 2·√(|Δv|/J). The
family is parameterised by the cruise velocity vc ∈ [−V, V] (vc may lie outside [v0, v1]
or have the other sign: the axis then overshoots and returns) and the cruise time Tc ≥ 0.

Least duration (`least`): with cruise the duration T(vc) = (Δ + g(vc − v0) + g(vc − v1))/vc,
g(x) = x·τ(|x|)/2, falls as |vc| grows (dT/dvc = −(T − g'₀ − g'₁)/vc and g' < τ), so the
optimum is at vc = ±V with Tc ≥ 0, or at Tc = 0 with the no-cruise displacement
D(vc) = (v0 + vc)/2·τ₀ + (vc + v1)/2·τ₁ equal to Δ; every root of D(vc) = Δ in [−V, V] is a
candidate and the fastest wins. This is B&M's profile for v0 = v1 = 0 (their closed forms:
cruise or not, constant acceleration or not) and, with boundary velocities, the same
construction without B&M's iterative reduction of the acceleration (each change is exact).

Given duration (`fitted`): T − τ₀ − τ₁ = Tc ≥ 0 and F(vc) = vc·T − g(vc − v0) − g(vc − v1) − Δ
= 0; F rises strictly in vc wherever Tc ≥ 0 (F' = Tc + (τ − g') terms > 0), so on each
interval of vc with Tc ≥ 0 there is at most one root, found by bisection. The limits are kept
by construction: |vc| ≤ V, the changes use ±J and at most ±A.

Synchronisation (`synchronised`) of the axes of one segment on the straight line
q(t) = q0 + Δ·s(t): where the boundary velocities are multiples of Δ (rest to rest, or
moving along the line), one normalised profile s: 0 → 1 under the tightest ratios
V_s = min V_j/|Δ_j| (and A_s, J_s alike) times every axis ("phase" synchronisation: the
least duration of any motion on that line). Otherwise ("time" synchronisation) each axis gets
the profile that fits the slowest axis's least duration, lengthened where an axis has no
profile of that duration (a blocked interval), and the axes leave the line between the ends.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from itertools import pairwise

import numpy as np

from trajc._frozen import readonly

#: phases of a double-S
N_PHASES = 7
#: subdivisions of each smooth piece of D(vc) and of Tc(vc) when bracketing their roots
_SUBDIVISIONS = 24
#: a time within this fraction of the least duration is the least duration (rounding)
_TIME_SLACK = 1e-12
#: a phase shorter than this (s) is dropped when lowering: its neighbour covers it
_SHORT_PHASE_S = 1e-12


class Infeasible(ValueError):
    """No double-S meets the request. least: the least duration it would take (s; inf where
    none does, e.g. a boundary velocity over the velocity limit); axis: which axis."""

    def __init__(self, message: str, least: float = math.inf, axis: int = -1) -> None:
        super().__init__(message)
        self.least, self.axis = least, axis


@dataclass(frozen=True, slots=True)
class AxisLimits:
    """Velocity, acceleration and jerk limits of one axis (> 0, finite)."""

    velocity: float
    acceleration: float
    jerk: float


@dataclass(frozen=True, slots=True)
class Profile:
    """One axis's double-S from position p0 and velocity v0 (acceleration 0): the seven
    phase durations (7,) s, their constant jerks (7,), the cruise velocity and the limits
    it was made under: the axis's own divided by scale, scale², scale³ (scale ≥ 1; > 1 for
    a given duration longer than the least one, see `fitted`)."""

    p0: float
    v0: float
    durations: np.ndarray
    jerks: np.ndarray
    cruise: float
    limits: AxisLimits
    scale: float = 1.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "durations", readonly(np.asarray(self.durations, float)))
        object.__setattr__(self, "jerks", readonly(np.asarray(self.jerks, float)))

    @property
    def duration(self) -> float:
        return float(np.sum(self.durations))

    def coefficients(self) -> np.ndarray:
        """(7, 4) ascending local-time cubic of every phase: [p, v, a/2, j/6] at its start,
        each phase's start state the exact end state of the one before."""
        out = np.zeros((N_PHASES, 4))
        p, v, a = self.p0, self.v0, 0.0
        for k, (t, j) in enumerate(zip(self.durations, self.jerks)):
            out[k] = (p, v, a / 2, j / 6)
            p, v, a = (
                p + v * t + a * t * t / 2 + j * t**3 / 6,
                v + a * t + j * t * t / 2,
                a + j * t,
            )
        return out

    def end_state(self) -> tuple[float, float, float]:
        c = self.coefficients()[-1]
        t = float(self.durations[-1])
        return (
            float(c[0] + c[1] * t + c[2] * t * t + c[3] * t**3),
            float(c[1] + 2 * c[2] * t + 3 * c[3] * t * t),
            float(2 * c[2] + 6 * c[3] * t),
        )

    def binding(self) -> tuple[str, ...]:
        """Which limit each phase runs at (the limits scaled down by `scale`): "jerk" (1, 3,
        5, 7), "acceleration" (2, 6), "velocity" (4, cruising at V) or "duration" (4, a
        slower cruise a given duration sets); "" for a phase of zero length."""
        out = []
        for k, t in enumerate(self.durations):
            if t <= 0.0:
                out.append("")
            elif k in (1, 5):
                out.append("acceleration")
            elif k == 3:
                at_limit = abs(self.cruise) >= self.limits.velocity * (1 - 1e-12)
                out.append("velocity" if at_limit else "duration")
            else:
                out.append("jerk")
        return tuple(out)


def change_time(dv: np.ndarray | float, a: float, j: float) -> tuple[np.ndarray, np.ndarray]:
    """The fastest change of velocity by |dv| from and to zero acceleration: the durations
    of its jerk phases (each) and of its constant-acceleration phase. Arrays."""
    x = np.abs(np.asarray(dv, dtype=np.float64))
    full = x * j >= a * a
    tj = np.where(full, a / j, np.sqrt(x / j))
    ta = np.where(full, x / a - a / j, 0.0)
    return tj, np.maximum(ta, 0.0)


def _tau(dv: np.ndarray | float, a: float, j: float) -> np.ndarray:
    tj, ta = change_time(dv, a, j)
    return 2 * tj + ta


def _no_cruise_displacement(vc, v0, v1, lim: AxisLimits) -> np.ndarray:
    a, j = lim.acceleration, lim.jerk
    return (v0 + vc) / 2 * _tau(vc - v0, a, j) + (vc + v1) / 2 * _tau(vc - v1, a, j)


def _breakpoints(v0: float, v1: float, lim: AxisLimits) -> np.ndarray:
    """Where τ(vc − v0) or τ(vc − v1) changes form, within [−V, V], with both ends."""
    w = lim.acceleration**2 / lim.jerk
    v = lim.velocity
    pts = np.array([-v, v, v0, v1, v0 - w, v0 + w, v1 - w, v1 + w])
    return np.unique(np.clip(pts, -v, v))


def _grid(v0: float, v1: float, lim: AxisLimits) -> np.ndarray:
    bp = _breakpoints(v0, v1, lim)
    if len(bp) == 1:
        return bp
    parts = [np.linspace(a, b, _SUBDIVISIONS + 1)[:-1] for a, b in pairwise(bp)]
    return np.unique(np.concatenate([*parts, bp[-1:]]))


def _refine_extrema(f, grid: np.ndarray) -> np.ndarray:
    """The grid with the interior local extrema of f refined (golden section, all at once),
    so that two roots close to an extremum are bracketed apart."""
    y = f(grid)
    mid = y[1:-1]
    up = (mid > y[:-2]) & (mid >= y[2:])
    down = (mid < y[:-2]) & (mid <= y[2:])
    k = np.nonzero(up | down)[0] + 1
    if len(k) == 0:
        return grid
    lo, hi = grid[k - 1].copy(), grid[k + 1].copy()
    sign = np.where(up[k - 1], -1.0, 1.0)  # minimise sign·f
    g = 0.5 * (math.sqrt(5) - 1)
    for _ in range(40):
        m1, m2 = hi - g * (hi - lo), lo + g * (hi - lo)
        y12 = sign * f(np.concatenate([m1, m2])).reshape(2, -1)
        left = y12[0] < y12[1]
        hi, lo = np.where(left, m2, hi), np.where(left, lo, m1)
    return np.unique(np.concatenate([grid, 0.5 * (lo + hi)]))


def _roots(f, grid: np.ndarray) -> np.ndarray:
    """Every root of f bracketed by the grid (sign changes and exact zeros), to the last
    bits: regula falsi with the Illinois modification (the bracket is kept throughout)."""
    y = f(grid)
    found = list(grid[y == 0.0])
    k = np.nonzero(np.sign(y[:-1]) * np.sign(y[1:]) < 0)[0]
    lo, hi, flo, fhi = grid[k].copy(), grid[k + 1].copy(), y[k].copy(), y[k + 1].copy()
    floor = 1e-9 * float(np.max(np.abs(grid)))  # near vc = 0: relative to the grid's scale
    side = np.zeros(len(k))  # which end moved last: −1 lo, +1 hi
    done = np.zeros(len(k), dtype=bool)
    for _ in range(200):
        if len(k) == 0 or np.all(done):
            break
        x = (lo * fhi - hi * flo) / (fhi - flo)
        x = np.where((x <= lo) | (x >= hi) | ~np.isfinite(x), 0.5 * (lo + hi), x)
        fx = f(x)
        to_lo = np.sign(fx) == np.sign(flo)
        hit = fx == 0.0
        # Illinois: the end that stays twice running has its value halved
        fhi = np.where(to_lo & (side == -1), fhi / 2, fhi)
        flo = np.where(~to_lo & (side == 1), flo / 2, flo)
        lo, flo = np.where(to_lo & ~done, x, lo), np.where(to_lo & ~done, fx, flo)
        hi, fhi = np.where(~to_lo & ~done, x, hi), np.where(~to_lo & ~done, fx, fhi)
        lo, hi = np.where(hit & ~done, x, lo), np.where(hit & ~done, x, hi)
        side = np.where(to_lo, -1, 1)
        scale = np.maximum(np.maximum(np.abs(lo), np.abs(hi)), floor)
        done |= hit | ((hi - lo) <= 4 * np.finfo(float).eps * scale)
    found.extend(np.where(np.abs(flo) < np.abs(fhi), lo, hi))
    return np.array(found)


def _profile(delta_p0: float, v0: float, v1: float, vc: float, tc: float, lim: AxisLimits):
    a, j = lim.acceleration, lim.jerk
    t1, a1 = change_time(vc - v0, a, j)
    t2, a2 = change_time(v1 - vc, a, j)
    s1, s2 = np.sign(vc - v0), np.sign(v1 - vc)
    durations = [float(t1), float(a1), float(t1), max(tc, 0.0), float(t2), float(a2), float(t2)]
    jerks = [s1 * j, 0.0, -s1 * j, 0.0, s2 * j, 0.0, -s2 * j]
    return Profile(delta_p0, v0, np.array(durations), np.array(jerks), vc, lim)


def _check_ends(v0: float, v1: float, lim: AxisLimits) -> None:
    for v in (v0, v1):
        if abs(v) > lim.velocity * (1 + 1e-12):
            raise Infeasible(
                f"boundary velocity {v:.6g} exceeds the velocity limit {lim.velocity:.6g}"
            )


#: a profile without cruise whose cruise velocity is within this of a feasible cruise at ±V,
#: relative to V, is that cruise (`least`)
CRUISE_SAME = 1e-8


def least(delta: float, v0: float, v1: float, lim: AxisLimits, p0: float = 0.0) -> Profile:
    """The fastest double-S moving by `delta` from v0 to v1 (zero acceleration at both)."""
    _check_ends(v0, v1, lim)
    v0, v1 = (float(np.clip(v, -lim.velocity, lim.velocity)) for v in (v0, v1))
    if delta == 0.0 and v0 == 0.0 and v1 == 0.0:
        return _profile(p0, 0.0, 0.0, 0.0, 0.0, lim)
    a, j, vmax = lim.acceleration, lim.jerk, lim.velocity
    best: tuple[float, float, float] | None = None  # (T, vc, Tc)
    cruising = []  # the cruise velocities that reach Δ
    for vc in (vmax, -vmax):  # cruising at the velocity limit
        tc = (delta - float(_no_cruise_displacement(vc, v0, v1, lim))) / vc
        if tc >= 0.0:
            cruising.append(vc)
            t = float(_tau(vc - v0, a, j) + _tau(vc - v1, a, j)) + tc
            if best is None or t < best[0]:
                best = (t, vc, tc)

    def h(vc):
        return _no_cruise_displacement(vc, v0, v1, lim) - delta

    grid = _refine_extrema(h, _grid(v0, v1, lim))
    for vc in _roots(h, grid):
        # a root within CRUISE_SAME of a cruise velocity that reaches Δ is that profile with
        # no cruise to speak of, found less exactly: its vc is known to ~1e-15 of V, and near
        # a boundary velocity the displacement grows like the square root of the difference
        # (v0 = v1 = V = 3, Δ = 1e-4: a dip of 7e-11 below V missed Δ by 3e-10 and came out
        # 3e-6 "faster" than cruising at V all along)
        if any(abs(vc - c) <= CRUISE_SAME * vmax for c in cruising):
            continue
        t = float(_tau(vc - v0, a, j) + _tau(vc - v1, a, j))
        if best is None or t < best[0]:
            best = (t, float(vc), 0.0)
    if best is None:  # D(vc) − Δ keeps one sign on [−V, V] while cruise cannot help: none
        raise Infeasible("no double-S reaches the displacement within the velocity limit")
    return _profile(p0, v0, v1, best[1], best[2], lim)


def fitted(
    delta: float, v0: float, v1: float, lim: AxisLimits, duration: float, p0: float = 0.0
) -> Profile:
    """The double-S of exactly `duration` (s) within the limits (the least one if `duration`
    is within rounding of the least duration): the least one under the limits scaled down
    uniformly in time, V/λ, A/λ², J/λ³, for the λ ≥ 1 at which it takes `duration` (rest to
    rest: the least profile stretched in time by λ = duration / least; a retimed run, its
    boundary velocities divided by λ too, is the stretch of the one before); where no λ does
    (λ is bounded by the boundary velocities, |v| ≤ V/λ), the profile at the full jerk and
    acceleration limits with the slower cruise velocity that makes it last `duration` (of
    several, the one of least |vc|). Raises Infeasible with the least duration where none
    fits."""
    fastest = least(delta, v0, v1, lim, p0)
    if duration < fastest.duration * (1 - _TIME_SLACK):
        raise Infeasible(
            f"needs at least {fastest.duration:.9g} s, more than {duration:.9g} s",
            fastest.duration,
        )
    if duration <= fastest.duration * (1 + _TIME_SLACK):
        return _stretched(fastest, duration)
    v0, v1 = (float(np.clip(v, -lim.velocity, lim.velocity)) for v in (v0, v1))
    if delta == 0.0 and v0 == 0.0 and v1 == 0.0:
        return _profile(p0, 0.0, 0.0, 0.0, duration, lim)
    if v0 == 0.0 and v1 == 0.0:
        return _time_scaled(fastest, duration / fastest.duration)
    scaled = _scaled_limits(delta, v0, v1, lim, duration, fastest, p0)
    if scaled is not None:
        return scaled
    return _slower_cruise(delta, v0, v1, lim, duration, fastest, p0)


def _time_scaled(profile: Profile, k: float) -> Profile:
    """The profile stretched in time by k ≥ 1: every phase k times longer, jerks / k³."""
    lim = profile.limits
    return Profile(
        profile.p0,
        profile.v0,
        profile.durations * k,
        profile.jerks / k**3,
        profile.cruise / k,
        AxisLimits(lim.velocity / k, lim.acceleration / k**2, lim.jerk / k**3),
        profile.scale * k,
    )


def _scale_limits(lim: AxisLimits, k: float) -> AxisLimits:
    return AxisLimits(lim.velocity / k, lim.acceleration / k**2, lim.jerk / k**3)


def _scaled_limits(delta, v0, v1, lim: AxisLimits, duration, fastest, p0) -> Profile | None:
    """The least profile under the limits scaled by the λ at which it lasts `duration`
    (regula falsi on λ; the least duration grows with λ); None where no λ reaches it."""
    top = min(lim.velocity / max(abs(v0), abs(v1)) * (1 - 1e-12), 1e6)

    def gap(k: float) -> float:
        try:
            return least(delta, v0, v1, _scale_limits(lim, k), p0).duration - duration
        except Infeasible:
            return math.inf

    lo, hi, glo, ghi = 1.0, top, fastest.duration - duration, gap(top)
    if not (ghi >= 0.0 and math.isfinite(ghi)):
        return None
    side = 0
    for _ in range(100):
        k = (lo * ghi - hi * glo) / (ghi - glo)
        if not lo < k < hi:
            k = 0.5 * (lo + hi)
        g = gap(k)
        if not math.isfinite(g):
            return None
        if abs(g) <= 1e-13 * duration:
            lo = hi = k
            break
        if g < 0.0:
            lo, glo = k, g
            ghi = ghi / 2 if side == -1 else ghi
            side = -1
        else:
            hi, ghi = k, g
            glo = glo / 2 if side == 1 else glo
            side = 1
        if hi - lo <= 4e-16 * hi:
            break
    k = 0.5 * (lo + hi)
    found = least(delta, v0, v1, _scale_limits(lim, k), p0)
    if abs(found.duration - duration) > 1e-9 * duration:
        return None  # the least duration jumps over `duration` here
    out = _stretched(found, duration)
    return Profile(out.p0, out.v0, out.durations, out.jerks, out.cruise, out.limits, k)


def _slower_cruise(delta, v0, v1, lim: AxisLimits, duration, fastest, p0) -> Profile:
    """Full jerk and acceleration phases, the cruise velocity that makes it last `duration`."""
    a, j = lim.acceleration, lim.jerk

    def slack(vc):  # the cruise time left, Tc
        return duration - _tau(vc - v0, a, j) - _tau(vc - v1, a, j)

    def excess(vc):  # F(vc): the displacement over Δ
        x0, x1 = vc - v0, vc - v1
        g = x0 * _tau(x0, a, j) / 2 + x1 * _tau(x1, a, j) / 2
        return vc * duration - g - delta

    grid = _refine_extrema(slack, _grid(v0, v1, lim))
    ends = np.unique(np.concatenate([grid[[0, -1]], _roots(slack, grid)]))
    candidates: list[float] = []
    for lo, hi in pairwise(ends):
        if slack(np.array([0.5 * (lo + hi)]))[0] < 0.0:
            continue  # Tc < 0 inside: not a feasible interval
        f_lo, f_hi = excess(np.array([lo, hi]))
        if f_lo <= 0.0 <= f_hi:
            root = _roots(excess, np.array([lo, hi]))
            candidates.extend(root)
    if not candidates:
        raise Infeasible(
            f"no double-S of {duration:.9g} s fits (the boundary velocities block it)",
            fastest.duration,
        )
    vc = float(min(candidates, key=abs))
    tc = float(slack(np.array([vc]))[0])
    return _profile(p0, v0, v1, vc, max(tc, 0.0), lim)


def _stretched(profile: Profile, duration: float) -> Profile:
    """The profile with its phases scaled to sum to `duration` (a rounding's difference)."""
    k = duration / profile.duration if profile.duration > 0 else 0.0
    durations = profile.durations * k if k else np.array([0, 0, 0, duration, 0, 0, 0.0])
    return Profile(
        profile.p0,
        profile.v0,
        durations,
        profile.jerks,
        profile.cruise,
        profile.limits,
        profile.scale,
    )


@dataclass(frozen=True, slots=True)
class Synchronised:
    """A segment of n axes: `sync` "phase" (one normalised profile `line` of s: 0 → 1 scaled
    by `delta` (n,); `binding` names the axis whose ratio limits each of V_s, A_s, J_s) or
    "time" (one profile per axis in `axes`). duration in s."""

    sync: str
    duration: float
    delta: np.ndarray
    line: Profile | None
    axes: tuple[Profile, ...]
    binding_axis: tuple[int, int, int] = (-1, -1, -1)


def along_line(delta: np.ndarray, v0: np.ndarray, v1: np.ndarray) -> tuple[float, float] | None:
    """(ṡ0, ṡ1) where the boundary velocities are multiples of Δ (v = ṡ·Δ), else None."""
    norm2 = float(delta @ delta)
    if norm2 == 0.0:
        if not np.any(delta):
            return None
        # a displacement so small (≲ 1e-154) that its square underflows to 0: the rates
        # from Δ scaled to unit size (otherwise the segment fell to time synchronisation,
        # whose still axes get infinite preassigned limits: 0·∞ = NaN coefficients)
        size = float(np.abs(delta).max())
        unit = delta / size
        return _rates_along(unit, v0 / size, v1 / size, float(unit @ unit))
    return _rates_along(delta, v0, v1, norm2)


def _rates_along(
    delta: np.ndarray, v0: np.ndarray, v1: np.ndarray, norm2: float
) -> tuple[float, float] | None:
    rates = []
    for v in (v0, v1):
        s = float(v @ delta) / norm2
        if np.any(np.abs(v - s * delta) > 1e-12 * (np.abs(v) + np.abs(s * delta) + 1e-300)):
            return None
        rates.append(s)
    return rates[0], rates[1]


def line_limits(delta: np.ndarray, limits: list[AxisLimits]) -> tuple[AxisLimits, tuple]:
    """The limits of s on q0 + Δ·s: the tightest ratio of each kind over the moving axes,
    and which axis gives each."""
    moving = np.nonzero(delta != 0.0)[0]
    out, which = [], []
    for kind in ("velocity", "acceleration", "jerk"):
        ratios = np.array([getattr(limits[i], kind) / abs(delta[i]) for i in moving])
        k = int(np.argmin(ratios))
        out.append(float(ratios[k]))
        which.append(int(moving[k]))
    return AxisLimits(*out), tuple(which)


#: recent `synchronised` results by their inputs: planning, lowering and the report solve
#: the same segments (a pure function of its inputs, so a result is reused unchanged)
_SOLVED: dict[tuple, Synchronised] = {}
_SOLVED_MAX = 512


def synchronised(
    q0: np.ndarray,
    q1: np.ndarray,
    v0: np.ndarray,
    v1: np.ndarray,
    limits: list[AxisLimits],
    duration: float | None = None,
) -> Synchronised:
    """All axes of one segment from q0 to q1 (n,), velocities v0 → v1 (n,), accelerations
    zero at both ends: the least duration (`duration` None) or the given one. Raises
    Infeasible (with the least duration) where the given duration is too short."""
    a0, a1, b0, b1 = (np.asarray(x, dtype=np.float64) for x in (q0, q1, v0, v1))
    key = (a0.tobytes(), a1.tobytes(), b0.tobytes(), b1.tobytes(), tuple(limits), duration)
    found = _SOLVED.get(key)
    if found is None:
        found = _synchronised(a0, a1, b0, b1, limits, duration)
        if len(_SOLVED) >= _SOLVED_MAX:
            _SOLVED.pop(next(iter(_SOLVED)))
        _SOLVED[key] = found
    return found


def _synchronised(
    q0: np.ndarray,
    q1: np.ndarray,
    v0: np.ndarray,
    v1: np.ndarray,
    limits: list[AxisLimits],
    duration: float | None = None,
) -> Synchronised:
    """All axes of one segment from q0 to q1 (n,), velocities v0 → v1 (n,), accelerations
    zero at both ends: the least duration (`duration` None) or the given one. Raises
    Infeasible (with the least duration) where the given duration is too short."""
    q0, q1, v0, v1 = (np.asarray(x, dtype=np.float64) for x in (q0, q1, v0, v1))
    delta = q1 - q0
    rates = along_line(delta, v0, v1)
    if rates is not None:
        lim, which = line_limits(delta, limits)
        s0, s1 = rates
        for i, (a, b) in enumerate(zip(v0, v1)):
            _check_axis_ends(a, b, limits[i], i)
        s = least(1.0, s0, s1, lim) if duration is None else fitted(1.0, s0, s1, lim, duration)
        return Synchronised("phase", s.duration, delta, s, (), which)
    for i, (a, b) in enumerate(zip(v0, v1)):
        _check_axis_ends(a, b, limits[i], i)
    fastest = [
        least(float(d), float(a), float(b), lim) for d, a, b, lim in zip(delta, v0, v1, limits)
    ]
    slowest = max(p.duration for p in fastest)
    if duration is not None and duration < slowest * (1 - _TIME_SLACK):
        axis = int(np.argmax([p.duration for p in fastest]))
        raise Infeasible(f"needs at least {slowest:.9g} s", slowest, axis)
    t = slowest if duration is None else max(duration, slowest)
    axes = _fit_all(delta, v0, v1, limits, t, fixed=duration is not None)
    return Synchronised("time", axes[0].duration, delta, None, tuple(axes))


def _check_axis_ends(a: float, b: float, lim: AxisLimits, axis: int) -> None:
    try:
        _check_ends(a, b, lim)
    except Infeasible as exc:
        raise Infeasible(str(exc), math.inf, axis) from None


def _fit_all(delta, v0, v1, limits, t: float, fixed: bool) -> list[Profile]:
    """Every axis fitted to t; where one cannot be (a blocked interval) and t is not fixed,
    the least longer t where all fit (doubling, then bisection)."""

    def attempt(tt: float) -> list[Profile] | None:
        try:
            return [
                fitted(float(d), float(a), float(b), lim, tt)
                for d, a, b, lim in zip(delta, v0, v1, limits)
            ]
        except Infeasible:
            return None

    found = attempt(t)
    if found is not None:
        return found
    if fixed:
        raise Infeasible(f"no time-synchronised double-S of {t:.9g} s fits", t)
    lo, step = t, t * 1e-6
    while True:
        hi = t + step
        found = attempt(hi)
        if found is not None:
            break
        lo, step = hi, step * 2
        if step > 1e6 * t:
            raise Infeasible("no time-synchronised double-S fits", math.inf)
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        got = attempt(mid)
        if got is None:
            lo = mid
        else:
            hi, found = mid, got
    return found


def axis_coefficients(sync: Synchronised, q0: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
    """Per axis: its phase durations (7,) and cubic coefficients (7, 4) in local time."""
    if sync.line is not None:
        c = sync.line.coefficients()
        pairs = zip(sync.delta, q0)
        return [(sync.line.durations, _scaled(c, float(d), float(q))) for d, q in pairs]
    return [(p.durations, _offset(p.coefficients(), q)) for p, q in zip(sync.axes, q0)]


def _scaled(c: np.ndarray, d: float, q: float) -> np.ndarray:
    out = c * d
    out[:, 0] += q
    return out


def _offset(c: np.ndarray, q: float) -> np.ndarray:
    out = c.copy()
    out[:, 0] += q
    return out


def pieces(durations: np.ndarray, coeffs: np.ndarray, t0: float, t1: float):
    """Breaks and coefficients of one axis over [t0, t1]: the phases longer than
    _SHORT_PHASE_S (a shorter one is covered by its neighbour, its start polynomial extended)."""
    from trajc.piecewise import shift

    starts = t0 + np.concatenate([[0.0], np.cumsum(durations)[:-1]])
    keep = durations > _SHORT_PHASE_S
    if not np.any(keep):
        return np.array([t0, t1]), coeffs[3:4]
    idx = np.nonzero(keep)[0]
    out_c = coeffs[idx].copy()
    breaks = starts[idx].copy()
    if breaks[0] != t0:  # a short first phase: the first kept one starts at t0
        out_c[0] = shift(out_c[0][None], t0 - breaks[0])[0]
        breaks[0] = t0
    return np.append(breaks, t1), out_c
