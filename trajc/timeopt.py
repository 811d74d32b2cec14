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
points; its answers are grid-exact, and `solve` checks the result between grid points through
the exact validator of the trajectory (see plan.time_optimal).

With u constant on each step, s(t) is quadratic in t there, so q(s(t)) is a polynomial of
degree 6 per step: the trajectory stays piecewise polynomial and is validated exactly.
"""

from __future__ import annotations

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


def chord_path(points: np.ndarray) -> ChordPath:
    """The C² spline through points (k+1, n) in chord length, end slopes along the first and
    last chords (unit speed there), so a two-point path is the straight line."""
    chords = np.linalg.norm(np.diff(points, axis=0), axis=1)
    if np.any(chords <= 0):
        raise ValueError("consecutive points of a time-optimal run coincide")
    knots = np.concatenate([[0.0], np.cumsum(chords)])
    n = points.shape[1]
    velocities = np.full_like(points, np.nan)
    velocities[0] = (points[1] - points[0]) / chords[0]
    velocities[-1] = (points[-1] - points[-2]) / chords[-1]
    nan = np.full_like(points, np.nan)
    curve = lower_run(RunInput(knots, points, velocities, nan, nan.copy()))
    assert curve.n_joints == n
    return ChordPath(knots, curve)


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


def _constraints(path: ChordPath, s: np.ndarray, v: np.ndarray, a: np.ndarray):
    """Per grid point: q' and q'' (m+1, n) and the maximum-velocity curve x_max (m+1,)."""
    d1, d2 = path.curve.sample(s, 1), path.curve.sample(s, 2)
    with np.errstate(divide="ignore"):
        xv = np.where(np.abs(d1) > 1e-12, v**2 / d1**2, np.inf)
        # where q' vanishes (a singular arc) the acceleration bound limits x alone
        xa = np.where((np.abs(d1) <= 1e-12) & (np.abs(d2) > 0), a / np.abs(d2), np.inf)
    return d1, d2, np.minimum(xv, xa).min(axis=1)


def _u_bounds(
    d1: np.ndarray, d2: np.ndarray, x: float, a: np.ndarray
) -> tuple[float, float, int, int]:
    """Interval of s̈ the acceleration limits allow at path speed² x, and the joints that bind
    each end (−1: none)."""
    lo, hi, jl, jh = -math.inf, math.inf, -1, -1
    for j in range(len(a)):
        if abs(d1[j]) <= 1e-12:
            continue
        b1, b2 = (-a[j] - d2[j] * x) / d1[j], (a[j] - d2[j] * x) / d1[j]
        low, high = min(b1, b2), max(b1, b2)
        if high < hi:
            hi, jh = high, j
        if low > lo:
            lo, jl = low, j
    return lo, hi, jl, jh


def _stage_interval(d1, d2, xmax, a, delta, nxt_lo, nxt_hi) -> tuple[float, float] | None:
    """The x at a grid point from which some admissible u reaches [nxt_lo, nxt_hi] after a
    step of length delta: a 2-variable LP, solved exactly by its vertices."""
    rows, rhs = [], []
    for j in range(len(a)):  # q'u + q''x ≤ a and −(q'u + q''x) ≤ a, as [x, u] rows
        rows += [[d2[j], d1[j]], [-d2[j], -d1[j]]]
        rhs += [a[j], a[j]]
    rows += [[1.0, 0.0], [-1.0, 0.0], [1.0, 2 * delta], [-1.0, -2 * delta]]
    rhs += [xmax, 0.0, nxt_hi, -nxt_lo]
    g, h = np.array(rows), np.array(rhs)
    finite = np.isfinite(h)
    g, h = g[finite], h[finite]
    i, j = np.triu_indices(len(g), 1)
    det = g[i, 0] * g[j, 1] - g[i, 1] * g[j, 0]
    ok = np.abs(det) > 1e-14
    i, j, det = i[ok], j[ok], det[ok]
    xs = (h[i] * g[j, 1] - g[i, 1] * h[j]) / det
    us = (g[i, 0] * h[j] - h[i] * g[j, 0]) / det
    slack = g @ np.vstack([xs, us]) - h[:, None]
    feasible = np.all(slack <= 1e-9 * np.maximum(1.0, np.abs(h))[:, None], axis=0)
    if not np.any(feasible):
        return None
    return float(max(xs[feasible].min(), 0.0)), float(xs[feasible].max())


def grid(path: ChordPath, grid_points: int = GRID_POINTS) -> np.ndarray:
    """The grid a path is solved on: uniform steps and the via knots."""
    uniform = np.linspace(0.0, path.length, grid_points + 1)
    step = path.length / grid_points
    # the via knots join the grid; uniform points too close to one would make a sliver step
    near = np.min(np.abs(uniform[:, None] - path.knots[None, :]), axis=1) < 1e-3 * step
    return np.unique(np.concatenate([uniform[~near], path.knots]))


def solve(
    path: ChordPath,
    v: np.ndarray,
    a: np.ndarray,
    names: tuple[str, ...],
    grid_points: int = GRID_POINTS,
) -> Profile:
    """The fastest rest-to-rest timing of the path under joint velocity limits v and
    acceleration limits a: (n,), or (g, n) per point of `grid(path, grid_points)`."""
    s = grid(path, grid_points)
    v = np.broadcast_to(v, (len(s), len(names)))
    a = np.broadcast_to(a, (len(s), len(names)))
    d1, d2, xmax = _constraints(path, s, v, a)
    m = len(s) - 1
    delta = np.diff(s)
    lo, hi = np.zeros(m + 1), np.zeros(m + 1)
    for i in range(m - 1, -1, -1):  # backward: from where can the end be reached at rest
        interval = _stage_interval(d1[i], d2[i], xmax[i], a[i], delta[i], lo[i + 1], hi[i + 1])
        if interval is None:
            j = int(
                np.argmin(
                    np.where(np.abs(d1[i]) > 0, v[i] ** 2 / np.maximum(d1[i] ** 2, 1e-300), np.inf)
                )
            )
            raise ToppInfeasible(
                float(s[i]), j, f"no path speed satisfies the limits at s={s[i]:.6g}"
            )
        lo[i], hi[i] = interval
    # forward: accelerate as hard as the limits and the reachable set allow
    s_out, x_out, u_out, labels = [s[0]], [0.0], [], []
    x = 0.0
    for i in range(m):
        u_lo, u_hi, _, j_hi = _u_bounds(d1[i], d2[i], x, a[i])
        cap = (hi[i + 1] - x) / (2 * delta[i])
        if u_hi <= cap:
            u, label = u_hi, f"acceleration {names[j_hi]}" if j_hi >= 0 else "none"
        else:
            # the forward line meets the boundary inside the step: split there, exactly
            slope = (hi[i + 1] - hi[i]) / delta[i]
            denom = 2 * u_hi - slope
            sigma = (hi[i] - x) / denom if denom > 0 else -1.0
            if 1e-6 * delta[i] < sigma < delta[i] * (1 - 1e-6) and math.isfinite(u_hi):
                x_mid = x + 2 * u_hi * sigma
                s_out.append(s[i] + sigma)
                x_out.append(x_mid)
                u_out.append(u_hi)
                labels.append(f"acceleration {names[j_hi]}")
                x, rest = x_mid, delta[i] - sigma
                u = (hi[i + 1] - x) / (2 * rest)
            else:
                # or it runs on (at most along the maximum-velocity curve) and brakes as hard
                # as the limits allow onto the boundary: split where the braking starts
                u1 = min(u_hi, max(0.0, (xmax[i + 1] - x) / (2 * delta[i])))
                u2 = u_lo
                sigma = -1.0
                if math.isfinite(u2) and u1 > u2:
                    sigma = (hi[i + 1] - x - 2 * u2 * delta[i]) / (2 * (u1 - u2))
                if 1e-6 * delta[i] < sigma < delta[i] * (1 - 1e-6):
                    x_mid = x + 2 * u1 * sigma
                    s_out.append(s[i] + sigma)
                    x_out.append(x_mid)
                    u_out.append(u1)
                    labels.append(
                        "velocity (maximum-velocity curve)"
                        if u1 < u_hi
                        else f"acceleration {names[j_hi]}"
                    )
                    x = x_mid
                    u = (hi[i + 1] - x) / (2 * (delta[i] - sigma))
                else:
                    u = cap
            label = _boundary_label(u, d1[i], d2[i], x, a[i], xmax[i + 1], hi[i + 1], names)
        u = max(u, u_lo) if math.isfinite(u_lo) else u
        x_next = max(x + 2 * u * (s[i + 1] - s_out[-1]), 0.0)
        s_out.append(s[i + 1])
        x_out.append(x_next)
        u_out.append(u)
        labels.append(label)
        x = x_next
    s_arr, x_arr, u_arr = np.array(s_out), np.array(x_out), np.array(u_out)
    x_arr[-1] = 0.0  # rest at the end: the last step lands within rounding of it
    steps = np.diff(s_arr)
    # s̈ of each step from its end speeds, so that ṡ(t) is continuous between steps and the
    # last step really ends at rest (its u was chosen for the unrounded end)
    u_arr = np.diff(x_arr) / (2 * steps)
    speeds = np.sqrt(x_arr)
    dt = 2 * steps / np.maximum(speeds[:-1] + speeds[1:], 1e-300)
    return Profile(s_arr, x_arr, u_arr, np.concatenate([[0.0], np.cumsum(dt)]), tuple(labels))


def _boundary_label(u, d1, d2, x, a, xmax_next, hi_next, names) -> str:
    if hi_next >= xmax_next * (1 - 1e-9):
        return "velocity (maximum-velocity curve)"
    lo, _, j_lo, _ = _u_bounds(d1, d2, x, a)
    if j_lo >= 0 and abs(u - lo) <= 1e-9 * max(1.0, abs(lo)):
        return f"deceleration {names[j_lo]}"
    return "deceleration (reachable set)"


def lower(path: ChordPath, profile: Profile, t0: float) -> Piecewise:
    """q(s(t)) as degree-6 pieces per step, absolute time from t0."""
    s0, speeds, u = profile.s[:-1], np.sqrt(profile.x[:-1]), profile.u
    piece = np.clip(
        np.searchsorted(path.curve.breaks, s0 + 1e-12 * path.length, side="right") - 1,
        0,
        len(path.curve.breaks) - 2,
    )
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
