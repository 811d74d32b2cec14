"""Time-optimal timing along a fixed joint-space path under jerk limits as well as velocity,
acceleration and torque limits: sequential linear programmes in the path parameter, numpy
(each programme built and solved by `trajc.jerk_programme`, with scipy's HiGHS `linprog`).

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
that law stays within the limits (`jerk_programme._rest_cap`), and the grid is refined
geometrically towards both ends (`grid`), where the acceleration ramps up within a small
fraction of a step.
Moving ends (ṡ ≠ 0) start and end with s̈ = 0.

Lowering (`lower`): on each step every joint follows the quintic in time through the path's
position, velocity q'·ṡ and acceleration q̈ at both nodes over h_i; so joint position,
velocity and acceleration are continuous, equal the path's at every node (way-points are
nodes), and are zero-acceleration at the ends. Between nodes the quintic stays within
interpolation error of q(s(t)) (a few milliseconds per step; along a straight line it is
q(s(t)) exactly, since s(t) is cubic and q(s) linear).

What is guaranteed: nothing here promises the limits between nodes, nor at them. The caller,
`trajc.optimal.verified_jerk_profile`, lowers each answer and checks the emitted polynomials
exactly (their extremes, `trajc.extremes`) and torque on dense samples, tightens
the limits of the steps that exceed and solves again, and removes what is left by a uniform
stretch of time (velocity, acceleration, jerk scale by 1/k, 1/k², 1/k³); so what is emitted
keeps every kinematic limit exactly, and torque as densely as `optimal` samples it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from trajc.jerk_programme import Anchor, Bounds, Terms, path_terms, programme
from trajc.piecewise import Piecewise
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
    at = Anchor(np.maximum(start, floor), np.zeros(len(s)), np.zeros(len(s) - 1))
    current: tuple[np.ndarray, np.ndarray] | None = None
    duration = math.inf
    for _ in range(ITERATIONS):
        trust = None if current is None else at.x * (1 + TRUST) + floor
        try:
            current = programme(terms, bounds, at, trust, x_ends, rest)
        except ToppInfeasible:
            if current is None:
                raise
            break  # a later linearisation the solver cannot meet: keep the last answer
        h = step_durations(s, *current)
        new = float(h.sum())
        # the step durations the dynamics were linearised with: settled, or go on
        settled = np.max(np.abs(h - at.h) / h) <= SETTLED
        changed, duration = abs(duration - new), new
        at = Anchor(np.maximum(current[0], floor), current[1], np.where(np.isfinite(h), h, 0.0))
        if changed <= TOLERANCE * new and settled:
            break
    assert current is not None
    x, u = current
    h = step_durations(s, x, u)
    if not np.all(np.isfinite(h)):
        raise ToppInfeasible(float(s[0]), 0, "no jerk-limited timing leaves the path's ends")
    t = np.concatenate([[0.0], np.cumsum(h)])
    return JerkProfile(s, x, u, t, _labels(terms, bounds, x, u, h, names))


def _labels(terms: Terms, bounds: Bounds, x, u, h, names) -> tuple[str, ...]:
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
