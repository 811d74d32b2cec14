"""A spline that starts and ends with the acceleration it is given (Biagiotti & Melchiorri
§4.4.4, one added knot per imposed end): zero where a jerk limit is known, so it leaves a rest
or meets a C² neighbour without an acceleration step."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import sized
from hypothesis import given, settings
from hypothesis import strategies as st

from trajc.schemes import RunInput, spline


def _run(times, q, acc=None, jerk=None) -> RunInput:
    t = np.asarray(times, float)
    q = np.asarray(q, float).reshape(len(t), -1)
    nan = np.full(q.shape, np.nan)
    a = nan.copy()
    if acc is not None:
        a[[0, -1]] = np.asarray(acc, float).reshape(2, -1)
    limits = None
    if jerk is not None:
        inf = np.full(q.shape[1], np.inf)
        limits = (inf, inf, np.asarray(jerk, float))
    return RunInput(t, q, nan, a, nan, limits)


def _continuity(curve) -> tuple[float, float, float]:
    inner = curve.breaks[1:-1]
    jumps = [
        np.max(np.abs(curve.at_ends(order)[:-1] - curve.sample(inner, order)), initial=0.0)
        for order in (0, 1, 2)
    ]
    return tuple(jumps)  # type: ignore[return-value]


def test_a_known_jerk_limit_starts_and_ends_the_spline_without_acceleration():
    times, q = [0.0, 1.0, 2.5, 3.0], [0.0, 1.0, -1.0, 2.0]
    free = spline.lower_run(_run(times, q))
    held = spline.lower_run(_run(times, q, jerk=[100.0]))
    assert abs(free.sample(np.array([0.0]), 2)[0, 0]) > 1  # the clamped spline's own
    ends = held.sample(np.array([0.0, 3.0]), 2)[:, 0]
    assert ends == pytest.approx([0, 0], abs=1e-12)
    assert held.sample(np.array(times), 0)[:, 0] == pytest.approx(q, abs=1e-12)
    assert held.sample(np.array([0.0, 3.0]), 1)[:, 0] == pytest.approx([0, 0], abs=1e-12)
    assert max(_continuity(held)) < 1e-9
    assert len(held.breaks) == len(times) + 2


def test_without_a_jerk_limit_the_spline_is_the_textbook_clamped_one():
    times, q = [0.0, 1.0, 2.5], [0.0, 1.0, -1.0]
    got = spline.lower_run(_run(times, q, acc=[0.5, 0.5]))  # a neighbour's, not imposed
    assert len(got.breaks) == 3
    v = spline.knot_velocities(np.array(times), np.array(q)[:, None], np.zeros(1), np.zeros(1))
    assert got.sample(np.array([1.0]), 1)[0, 0] == pytest.approx(v[1, 0], abs=1e-15)


def test_given_end_accelerations_are_met_and_free_joints_keep_the_clamped_spline():
    times = [0.0, 0.8, 2.0]
    q = np.array([[0.0, 0.3], [0.5, -0.2], [0.2, 0.4]])
    acc = np.array([[0.7, 0.0], [-1.1, 0.0]])
    got = spline.lower_run(_run(times, q, acc=acc, jerk=[100.0, np.inf]))  # joint 2: free
    plain = spline.lower_run(_run(times, q))
    ends = got.sample(np.array([0.0, 2.0]), 2)
    assert ends[:, 0] == pytest.approx([0.7, -1.1], abs=1e-12)
    t = np.linspace(0, 2, 101)
    np.testing.assert_allclose(got.sample(t)[:, 1], plain.sample(t)[:, 1], atol=1e-12)
    assert max(_continuity(got)) < 1e-9


def test_a_single_segment_rest_to_rest_peaks_at_the_quintics_velocity():
    got = spline.lower_run(_run([0.0, 2.0], [1.0, 3.0], jerk=[50.0]))
    assert got.breaks == pytest.approx([0, 0.4, 1.6, 2])
    t = np.linspace(0, 2, 4001)
    assert np.max(got.sample(t, 1)) == pytest.approx(1.875 * 2 / 2, rel=1e-6)
    assert got.sample(np.array([0.0, 2.0]), 2)[:, 0] == pytest.approx([0, 0], abs=1e-12)
    assert got.sample(np.array([2.0]))[0, 0] == pytest.approx(3.0, abs=1e-12)


@settings(max_examples=sized(60), deadline=None)
@given(
    st.lists(st.floats(0.2, 3.0), min_size=1, max_size=6),
    st.data(),
)
def test_end_accelerations_hold_for_any_knots(durations, data):
    times = np.concatenate([[0.0], np.cumsum(durations)])
    q = np.array(data.draw(st.lists(st.floats(-3, 3), min_size=len(times), max_size=len(times))))
    a0, a1 = data.draw(st.floats(-5, 5)), data.draw(st.floats(-5, 5))
    got = spline.lower_run(_run(times, q, acc=[a0, a1], jerk=[1.0]))
    assert got.sample(times[[0, -1]], 2)[:, 0] == pytest.approx([a0, a1], abs=1e-8)
    assert got.sample(times, 0)[:, 0] == pytest.approx(q, abs=1e-9)
    assert got.sample(times[[0, -1]], 1)[:, 0] == pytest.approx([0, 0], abs=1e-9)
    scale = 1 + np.max(np.abs(got.sample(np.linspace(0, times[-1], 50), 2)))
    jumps = _continuity(got)
    assert jumps[0] < 1e-9 and jumps[1] < 1e-9 * scale and jumps[2] < 1e-8 * scale
