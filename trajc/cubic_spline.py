"""The C² cubic spline through samples, with not-a-knot or clamped (given slope) ends, and its
values: what the Cartesian stage seeds its set-point IK with (`trajc.tracking`).

The knot slopes s_i solve the tridiagonal system of `trajc.schemes.spline` (acceleration
continuous at every interior knot); a not-a-knot end instead makes the third derivative
continuous across the second knot:

    h_1·s_0 + (x_2 − x_0)·s_1 = ((h_0 + 2(x_2 − x_0))·h_1·m_0 + h_0²·m_1) / (x_2 − x_0),

m_i the chord slopes, h_i the knot spacings. This is scipy's `CubicSpline`, float for float:
the system is built with its expressions, solved by LAPACK dgtsv's elimination (row
interchanges where a sub-diagonal entry outweighs the pivot) that its `solve_banded` calls,
and the pieces are evaluated as its `PPoly` does (the power sum c₃ + c₂·s + c₁·s² + c₀·s³ in
that order). It replaces scipy here because `import scipy.interpolate` cost 0.3–0.5 s CPU
(scipy.optimize, sparse and special come with it) in every Cartesian compile's process, about
a sixth of trajc's own share of it; tests/test_cubic_spline.py compares the two bit for bit.
"""

from __future__ import annotations

import numpy as np


def through(
    xs: np.ndarray,
    ys: np.ndarray,
    x: np.ndarray,
    start_slope: np.ndarray | None = None,
    end_slope: np.ndarray | None = None,
) -> np.ndarray:
    """Values (len(x), k) at x of the C² cubic spline through ys (n, k) at strictly increasing
    xs (n,), n ≥ 2; an end with a slope (k,) is clamped to it, one without is not-a-knot
    (with both ends free and n = 3, the parabola through the three samples; with n = 2, the
    chord). x outside [xs[0], xs[-1]] extends the end pieces."""
    xs = np.asarray(xs, dtype=np.float64)
    ys = np.asarray(ys, dtype=np.float64)
    slopes = knot_slopes(xs, ys, start_slope, end_slope)
    return _evaluate(xs, ys, slopes, np.asarray(x, dtype=np.float64))


def knot_slopes(
    xs: np.ndarray,
    ys: np.ndarray,
    start_slope: np.ndarray | None = None,
    end_slope: np.ndarray | None = None,
) -> np.ndarray:
    """The spline's first derivatives (n, k) at its knots (see `through`)."""
    n = len(xs)
    dx = np.diff(xs)
    dxr = dx[:, None]
    slope = np.diff(ys, axis=0) / dxr
    if n == 2:
        start = slope[0] if start_slope is None else start_slope
        end = slope[0] if end_slope is None else end_slope
        return _solve(*_clamped_pair(slope, start, end))
    if n == 3 and start_slope is None and end_slope is None:
        return _parabola(dx, dxr, slope)
    upper = np.zeros(n)  # the banded rows of scipy's system: A[0, 1:], A[1], A[2, :-1]
    diag = np.zeros(n)
    lower = np.zeros(n)
    diag[1:-1] = 2 * (dx[:-1] + dx[1:])
    upper[2:] = dx[:-1]
    lower[:-2] = dx[1:]
    b = np.empty(ys.shape)
    b[1:-1] = 3 * (dxr[1:] * slope[:-1] + dxr[:-1] * slope[1:])
    if start_slope is None:
        diag[0] = dx[1]
        upper[1] = xs[2] - xs[0]
        d = xs[2] - xs[0]
        b[0] = ((dxr[0] + 2 * d) * dxr[1] * slope[0] + dxr[0] ** 2 * slope[1]) / d
    else:
        diag[0] = 1
        upper[1] = 0
        b[0] = start_slope
    if end_slope is None:
        diag[-1] = dx[-2]
        lower[-2] = xs[-1] - xs[-3]
        d = xs[-1] - xs[-3]
        b[-1] = (dxr[-1] ** 2 * slope[-2] + (2 * d + dxr[-1]) * dxr[-2] * slope[-1]) / d
    else:
        diag[-1] = 1
        lower[-2] = 0
        b[-1] = end_slope
    return _solve(lower[:-1], diag, upper[1:], b)


def _clamped_pair(slope: np.ndarray, start: np.ndarray, end: np.ndarray):
    """scipy's two-knot system: both ends clamped (a free end takes the chord's slope)."""
    b = np.empty((2, slope.shape[1]))
    b[0], b[1] = start, end
    return np.zeros(1), np.ones(2), np.zeros(1), b


def _parabola(dx: np.ndarray, dxr: np.ndarray, slope: np.ndarray) -> np.ndarray:
    """Three knots, both ends not-a-knot: the parabola through them (scipy's dense 3×3)."""
    a = np.zeros((3, 3))
    a[0, 0] = 1
    a[0, 1] = 1
    a[1, 0] = dx[1]
    a[1, 1] = 2 * (dx[0] + dx[1])
    a[1, 2] = dx[0]
    a[2, 1] = 1
    a[2, 2] = 1
    b = np.empty((3, slope.shape[1]))
    b[0] = 2 * slope[0]
    b[1] = 3 * (dxr[0] * slope[1] + dxr[1] * slope[0])
    b[2] = 2 * slope[1]
    return np.linalg.solve(a, b)


def _solve(lower: np.ndarray, diag: np.ndarray, upper: np.ndarray, b: np.ndarray) -> np.ndarray:
    """x of the tridiagonal system (sub-diagonal lower (n−1,), diagonal (n,), super-diagonal
    upper (n−1,)) · x = b (n, k), by LAPACK dgtsv's algorithm: Gaussian elimination with
    partial pivoting between adjacent rows, then back substitution through the (up to two)
    super-diagonals it leaves. Each column sees the scalar arithmetic dgtsv does, in its
    order, on Python floats (IEEE doubles, as Fortran's): a row operation on a short list is
    ~10x cheaper than on a numpy row."""
    dl = [float(v) for v in lower]
    d = [float(v) for v in diag]
    du = [float(v) for v in upper]
    n = len(d)
    rows = np.asarray(b, dtype=np.float64).tolist()
    for i in range(n - 1):
        if abs(d[i]) >= abs(dl[i]):  # no row interchange
            if d[i] == 0.0:
                raise np.linalg.LinAlgError("singular tridiagonal system")
            fact = dl[i] / d[i]
            d[i + 1] = d[i + 1] - fact * du[i]
            rows[i + 1] = [v - fact * u for v, u in zip(rows[i + 1], rows[i])]
            dl[i] = 0.0
        else:  # interchange rows i and i+1
            fact = d[i] / dl[i]
            d[i] = dl[i]
            temp = d[i + 1]
            d[i + 1] = du[i] - fact * temp
            if i < n - 2:
                dl[i] = du[i + 1]
                du[i + 1] = -fact * dl[i]
            du[i] = temp
            row = rows[i]
            rows[i] = rows[i + 1]
            rows[i + 1] = [t - fact * u for t, u in zip(row, rows[i])]
    if d[n - 1] == 0.0:
        raise np.linalg.LinAlgError("singular tridiagonal system")
    rows[n - 1] = [v / d[n - 1] for v in rows[n - 1]]
    if n > 1:
        rows[n - 2] = [(v - du[n - 2] * w) / d[n - 2] for v, w in zip(rows[n - 2], rows[n - 1])]
    for i in range(n - 3, -1, -1):
        rows[i] = [
            (v - du[i] * w - dl[i] * z) / d[i] for v, w, z in zip(rows[i], rows[i + 1], rows[i + 2])
        ]
    return np.array(rows, dtype=np.float64).reshape(np.shape(b))


def _evaluate(xs: np.ndarray, ys: np.ndarray, slopes: np.ndarray, x: np.ndarray) -> np.ndarray:
    """The Hermite pieces through (xs, ys) with knot slopes, at x: scipy's CubicHermiteSpline
    coefficients, evaluated as its PPoly does (interval x_i ≤ x < x_{i+1}, the last closed)."""
    dxr = np.diff(xs)[:, None]
    slope = np.diff(ys, axis=0) / dxr
    t = (slopes[:-1] + slopes[1:] - 2 * slope) / dxr
    c0 = t / dxr
    c1 = (slope - slopes[:-1]) / dxr - t
    i = np.clip(np.searchsorted(xs, x, side="right") - 1, 0, len(xs) - 2)
    s = (x - xs[i])[:, None]
    s2 = s * s
    return 0.0 + ys[:-1][i] + slopes[:-1][i] * s + c1[i] * s2 + c0[i] * (s2 * s)
