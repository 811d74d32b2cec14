"""Exact extremes of piecewise polynomials: for every piece and joint, the least and greatest
value of a derivative over the piece and where they occur, from the piece's ends and the real
roots of its next derivative (companion-matrix eigenvalues), so that a limit exceeded between
two set-points is found as surely as one exceeded at a set-point. What validation, retiming and
the planners' checks read limits against.
"""

from __future__ import annotations

from dataclasses import dataclass
from math import comb, perm

import numpy as np


@dataclass(frozen=True, slots=True)
class Extremes:
    """For each of m intervals (pieces, or single samples) and joint: the min and max of a
    quantity and the absolute times where they occur; owner: the segment of each interval."""

    lo: np.ndarray
    lo_t: np.ndarray
    hi: np.ndarray
    hi_t: np.ndarray
    owner: np.ndarray


def piece_extremes(coeffs: np.ndarray, durations: np.ndarray, order: int) -> Extremes:
    """Exact extremes of derivative `order` on each piece: coeffs (m, n_joints, d+1).
    Times are local (τ); owner is left empty (see `kinematic_extremes`).

    The candidates of each (piece, joint) are τ = 0, τ = T and the real roots of the next
    derivative inside [0, T], in that order; the first least (greatest) value wins. The
    (piece, joint) rows are taken in blocks of _BLOCK, each held coefficient-major,
    (d+1, rows), so that every step is one pass over a short contiguous row that stays in
    cache: first every row's ends, then the rows whose derivative may vanish (gathered from
    all blocks, in blocks of their own) their roots; the rows are independent, so blocks
    give the numbers one pass would."""
    # the pieces' common degree (a trajectory of cubics is stored in degree-6 slots)
    m, nj = coeffs.shape[:2]
    flat = coeffs.reshape(m * nj, -1)
    used = np.nonzero(np.any(flat != 0, axis=0))[0]
    width = min(max(int(used[-1]) + 1 if len(used) else 1, order + 2), flat.shape[1])
    ends = np.repeat(durations, nj)
    # the derivative's top `order` coefficients are zero by construction: Horner's rule and
    # the roots start below them (the same values: those steps added +0 to +0), and the sign
    # test keeps the common degree's Bernstein form, its zero terms left out
    live = max(width - order, 1)
    out = np.empty((4, m * nj))
    may = []
    for s in range(0, m * nj, _BLOCK):
        rows = slice(s, s + _BLOCK)
        f, df = _rows_and_derivative(flat[rows, :width], order, live)
        out[:, rows] = _end_extremes(f, ends[rows])
        may.append(s + np.nonzero(_may_vanish(df.T, ends[rows], width - 1))[0])
    # only a derivative that may vanish on its piece can place an extreme inside it: the
    # others' roots (all outside, or complex) would not count, so they are not computed (at
    # 1 kHz most Hermite pieces' velocities keep one sign); those rows of every block are
    # taken together, in blocks of their own
    inner = np.concatenate(may)
    for s in range(0, len(inner), _BLOCK):
        may_rows = inner[s : s + _BLOCK]
        f, df = _rows_and_derivative(flat[may_rows, :width], order, live)
        out[:, may_rows] = _with_inner_extremes(f, df, ends[may_rows], out[:, may_rows])
    lo, lo_t, hi, hi_t = (a.reshape(m, nj) for a in out)
    return Extremes(lo, lo_t, hi, hi_t, np.empty(0))


_BLOCK = 4096  # (piece, joint) rows per block of `piece_extremes`


def _rows_and_derivative(
    coeffs: np.ndarray, order: int, live: int
) -> tuple[np.ndarray, np.ndarray]:
    """Derivative `order` of polynomials (N, d+1), coefficient-major (live, N) (its top
    coefficients, zero by construction, left out), and that derivative's own derivative."""
    f = _derivative_rows(coeffs.T, order, live)
    return f, _derivative_rows(f, 1, max(live - 1, 1))


def _end_extremes(f: np.ndarray, ends: np.ndarray) -> np.ndarray:
    """lo, lo_t, hi, hi_t (4, N) of the polynomials f (d+1, N), coefficient-major, over
    their two ends τ = 0 and τ = T (ends (N,)), in that order: the first least (greatest)
    value wins."""
    out = np.empty((4, len(ends)))
    lo, lo_t, hi, hi_t = out
    lo[:] = _at_zero(f)
    lo_t[:] = 0.0
    hi[:], hi_t[:] = lo, lo_t
    at_end = _horner_rows(f, ends)
    _take_lower(lo, lo_t, at_end, ends)
    _take_higher(hi, hi_t, at_end, ends)
    return out


def _with_inner_extremes(
    f: np.ndarray, df: np.ndarray, ends: np.ndarray, found: np.ndarray
) -> np.ndarray:
    """The extremes `found` (4, N) (lo, lo_t, hi, hi_t, of the ends) with the candidates
    inside each piece taken after them: the real roots of df, f's derivative, on [0, ends],
    in their order (`_real_roots`)."""
    out = found.copy()
    lo, lo_t, hi, hi_t = out
    roots = _real_roots(df.T)
    for k in range(roots.shape[1]):
        root = roots[:, k]
        if np.all(np.isnan(root)):  # no row has this root (real and within its degree)
            continue
        inside = ~np.isnan(root) & (root >= 0) & (root <= ends)
        tau = np.where(inside, root, 0.0)
        value = _horner_rows(f, tau)
        _take_lower(lo, lo_t, np.where(inside, value, np.inf), tau)
        _take_higher(hi, hi_t, np.where(inside, value, -np.inf), tau)
    return out


def _at_zero(f: np.ndarray) -> np.ndarray:
    """`_horner_rows(f, 0)`: the constant coefficients, but for the sign of a zero one, which
    Horner's rule takes from the terms above it (those rows are evaluated)."""
    out = f[0].copy()
    zero = np.nonzero(out == 0)[0]
    if len(zero):
        out[zero] = _horner_rows(f[:, zero], np.zeros(len(zero)))
    return out


def _derivative_rows(rows: np.ndarray, order: int, count: int | None = None) -> np.ndarray:
    """`piecewise.derivative` of coefficient-major rows (d+1, N): the same products, those
    by 1 left out; its first `count` rows (all where None)."""
    count = len(rows) if count is None else count
    out = np.zeros((count, rows.shape[1]))
    for k in range(min(count, len(rows) - order)):
        factor = float(perm(k + order, order))
        if factor == 1:
            out[k] = rows[k + order]
        else:
            np.multiply(rows[k + order], factor, out=out[k])
    return out


def _horner_rows(rows: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """Σ_k rows[k]·τ^k for coefficient-major rows (d+1, N) at τ (N,), by Horner's rule in
    the order `piecewise.horner` takes (the same values)."""
    value = np.zeros_like(tau)
    for k in range(len(rows) - 1, -1, -1):
        value = value * tau + rows[k]
    return value


def _take_lower(best: np.ndarray, best_t: np.ndarray, value: np.ndarray, t: np.ndarray) -> None:
    """Where `value` is below `best` (or NaN where `best` is not: as `np.argmin` takes the
    first NaN), take it and its time, in place: a running first minimum over candidates."""
    take = (value < best) | (np.isnan(value) & ~np.isnan(best))
    np.copyto(best, value, where=take)
    np.copyto(best_t, t, where=take)


def _take_higher(best: np.ndarray, best_t: np.ndarray, value: np.ndarray, t: np.ndarray) -> None:
    """`_take_lower` for the first maximum."""
    take = (value > best) | (np.isnan(value) & ~np.isnan(best))
    np.copyto(best, value, where=take)
    np.copyto(best_t, t, where=take)


#: A polynomial is taken to keep its sign on [0, T] only where every Bernstein coefficient
#: clears zero by this much relative to the sum of |c_k T^k|: far above the rounding of the
#: coefficients, so the polynomial is then bounded away from zero there.
SIGN_MARGIN = 1e-9


def _may_vanish(polys: np.ndarray, durations: np.ndarray, degree: int | None = None) -> np.ndarray:
    """Whether each ascending polynomial (N, w) may have a root on [0, T] (durations (N,)):
    False only where its Bernstein coefficients of degree d on [0, T] (whose convex hull
    holds the polynomial) all have one sign with room to spare (SIGN_MARGIN); d = `degree`
    (≥ w − 1: the coefficients past w are zeros, their terms left out), else w − 1.
    Coefficient-major, one pass per coefficient."""
    width = polys.shape[1]
    d = width - 1 if degree is None else degree
    rows = polys.T
    scaled = [rows[0]]  # a_k T^k: the polynomial in u = τ / T, on [0, 1]
    power = durations
    for k in range(1, width):
        scaled.append(rows[k] * power)
        if k + 1 < width:
            power = power * durations
    total = np.abs(scaled[0])
    for k in range(1, width):
        total = total + np.abs(scaled[k])
    margin = SIGN_MARGIN * total
    below_margin = -margin
    above = np.ones(len(durations), dtype=bool)
    below = np.ones(len(durations), dtype=bool)
    for i in range(d + 1):  # b_i = Σ_{k ≤ i} C(i, k) / C(d, k) · a_k (the products by 1 left out)
        b = scaled[0]
        for k in range(1, min(i, width - 1) + 1):
            weight = comb(i, k) / comb(d, k)
            b = b + (scaled[k] if weight == 1 else scaled[k] * weight)
        above &= b > margin
        below &= b < below_margin
    return ~(above | below)


def _real_roots(polys: np.ndarray) -> np.ndarray:
    """Real roots of each ascending polynomial (N, d+1) → (N, d), NaN-padded (batched
    companion-matrix eigenvalues, grouped by effective degree)."""
    n, width = polys.shape
    out = np.full((n, max(width - 1, 1)), np.nan)
    for d, rows in _by_degree(polys):
        p = polys[rows, : d + 1]
        if d == 1:
            out[rows, 0] = -p[:, 0] / p[:, 1]
            continue
        if d == 2:  # closed form, in the cancellation-free arrangement
            c, b, a = p[:, 0], p[:, 1], p[:, 2]
            disc = b * b - 4 * a * c
            real = disc >= 0
            q = -0.5 * (b + np.where(b >= 0, 1.0, -1.0) * np.sqrt(np.where(real, disc, 0.0)))
            safe_q = np.where(q != 0, q, 1.0)
            out[rows, 0] = np.where(real, q / a, np.nan)
            out[rows, 1] = np.where(real & (q != 0), c / safe_q, np.where(real, 0.0, np.nan))
            continue
        companion = np.zeros((len(p), d, d))
        companion[:, 0, :] = -p[:, d - 1 :: -1] / p[:, d : d + 1]
        if d > 1:
            companion[:, np.arange(1, d), np.arange(d - 1)] = 1.0
        eig = np.linalg.eigvals(companion)
        real = np.abs(eig.imag) <= 1e-9 * np.maximum(1.0, np.abs(eig.real))
        out[rows, :d] = np.where(real, eig.real, np.nan)
    return out


def _by_degree(polys: np.ndarray) -> list[tuple[int, np.ndarray | slice]]:
    """The rows of polynomials (N, w) of each effective degree d ≥ 1, (d, rows); all rows
    at once (a slice) where every one has the full degree w − 1, the common case."""
    width = polys.shape[1]
    if width > 1 and np.all(np.abs(polys[:, -1]) > 0):  # (the test below, on one column)
        return [(width - 1, slice(None))]
    nonzero = np.abs(polys) > 0
    degree = np.where(nonzero.any(axis=1), width - 1 - np.argmax(nonzero[:, ::-1], axis=1), 0)
    out: list[tuple[int, np.ndarray | slice]] = []
    for d in range(1, width):
        rows = np.nonzero(degree == d)[0]
        if len(rows):
            out.append((d, rows))
    return out
