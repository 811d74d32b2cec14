"""The constraint rows and reachability stages of the time-optimal solver (`trajc.timeopt`),
pure numpy.

Along a path with x = ṡ² and u = s̈ every limit is a row lo ≤ a·u + b·x ≤ hi at each grid
point (`constraints`: joint accelerations, torques with `Effort`; the velocity limits and
singular rows bound x alone). Per grid step the rows also hold between its ends (`_steps`),
and `_Stages` eliminates u from them (Fourier–Motzkin), so that the backward and forward
passes of `timeopt.solve` are 2-variable LPs over the step's few lines that can bind.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from trajc.timeopt import ChordPath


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
    jerk = 6 * path.curve.coeffs[step_pieces(path, s[:-1]), :, 3]  # d³q/ds³ on each step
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
    a_rows, b_rows, lo_rows, hi_rows = (np.hstack(m) for m in (a, b, lo, hi))
    xv = _velocity_bound(d1, d2, jerk, v, np.diff(s))
    with np.errstate(divide="ignore", invalid="ignore"):
        # a singular row bounds b·x within [lo, hi]: x ≤ hi/b (b > 0) or lo/b (b < 0)
        cap = np.where(b_rows > 0, hi_rows / b_rows, np.where(b_rows < 0, lo_rows / b_rows, np.inf))
        singular = _singular(a_rows, b_rows) & np.isfinite(lo_rows)
        cap = np.where(singular, np.maximum(cap, 0.0), np.inf)
    xmax = np.minimum(xv, cap.min(axis=1))
    return Rows(a_rows, b_rows, lo_rows, hi_rows, tuple(kinds), tuple(joints), xmax, 2.5 * jerk)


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


def step_pieces(path: ChordPath, s0: np.ndarray) -> np.ndarray:
    """The spline piece each step starting at s0 lies in (steps never straddle a knot)."""
    return np.clip(
        np.searchsorted(path.curve.breaks, s0 + 1e-12 * path.length, side="right") - 1,
        0,
        len(path.curve.breaks) - 2,
    )
