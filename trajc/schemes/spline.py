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
    """The spline through every point of the run; end velocities from the run's boundary."""
    v_start = np.nan_to_num(run.velocities[0], nan=0.0)
    v_end = np.nan_to_num(run.velocities[-1], nan=0.0)
    v = knot_velocities(run.times, run.positions, v_start, v_end)
    coeffs = [
        coefficients(run.positions[i], run.positions[i + 1], d, v[i], v[i + 1])
        for i, d in enumerate(np.diff(run.times))
    ]
    return Piecewise(run.times, np.stack(coeffs))
