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
quadratic's bow taken off (`reachability._steps`), the velocity bound holds with the bow of
v²/q'² below its chord (`reachability._velocity_bound`), and a switching-point split whose
two parts would leave a limit is undone (`_kept_splits`). `trajc.optimal` still checks the
result between grid points (`peaks`, and torque samples) and tightens or stretches what
rounding or torque leaves.

With u constant on each step, s(t) is quadratic in t there, so q(s(t)) is a polynomial of
degree 6 per step: the trajectory stays piecewise polynomial and is validated exactly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from trajc.piecewise import Piecewise
from trajc.reachability import (
    Effort,
    Rows,
    _Stages,
    _u_bounds,
    constraints,
    step_pieces,
)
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
    pieces: ClassVar[str] = "degree-6 pieces"  # what `lower` makes of it

    @property
    def duration(self) -> float:
        return float(self.t[-1])

    def time_at(self, s: np.ndarray) -> np.ndarray:
        """Times (from 0) at which the profile passes path positions s (grid points)."""
        return np.interp(s, self.s, self.t)

    def stretched(self, factor: float) -> Profile:
        """The same path at 1/factor of the speed: times × factor, ṡ / factor, s̈ / factor²."""
        return Profile(self.s, self.x / factor**2, self.u / factor**2, self.t * factor, self.active)

    def lower(self, path: ChordPath, t0: float) -> Piecewise:
        return lower(path, self, t0)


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
    stages = _Stages(rows, np.diff(s))
    x_start, x_end = speeds[0] ** 2, speeds[1] ** 2
    lo, hi = _backward(rows, stages, s, speeds, names)
    if not lo[0] * (1 - 1e-9) <= x_start <= hi[0] * (1 + 1e-9) + 1e-15:
        raise ToppInfeasible(
            float(s[0]),
            0,
            f"starting at path speed ṡ = {speeds[0]:.6g}, the end cannot be reached within the "
            f"limits (the start speed must lie in {math.sqrt(lo[0]):.6g}–{math.sqrt(hi[0]):.6g})",
        )
    s_out, x_out, labels, boundary = _forward(stages, s, rows.xmax, hi, x_start)
    s_arr, x_arr = np.array(s_out), np.array(x_out)
    x_arr[-1] = x_end  # the end speed: the last step lands within rounding of it
    named = _labels(labels, boundary, rows, stages, np.array(hi), names)
    keep, label_of = _kept_splits(path, s, s_arr, x_arr, _step_accelerations(s_arr, x_arr), v, a)
    if keep is not None:
        s_arr, x_arr = s_arr[keep], x_arr[keep]
        named = tuple(named[k] for k in label_of)
    steps, u_arr = np.diff(s_arr), _step_accelerations(s_arr, x_arr)
    root = np.sqrt(x_arr)
    dt = 2 * steps / np.maximum(root[:-1] + root[1:], 1e-300)
    return Profile(s_arr, x_arr, u_arr, np.concatenate([[0.0], np.cumsum(dt)]), named)


def _backward(
    rows: Rows, stages: _Stages, s: np.ndarray, speeds: tuple[float, float], names
) -> tuple[list[float], list[float]]:
    """The backward pass: at every grid point the interval [lo, hi] of x = ṡ² from which the
    end (at speeds[1]) can still be reached within the limits (Python floats, see _Stages)."""
    m = len(s) - 1
    x_end = speeds[1] ** 2
    lo, hi = [0.0] * (m + 1), [0.0] * (m + 1)
    u_lo, u_hi, _, _ = _u_bounds(rows, m, x_end)  # the end speed: some s̈ must be admissible
    if u_lo > u_hi + 1e-9 * max(1.0, abs(u_hi)) or rows.xmax[m] < x_end * (1 - 1e-12):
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
    return lo, hi


def _forward(stages: _Stages, s: np.ndarray, xmax: np.ndarray, hi: list[float], x: float):
    """The forward pass from x = ṡ² at the start: accelerate as hard as the limits and the
    reachable set (upper ends `hi`) allow, splitting a step where the profile meets the
    set's boundary inside it. Returns the path positions and x of the profile's points,
    each step's label code (a row r ≥ 0 pushing, _NONE, _ON_MVC, or _BOUNDARY for a step
    onto the boundary, named later from `boundary`: grid step, s̈, x there)."""
    boundary: tuple[list, list, list] = ([], [], [])  # grid step, s̈, x there
    onto_step, onto_u, onto_x = (c.append for c in boundary)
    grid_s, steps, top = s.tolist(), np.diff(s).tolist(), xmax.tolist()
    s_out, x_out, labels = [grid_s[0]], [x], []
    u_bounds, lower, upper, span = stages.u_bounds, stages._lower, stages._upper, stages._span
    for i in range(len(steps)):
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
        else:  # the forward line meets the boundary inside the step
            split = _onto_boundary(x, u_lo, u_hi, step, hi[i], nxt, top[i + 1])
            if split is not None:
                sigma, x, split_label = split
                s_out.append(grid_s[i] + sigma)
                x_out.append(x)
                labels.append(pushing if split_label is None else split_label)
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
    return s_out, x_out, labels, boundary


def _onto_boundary(
    x: float, u_lo: float, u_hi: float, step: float, here: float, nxt: float, top: float
) -> tuple[float, float, int | None] | None:
    """Where a forward step from x (s̈ within [u_lo, u_hi]) that would overshoot the
    reachable set (upper ends `here`, `nxt` at the step's ends; `top` the maximum-velocity
    curve at its end) splits: (σ into the step, x there, the label of the part before the
    split: None for the row pushing, _ON_MVC along the maximum-velocity curve), or None
    where it is not split (it brakes onto the boundary over the whole step)."""
    # the forward line meets the boundary inside the step: split there, exactly
    slope = (nxt - here) / step
    denom = 2 * u_hi - slope
    sigma = (here - x) / denom if denom > 0 else -1.0
    inside = 1e-6 * step < sigma < step * (1 - 1e-6) and math.isfinite(u_hi)
    if inside:  # the boundary is not linear between grid points: the braking onto
        # it after the split must itself be admissible, or the step is not split
        after = (nxt - x - 2 * u_hi * sigma) / (2 * (step - sigma))
        inside = not math.isfinite(u_lo) or after >= u_lo
    if inside:
        return sigma, x + 2 * u_hi * sigma, None
    # or it runs on (at most along the maximum-velocity curve) and brakes as hard as the
    # limits allow onto the boundary: split where the braking starts
    u1 = min(u_hi, max(0.0, (top - x) / (2 * step)))
    sigma = -1.0
    if math.isfinite(u_lo) and u1 > u_lo:
        sigma = (nxt - x - 2 * u_lo * step) / (2 * (u1 - u_lo))
    if 1e-6 * step < sigma < step * (1 - 1e-6):
        return sigma, x + 2 * u1 * sigma, (_ON_MVC if u1 < u_hi else None)
    return None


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
    piece = step_pieces(path, s0)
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


def lower(path: ChordPath, profile: Profile, t0: float) -> Piecewise:
    """q(s(t)) as degree-6 pieces per step, absolute time from t0."""
    s0, speeds, u = profile.s[:-1], np.sqrt(profile.x[:-1]), profile.u
    piece = step_pieces(path, s0)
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
