"""Time-optimal timing along a fixed joint-space path (the notes' optimal-control family),
pure numpy.

The path is the C² cubic spline through the run's points parameterised by chord length s (m or
rad of joint-space distance, so consecutive points are their Euclidean distance apart and a
two-point run is the straight line). Along it, with x = ṡ² and u = s̈, the joint velocity and
acceleration limits are linear in (u, x):

    x ≤ v_j² / q_j'(s)²,        −a_j ≤ q_j'(s)·u + q_j''(s)·x ≤ a_j.

Method: reachability analysis on a grid (Pham & Pham 2018, "TOPP-RA"), which is the phase-plane
shooting method made robust: the backward pass computes at each grid point the interval of
path speeds from which the end can still be reached at rest (the set the backward
maximum-deceleration integration bounds, including where it touches the maximum-velocity
curve), the forward pass accelerates as hard as the constraints and that interval allow
(the forward maximum-acceleration integration). Where the forward profile meets the boundary
inside a grid step, the step is split at the exact crossing, so the switching points of
bang-bang profiles are exact and a single joint gets the analytic trapezoid. Chosen over
numerical integration with explicit switching-point search because it needs no special case
for singular arcs (where a constraint's u-coefficient q_j' vanishes, the constraint bounds x
alone and enters the maximum-velocity curve) and cannot miss a switching point between grid
points. Its steps keep the limits between grid points too, not only at them: on a step, x is
linear in s, so q̈ is a quadratic in s and each end's acceleration rows also hold with that
quadratic's bow taken off (`_steps`), the velocity bound holds with the bow of v²/q'² below
its chord (`_velocity_bound`), and a switching-point split whose two parts would leave a
limit is undone (`_kept_splits`). `plan` still checks the result between grid points
(`peaks`, and torque samples) and tightens or stretches what rounding or torque leaves.

With u constant on each step, s(t) is quadratic in t there, so q(s(t)) is a polynomial of
degree 6 per step: the trajectory stays piecewise polynomial and is validated exactly.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from trajc.piecewise import Piecewise
from trajc.schemes.run import RunInput
from trajc.schemes.spline import lower_run

GRID_POINTS = 1000  # grid steps along a run (plus its via points)


class ToppInfeasible(ValueError):
    """No positive path speed satisfies the limits at path position s (joint j)."""

    def __init__(self, s: float, joint: int, message: str) -> None:
        super().__init__(message)
        self.s, self.joint = s, joint


@dataclass(frozen=True)
class ChordPath:
    """knots (k+1,) chord-length values of the points; curve: q(s), (k+1) points."""

    knots: np.ndarray
    curve: Piecewise

    @property
    def length(self) -> float:
        return float(self.knots[-1])


def chord_path(
    points: np.ndarray, start: np.ndarray | None = None, end: np.ndarray | None = None
) -> ChordPath:
    """The C² spline through points (k+1, n) in chord length, end slopes along the first and
    last chords (unit speed there), so a two-point path is the straight line; or, where the
    run starts or ends moving (joint velocities `start`, `end`), along those velocities."""
    chords = np.linalg.norm(np.diff(points, axis=0), axis=1)
    if np.any(chords <= 0):
        raise ValueError("consecutive points of a time-optimal run coincide")
    knots = np.concatenate([[0.0], np.cumsum(chords)])
    slopes = [(points[1] - points[0]) / chords[0], (points[-1] - points[-2]) / chords[-1]]
    for k, given in ((0, start), (1, end)):
        if given is not None and np.linalg.norm(given) > 0:
            slopes[k] = given / np.linalg.norm(given)
    return ChordPath(knots, spline_through(knots, points, *slopes))


def spline_through(
    s: np.ndarray, points: np.ndarray, start: np.ndarray, end: np.ndarray
) -> Piecewise:
    """The C² cubic spline q(s) through points (k+1, n) at s (k+1,) with end slopes dq/ds."""
    slopes = np.full_like(points, np.nan)
    slopes[0], slopes[-1] = start, end
    nan = np.full_like(points, np.nan)
    return lower_run(RunInput(s, points, slopes, nan, nan.copy()))


@dataclass(frozen=True)
class Profile:
    """The optimal timing on grid s (m+1,): x = ṡ² there, u = s̈ on each step (m,), times t
    (m+1,) from 0, and per step the constraint that binds (a label)."""

    s: np.ndarray
    x: np.ndarray
    u: np.ndarray
    t: np.ndarray
    active: tuple[str, ...]

    @property
    def duration(self) -> float:
        return float(self.t[-1])

    def time_at(self, s: np.ndarray) -> np.ndarray:
        """Times (from 0) at which the profile passes path positions s (grid points)."""
        return np.interp(s, self.s, self.t)

    def stretched(self, factor: float) -> Profile:
        """The same path at 1/factor of the speed: times × factor, ṡ / factor, s̈ / factor²."""
        return Profile(self.s, self.x / factor**2, self.u / factor**2, self.t * factor, self.active)


@dataclass(frozen=True)
class Effort:
    """Torque as a function of the path, per grid point (g,) and joint (n,):
    τ = inertia·u + velocity·x + static with x = ṡ², u = s̈, where inertia = M(q)·q',
    velocity = M(q)·q'' + C(q, q')·q' and static = g(q) + Coulomb friction·sign(q'); limit the
    |τ| allowed. (Viscous friction, ∝ ṡ, is not linear in x: `plan` checks the lowered result
    with it and tightens `limit` where it adds.)"""

    inertia: np.ndarray
    velocity: np.ndarray
    static: np.ndarray
    limit: np.ndarray


@dataclass(frozen=True)
class Rows:
    """The linear constraints lo ≤ a·u + b·x ≤ hi at every grid point (g,) and row (r,):
    the joints' accelerations (a = q', b = q'', ± the limit) and, with `Effort`, their
    torques; `kinds` and `joints` name each row. xmax (g,): the bound on x of the velocity
    limits and of rows whose u-coefficient vanishes there (singular arcs). bend (g − 1, n):
    per step, how its joint accelerations bow between its ends (see `_steps`), or None."""

    a: np.ndarray
    b: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    kinds: tuple[str, ...]
    joints: tuple[int, ...]
    xmax: np.ndarray
    bend: np.ndarray | None = None

    def label(self, row: int, names: tuple[str, ...], accelerating: bool) -> str:
        joint = names[self.joints[row]]
        if self.kinds[row] == "acceleration":
            return f"{'acceleration' if accelerating else 'deceleration'} {joint}"
        return f"torque {joint} ({'accelerating' if accelerating else 'braking'})"


def _singular(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Rows whose u-coefficient vanishes (relative to the row): they bound x alone."""
    return np.abs(a) <= 1e-12 * np.maximum(1.0, np.abs(b))


def constraints(
    path: ChordPath, s: np.ndarray, v: np.ndarray, acc: np.ndarray, effort: Effort | None = None
) -> Rows:
    """The rows of the velocity, acceleration and (optionally) torque limits on grid s (the
    grid of `grid`: no step straddles a knot)."""
    d1, d2 = path.curve.sample(s, 1), path.curve.sample(s, 2)
    jerk = 6 * path.curve.coeffs[_pieces(path, s[:-1]), :, 3]  # d³q/ds³ on each step
    n = d1.shape[1]
    a, b, lo, hi = [d1], [d2], [-acc], [acc]
    kinds, joints = ["acceleration"] * n, list(range(n))
    if effort is not None:
        a.append(effort.inertia)
        b.append(effort.velocity)
        lo.append(-effort.limit - effort.static)
        hi.append(effort.limit - effort.static)
        kinds += ["torque"] * n
        joints += list(range(n))
    a, b, lo, hi = (np.hstack(m) for m in (a, b, lo, hi))
    xv = _velocity_bound(d1, d2, jerk, v, np.diff(s))
    with np.errstate(divide="ignore", invalid="ignore"):
        # a singular row bounds b·x within [lo, hi]: x ≤ hi/b (b > 0) or lo/b (b < 0)
        cap = np.where(b > 0, hi / b, np.where(b < 0, lo / b, np.inf))
        cap = np.where(_singular(a, b) & np.isfinite(lo), np.maximum(cap, 0.0), np.inf)
    xmax = np.minimum(xv, cap.min(axis=1))
    return Rows(a, b, lo, hi, tuple(kinds), tuple(joints), xmax, 2.5 * jerk)


def _velocity_bound(d1, d2, jerk, v, delta) -> np.ndarray:
    """The bound on x = ṡ² at each grid point from the velocity limits, x·q'² ≤ v², such
    that a step's x (linear in s) keeps it between grid points too: the limit's curve
    f = v²/q'² lies above its chord less sup f''·δ²/8 on a step, which comes off f at both
    its ends. On a step q'' is linear and q‴ constant, so |q''| ≤ its larger end and |q'| ≥
    its least (at an end, or where q'' changes sign: q' + q''·τ/2 there), which bound
    f'' = v²·(6·q''²/q'⁴ − 2·q‴/q'³) from above. Where that margin is large against f (q'
    nearly vanishes on the step, or changes sign), both ends take the least f on the step
    instead, v²/max q'² (the largest |q'| lies at an end or at that vertex)."""
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        reach = np.minimum(v[:-1], v[1:]) ** 2  # (m, n): the step's own least limit
        q1a, q1b, q2a, q2b = d1[:-1], d1[1:], d2[:-1], d2[1:]
        # q' at the vertex of the quadratic q' (where the linear q'' crosses zero)
        turn = q2a * q2b < 0
        tau = np.where(turn, q2a / (q2a - q2b), 0.0) * delta[:, None]
        q1v = np.where(turn, q1a + q2a * tau / 2, q1a)
        same = (q1a * q1b > 0) & (q1a * q1v > 0)  # q' keeps its sign on the step
        least = np.where(same, np.minimum(np.minimum(np.abs(q1a), np.abs(q1b)), np.abs(q1v)), 0.0)
        most = np.maximum(np.maximum(np.abs(q1a), np.abs(q1b)), np.abs(q1v))
        bend = np.maximum(np.abs(q2a), np.abs(q2b))
        inv = 1.0 / least  # (no integer powers: numpy's pow is far slower than products)
        inv2 = inv * inv
        bow = reach * inv2 * (6 * bend * bend * inv2 + 2 * np.abs(jerk) * inv)
        gap = bow * (delta * delta / 8)[:, None]
        f = [reach / (q1a * q1a), reach / (q1b * q1b)]
        flat = reach / (most * most)
        steep = ~(gap <= 0.25 * flat) | (least == 0)  # NaN, or q' reaches 0: steep
        ends = [np.where(steep, flat, fk - gap) for fk in f]
        ends = [np.where(np.isnan(e), np.inf, e) for e in ends]
    xv = np.full(d1.shape, np.inf)
    xv[:-1] = ends[0]
    xv[1:] = np.minimum(xv[1:], ends[1])
    return np.maximum(xv.min(axis=1), 0.0)


def _steps(rows: Rows, delta: np.ndarray):
    """The rows each step from grid point i (length delta[i]) must keep with its one s̈ = u,
    as (a, b, lo, hi, row) (m, C) in (u, x_i), `row` (C,) the row of `rows` of each column:
    those at i, then those at i + 1 with x_{i+1} = x_i + 2·delta·u (so the arrival is
    admissible too: the "interpolation" discretisation of TOPP-RA).

    Between its ends a step's joint acceleration q̈ = q'·u + q''·x is a quadratic in s with
    τ² coefficient bend·u (bend = 15·c3 of the joint's cubic piece, x being linear in s),
    so it bows beyond its chord by up to |bend·u|·δ²/4, towards the sign of −bend·u. With
    `rows.bend`, each end's acceleration rows come once more with their u-coefficient less
    bend·δ²/4: with the plain rows that keeps q̈ within its limits over the whole step (the
    shifted row binds on the side the quadratic bows to, the plain one on the other)."""
    m, d = len(delta), delta[:, None]
    r = len(rows.kinds)
    a = [rows.a[:m], rows.a[1 : m + 1] + 2 * d * rows.b[1 : m + 1]]
    b, lo, hi = [rows.b[:m], rows.b[1:]], [rows.lo[:m], rows.lo[1:]], [rows.hi[:m], rows.hi[1:]]
    row = [np.arange(r), np.arange(r)]
    if rows.bend is not None:
        n = rows.bend.shape[1]  # the acceleration rows come first
        a += [x[:, :n] - rows.bend * d**2 / 4 for x in a]
        b += [x[:, :n] for x in b]
        lo += [x[:, :n] for x in lo]
        hi += [x[:, :n] for x in hi]
        row += [np.arange(n), np.arange(n)]
    return (*(np.hstack(x) for x in (a, b, lo, hi)), np.concatenate(row))


def _u_bounds(rows: Rows, i: int, x: float) -> tuple[float, float, int, int]:
    """Interval of s̈ the rows at grid point i allow at path speed² x, and the rows that
    bind each end (−1: none). (Within a step: `_Stages.u_bounds`.)"""
    a, b, lo, hi = rows.a[i], rows.b[i], rows.lo[i], rows.hi[i]
    live = ~_singular(a, b) & np.isfinite(lo)
    if not np.any(live):
        return -math.inf, math.inf, -1, -1
    safe = np.where(live, a, 1.0)
    b1, b2 = (lo - b * x) / safe, (hi - b * x) / safe
    low = np.where(live, np.minimum(b1, b2), -np.inf)
    high = np.where(live, np.maximum(b1, b2), np.inf)
    jl, jh = int(np.argmax(low)), int(np.argmin(high))
    return float(low[jl]), float(high[jh]), jl, jh


class _Stages:
    """The passes' 2-variable LPs, by eliminating u (Fourier–Motzkin): each step's rows
    (`_steps`) bound u between lines in x, lower ones α + β·x and upper ones γ + η·x (a
    row's two lines are parallel: β = η); some u exists at x iff every lower line is below
    every upper one. The pairs among a step's own lines do not depend on the pass, so their
    x-interval is computed for all steps at once; per step only the pairs with the two
    lines of the reachable set at the next point, u ∈ [(lo' − x)/2δ, (hi' − x)/2δ], remain.

    Every use looks at x in [0, X] with X the step's bound before the passes (the
    maximum-velocity curve and the rows free of u), so each step keeps only the lines that
    can reach their envelope there (`_may_bind`): a few of its 2R + 2n lines, typically.
    The passes are sequential (each step needs its neighbour's answer) and run over plain
    Python floats: for a step's few lines that costs a fraction of numpy's per-call time."""

    def __init__(self, rows: Rows, delta: np.ndarray) -> None:
        m = len(delta)
        a, b, lo, hi, row = _steps(rows, delta)
        self.row = row
        singular = _singular(a, b)
        free = singular & np.isfinite(lo)
        live = ~singular & np.isfinite(lo) & np.isfinite(hi)
        safe = np.where(live, a, 1.0)
        pos = a > 0
        with np.errstate(divide="ignore", invalid="ignore"):
            # lines u ≥ α + β·x and u ≤ γ + η·x; absent ones at ∓∞
            self.alpha = np.where(live, np.where(pos, lo, hi) / safe, -np.inf)
            self.gamma = np.where(live, np.where(pos, hi, lo) / safe, np.inf)
            self.beta = self.eta = np.where(live, -b / safe, 0.0)
        xhi, xlo = rows.xmax[:m].copy(), np.zeros(m)
        if free.any():  # rows free of u bound x alone: lo ≤ b·x ≤ hi
            with np.errstate(divide="ignore", invalid="ignore"):
                up = np.where(b > 0, hi / b, np.where(b < 0, lo / b, np.inf))
                down = np.where(b > 0, lo / b, np.where(b < 0, hi / b, -np.inf))
            gap = free & (b == 0) & ~((lo <= 0) & (hi >= 0))
            xhi = np.minimum(xhi, np.where(free, up, np.inf).min(axis=1))
            xhi = np.where(gap.any(axis=1), -np.inf, xhi)
            xlo = np.maximum(np.where(free, down, -np.inf).max(axis=1), 0.0)
        span = np.maximum(xhi, 0.0)[:, None] * (1 + 1e-9)
        with np.errstate(invalid="ignore"):
            lower = _may_bind(self.alpha, self.alpha + self.beta * span, False)
            upper = _may_bind(self.gamma, self.gamma + self.eta * span, True)
        # the pairs among a step's own (kept) lines, all steps at once, in groups of
        # steps by how many lines they kept (most keep one or two)
        al, be = _packed(lower, self.alpha, self.beta)
        ga, et = _packed(upper, self.gamma, self.eta)
        kept = np.maximum(lower.sum(axis=1), upper.sum(axis=1))
        for least, most in ((1, 1), (2, 2), (3, 4), (5, 8), (9, 16), (17, len(row))):
            group = np.nonzero((kept >= least) & (kept <= most))[0]
            if len(group) == 0:
                continue
            lines = [x[group, :most] for x in (al, be, ga, et)]
            lo_, hi_ = self._pairs(
                lines[0][:, :, None], lines[1][:, :, None], lines[2][:, None], lines[3][:, None]
            )
            xlo[group] = np.maximum(xlo[group], lo_.max(axis=(1, 2)))
            xhi[group] = np.minimum(xhi[group], hi_.min(axis=(1, 2)))
        self._span = span[:, 0].tolist()
        self._w = (1.0 / (2 * delta)).tolist()
        self._xlo, self._xhi = xlo.tolist(), xhi.tolist()
        self._lower = _per_step(lower, None, self.alpha, self.beta)
        self._upper = _per_step(upper, row, self.gamma, self.eta)

    def u_bounds(self, i: int, x: float) -> tuple[float, float, int]:
        """Interval of s̈ a step from grid point i allows at path speed² x (at both its
        ends), and the row (of `Rows`) that bounds it from above (−1: none)."""
        if not 0.0 <= x <= self._span[i]:  # outside the kept lines' range: all of them
            low = self.alpha[i] + self.beta[i] * x
            high = self.gamma[i] + self.eta[i] * x
            jh = int(np.argmin(high))
            return (
                float(low.max()),
                float(high[jh]),
                int(self.row[jh]) if np.isfinite(high[jh]) else -1,
            )
        low, high, jh = -math.inf, math.inf, -1
        for al, be in self._lower[i]:
            v = al + be * x
            if v > low:
                low = v
        for ga, et, j in self._upper[i]:
            v = ga + et * x
            if v < high:
                high, jh = v, j
        return low, high, jh

    @staticmethod
    def _pairs(alpha, beta, gamma, eta):
        """x-bounds of every (lower, upper) pair of lines: (β − η)·x ≤ γ − α."""
        c, r = beta - eta, gamma - alpha
        with np.errstate(divide="ignore", invalid="ignore"):
            bound = r / c
        hi_ = np.where(c > 0, bound, np.inf)
        lo_ = np.where(c < 0, bound, -np.inf)
        return lo_, np.where((c == 0) & (r < 0), -np.inf, hi_)  # parallel lines apart

    def interval(self, i: int, nxt_lo: float, nxt_hi: float) -> tuple[float, float] | None:
        """The x at grid point i from which some admissible u reaches [nxt_lo, nxt_hi]."""
        w = self._w[i]
        xlo, xhi = self._xlo[i], self._xhi[i]
        top, bottom = nxt_hi * w, nxt_lo * w
        # lower lines below u ≤ (hi' − x)·w: (β + w)·x ≤ hi'·w − α
        for al, be in self._lower[i]:
            c = be + w
            if c > 0:
                bound = (top - al) / c
                if bound < xhi:
                    xhi = bound
            elif c < 0:
                bound = (top - al) / c
                if bound > xlo:
                    xlo = bound
            elif top < al:  # parallel lines apart
                xhi = -math.inf
        # and (lo' − x)·w below the upper lines: −(η + w)·x ≤ γ − lo'·w
        for ga, et, _ in self._upper[i]:
            c = et + w
            if c > 0:
                bound = (bottom - ga) / c
                if bound > xlo:
                    xlo = bound
            elif c < 0:
                bound = (bottom - ga) / c
                if bound < xhi:
                    xhi = bound
            elif ga < bottom:
                xhi = -math.inf
        scale = xhi if xhi > 1.0 else -xhi if xhi < -1.0 else 1.0
        if xlo > xhi + 1e-9 * scale:
            return None
        return xlo, (xhi if xhi > xlo else xlo)


def _may_bind(v0: np.ndarray, v1: np.ndarray, lowest: bool) -> np.ndarray:
    """Which of each step's lines (values v0, v1 (m, C) at the two ends of an interval, ±∞
    where absent) can be part of their lower (`lowest`) or upper envelope there: the
    envelope lies below the lower envelope of the two lines lowest at either end (one line
    where the same is lowest at both), and a line above that at both ends and at the pair's
    crossing (the kink of the pair's envelope; a line minus it is convex) never binds."""
    if not lowest:
        v0, v1 = -v0, -v1
    idx = np.arange(len(v0))
    a, b = np.argmin(v0, axis=1), np.argmin(v1, axis=1)
    a0, a1, b0, b1 = v0[idx, a], v1[idx, a], v0[idx, b], v1[idx, b]
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        cross = (b0 - a0) + (a1 - b1)  # ≥ 0: a is lowest at the start, b at the end
        t = np.where((cross > 0) & np.isfinite(cross), (b0 - a0) / cross, 0.0)[:, None]
        at_cross = v0 + t * (v1 - v0)  # every line where a and b cross
        pair = np.minimum(at_cross[idx, a], at_cross[idx, b])[:, None]
        slack = 1e-9 * (1.0 + np.abs(v0) + np.abs(v1))
        below = (v0 <= v0.min(axis=1, keepdims=True) + slack) | (
            v1 <= v1.min(axis=1, keepdims=True) + slack
        )
        below |= at_cross <= pair + slack
    present = np.isfinite(v0)
    # a line that leaves every bound within the interval (no finite end there) is not pruned
    unbounded = (present & ~np.isfinite(v1)).any(axis=1, keepdims=True)
    return present & (below | unbounded)


def _per_step(mask: np.ndarray, rows: np.ndarray | None, *values: np.ndarray) -> list[list]:
    """For each step (row of mask), the tuples of `values` at its masked columns, each
    followed by the row of `Rows` the column is (`rows[column]`) unless that is None."""
    step, col = np.nonzero(mask)
    named = [] if rows is None else [rows[col].tolist()]
    flat = list(zip(*(v[step, col].tolist() for v in values), *named))
    ends = np.concatenate([[0], np.cumsum(mask.sum(axis=1))]).tolist()
    return [flat[a:b] for a, b in itertools.pairwise(ends)]


def _packed(mask: np.ndarray, *values: np.ndarray) -> list[np.ndarray]:
    """Each step's masked columns of `values` moved to the front, in order, the rest absent
    (NaN, which no comparison selects): a step's first K columns then hold its K lines."""
    step, col = np.nonzero(mask)
    place = (np.cumsum(mask, axis=1) - 1)[step, col]
    out = []
    for v in values:
        packed = np.full(mask.shape, np.nan)
        packed[step, place] = v[step, col]
        out.append(packed)
    return out


def grid(path: ChordPath, grid_points: int = GRID_POINTS) -> np.ndarray:
    """The grid a path is solved on: uniform steps and the via knots."""
    uniform = np.linspace(0.0, path.length, grid_points + 1)
    step = path.length / grid_points
    # the via knots join the grid; uniform points too close to one would make a sliver step
    near = np.min(np.abs(uniform[:, None] - path.knots[None, :]), axis=1) < 1e-3 * step
    return np.unique(np.concatenate([uniform[~near], path.knots]))


def _infeasible(rows: Rows, i: int, s: float, names: tuple[str, ...]) -> ToppInfeasible:
    """Why no path speed works at grid point i: a static torque (gravity and Coulomb
    friction) above its limit, else the two rows whose s̈ intervals do not meet at rest."""
    torque = [r for r, k in enumerate(rows.kinds) if k == "torque"]
    if torque:
        static = -(rows.lo[i, torque] + rows.hi[i, torque]) / 2  # rows are ±limit − static
        limit = (rows.hi[i, torque] - rows.lo[i, torque]) / 2
        ratio = np.abs(static) / limit
        j = int(np.argmax(ratio))
        if ratio[j] > 1:
            return ToppInfeasible(
                s,
                j,
                f"the static torque (gravity and friction) of {names[j]} is "
                f"{static[j]:.6g} N·m at s={s:.6g}, above its limit of {limit[j]:.6g}",
            )
    _, _, jl, jh = _u_bounds(rows, i, 0.0)
    j = rows.joints[jh] if jh >= 0 else 0
    return ToppInfeasible(
        s,
        j,
        f"no path speed satisfies the limits at s={s:.6g}: the {rows.kinds[jl]} limit of "
        f"{names[rows.joints[jl]]} and the {rows.kinds[jh]} limit of {names[j]} admit no s̈ "
        "together",
    )


def solve(
    path: ChordPath,
    v: np.ndarray,
    a: np.ndarray,
    names: tuple[str, ...],
    grid_points: int = GRID_POINTS,
    effort: Effort | None = None,
    speeds: tuple[float, float] = (0.0, 0.0),
) -> Profile:
    """The fastest timing of the path from path speed ṡ = speeds[0] to speeds[1] (rest by
    default) under joint velocity limits v and acceleration limits a: (n,), or (g, n) per
    point of `grid(path, grid_points)`; and torque limits where `effort` (on that grid) is
    given."""
    s = grid(path, grid_points)
    v = np.broadcast_to(v, (len(s), len(names)))
    a = np.broadcast_to(a, (len(s), len(names)))
    rows = constraints(path, s, v, a, effort)
    xmax = rows.xmax
    m = len(s) - 1
    delta = np.diff(s)
    x_start, x_end = speeds[0] ** 2, speeds[1] ** 2
    stages = _Stages(rows, delta)
    # the sequential passes run over Python floats (see _Stages)
    lo, hi = [0.0] * (m + 1), [0.0] * (m + 1)
    u_lo, u_hi, _, _ = _u_bounds(rows, m, x_end)  # the end speed: some s̈ must be admissible
    if u_lo > u_hi + 1e-9 * max(1.0, abs(u_hi)) or xmax[m] < x_end * (1 - 1e-12):
        if x_end > 0:
            raise ToppInfeasible(
                float(s[m]), 0, f"the end speed ṡ = {speeds[1]:.6g} exceeds the limits"
            )
        raise _infeasible(rows, m, float(s[m]), names)
    lo[m] = hi[m] = x_end
    interval = stages.interval
    for i in range(m - 1, -1, -1):  # backward: from where can the end be reached
        found = interval(i, lo[i + 1], hi[i + 1])
        if found is None:
            raise _infeasible(rows, i, float(s[i]), names)
        lo[i], hi[i] = found
    if not lo[0] * (1 - 1e-9) <= x_start <= hi[0] * (1 + 1e-9) + 1e-15:
        raise ToppInfeasible(
            float(s[0]),
            0,
            f"starting at path speed ṡ = {speeds[0]:.6g}, the end cannot be reached within the "
            f"limits (the start speed must lie in {math.sqrt(lo[0]):.6g}–{math.sqrt(hi[0]):.6g})",
        )
    # forward: accelerate as hard as the limits and the reachable set allow
    # labels as codes, named after the loop: a row r ≥ 0 pushing, _NONE, _ON_MVC, or
    # _BOUNDARY for a step onto the reachable set's boundary (named from `boundary`)
    boundary: tuple[list, list, list] = ([], [], [])  # grid step, s̈, x there
    onto_step, onto_u, onto_x = (c.append for c in boundary)
    grid_s, steps, top = s.tolist(), delta.tolist(), xmax.tolist()
    s_out, x_out, labels = [grid_s[0]], [x_start], []
    x = x_start
    u_bounds, lower, upper, span = stages.u_bounds, stages._lower, stages._upper, stages._span
    for i in range(m):
        if 0.0 <= x <= span[i]:  # stages.u_bounds, inline: this loop is the hot path
            u_lo, u_hi, j_hi = -math.inf, math.inf, -1
            for al, be in lower[i]:
                bound = al + be * x
                if bound > u_lo:
                    u_lo = bound
            for ga, et, j in upper[i]:
                bound = ga + et * x
                if bound < u_hi:
                    u_hi, j_hi = bound, j
        else:
            u_lo, u_hi, j_hi = u_bounds(i, x)
        pushing = j_hi if j_hi >= 0 else _NONE
        step, nxt = steps[i], hi[i + 1]
        cap = (nxt - x) / (2 * step)
        if u_hi <= cap:
            u, label = u_hi, pushing
        else:
            # the forward line meets the boundary inside the step: split there, exactly
            slope = (nxt - hi[i]) / step
            denom = 2 * u_hi - slope
            sigma = (hi[i] - x) / denom if denom > 0 else -1.0
            inside = 1e-6 * step < sigma < step * (1 - 1e-6) and math.isfinite(u_hi)
            if inside:  # the boundary is not linear between grid points: the braking onto
                # it after the split must itself be admissible, or the step is not split
                after = (nxt - x - 2 * u_hi * sigma) / (2 * (step - sigma))
                inside = not math.isfinite(u_lo) or after >= u_lo
            if inside:
                x_mid = x + 2 * u_hi * sigma
                s_out.append(grid_s[i] + sigma)
                x_out.append(x_mid)
                labels.append(pushing)
                x, rest = x_mid, step - sigma
                u = (nxt - x) / (2 * rest)
            else:
                # or it runs on (at most along the maximum-velocity curve) and brakes as hard
                # as the limits allow onto the boundary: split where the braking starts
                u1 = min(u_hi, max(0.0, (top[i + 1] - x) / (2 * step)))
                u2 = u_lo
                sigma = -1.0
                if math.isfinite(u2) and u1 > u2:
                    sigma = (nxt - x - 2 * u2 * step) / (2 * (u1 - u2))
                if 1e-6 * step < sigma < step * (1 - 1e-6):
                    x_mid = x + 2 * u1 * sigma
                    s_out.append(grid_s[i] + sigma)
                    x_out.append(x_mid)
                    labels.append(_ON_MVC if u1 < u_hi else pushing)
                    x = x_mid
                    u = (nxt - x) / (2 * (step - sigma))
                else:
                    u = cap
            onto_step(i)
            onto_u(u)
            onto_x(x)
            label = _BOUNDARY
        if u < u_lo:
            u = u_lo
        x = x + 2 * u * (grid_s[i + 1] - s_out[-1])
        if x < 0.0:
            x = 0.0
        s_out.append(grid_s[i + 1])
        x_out.append(x)
        labels.append(label)
    s_arr, x_arr = np.array(s_out), np.array(x_out)
    x_arr[-1] = x_end  # the end speed: the last step lands within rounding of it
    named = _labels(labels, boundary, rows, stages, np.array(hi), names)
    keep, label_of = _kept_splits(path, s, s_arr, x_arr, _step_accelerations(s_arr, x_arr), v, a)
    if keep is not None:
        s_arr, x_arr = s_arr[keep], x_arr[keep]
        named = tuple(named[k] for k in label_of)
    steps, u_arr = np.diff(s_arr), _step_accelerations(s_arr, x_arr)
    speeds = np.sqrt(x_arr)
    dt = 2 * steps / np.maximum(speeds[:-1] + speeds[1:], 1e-300)
    return Profile(s_arr, x_arr, u_arr, np.concatenate([[0.0], np.cumsum(dt)]), named)


def _step_accelerations(s: np.ndarray, x: np.ndarray) -> np.ndarray:
    """s̈ of each step from its end speeds, so that ṡ(t) is continuous between steps and the
    last step really ends at rest (its u was chosen for the unrounded end)."""
    return np.diff(x) / (2 * np.diff(s))


def _kept_splits(path, grid_s, s, x, u, v, a):
    """The forward pass splits a grid step where it meets the boundary inside it, for exact
    switching points; but only the whole step's rows are constraints, and a split's two
    parts can leave the limits between them. Such splits are undone: that grid step then
    runs at the one s̈ that lands on the boundary, which the rows admit (the backward
    pass's construction). Returns the mask of the points kept (None: all) and, per step
    then, the step whose label it takes (a merged step: its braking part's)."""
    split = ~np.isin(s[1:-1], grid_s)
    if not split.any():
        return None, None
    point = np.nonzero(split)[0] + 1
    part = np.concatenate([point - 1, point])  # the steps either side of each split point
    peak_v, peak_a = _peaks(path, s[part], x[part], u[part], s[part + 1] - s[part])
    cell = np.clip(np.searchsorted(grid_s, s[point], side="right") - 1, 0, len(grid_s) - 2)
    cell = np.concatenate([cell, cell])
    over = (peak_v > np.minimum(v[cell], v[cell + 1]) * (1 + 1e-9)).any(axis=1)
    over |= (peak_a > np.minimum(a[cell], a[cell + 1]) * (1 + 1e-9)).any(axis=1)
    undone = np.zeros(len(s) - 2, dtype=bool)
    undone[point - 1] = over[: len(point)] | over[len(point) :]
    if not undone.any():
        return None, None
    keep = np.concatenate([[True], ~undone, [True]])
    starts = np.nonzero(keep[:-1])[0]
    gone = np.concatenate([undone, [False]])  # is the point after step k's start undone
    return keep, np.where(gone[starts], starts + 1, starts).tolist()


_NONE, _ON_MVC, _BOUNDARY = -1, -2, -3


def _labels(codes, boundary, rows: Rows, stages: _Stages, hi: np.ndarray, names):
    """The forward pass's label codes as names. A step onto the boundary rides the
    maximum-velocity curve where the boundary is that curve, else brakes on the row that
    bounds its s̈ from below (or on the reachable set alone)."""
    r = len(rows.kinds)
    mvc = "velocity (maximum-velocity curve)"
    # codes −2 (on the curve) and −1 (none) index the table's end; −3 is overwritten below
    table = np.array([rows.label(j, names, True) for j in range(r)] + [mvc, "none"], object)
    codes = np.array(codes)
    named = table[codes]
    i = np.array(boundary[0], dtype=int)
    if len(i):
        u, x = np.array(boundary[1]), np.array(boundary[2])
        low = stages.alpha[i] + stages.beta[i] * x[:, None]
        j = np.argmax(low, axis=1)
        lo = low[np.arange(len(i)), j]
        braking = np.isfinite(lo) & (np.abs(u - lo) <= 1e-9 * np.maximum(1.0, np.abs(lo)))
        on_curve = hi[i + 1] >= rows.xmax[i + 1] * (1 - 1e-9)
        brakes = [rows.label(k, names, False) for k in range(r)]
        onto = np.array(brakes + [mvc, "deceleration (reachable set)"], object)
        named[codes == _BOUNDARY] = onto[
            np.where(on_curve, r, np.where(braking, stages.row[j], r + 1))
        ]
    return tuple(named.tolist())


def peaks(path: ChordPath, profile: Profile) -> tuple[np.ndarray, np.ndarray]:
    """The exact largest |q̇| and |q̈| of every joint on every step of the profile, (steps, n),
    in closed form in the path variable: on a step, x = ṡ² is linear in s and the spline
    q(s) cubic, so q̈ = q'·s̈ + q''·x is a quadratic in s (its extremes: the ends and the
    vertex), and |q̇| = |q'|·√x peaks where q̈ = 0 (the roots of that quadratic). The same
    numbers as the extremes of the lowered degree-6 pieces in time, without their roots."""
    return _peaks(path, profile.s[:-1], profile.x[:-1], profile.u, np.diff(profile.s))


def _peaks(path: ChordPath, s0: np.ndarray, x0: np.ndarray, u: np.ndarray, h: np.ndarray):
    """`peaks` of the steps (k,) from path positions s0 with x0 there, s̈ u, lengths h."""
    curve = path.curve
    piece = _pieces(path, s0)
    sg = (s0 - curve.breaks[piece])[:, None]
    h = h[:, None]
    c = curve.coeffs[piece]  # (k, n, 4) ascending in the piece's variable
    c1, c2, c3 = c[:, :, 1], c[:, :, 2], c[:, :, 3]
    uu, xx = u[:, None], x0[:, None]
    d1 = c1 + 2 * c2 * sg + 3 * c3 * sg**2  # q' at the step's start
    e = c2 + 3 * c3 * sg  # q''/2 there
    # q̈(τ) = a0 + a1·τ + a2·τ², τ ∈ [0, h] from the step's start
    a0, a1, a2 = uu * d1 + 2 * e * xx, 6 * (e * uu + c3 * xx), 15 * c3 * uu
    e2, c33 = 2 * e, 3 * c3

    def speed(tau):  # |q̇| at τ (where τ is inside the step)
        return np.abs(d1 + tau * (e2 + c33 * tau)) * np.sqrt(np.maximum(xx + 2 * uu * tau, 0.0))

    def inside(tau):
        return np.where((tau >= 0) & (tau <= h), tau, 0.0)  # NaN compares false: 0

    end = a0 + h * (a1 + h * a2)
    peak_v = np.maximum(speed(0.0), speed(np.broadcast_to(h, a0.shape)))
    with np.errstate(divide="ignore", invalid="ignore"):
        vertex = inside(-a1 / (2 * a2))
        peak_a = np.maximum(
            np.maximum(np.abs(a0), np.abs(end)), np.abs(a0 + vertex * (a1 + vertex * a2))
        )
        # |q̇| peaks where q̈ = 0: the roots (cancellation-free), one where q̈ is linear in τ
        root = -0.5 * (a1 + np.copysign(np.sqrt(a1 * a1 - 4 * a2 * a0), a1))
        square = a2 != 0
        for tau in (np.where(square, root / a2, -a0 / a1), np.where(square, a0 / root, np.nan)):
            peak_v = np.maximum(peak_v, speed(inside(tau)))
    return peak_v, peak_a


def _pieces(path: ChordPath, s0: np.ndarray) -> np.ndarray:
    """The spline piece each step starting at s0 lies in (steps never straddle a knot)."""
    return np.clip(
        np.searchsorted(path.curve.breaks, s0 + 1e-12 * path.length, side="right") - 1,
        0,
        len(path.curve.breaks) - 2,
    )


def lower(path: ChordPath, profile: Profile, t0: float) -> Piecewise:
    """q(s(t)) as degree-6 pieces per step, absolute time from t0."""
    s0, speeds, u = profile.s[:-1], np.sqrt(profile.x[:-1]), profile.u
    piece = _pieces(path, s0)
    alpha = s0 - path.curve.breaks[piece]
    p1 = np.stack([alpha, speeds, u / 2], axis=1)  # w(τ) = α + ṡτ + s̈τ²/2 (spline variable)
    powers = [np.zeros((len(u), 7)), np.zeros((len(u), 7))]
    powers[0][:, 0] = 1.0
    powers[1][:, :3] = p1
    for _ in (2, 3):
        prev = powers[-1]
        nxt = np.zeros_like(prev)
        for i in range(3):
            nxt[:, i:] += prev[:, : 7 - i] * p1[:, i : i + 1]
        powers.append(nxt)
    c = path.curve.coeffs[piece]  # (m, n, 4)
    coeffs = np.einsum("mjk,mkd->mjd", c, np.stack(powers, axis=1))
    return Piecewise(profile.t + t0, coeffs)
