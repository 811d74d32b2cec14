"""Time-optimal timing along a fixed joint-space path under jerk limits as well as velocity,
acceleration and torque limits: sequential linear programmes in the path parameter, numpy
(scipy's HiGHS `linprog` for each programme, imported only here).

The path is `timeopt.ChordPath` (q(s) a C² cubic spline). On a grid s_0..s_m the unknowns
are b_i = ṡ² and a_i = s̈ at the nodes, and each step follows a cubic in time s(t) (constant
path jerk), whose node states satisfy

    12·Δs_i = 6·h_i·(ṡ_i + ṡ_{i+1}) − h_i²·(a_{i+1} − a_i)        (`step_durations`: h_i)
    b_{i+1} − b_i = (a_i + a_{i+1})·Δs_i + (a_{i+1}² − a_i²)·h_i²/12.

Joint velocity q'·√b, acceleration q̈ = q''·b + q'·a and torque (`reachability.Effort`:
inertia·a + velocity·b + static) are linear in (b, a) or bound b alone; they are imposed at
the nodes and (velocity, acceleration) at the steps' midpoints. The jerk is imposed as each
step's mean, |q̈_{i+1} − q̈_i| ≤ J·h_i, which is the jerk of a jerk arc exactly (the issue's
pointwise form, |q'''b + 3q''a + q'·da/ds| ≤ J/√b at the nodes, over-constrains the
ramp from rest, where s̈ is concave in s). h_i = 2Δs_i/(√b_i + √b_{i+1}) + h_i²·(a_{i+1} −
a_i)/(6(√b_i + √b_{i+1})): its first term is convex in b, so J·h_i is replaced by its
tangent at the last answer, which lies below it (conservative); the second term, and the
a² term of the dynamics, are linearised at the last answer (exact once the sequence
settles). Each programme minimises the duration's tangent, within a trust region on b
(at most 1 + TRUST times the last answer); the first is linearised at the velocity/
acceleration optimum (`timeopt.solve`), faster than any jerk-limited timing. The sequence
stops when the duration changes by less than TOLERANCE and the step durations by less than
SETTLED. It is a sequential convex programme, not a convex–concave one: its answers are
not feasible by construction, only close to the constraints; what makes the output sound is
the check that follows.

Rest ends: a jerk-limited start from rest is s = j·t³/6 (b ∝ s^(4/3)): on a first or last
step at rest b = 3/2·|a|·Δs (the same relation, exactly), its s̈ capped so that the jerk of
that law stays within the limits (`_rest_cap`), and the grid is refined geometrically towards
both ends (`grid`), where the acceleration ramps up within a small fraction of a step.
Moving ends (ṡ ≠ 0) start and end with s̈ = 0.

Lowering (`lower`): on each step every joint follows the quintic in time through the path's
position, velocity q'·ṡ and acceleration q̈ at both nodes over h_i; so joint position,
velocity and acceleration are continuous, equal the path's at every node (way-points are
nodes), and are zero-acceleration at the ends. Between nodes the quintic stays within
interpolation error of q(s(t)) (a few milliseconds per step; along a straight line it is
q(s(t)) exactly, since s(t) is cubic and q(s) linear).

What is guaranteed: nothing here promises the limits between nodes, nor at them. The caller,
`trajc.optimal.verified_jerk_profile`, lowers each answer and checks the emitted polynomials
exactly (their extremes, `validate.piece_extremes`) and torque on dense samples, tightens
the limits of the steps that exceed and solves again, and removes what is left by a uniform
stretch of time (velocity, acceleration, jerk scale by 1/k, 1/k², 1/k³); so what is emitted
keeps every kinematic limit exactly, and torque as densely as `optimal` samples it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from trajc.piecewise import Piecewise
from trajc.reachability import Effort, step_pieces
from trajc.schemes.quintic import coefficients as quintic_coefficients
from trajc.timeopt import ChordPath, ToppInfeasible

GRID_POINTS = 300  # uniform grid steps along a run (plus vias and the refinement at its ends)
END_REFINEMENT = 14  # nodes towards each end at halving distances (down to 2^-14 of a step)
ITERATIONS = 12  # linear programmes at most per solve
TOLERANCE = 1e-5  # stop when a programme changes the duration by less than this fraction
SETTLED = 1e-2  # and when the step durations moved by less than this fraction since the last
TRUST = 1.0  # a programme may raise b by at most this fraction of the last answer (+ floor)
_GAUSS = np.polynomial.legendre.leggauss(8)


@dataclass(frozen=True)
class JerkProfile:
    """A jerk-limited timing on nodes s (m+1,): x = ṡ², u = s̈ at the nodes (m+1,), times t
    (m+1,) from 0, and per step the constraint that binds most (a label)."""

    s: np.ndarray
    x: np.ndarray
    u: np.ndarray
    t: np.ndarray
    active: tuple[str, ...]
    pieces: ClassVar[str] = "quintic pieces (jerk-limited)"  # what `lower` makes of it

    @property
    def duration(self) -> float:
        return float(self.t[-1])

    def time_at(self, s: np.ndarray) -> np.ndarray:
        """Times (from 0) at which the profile passes path positions s (nodes)."""
        return np.interp(s, self.s, self.t)

    def stretched(self, factor: float) -> JerkProfile:
        """The same path at 1/factor of the speed: times × factor, ṡ / factor, s̈ / factor²."""
        return JerkProfile(
            self.s, self.x / factor**2, self.u / factor**2, self.t * factor, self.active
        )

    def lower(self, path: ChordPath, t0: float) -> Piecewise:
        return lower(path, self, t0)


def grid(
    path: ChordPath, grid_points: int = GRID_POINTS, rest: tuple[bool, bool] = (True, True)
) -> np.ndarray:
    """Uniform steps, the via knots, and END_REFINEMENT nodes towards each end at rest
    (`rest`: start, end) at halving distances from it (a jerk-limited start or stop happens
    within a small part of a uniform step; a moving end needs none)."""
    step = path.length / grid_points
    uniform = np.linspace(0.0, path.length, grid_points + 1)
    near = np.min(np.abs(uniform[:, None] - path.knots[None, :]), axis=1) < 1e-3 * step
    ends = step * 0.5 ** np.arange(1, END_REFINEMENT + 1)
    refined = np.concatenate(
        [ends[: len(ends) * rest[0]], (path.length - ends)[: len(ends) * rest[1]]]
    )
    return np.unique(np.concatenate([uniform[~near], path.knots, refined]))


@dataclass(frozen=True)
class _Terms:
    """The path's derivatives on grid s (g,): at the nodes, d1 = q', d2 = q'' (g, n)
    (continuous: the spline is C²); per step (g − 1,) at its start and end by the step's own
    spline piece, e1, e2, e3 = q', q'', q''' (2, g − 1, n); m1, m2 = q', q'' at the steps'
    midpoints (g − 1, n)."""

    s: np.ndarray
    d1: np.ndarray
    d2: np.ndarray
    e1: np.ndarray
    e2: np.ndarray
    e3: np.ndarray
    m1: np.ndarray
    m2: np.ndarray

    @property
    def delta(self) -> np.ndarray:
        return np.diff(self.s)


def path_terms(path: ChordPath, s: np.ndarray) -> _Terms:
    """`_Terms` of the path on grid s."""
    from trajc.piecewise import derivative, horner

    curve = path.curve
    piece = step_pieces(path, s[:-1])
    local = np.stack([s[:-1] - curve.breaks[piece], s[1:] - curve.breaks[piece]])
    e = [
        np.stack([horner(derivative(curve.coeffs, k)[piece], tau) for tau in local])
        for k in (1, 2, 3)
    ]
    mid = (s[:-1] + s[1:]) / 2
    return _Terms(
        s,
        curve.sample(s, 1),
        curve.sample(s, 2),
        e[0],
        e[1],
        e[2],
        curve.sample(mid, 1),
        curve.sample(mid, 2),
    )


def step_durations(s: np.ndarray, x: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Each step's duration: that of the cubic in time s(t) (constant path jerk) from ṡ_i, s̈_i
    that covers Δs_i and arrives with s̈_{i+1}, 12Δs = 6h(ṡ_i + ṡ_{i+1}) − h²(s̈_{i+1} − s̈_i)
    (its smaller root, cancellation-free; the lowered quintic then has no degree-5 term
    along a line). It is √(6Δs/|s̈|) on a step from or to rest where b = 3/2·|s̈|·Δs. Where
    no such cubic exists, the model's ∫ ds/√b with b quadratic in s (Gauss–Legendre)."""
    delta = np.diff(s)
    speed = np.sqrt(np.maximum(x, 0.0))
    total, rise = speed[:-1] + speed[1:], u[1:] - u[:-1]
    disc = 36 * total**2 - 48 * rise * delta
    k = rise / delta
    nodes, weights = _GAUSS
    sigma = (nodes[None, :] + 1) / 2 * delta[:, None]
    b = x[:-1, None] + 2 * u[:-1, None] * sigma + k[:, None] * sigma**2
    with np.errstate(divide="ignore", invalid="ignore"):
        model = (weights[None, :] / np.sqrt(np.maximum(b, 0.0))).sum(axis=1) * delta / 2
        cubic = 24 * delta / (6 * total + np.sqrt(np.maximum(disc, 0.0)))
    h = np.where((disc >= 0) & (total > 0), cubic, model)
    return np.where(np.isfinite(h) & (h > 0), h, np.inf)


def lower(path: ChordPath, profile: JerkProfile, t0: float) -> Piecewise:
    """Quintic pieces in time through the path's position, velocity q'·ṡ and acceleration
    q''·ṡ² + q'·s̈ at the profile's nodes; absolute time from t0."""
    q, d1, d2 = (path.curve.sample(profile.s, k) for k in range(3))
    speed = np.sqrt(profile.x)[:, None]
    qd, qdd = d1 * speed, d2 * profile.x[:, None] + d1 * profile.u[:, None]
    h = np.diff(profile.t)[:, None]
    coeffs = quintic_coefficients(q[:-1], q[1:], h, qd[:-1], qd[1:], qdd[:-1], qdd[1:])
    return Piecewise(profile.t + t0, coeffs)


@dataclass(frozen=True)
class Bounds:
    """Per node (g, n): joint velocity, acceleration and jerk limits (inf: none), and the
    torque model on the same grid (None: no torque limits)."""

    velocity: np.ndarray
    acceleration: np.ndarray
    jerk: np.ndarray
    effort: Effort | None = None


def solve(
    path: ChordPath,
    bounds: Bounds,
    names: tuple[str, ...],
    s: np.ndarray,
    start: np.ndarray,
    speeds: tuple[float, float] = (0.0, 0.0),
) -> JerkProfile:
    """The jerk-limited timing on grid s from path speed speeds[0] to speeds[1] (s̈ = 0 at
    both ends), by sequential linear programmes linearised first at x = ṡ² `start` (g,)
    (a faster timing, e.g. the velocity/acceleration optimum on s)."""
    terms = path_terms(path, s)
    x_ends = (speeds[0] ** 2, speeds[1] ** 2)
    rest = (x_ends[0] == 0.0, x_ends[1] == 0.0)
    floor = 1e-12 * max(float(np.max(start)), 1e-12)
    at = _Anchor(np.maximum(start, floor), np.zeros(len(s)), np.zeros(len(s) - 1))
    current: tuple[np.ndarray, np.ndarray] | None = None
    duration = math.inf
    for _ in range(ITERATIONS):
        trust = None if current is None else at.x * (1 + TRUST) + floor
        try:
            current = _programme(terms, bounds, at, trust, x_ends, rest)
        except ToppInfeasible:
            if current is None:
                raise
            break  # a later linearisation the solver cannot meet: keep the last answer
        h = step_durations(s, *current)
        new = float(h.sum())
        # the step durations the dynamics were linearised with: settled, or go on
        settled = np.max(np.abs(h - at.h) / h) <= SETTLED
        changed, duration = abs(duration - new), new
        at = _Anchor(np.maximum(current[0], floor), current[1], np.where(np.isfinite(h), h, 0.0))
        if changed <= TOLERANCE * new and settled:
            break
    assert current is not None
    x, u = current
    h = step_durations(s, x, u)
    if not np.all(np.isfinite(h)):
        raise ToppInfeasible(float(s[0]), 0, "no jerk-limited timing leaves the path's ends")
    t = np.concatenate([[0.0], np.cumsum(h)])
    return JerkProfile(s, x, u, t, _labels(terms, bounds, x, u, h, names))


@dataclass(frozen=True)
class _Anchor:
    """Where a programme is linearised: x = ṡ², u = s̈ at the nodes (g,), step durations h
    (g − 1,) (u, h zero at the first, which drops the terms they carry)."""

    x: np.ndarray
    u: np.ndarray
    h: np.ndarray


def _programme(terms: _Terms, bounds: Bounds, at: _Anchor, trust, x_ends, rest):
    """One linear programme, linearised at `at`: the fastest (b, a) by the duration's
    tangent there, b ≤ `trust` (None: no trust region)."""
    from scipy.optimize import linprog

    g = len(terms.s)
    rows = _Rows(2 * g)
    _dynamics(rows, terms, at, rest)
    _node_rows(rows, terms, bounds)
    _midpoint_rows(rows, terms, bounds, rest)
    _jerk_rows(rows, terms, bounds, at, rest)
    upper = _velocity_cap(terms, bounds)
    if trust is not None:
        upper = np.minimum(upper, trust)
    lo_b, hi_b = np.zeros(g), upper
    lo_a, hi_a = np.full(g, -np.inf), np.full(g, np.inf)
    lo_b[0] = hi_b[0] = x_ends[0]
    lo_b[-1] = hi_b[-1] = x_ends[1]
    lo_a[0] = hi_a[0] = lo_a[-1] = hi_a[-1] = 0.0
    if rest[0]:
        hi_a[1] = min(hi_a[1], _rest_cap(terms, bounds, 0))
    if rest[1]:
        lo_a[-2] = max(lo_a[-2], -_rest_cap(terms, bounds, -1))
    cost = np.concatenate([_duration_gradient(terms.delta, at.x), np.zeros(g)])
    a_ub, b_ub, a_eq, b_eq = rows.matrices()
    result = linprog(
        cost,
        A_ub=a_ub,
        b_ub=b_ub,
        A_eq=a_eq,
        b_eq=b_eq,
        bounds=np.stack([np.concatenate([lo_b, lo_a]), np.concatenate([hi_b, hi_a])], axis=1),
        method="highs",
    )
    if result.status != 0:
        raise ToppInfeasible(
            float(terms.s[0]), 0, f"the jerk-limited programme failed: {result.message}"
        )
    z = np.asarray(result.x, dtype=np.float64)
    return np.maximum(z[:g], 0.0), z[g:]


class _Rows:
    """Sparse rows over the variables (b (g,), a (g,)): inequalities ≤ and equalities."""

    def __init__(self, width: int) -> None:
        self.width = width
        self.ub: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = []
        self.eq: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = []

    def add(self, columns, values, rhs, equal: bool = False) -> None:
        """Rows r: Σ_k values[k][r]·z[columns[k][r]] ≤ rhs[r] (or =); columns, values: lists
        of (r,) arrays (broadcast)."""
        rhs = np.atleast_1d(np.asarray(rhs, dtype=np.float64)).ravel()
        cols = np.stack([np.broadcast_to(c, rhs.shape) for c in columns], axis=1)
        vals = np.stack([np.broadcast_to(v, rhs.shape) for v in values], axis=1)
        keep = np.isfinite(rhs)
        block = (cols[keep], vals[keep], rhs[keep], np.arange(int(keep.sum())))
        (self.eq if equal else self.ub).append(block)

    def matrices(self):
        """(A_ub, b_ub, A_eq, b_eq) as CSR matrices and vectors (duplicate entries add)."""
        from scipy.sparse import csr_matrix

        out: list = []
        for blocks in (self.ub, self.eq):
            rows, cols, vals, rhs, offset = [], [], [], [], 0
            for c, v, r, index in blocks:
                rows.append(np.repeat(index + offset, c.shape[1]))
                cols.append(c.ravel())
                vals.append(v.ravel())
                rhs.append(r)
                offset += len(r)
            shape = (offset, self.width)
            if not blocks:
                out += [None, None]
                continue
            triplets = (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols)))
            out += [csr_matrix(triplets, shape=shape), np.concatenate(rhs)]
        return out


def _dynamics(rows: _Rows, terms: _Terms, at: _Anchor, rest) -> None:
    """The node states of a cubic in time s(t) per step (constant path jerk, so the lowered
    quintics carry no spurious jerk): b_{i+1} − b_i = (a_i + a_{i+1})·Δs_i + (a_{i+1}² − a_i²)·
    h_i²/12, its last term linearised as (a_{i+1} − a_i)·(ā_i + ā_{i+1})·h̄_i²/12 at the anchor
    (exact once the sequence settles); on a first or last step at rest, the cubic-from-rest
    law b = 3/2·|a|·Δs at its inner node (the same relation, exactly)."""
    g, delta = len(terms.s), terms.delta
    i = np.arange(g - 1)
    bend = (at.u[:-1] + at.u[1:]) * at.h**2 / 12
    wa, wb = -delta + bend, -delta - bend  # coefficients of a_i and a_{i+1}
    if rest[0]:
        wa[0], wb[0] = 0.0, -1.5 * delta[0]
    if rest[1]:
        wa[-1], wb[-1] = -1.5 * delta[-1], 0.0
    cols = [i + 1, i, g + i, g + i + 1]
    rows.add(cols, [1.0, -1.0, wa, wb], np.zeros(g - 1), equal=True)


def _node_rows(rows: _Rows, terms: _Terms, bounds: Bounds) -> None:
    """|q''·b + q'·a| ≤ A and the torque rows at every node (scaled by their limits)."""
    g, n = terms.d1.shape
    node = np.repeat(np.arange(g), n)
    for sign in (1.0, -1.0):
        lim = bounds.acceleration.ravel()
        scale = 1 / lim
        rows.add(
            [node, g + node],
            [sign * terms.d2.ravel() * scale, sign * terms.d1.ravel() * scale],
            np.where(np.isfinite(lim), 1.0, np.inf),
        )
        if bounds.effort is not None:
            e = bounds.effort
            limit = np.broadcast_to(e.limit, (g, n)).ravel()
            rhs = (limit - sign * e.static.ravel()) / limit
            rows.add(
                [node, g + node],
                [sign * e.velocity.ravel() / limit, sign * e.inertia.ravel() / limit],
                rhs,
            )


def _midpoint_rows(rows: _Rows, terms: _Terms, bounds: Bounds, rest) -> None:
    """Velocity and acceleration at the midpoint of every step (but the cubic-from-rest ones),
    where the path bends away from its nodes: there b = b_i + Δs·(3a_i + a_{i+1})/4 and
    s̈ = (a_i + a_{i+1})/2 (s̈ linear in s), under the tighter of the two nodes' limits."""
    g, n = terms.d1.shape
    steps = _general_steps(g, rest)
    delta = terms.delta[steps][:, None]
    i = np.repeat(steps, n)
    velocity = np.minimum(bounds.velocity[steps], bounds.velocity[steps + 1])
    with np.errstate(divide="ignore"):
        cap = np.min(velocity**2 / terms.m1[steps] ** 2, axis=1)
    rows.add(
        [steps, g + steps, g + steps + 1],
        [np.ones(len(steps)), 0.75 * delta[:, 0], 0.25 * delta[:, 0]],
        np.where(np.isnan(cap), np.inf, cap),
    )
    lim = np.minimum(bounds.acceleration[steps], bounds.acceleration[steps + 1])
    d1, d2 = terms.m1[steps] / lim, terms.m2[steps] / lim
    for sign in (1.0, -1.0):
        rows.add(
            [i, g + i, g + i + 1],
            [
                (sign * d2).ravel(),
                (sign * (d2 * 0.75 * delta + d1 / 2)).ravel(),
                (sign * (d2 * 0.25 * delta + d1 / 2)).ravel(),
            ],
            np.where(np.isfinite(lim), 1.0, np.inf).ravel(),
        )


def _general_steps(g: int, rest) -> np.ndarray:
    """The steps of a g-node grid that follow the general law (b quadratic in s): all but a
    first or last step at rest."""
    steps = np.arange(g - 1)
    return steps[int(rest[0]) : len(steps) - int(rest[1])]


def _jerk_rows(rows: _Rows, terms: _Terms, bounds: Bounds, at: _Anchor, rest) -> None:
    """On every step i (but the cubic-from-rest ones), the mean jerk: |Δq̈_i| ≤ J·h_i with
    q̈ = q''·b + q'·a at the nodes (linear) and the step's duration (`step_durations`)
    h_i = 2Δs_i/(√b_i + √b_{i+1}) + h_i²·(a_{i+1} − a_i)/(6(√b_i + √b_{i+1})): its first
    term, convex in b, replaced by its tangent at the anchor (below it: conservative), the
    second linearised there. The mean is the jerk of a jerk arc exactly (constant jerk:
    Δq̈ = J·h); the emitted pieces' peaks are checked (`trajc.optimal`)."""
    g, n = terms.d1.shape
    steps = _general_steps(g, rest)
    anchor = at.x
    root = np.sqrt(anchor)
    total = root[steps] + root[steps + 1]
    # h(b)/h̄ ≥ 1 − Σ_e (b_e − b̄_e)/(2·R̄·√b̄_e), R̄ = √b̄_i + √b̄_{i+1}
    slope = [-1 / (2 * total * root[steps + e]) for e in (0, 1)]
    free = 1 - sum(s * anchor[steps + e] for e, s in enumerate(slope))
    lim = np.minimum(bounds.jerk[steps], bounds.jerk[steps + 1])  # (k, n)
    scale = total[:, None] / (2 * terms.delta[steps][:, None] * lim)  # 1/(J·h̄)
    rise = np.repeat(at.h[steps] ** 2 / (12 * terms.delta[steps]), n)  # per unit a_{i+1} − a_i
    i = np.repeat(steps, n)
    d1, d2 = terms.d1, terms.d2
    for sign in (1.0, -1.0):
        w = sign * scale
        rows.add(
            [i, i + 1, g + i, g + i + 1],
            [
                (-w * d2[steps]).ravel() - np.repeat(slope[0], n),
                (w * d2[steps + 1]).ravel() - np.repeat(slope[1], n),
                (-w * d1[steps]).ravel() + rise,
                (w * d1[steps + 1]).ravel() - rise,
            ],
            np.where(np.isfinite(lim), np.repeat(free, n).reshape(lim.shape), np.inf).ravel(),
        )


def _rest_cap(terms: _Terms, bounds: Bounds, end: int) -> float:
    """The largest |s̈| at the inner node of a first (end 0) or last (−1) step at rest for
    which the cubic-from-rest law keeps the jerk: on it √b = √(3/2·|a|·Δs), s⃛ = |a|^(3/2)/
    √(6Δs), and |q⃛| ≤ |a|^(3/2)·(|q'''|·(3Δs/2)^(3/2) + 3|q''|·√(3Δs/2) + |q'|/√(6Δs))."""
    step = 0 if end == 0 else len(terms.delta) - 1
    delta = terms.delta[step]
    c = np.zeros(terms.d1.shape[1])
    for side in (0, 1):
        c = np.maximum(
            c,
            np.abs(terms.e3[side, step]) * (1.5 * delta) ** 1.5
            + 3 * np.abs(terms.e2[side, step]) * math.sqrt(1.5 * delta)
            + np.abs(terms.e1[side, step]) / math.sqrt(6 * delta),
        )
    lim = np.minimum(bounds.jerk[step], bounds.jerk[step + 1])
    with np.errstate(divide="ignore", over="ignore"):  # c = 0 or tiny: no cap (inf)
        caps = (lim / c) ** (2 / 3)
    return float(np.min(caps))


def _velocity_cap(terms: _Terms, bounds: Bounds) -> np.ndarray:
    """The largest b at each node that the velocity limits allow: min v²/q'²."""
    with np.errstate(divide="ignore"):
        cap = bounds.velocity**2 / terms.d1**2
    return np.min(np.where(np.isnan(cap), np.inf, cap), axis=1)


def _duration_gradient(delta: np.ndarray, x: np.ndarray) -> np.ndarray:
    """∂T/∂b of T = Σ 2Δs_i/(√b_i + √b_{i+1}) at b = x (the ends, where b may be 0, get 0:
    they are fixed)."""
    root = np.sqrt(x)
    per = -delta / (root[:-1] + root[1:]) ** 2  # ∂/∂√b of each step's term
    grad = np.zeros_like(x)
    with np.errstate(divide="ignore", invalid="ignore"):
        grad[:-1] += np.where(root[:-1] > 0, per / root[:-1], 0.0)
        grad[1:] += np.where(root[1:] > 0, per / root[1:], 0.0)
    grad[0] = grad[-1] = 0.0
    return grad


def _labels(terms: _Terms, bounds: Bounds, x, u, h, names) -> tuple[str, ...]:
    """Per step, the limit nearest to binding (velocity, acceleration or torque of a joint at
    the step's start node, or its mean jerk over the step of duration h), 'none' where none
    is within 1 %."""
    root = np.sqrt(x)[:, None]
    velocity = np.abs(terms.d1) * root / bounds.velocity
    qdd = terms.d2 * x[:, None] + terms.d1 * u[:, None]
    acceleration = np.abs(qdd) / bounds.acceleration
    jerk = np.abs(np.diff(qdd, axis=0)) / h[:, None] / bounds.jerk[:-1]
    kinds = [("velocity", velocity[:-1]), ("acceleration", acceleration[:-1]), ("jerk", jerk)]
    if bounds.effort is not None:
        e = bounds.effort
        tau = e.inertia * u[:, None] + e.velocity * x[:, None] + e.static
        kinds.append(("torque", (np.abs(tau) / e.limit)[:-1]))
    ratio = np.stack([r for _, r in kinds])  # (kinds, steps, n)
    flat = ratio.transpose(1, 0, 2).reshape(len(h), -1)
    best = np.argmax(flat, axis=1)
    n = terms.d1.shape[1]
    out = []
    for step, b in enumerate(best):
        kind, joint = kinds[b // n][0], names[b % n]
        out.append(f"{kind} {joint}" if flat[step, b] >= 0.99 else "none")
    return tuple(out)
