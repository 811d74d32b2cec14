"""Cubic spline through any number of via points, continuous in velocity and acceleration,
with clamped end velocities (notes, "Cubic Splines"; the n-segment case Craig refers to).

Each segment is the Hermite cubic of `cubic.coefficients`; the knot velocities v_i solve the
tridiagonal system that makes the acceleration continuous at every interior knot:

    h_i·v_{i−1} + 2(h_{i−1} + h_i)·v_i + h_{i−1}·v_{i+1}
        = 3·(h_i·(q_i − q_{i−1})/h_{i−1} + h_{i−1}·(q_{i+1} − q_i)/h_i),   h_i = t_{i+1} − t_i.
"""

from __future__ import annotations

import numpy as np

from trajc.piecewise import Piecewise
from trajc.schemes.cubic import coefficients
from trajc.schemes.run import RunInput


def knot_velocities(
    times: np.ndarray, positions: np.ndarray, v_start: np.ndarray, v_end: np.ndarray
) -> np.ndarray:
    """Velocities (n, n_joints) at the knots of the C² clamped spline."""
    n = len(times)
    velocities = np.empty_like(positions)
    velocities[0], velocities[-1] = v_start, v_end
    if n == 2:
        return velocities
    h = np.diff(times)
    slopes = np.diff(positions, axis=0) / h[:, None]
    lower, upper = h[1:], h[:-1]  # coefficients of v_{i−1} and v_{i+1}
    diag = 2 * (h[:-1] + h[1:])
    rhs = 3 * (h[1:, None] * slopes[:-1] + h[:-1, None] * slopes[1:])
    rhs[0] -= lower[0] * v_start
    rhs[-1] -= upper[-1] * v_end
    velocities[1:-1] = _thomas(lower, diag, upper, rhs)
    return velocities


def _thomas(lower: np.ndarray, diag: np.ndarray, upper: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Solve a diagonally dominant tridiagonal system; rhs (m, k). lower[0], upper[-1] unused."""
    m = len(diag)
    c = np.zeros(m)
    d = np.zeros_like(rhs)
    c[0], d[0] = upper[0] / diag[0], rhs[0] / diag[0]
    for i in range(1, m):
        denom = diag[i] - lower[i] * c[i - 1]
        c[i] = upper[i] / denom
        d[i] = (rhs[i] - lower[i] * d[i - 1]) / denom
    x = np.empty_like(rhs)
    x[-1] = d[-1]
    for i in range(m - 2, -1, -1):
        x[i] = d[i] - c[i] * x[i + 1]
    return x


def lower_run(run: RunInput) -> Piecewise:
    """The spline through every point of the run; end velocities from the run's boundary,
    end accelerations too where they are imposed (`end_accelerations`)."""
    v_start = np.nan_to_num(run.velocities[0], nan=0.0)
    v_end = np.nan_to_num(run.velocities[-1], nan=0.0)
    imposed = end_accelerations(run)
    times, positions = run.times, run.positions
    if np.any(np.isfinite(imposed)):
        times, positions = with_end_accelerations(times, positions, v_start, v_end, imposed)
    return clamped(times, positions, v_start, v_end)


def clamped(
    times: np.ndarray, positions: np.ndarray, v_start: np.ndarray, v_end: np.ndarray
) -> Piecewise:
    """The C² cubic spline through the knots with the given end velocities."""
    v = knot_velocities(times, positions, v_start, v_end)
    coeffs = [
        coefficients(positions[i], positions[i + 1], d, v[i], v[i + 1])
        for i, d in enumerate(np.diff(times))
    ]
    return Piecewise(times, np.stack(coeffs))


def end_accelerations(run: RunInput) -> np.ndarray:
    """(2, n_joints) the accelerations the run must start and end with, NaN where free.
    Where a joint's jerk limit is known: as the plan gives them (a Cartesian neighbour's),
    else zero — a clamped spline leaves a rest (or meets a C² neighbour) with an
    acceleration of its own, a step no jerk limit allows. Without one, the textbook clamped
    spline (its end accelerations free; imposing one end alone raises its peak velocity)."""
    given = run.accelerations[[0, -1]]
    if run.limits is None:
        return np.full_like(given, np.nan)
    jerk_known = np.isfinite(run.limits[2])
    return np.where(jerk_known, np.nan_to_num(given, nan=0.0), np.nan)


def with_end_accelerations(
    times: np.ndarray,
    positions: np.ndarray,
    v_start: np.ndarray,
    v_end: np.ndarray,
    accelerations: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Knots and positions of the clamped spline that also starts and ends with
    `accelerations` (2, n_joints; NaN: free) — Biagiotti & Melchiorri §4.4.4: a free knot is
    added inside the first (last) segment, at its middle (a single segment: two, at 1/5 and
    4/5 of it), and its position chosen so that the end acceleration is the one given. The
    spline is linear in its knot positions, so those positions solve a 2×2 (1×1) system, the
    same for every joint. A joint whose end acceleration is free gets the clamped spline's
    own value at the added knot: the clamped spline is then unchanged (it is the unique one
    through the refined knots)."""
    n = len(times)
    ends = [e for e in (0, 1) if np.any(np.isfinite(accelerations[e]))]
    h = np.diff(times)
    added: list[float] = []
    for e in ends:
        if n == 2 and len(ends) == 2:  # one segment, two added knots: at 1/5 and 4/5,
            # where a rest-to-rest move peaks at the quintic's 1.875·Δ/T (at the thirds 2.25)
            added.append(times[0] + h[0] * (0.2 if e == 0 else 0.8))
        elif e == 0:
            added.append(times[0] + h[0] / 2)
        else:
            added.append(times[-2] + h[-1] / 2)
    new_times = np.sort(np.concatenate([times, added]))
    slots = np.searchsorted(new_times, added)
    given = np.isin(np.arange(len(new_times)), slots, invert=True)

    def spline_with(free: np.ndarray, v0: np.ndarray, v1: np.ndarray, q: np.ndarray):
        full = np.empty((len(new_times), q.shape[1]))
        full[given], full[slots] = q, free
        vel = knot_velocities(new_times, full, v0, v1)
        return full, vel

    def end_acc(full: np.ndarray, vel: np.ndarray) -> np.ndarray:
        h0, h1 = new_times[1] - new_times[0], new_times[-1] - new_times[-2]
        a0 = 6 * (full[1] - full[0]) / h0**2 - (4 * vel[0] + 2 * vel[1]) / h0
        a1 = -6 * (full[-1] - full[-2]) / h1**2 + (2 * vel[-2] + 4 * vel[-1]) / h1
        return np.stack([a0, a1])[ends]

    k = len(ends)
    base = end_acc(*spline_with(np.zeros((k, positions.shape[1])), v_start, v_end, positions))
    # the response of the end accelerations to each added position, all else zero
    still, rest = np.zeros(1), np.zeros((len(times), 1))
    matrix = np.column_stack(
        [end_acc(*spline_with(unit[:, None], still, still, rest))[:, 0] for unit in np.eye(k)]
    )
    want = np.where(np.isfinite(accelerations[ends]), accelerations[ends], base)
    free = np.linalg.solve(matrix, want - base)
    # joints left free: the clamped spline's own positions at the added knots
    own = clamped(times, positions, v_start, v_end).sample(np.array(added))
    free = np.where(np.isfinite(accelerations[ends]), free, own)
    full, _ = spline_with(free, v_start, v_end, positions)
    return new_times, full
