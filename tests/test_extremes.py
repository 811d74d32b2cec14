"""Exact per-piece extremes skip the roots of derivatives that keep their sign on a piece;
the extremes (values and times) are bitwise those found with every root computed."""

from __future__ import annotations

import numpy as np
import pytest

from trajc import extremes
from trajc.cartesian import hermite
from trajc.piecewise import derivative


def hermite_coeffs(m: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Quintic Hermite pieces at 1 kHz (as a Cartesian segment's), six joints."""
    rng = np.random.default_rng(seed)
    times = np.arange(m + 1) / 1000.0
    q = np.cumsum(rng.normal(0, 1e-3, (m + 1, 6)), axis=0)
    qd = np.cumsum(rng.normal(0, 0.05, (m + 1, 6)), axis=0)
    a = np.cumsum(rng.normal(0, 2.0, (m + 1, 6)), axis=0)
    curve = hermite(times, q, qd, a, a)
    return curve.coeffs, curve.durations


def random_coeffs(m: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Random polynomials of degree 6 with magnitudes over many decades, some with a root of
    their derivative right at a piece's end."""
    rng = np.random.default_rng(seed)
    coeffs = rng.normal(size=(m, 3, 7)) * 10.0 ** rng.integers(-6, 6, (m, 3, 7))
    durations = rng.uniform(1e-4, 2.0, m)
    coeffs[::7, :, 2:] = 0.0  # some of lower degree
    coeffs[1::5, :, 1] = -2 * coeffs[1::5, :, 2] * durations[1::5, None]  # q' = 0 at τ = T
    return coeffs, durations


@pytest.mark.parametrize("make", [hermite_coeffs, random_coeffs])
@pytest.mark.parametrize("seed", [0, 1])
def test_pruned_extremes_are_bitwise_those_of_every_root(monkeypatch, make, seed):
    coeffs, durations = make(3000, seed)
    pruned = [extremes.piece_extremes(coeffs, durations, order) for order in range(3)]
    monkeypatch.setattr(
        extremes, "_may_vanish", lambda p, d, degree=None: np.ones(len(p), dtype=bool)
    )
    full = [extremes.piece_extremes(coeffs, durations, order) for order in range(3)]
    for a, b in zip(pruned, full):
        for name in ("lo", "lo_t", "hi", "hi_t"):
            assert np.array_equal(getattr(a, name), getattr(b, name)), name


def test_a_polynomial_with_a_root_on_its_piece_may_vanish():
    rng = np.random.default_rng(3)
    n = 5000
    durations = rng.uniform(1e-4, 2.0, n)
    roots = np.column_stack(
        [durations * rng.uniform(0, 1, n), rng.normal(0, 3, n), rng.normal(0, 3, n)]
    )
    # (τ − r0)(τ − r1)(τ − r2) times a scale, ascending coefficients
    polys = np.array([np.polynomial.polynomial.polyfromroots(r) for r in roots])
    polys *= 10.0 ** rng.integers(-6, 6, (n, 1))
    assert np.all(extremes._may_vanish(polys, durations))
    # and the most of those that keep well clear of their pieces are skipped
    clear = np.array([np.polynomial.polynomial.polyfromroots([-1.0, -2.0, 3.0])] * 10)
    assert not np.any(extremes._may_vanish(clear, np.full(10, 1.0)))


def candidate_extremes(coeffs, durations, order):
    """The reference: every candidate (τ = 0, τ = T, each real root of the next derivative)
    of every (piece, joint) in one (m, n_joints, c) array, np.argmin / np.argmax over it."""
    used = np.nonzero(np.any(coeffs != 0, axis=(0, 1)))[0]
    coeffs = coeffs[:, :, : max(int(used[-1]) + 1 if len(used) else 1, order + 2)]
    f = derivative(coeffs, order)
    df = derivative(f, 1)
    m, nj, width = coeffs.shape
    roots = extremes._real_roots(df.reshape(m * nj, width)).reshape(m, nj, -1)
    ends = np.broadcast_to(durations[:, None, None], (m, nj, 1))
    candidates = np.concatenate([np.zeros((m, nj, 1)), ends, roots], axis=-1)
    inside = ~np.isnan(candidates) & (candidates >= 0) & (candidates <= ends)
    tau = np.where(inside, candidates, 0.0)
    values = np.zeros_like(tau)
    for k in range(width - 1, -1, -1):
        values = values * tau + f[:, :, k : k + 1]
    lo_i = np.argmin(np.where(inside, values, np.inf), axis=-1)[..., None]
    hi_i = np.argmax(np.where(inside, values, -np.inf), axis=-1)[..., None]
    pick = np.take_along_axis
    return [pick(a, i, axis=-1)[..., 0] for a, i in ((values, lo_i), (tau, lo_i))] + [
        pick(a, i, axis=-1)[..., 0] for a, i in ((values, hi_i), (tau, hi_i))
    ]


@pytest.mark.parametrize("make", [hermite_coeffs, random_coeffs])
def test_extremes_by_blocks_and_running_minima_are_bitwise_those_of_one_candidate_array(make):
    """piece_extremes (coefficient-major blocks, a running first min/max, roots only where
    they may count) gives, value for value and time for time, the extremes of one array of
    every candidate reduced by np.argmin / np.argmax (the first of equal values wins)."""
    coeffs, durations = make(5000, 4)  # more rows than one block
    coeffs = coeffs.copy()
    coeffs[::11] = coeffs[::11].round(1)  # ties between candidates, and zero coefficients
    for order in range(4):
        got = extremes.piece_extremes(coeffs, durations, order)
        want = candidate_extremes(coeffs, durations, order)
        for name, w in zip(("lo", "lo_t", "hi", "hi_t"), want):
            assert np.array_equal(getattr(got, name), w), (order, name)


def test_the_sign_test_of_a_trimmed_polynomial_is_that_of_its_zero_padded_form():
    """piece_extremes drops a derivative's structurally zero top coefficients and asks
    `_may_vanish` for the common degree's Bernstein form: the same decisions as the padded
    coefficients (their terms were +0), on polynomials near and far from a root."""
    rng = np.random.default_rng(8)
    n = 4000
    durations = rng.uniform(1e-4, 2.0, n)
    for width in (1, 2, 3, 5):
        polys = rng.normal(size=(n, width)) * 10.0 ** rng.integers(-6, 6, (n, 1))
        polys[::3, 0] += 5 * np.abs(polys[::3]).sum(axis=1)  # some that keep their sign
        for pad in (0, 1, 3):
            padded = np.concatenate([polys, np.zeros((n, pad))], axis=1)
            expected = extremes._may_vanish(padded, durations)
            got = extremes._may_vanish(polys, durations, width - 1 + pad)
            assert np.array_equal(got, expected), (width, pad)
            assert 0 < expected.sum() < n or width == 1


def test_the_value_at_zero_is_horners_sign_of_zero_included():
    """`_at_zero` takes the constant coefficients, and Horner's rule where one is a zero:
    bit for bit `_horner_rows(f, 0)`, whose zero takes its sign from the terms above it."""
    rng = np.random.default_rng(12)
    f = rng.normal(size=(6, 400))
    f[0, ::2] = 0.0
    f[0, 1::4] = -0.0
    f[1:, ::3] = -f[1:, ::3] * (rng.uniform(size=(5, 134)) < 0.5)
    f[1:, ::5] = 0.0
    f[1:, 1::7] = -0.0
    got = extremes._at_zero(f)
    want = extremes._horner_rows(f, np.zeros(f.shape[1]))
    assert np.array_equal(got.view(np.int64), want.view(np.int64))
    assert np.any(np.signbit(want[f[0] == 0])) and not np.all(np.signbit(want[f[0] == 0]))


@pytest.mark.parametrize("width", [2, 3, 4, 5])
def test_roots_of_full_degree_rows_at_once_are_those_grouped_by_degree(width):
    """Where every row has the full degree `_real_roots` takes them at once: the roots of
    each row are bitwise those it finds with rows of lower degree among them."""
    rng = np.random.default_rng(width)
    polys = rng.normal(size=(3000, width)) * 10.0 ** rng.integers(-4, 4, (3000, 1))
    mixed = polys.copy()
    mixed[::4, -1] = 0.0
    alone = extremes._real_roots(polys)
    among = extremes._real_roots(mixed)
    keep = np.ones(len(polys), dtype=bool)
    keep[::4] = False
    assert np.array_equal(alone[keep], among[keep], equal_nan=True)
    assert extremes._by_degree(polys) == [(width - 1, slice(None))]
    assert all(isinstance(rows, np.ndarray) for _, rows in extremes._by_degree(mixed))
