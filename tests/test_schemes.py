"""Golden values of DESIGN.md (Craig ch. 7), through the schemes' public API, to 1e-9."""

from __future__ import annotations

import math

import numpy as np
import pytest

from trajc.schemes import RunInput, Scheme, cubic, lower, lspb, quintic, spline


def run(times, q, blend=None, velocities=None, accelerations=None) -> RunInput:
    t = np.asarray(times, float)
    q = np.asarray(q, float).reshape(len(t), -1)
    nan = np.full(q.shape, np.nan)
    return RunInput(
        t,
        q,
        nan if velocities is None else np.asarray(velocities, float).reshape(q.shape),
        nan if accelerations is None else np.asarray(accelerations, float).reshape(q.shape),
        nan if blend is None else np.full(q.shape, blend),
    )


def test_cubic_rest_to_rest_craig_7_1():
    c = cubic.coefficients(np.array([15.0]), np.array([75.0]), 3.0, np.zeros(1), np.zeros(1))
    assert c[0] == pytest.approx([15, 0, 20, -40 / 9], abs=1e-9)
    curve = lower(Scheme.CUBIC, run([0, 3], [15, 75]))
    assert curve.sample(np.array([1.5]))[0, 0] == pytest.approx(45, abs=1e-9)
    assert curve.sample(np.array([1.5]), 1)[0, 0] == pytest.approx(30, abs=1e-9)
    assert curve.sample(np.array([0.0, 3.0]), 2)[:, 0] == pytest.approx([40, -40], abs=1e-9)


def test_cubic_with_end_velocity():
    c = cubic.coefficients(np.array([15.0]), np.array([75.0]), 3.0, np.zeros(1), np.array([10.0]))
    assert c[0, 2] == pytest.approx(50 / 3, abs=1e-9)
    assert c[0, 3] == pytest.approx(-10 / 3, abs=1e-9)


def test_two_cubics_continuous_acceleration_at_via():
    curve = lower(Scheme.SPLINE, run([0, 1, 2], [5, 15, 40]))
    assert curve.coeffs[0, 0] == pytest.approx([5, 0, 3.75, 6.25], abs=1e-9)
    assert curve.coeffs[1, 0] == pytest.approx([15, 26.25, 22.5, -23.75], abs=1e-9)


def test_spline_matches_notes_closed_form_for_equal_durations():
    q0, qv, qg, tf = 3.0, -7.0, 11.0, 1.7
    c = lower(Scheme.SPLINE, run([0, tf, 2 * tf], [q0, qv, qg])).coeffs[:, 0]
    assert c[0, 2] == pytest.approx((12 * qv - 3 * qg - 9 * q0) / (4 * tf**2), abs=1e-9)
    assert c[0, 3] == pytest.approx((-8 * qv + 3 * qg + 5 * q0) / (4 * tf**3), abs=1e-9)
    assert c[1, 1] == pytest.approx((3 * qg - 3 * q0) / (4 * tf), abs=1e-9)
    assert c[1, 3] == pytest.approx((8 * qv - 5 * qg - 3 * q0) / (4 * tf**3), abs=1e-9)


def test_cubic_via_velocity_heuristic():
    times = np.array([0, 1, 2, 3.0])
    q = np.array([[0.0], [10.0], [30.0], [20.0]])
    v = cubic.via_velocities(times, q, np.full(q.shape, np.nan))
    assert v[:, 0] == pytest.approx([0, 15, 0, 0])  # average; then slope changes sign
    given = np.full(q.shape, np.nan)
    given[1] = 5.0
    assert cubic.via_velocities(times, q, given)[1, 0] == 5.0


def test_lspb_single_segment():
    assert lspb.min_single_acceleration(60, 3) == pytest.approx(80 / 3, abs=1e-9)
    tb = lspb.single_blend_time(60, 3, 40)
    assert tb == pytest.approx(1.5 - math.sqrt(4800) / 80, abs=1e-9)
    assert tb == pytest.approx(0.633975, abs=1e-6)
    curve = lower(Scheme.LSPB, run([0, 3], [15, 75], blend=40))
    assert curve.sample(np.array([1.5]), 1)[0, 0] == pytest.approx(40 * tb, abs=1e-9)
    assert 40 * tb == pytest.approx(25.358984, abs=1e-6)
    assert lspb.single_blend_time(60, 3, 60) == pytest.approx(0.381966, abs=1e-6)
    with pytest.raises(lspb.LspbInfeasible) as exc:
        lower(Scheme.LSPB, run([0, 3], [15, 75], blend=26))
    assert exc.value.acceleration == pytest.approx(80 / 3, rel=1e-9)


def test_lspb_single_segment_downward_mirrors_upward():
    up = lower(Scheme.LSPB, run([0, 3], [15, 75], blend=40))
    down = lower(Scheme.LSPB, run([0, 3], [75, 15], blend=40))
    t = np.linspace(0, 3, 31)
    assert down.sample(t)[:, 0] == pytest.approx(90 - up.sample(t)[:, 0], abs=1e-9)
    assert down.breaks == pytest.approx(up.breaks, abs=1e-12)


def test_lspb_through_vias_craig():
    times, q = np.array([0, 2, 3, 6.0]), np.array([10, 35, 25, 10.0])
    b = lspb.joint_blends(times, q, np.full(4, 50.0))
    expected_blend = [2 - math.sqrt(3), 0.467949, 0.098275, 3 - math.sqrt(8.4)]
    assert b.blend[[0, 3]] == pytest.approx(expected_blend[0:4:3], abs=1e-9)
    assert b.blend == pytest.approx(expected_blend, abs=1e-6)
    assert b.velocity == pytest.approx([13.397460, -10, -5.086233], abs=1e-6)
    assert b.velocity[1] == -10.0
    assert b.linear == pytest.approx([1.498076, 0.716888, 2.849138], abs=1e-6)
    curve = lower(Scheme.LSPB, run(times, q, blend=50))
    assert curve.sample(np.array([1.0]))[0, 0] == pytest.approx(
        35 - 25 / (2 - b.blend[0] / 2), abs=1e-9
    )
    assert curve.sample(np.array([1.0]))[0, 0] == pytest.approx(21.602540, abs=1e-6)
    # via points are approached, not passed; start and goal are reached at rest
    assert curve.sample(np.array([2.0]))[0, 0] != pytest.approx(35, abs=1e-3)
    assert curve.sample(np.array([0.0, 6.0]))[:, 0] == pytest.approx([10, 10], abs=1e-9)
    assert curve.sample(np.array([0.0, 6.0]), 1)[:, 0] == pytest.approx([0, 0], abs=1e-9)


def test_lspb_through_vias_infeasible_names_least_acceleration():
    times, q = np.array([0, 0.5, 1.0]), np.array([0, 10, 0.0])
    with pytest.raises(lspb.LspbInfeasible) as exc:
        lower(Scheme.LSPB, run(times, q, blend=20))
    need = exc.value.acceleration
    ok = lspb.joint_blends(times, q, np.full(3, need * (1 + 1e-9)))
    assert lspb.infeasible_segment(ok) is None
    bad = lspb.joint_blends(times, q, np.full(3, need * (1 - 1e-6)))
    assert lspb.infeasible_segment(bad) is not None


def test_quintic_rest_to_rest():
    curve = lower(Scheme.QUINTIC, run([0, 3], [15, 75]))
    t = np.linspace(0, 3, 30001)
    v, a = curve.sample(t, 1)[:, 0], curve.sample(t, 2)[:, 0]
    assert curve.sample(np.array([1.5]), 1)[0, 0] == pytest.approx(15 * 60 / (8 * 3), abs=1e-9)
    assert v.max() == pytest.approx(37.5, abs=1e-9)
    assert np.abs(a).max() == pytest.approx(200 / (3 * math.sqrt(3)), abs=1e-6)


def test_quintic_boundary_velocity_and_acceleration():
    c = quintic.coefficients(
        *(np.array([x]) for x in (1.0, 4.0)),
        2.0,
        np.array([0.5]),
        np.array([-1.0]),
        np.array([2.0]),
        np.array([0.3]),
    )
    from trajc.piecewise import Piecewise

    curve = Piecewise(np.array([0, 2.0]), c[None])
    ends = np.array([0.0, 2.0])
    assert curve.sample(ends, 0)[:, 0] == pytest.approx([1, 4], abs=1e-12)
    assert curve.sample(ends, 1)[:, 0] == pytest.approx([0.5, -1], abs=1e-12)
    assert curve.sample(ends, 2)[:, 0] == pytest.approx([2, 0.3], abs=1e-12)


def test_spline_clamped_end_velocities():
    times = np.array([0, 1, 2.5, 3.0])
    q = np.array([[0.0], [1.0], [-1.0], [2.0]])
    v = spline.knot_velocities(times, q, np.array([0.3]), np.array([-0.2]))
    assert v[[0, -1], 0] == pytest.approx([0.3, -0.2])


@pytest.mark.parametrize("order", range(8))
def test_derivative_coefficients_match_numpy_polynomial(order):
    from trajc.piecewise import derivative

    coeffs = np.random.default_rng(order).normal(size=(5, 3, 7))
    got = derivative(coeffs, order)
    assert got.shape == coeffs.shape
    for i in range(5):
        for j in range(3):
            want = np.polynomial.polynomial.polyder(coeffs[i, j], order)
            np.testing.assert_allclose(got[i, j, : len(want)], want, rtol=1e-14)
            assert not np.any(got[i, j, max(len(want), 7 - order) :])


@pytest.mark.parametrize("order", range(3))
def test_sampling_piece_by_piece_gives_the_numbers_of_sampling_time_by_time(order):
    """Piecewise.sample over a fine ordered grid (evaluated piece by piece) gives the same
    floats as each time's own piece's polynomial; unordered times take the other path."""
    from trajc.piecewise import BY_PIECE, Piecewise, derivative, horner

    rng = np.random.default_rng(order)
    breaks = np.cumsum(np.concatenate([[0.0], rng.uniform(0.5, 2.0, size=4)]))
    curve = Piecewise(breaks, rng.normal(size=(4, 3, 6)))
    t = np.linspace(-0.1, breaks[-1] + 0.1, 4 * BY_PIECE * 3 + 1)  # clamped at the ends
    clipped = np.clip(t, breaks[0], breaks[-1])
    idx = curve.piece_index(clipped)
    want = horner(derivative(curve.coeffs, order)[idx], clipped - breaks[idx])
    np.testing.assert_array_equal(curve.sample(t, order), want)
    shuffled = rng.permutation(len(t))
    np.testing.assert_array_equal(curve.sample(t[shuffled], order), want[shuffled])


def test_a_sampler_gives_the_numbers_of_each_time_s_own_piece():
    """Piecewise.sampler: several orders at once, at times in and out of order and outside
    the curve, and the pieces' starts and ends, are each bitwise Horner's rule on the time's
    own piece of the derivative (`horner(derivative(coeffs, k)[idx], τ)`), as `sample` is."""
    from trajc.piecewise import BY_PIECE, Piecewise, derivative, horner

    rng = np.random.default_rng(7)
    breaks = np.cumsum(np.concatenate([[0.0], rng.uniform(1e-3, 2.0, size=40)]))
    coeffs = rng.normal(size=(40, 3, 6)) * 10.0 ** rng.integers(-4, 4, (40, 3, 6))
    curve = Piecewise(breaks, coeffs)
    sampler = curve.sampler((0, 1, 2, 3))

    def own_piece(t, order):
        clipped = np.clip(t, breaks[0], breaks[-1])
        idx = curve.piece_index(clipped)
        return horner(derivative(coeffs, order)[idx], clipped - breaks[idx])

    fine = np.linspace(-0.5, breaks[-1] + 0.5, 40 * BY_PIECE * 2)  # piece by piece
    for t in (fine, rng.permutation(fine), rng.uniform(-1.0, breaks[-1] + 1.0, 999), breaks):
        for order, got in zip((2, 0, 3), sampler.samples(t, (2, 0, 3))):
            np.testing.assert_array_equal(got, own_piece(t, order))
    for order in range(4):
        ends = horner(derivative(coeffs, order), np.diff(breaks))
        np.testing.assert_array_equal(sampler.at_ends(order), ends)
        np.testing.assert_array_equal(sampler.at_starts(order), own_piece(breaks[:-1], order))
