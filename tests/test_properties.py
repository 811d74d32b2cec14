"""Hypothesis properties of the schemes and the evaluator over random via points and times."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, example, given
from hypothesis import strategies as st

from trajc.extremes import piece_extremes
from trajc.piecewise import Piecewise
from trajc.schemes import LOWERED, RunInput, Scheme, lower, lspb


@st.composite
def runs(draw, min_points=2, max_points=7, n_joints=2):
    n = draw(st.integers(min_points, max_points))
    durations = draw(st.lists(st.floats(0.05, 5.0), min_size=n - 1, max_size=n - 1))
    times = np.concatenate([[0.0], np.cumsum(durations)])
    q = draw(
        st.lists(
            st.lists(st.floats(-3.0, 3.0), min_size=n_joints, max_size=n_joints),
            min_size=n,
            max_size=n,
        )
    )
    return times, np.array(q)


def make(times, q, blend=np.nan):
    nan = np.full(q.shape, np.nan)
    return RunInput(times, q, nan, nan, np.full(q.shape, blend))


_T6 = np.array([0.0, 1.0, 2.0, 3.0, 6.0, 7.0])


def _subnormal_move(size: float) -> np.ndarray:
    q = np.zeros((6, 2))
    q[4, 1] = size
    return q


def left_right(curve: Piecewise, t: float, order: int):
    i = int(np.searchsorted(curve.breaks, t)) - 1  # piece ending at t
    from trajc.piecewise import derivative, horner

    left = horner(derivative(curve.coeffs, order)[[i]], np.array([t - curve.breaks[i]]))[0]
    right = curve.sample(np.array([t]), order)[0]
    return left, right


def scale(*arrays):
    return 1.0 + max(float(np.max(np.abs(a))) for a in arrays)


@given(runs(), st.sampled_from([Scheme.CUBIC, Scheme.SPLINE, Scheme.QUINTIC]))
def test_interpolating_schemes_pass_through_every_way_point(data, scheme):
    times, q = data
    curve = lower(scheme, make(times, q))
    assert np.allclose(curve.sample(times), q, atol=1e-9 * scale(q))
    assert np.allclose(curve.sample(times[[0, -1]], 1), 0.0, atol=1e-9 * scale(q))


@given(runs(min_points=3), st.sampled_from([Scheme.CUBIC, Scheme.SPLINE, Scheme.QUINTIC]))
def test_velocity_continuous_at_every_via(data, scheme):
    times, q = data
    curve = lower(scheme, make(times, q))
    tol = 1e-7 * scale(q) / min(np.diff(times)) ** 2
    for t in times[1:-1]:
        left, right = left_right(curve, t, 1)
        assert np.allclose(left, right, atol=tol)


@given(runs(min_points=3), st.sampled_from([Scheme.SPLINE, Scheme.QUINTIC]))
def test_acceleration_continuous_at_every_via(data, scheme):
    times, q = data
    curve = lower(scheme, make(times, q))
    tol = 1e-6 * scale(q) / min(np.diff(times)) ** 3
    for t in times[1:-1]:
        left, right = left_right(curve, t, 2)
        assert np.allclose(left, right, atol=tol)


@given(runs(min_points=2, max_points=6), st.floats(0.5, 50.0))
def test_lspb_is_c1_and_bounded_by_its_blend_acceleration(data, acc):
    times, q = data
    try:
        curve = lower(Scheme.LSPB, make(times, q, acc))
    except lspb.LspbInfeasible:
        return
    for t in curve.breaks[1:-1]:
        left, right = left_right(curve, t, 1)
        assert np.allclose(left, right, atol=1e-7 * scale(q, acc))
        left, right = left_right(curve, t, 0)
        assert np.allclose(left, right, atol=1e-9 * scale(q, acc))
    assert np.all(np.abs(curve.coeffs[:, :, 2] * 2) <= acc * (1 + 1e-9))
    assert np.allclose(curve.sample(times[[0, -1]]), q[[0, -1]], atol=1e-8 * scale(q, acc))
    assert np.allclose(curve.sample(times[[0, -1]], 1), 0.0, atol=1e-8 * scale(q, acc))


@given(runs(min_points=2, max_points=2, n_joints=1), st.floats(1.0, 10.0))
def test_lspb_single_segment_feasible_exactly_above_the_bound(data, factor):
    times, q = data
    bound = lspb.min_single_acceleration(q[1, 0] - q[0, 0], times[1])
    assume(abs(q[1, 0] - q[0, 0]) > 1e-9)  # below that, 0.999 · bound rounds to bound
    curve = lower(Scheme.LSPB, make(times, q, bound * factor))  # must not raise
    assert np.allclose(curve.sample(times), q, atol=1e-9 * scale(q))
    with pytest.raises(lspb.LspbInfeasible):
        lower(Scheme.LSPB, make(times, q, bound * 0.999))


@given(runs(min_points=3, max_points=6, n_joints=1))
def test_lspb_multi_via_feasible_above_reported_acceleration(data):
    times, q = data
    need = lspb.min_feasible_acceleration(times, q[:, 0], 1e-3)
    if not np.isfinite(need):
        return
    lower(Scheme.LSPB, make(times, q, need * 1.001))  # must not raise


@given(runs(), st.sampled_from(LOWERED), st.floats(0, 1))
# found by hypothesis: a move of 5e-324 (subnormal): its preassigned limits underflowed to 0
# (a division by zero), and at 1e-323 their few bits disagreed (Infeasible)
@example((_T6, _subnormal_move(5e-324)), Scheme.SCURVE, 0.0)
@example((_T6, _subnormal_move(1e-323)), Scheme.SCURVE, 0.7)
def test_derivatives_agree_with_finite_differences(data, scheme, frac):
    times, q = data
    try:
        curve = lower(scheme, make(times, q, 40.0))
    except lspb.LspbInfeasible:
        return
    i = int(frac * (len(curve.breaks) - 2))
    t0, t1 = curve.breaks[i], curve.breaks[i + 1]
    h = 1e-6 * (t1 - t0)
    t = np.array([t0 + 0.5 * (t1 - t0)])
    for order in (0, 1):
        fd = (curve.sample(t + h, order) - curve.sample(t - h, order)) / (2 * h)
        exact = curve.sample(t, order + 1)
        assert np.allclose(fd, exact, rtol=1e-4, atol=1e-4 * scale(q) / (t1 - t0) ** (order + 1))


@given(runs(), st.sampled_from(LOWERED))
# found by hypothesis: a displacement whose square underflows (along_line took it for none,
# and the still axis's infinite preassigned limits gave NaN coefficients)
@example((np.array([0.0, 1.0]), np.array([[0.0, 0.0], [0.0, 2.46303999e-266]])), Scheme.SCURVE)
def test_exact_extremes_bound_dense_samples(data, scheme):
    times, q = data
    try:
        curve = lower(scheme, make(times, q, 40.0))
    except lspb.LspbInfeasible:
        return
    t = np.linspace(curve.start, curve.end, 4001)
    for order in range(3):
        ext = piece_extremes(curve.coeffs, curve.durations, order)
        dense = curve.sample(t, order)
        tol = 1e-9 * (1 + np.abs(dense).max())
        assert np.all(dense.max(axis=0) <= ext.hi.max(axis=0) + tol)
        assert np.all(dense.min(axis=0) >= ext.lo.min(axis=0) - tol)


@given(
    seed=st.integers(0, 2**31 - 1),
    vias=st.integers(0, 4),
    joints=st.integers(1, 4),
)
def test_time_optimal_steps_keep_velocity_and_acceleration_between_grid_points(seed, vias, joints):
    """The solver's own profile (before any check or stretch) keeps |q̇| ≤ v and |q̈| ≤ a on
    every step, not only at grid points, and its velocity stays continuous: the bow of q̈
    and of v²/q'² between a step's ends is in its rows, and splits are made only where both
    parts keep the limits."""
    from trajc import timeopt

    rng = np.random.default_rng(seed)
    points = np.cumsum(rng.uniform(-1.5, 1.5, (vias + 2, joints)), axis=0)
    assume(np.all(np.linalg.norm(np.diff(points, axis=0), axis=1) > 1e-3))
    path = timeopt.chord_path(points)
    v, a = rng.uniform(0.3, 3.0, joints), rng.uniform(0.5, 8.0, joints)
    names = tuple(f"j{k}" for k in range(joints))
    profile = timeopt.solve(path, v, a, names, grid_points=120)
    peak_v, peak_a = timeopt.peaks(path, profile)
    # (the stage LPs accept intervals empty by up to 1e-9 relative, as rounding)
    assert (peak_v / v).max() <= 1 + 1e-8
    assert (peak_a / a).max() <= 1 + 1e-8
    assert profile.x[0] == 0.0 and profile.x[-1] == 0.0
    assert np.all(profile.x >= 0) and np.all(np.diff(profile.t) > 0)
