"""One linear programme of `trajc.timeopt_jerk`'s sequence, built and solved: the path's
terms on the grid (`Terms`), the caller's limits there (`Bounds`), where the programme is
linearised (`Anchor`), and its rows over the unknowns (b = ṡ², a = s̈ at the nodes): the
dynamics of a step whose s(t) is a cubic in time, joint acceleration and torque at the
nodes, velocity and acceleration at the steps' midpoints, each step's mean jerk; the
velocity cap and the rest-end s̈ caps as bounds, and the duration's tangent as the cost.
scipy's HiGHS `linprog` solves it (imported only here). The derivation is in
`trajc.timeopt_jerk`'s docstring.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from trajc.reachability import Effort, step_pieces
from trajc.timeopt import ChordPath, ToppInfeasible


@dataclass(frozen=True)
class Terms:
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


def path_terms(path: ChordPath, s: np.ndarray) -> Terms:
    """`Terms` of the path on grid s."""
    from trajc.piecewise import derivative, horner

    curve = path.curve
    piece = step_pieces(path, s[:-1])
    local = np.stack([s[:-1] - curve.breaks[piece], s[1:] - curve.breaks[piece]])
    e = [
        np.stack([horner(derivative(curve.coeffs, k)[piece], tau) for tau in local])
        for k in (1, 2, 3)
    ]
    mid = (s[:-1] + s[1:]) / 2
    return Terms(
        s,
        curve.sample(s, 1),
        curve.sample(s, 2),
        e[0],
        e[1],
        e[2],
        curve.sample(mid, 1),
        curve.sample(mid, 2),
    )


@dataclass(frozen=True)
class Bounds:
    """Per node (g, n): joint velocity, acceleration and jerk limits (inf: none), and the
    torque model on the same grid (None: no torque limits)."""

    velocity: np.ndarray
    acceleration: np.ndarray
    jerk: np.ndarray
    effort: Effort | None = None


@dataclass(frozen=True)
class Anchor:
    """Where a programme is linearised: x = ṡ², u = s̈ at the nodes (g,), step durations h
    (g − 1,) (u, h zero at the first, which drops the terms they carry)."""

    x: np.ndarray
    u: np.ndarray
    h: np.ndarray


def programme(terms: Terms, bounds: Bounds, at: Anchor, trust, x_ends, rest):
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


def _dynamics(rows: _Rows, terms: Terms, at: Anchor, rest) -> None:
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


def _node_rows(rows: _Rows, terms: Terms, bounds: Bounds) -> None:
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


def _midpoint_rows(rows: _Rows, terms: Terms, bounds: Bounds, rest) -> None:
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


def _jerk_rows(rows: _Rows, terms: Terms, bounds: Bounds, at: Anchor, rest) -> None:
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


def _rest_cap(terms: Terms, bounds: Bounds, end: int) -> float:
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


def _velocity_cap(terms: Terms, bounds: Bounds) -> np.ndarray:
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
