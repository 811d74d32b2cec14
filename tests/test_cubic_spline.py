"""trajc.cubic_spline against scipy's CubicSpline, which it replaces on the compile path: the
same values bit for bit (the set-point IK's seeds, and so every Cartesian output byte,
depend on them), clamped and not-a-knot ends, pivoting systems included."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.interpolate import CubicSpline

from trajc import cubic_spline


def _bits(a: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float64).view(np.uint64)


@st.composite
def _problems(draw):
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    n = draw(st.integers(2, 40))
    k = draw(st.integers(1, 7))
    # spacings over five decades: long spans beside short ones make dgtsv interchange rows
    xs = rng.normal() * 5 + np.cumsum(10.0 ** rng.uniform(-4, 1, n))
    ys = rng.normal(size=(n, k)) * 10.0 ** rng.uniform(-3, 3)
    ends = [None if draw(st.booleans()) else rng.normal(size=k) for _ in range(2)]
    x = np.concatenate([xs, rng.uniform(xs[0] - 1, xs[-1] + 1, 64)])
    return xs, ys, ends, x


@settings(max_examples=300, deadline=None)
@given(_problems())
def test_values_are_scipys_bit_for_bit(problem):
    xs, ys, ends, x = problem
    bc = tuple("not-a-knot" if e is None else (1, e) for e in ends)
    expected = CubicSpline(xs, ys, axis=0, bc_type=bc)(x)
    got = cubic_spline.through(xs, ys, x, *ends)
    assert got.shape == expected.shape
    np.testing.assert_array_equal(_bits(got), _bits(expected))


def test_interchanges_rows_where_scipys_lapack_does():
    # a long span after two short ones: the second pivot (x_1 − x_0 + x_2 − x_1 = 2e-3)
    # is outweighed by the sub-diagonal entry (the 10 m span), so dgtsv swaps the rows
    xs = np.array([0.0, 1e-3, 2e-3, 10.0, 10.5, 11.0])
    ys = np.sin(xs)[:, None] * np.array([1.0, -3.0])
    x = np.linspace(-0.5, 11.5, 301)
    np.testing.assert_array_equal(
        _bits(cubic_spline.through(xs, ys, x)), _bits(CubicSpline(xs, ys, axis=0)(x))
    )


def test_reproduces_a_cubic_exactly_and_meets_clamped_slopes():
    xs = np.array([0.0, 0.3, 1.1, 1.2, 2.0, 3.5])
    cubic = lambda t: 1.0 - 2.0 * t + 0.5 * t**2 + 0.25 * t**3  # noqa: E731
    slope = lambda t: -2.0 + t + 0.75 * t**2  # noqa: E731
    ys = cubic(xs)[:, None]
    x = np.linspace(0.0, 3.5, 101)
    # not-a-knot reproduces any cubic; so does clamping to its true end slopes
    for ends in ((None, None), (np.array([slope(0.0)]), np.array([slope(3.5)]))):
        values = cubic_spline.through(xs, ys, x, *ends)[:, 0]
        np.testing.assert_allclose(values, cubic(x), atol=1e-12)
    slopes = cubic_spline.knot_slopes(xs, ys, np.array([0.7]), np.array([-1.3]))
    assert slopes[0, 0] == 0.7 and slopes[-1, 0] == -1.3


def test_two_and_three_knots():
    ys = np.array([[0.0, 1.0], [2.0, -1.0], [1.0, 0.0]])
    xs = np.array([0.0, 1.0, 3.0])
    x = np.linspace(0.0, 3.0, 7)
    np.testing.assert_array_equal(
        _bits(cubic_spline.through(xs, ys, x)), _bits(CubicSpline(xs, ys, axis=0)(x))
    )
    chord = cubic_spline.through(xs[:2], ys[:2], np.array([0.25]))
    np.testing.assert_allclose(chord, [[0.5, 0.5]])
