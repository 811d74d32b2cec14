"""Time-optimal timing under jerk limits (`trajc.timeopt_jerk`, verified by
`trajc.optimal.verified_jerk_profile`): the emitted pieces keep velocity, acceleration, jerk
(and torque) on dense samples and by their exact extremes, the acceleration is continuous, a
straight line takes the synchronised double-S's duration, and no timing beats the
velocity/acceleration optimum."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import EXAMPLES, sized
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from trajc import double_s, optimal, timeopt
from trajc.compiler import compile_task
from trajc.extremes import piece_extremes
from trajc.limits import Limits

ROBOTS = EXAMPLES.parent / "robots"
NAMES = ("j1", "j2", "j3")
#: within this of the limits: the tolerance the issue states for dense samples
TOLERANCE = 1e-9


def limits(v, a, j, effort=None) -> Limits:
    n = len(v)
    inf = np.full(n, np.inf)
    e = inf if effort is None else np.asarray(effort, dtype=np.float64)
    return Limits(-inf, inf, *(np.asarray(x, dtype=np.float64) for x in (v, a, j)), e)


def assert_within(curve, lim: Limits) -> None:
    """Dense samples and exact piece extremes within the limits; acceleration continuous."""
    t = np.linspace(curve.start, curve.end, 40_001)
    for order, bound in ((1, lim.velocity), (2, lim.acceleration), (3, lim.jerk)):
        assert np.max(np.abs(curve.sample(t, order)) / bound) <= 1 + TOLERANCE
        ext = piece_extremes(curve.coeffs, curve.durations, order)
        assert np.max(np.maximum(np.abs(ext.lo), np.abs(ext.hi)) / bound) <= 1 + TOLERANCE
    left, right = curve.at_ends(2)[:-1], curve.sample(curve.breaks[1:-1], 2)
    scale = 1 + np.abs(left).max()
    assert np.max(np.abs(left - right)) <= 1e-9 * scale, "acceleration steps at a break"
    assert np.abs(curve.sample(np.array([curve.start, curve.end]), 2)).max() <= 1e-9 * scale


@pytest.mark.parametrize(
    ("delta", "v", "a", "j"),
    [
        ([1.0, 0.5, -0.8], [2.0, 2.0, 2.0], [10.0, 10.0, 10.0], [5000.0, 5000.0, 5000.0]),
        ([0.3, 0.0, 0.1], [1.0, 1.0, 1.0], [5.0, 5.0, 5.0], [20.0, 20.0, 20.0]),  # jerk binds
        ([0.05, 0.02, 0.0], [3.0, 3.0, 3.0], [20.0, 20.0, 20.0], [500.0, 500.0, 500.0]),
    ],
)
def test_a_straight_line_takes_the_synchronised_double_s_duration(delta, v, a, j):
    """On a straight joint-space line the jerk-limited optimum is the double-S of s with the
    tightest ratios of the limits (`double_s.synchronised`): trajc's timing is within 0.1 %
    of it, never shorter, and keeps every limit."""
    q0 = np.array([0.1, -0.2, 0.3])
    q1 = q0 + np.array(delta)
    path = timeopt.chord_path(np.stack([q0, q1]))
    lim = limits(v, a, j)
    profile, _ = optimal.verified_jerk_profile(path, lim, NAMES)
    axes = [double_s.AxisLimits(*map(float, x)) for x in zip(v, a, j)]
    closed = double_s.synchronised(q0, q1, np.zeros(3), np.zeros(3), axes).duration
    assert closed * (1 - 1e-9) <= profile.duration <= closed * 1.001  # measured 2e-4, 1e-7, 3e-6
    curve = profile.lower(path, 0.0)
    assert_within(curve, lim)
    assert curve.sample(np.array([curve.end]))[0] == pytest.approx(q1, abs=1e-12)


def test_never_faster_than_the_velocity_acceleration_optimum_and_close_to_it():
    """Franka-like limits on a curved three-point path: the jerk limit costs time (the v+a
    optimum is a lower bound) but at these jerk limits less than 5 %."""
    points = np.array([[0.0, 0.0, 0.0], [0.6, -0.4, 0.3], [1.1, 0.2, -0.2]])
    path = timeopt.chord_path(points)
    v, a = np.array([2.0, 2.0, 2.5]), np.array([15.0, 7.5, 10.0])
    lim = limits(v, a, 500 * a)
    va, _ = optimal.verified_profile(path, limits(v, a, np.full(3, np.inf)), NAMES)
    profile, _ = optimal.verified_jerk_profile(path, lim, NAMES)
    assert va.duration * (1 - 1e-6) <= profile.duration <= va.duration * 1.05
    assert_within(profile.lower(path, 0.0), lim)


@settings(max_examples=sized(4), deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.lists(st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3), min_size=2, max_size=4).filter(
        lambda p: np.all(np.linalg.norm(np.diff(np.array(p), axis=0), axis=1) > 0.05)
    ),
    st.floats(20.0, 2000.0),
)
def test_random_short_paths_keep_every_limit_with_continuous_acceleration(points, jerk):
    path = timeopt.chord_path(np.array(points))
    lim = limits([1.5, 2.0, 2.5], [6.0, 8.0, 10.0], [jerk, 1.5 * jerk, 2 * jerk])
    profile, _ = optimal.verified_jerk_profile(path, lim, NAMES)
    curve = profile.lower(path, 0.0)
    assert_within(curve, lim)
    # the path's way-points are passed: they are nodes of the timing
    hit = curve.sample(profile.time_at(path.knots))
    assert np.abs(hit - np.array(points)).max() <= 1e-9


def test_the_final_stretch_leaves_no_rounding_overshoot():
    """Found by the campaign above: settled at 1.0019 of the jerk limit, stretched by its
    cube root, the lowered pieces still reached 1 + 1.3e-9 of it (rounding on the short steps
    next to the rest); what is left now goes by a further stretch."""
    path = timeopt.chord_path(np.array([[0, 0, 0], [0, -0.5524885029340044, 0], [0, 0.9375, 1]]))
    lim = limits([1.5, 2.0, 2.5], [6.0, 8.0, 10.0], [20.0, 30.0, 40.0])
    profile, _ = optimal.verified_jerk_profile(path, lim, NAMES)
    curve = profile.lower(path, 0.0)
    jerk = piece_extremes(curve.coeffs, curve.durations, 3)
    assert np.max(np.maximum(np.abs(jerk.lo), np.abs(jerk.hi)) / lim.jerk) <= 1.0
    assert_within(curve, lim)


TASK = (
    f"robot: {ROBOTS / 'panda.urdf'}\n"
    "start: {joints: [0, -45deg, 0, -135deg, 0, 90deg, 45deg]}\n"
    "limits: {acceleration: [15, 7.5, 10, 12.5, 15, 20, 20], jerk: [7500, 3750, 5000, 6250, "
    "7500, 10000, 10000], velocity_scale: 0.8EFFORT}\n"
    "waypoints:\n"
    "  - name: reach\n"
    "    joints: [0.5, -0.5, 0.2, -2.0, 0.1, 1.2, 0.5]\n"
    "    scheme: time-optimal\n"
    "  - name: over\n"
    "    joints: [1.0, 0.0, 0.0, -1.5, 0.0, 1.8, 0.9]\n"
    "    scheme: time-optimal\n"
    "  - name: home\n"
    "    joints: [0, -45deg, 0, -135deg, 0, 90deg, 45deg]\n"
    "    scheme: quintic\n"
    "    duration: 2.5\n"
)


@pytest.mark.parametrize("effort", ["", ", effort_scale: 0.4"])
def test_a_task_with_jerk_limits_compiles_within_them_torque_included(tmp_path, effort):
    """The task's `limits.jerk` reaches the time-optimal step: the report (exact extremes,
    torque by inverse dynamics) finds no violation, acceleration steps included, and the
    jerk limit binds somewhere (the timing is time-optimal, not merely slow)."""
    task = tmp_path / "jerk.yaml"
    task.write_text(TASK.replace("EFFORT", effort))
    c = compile_task(task)
    assert c.report.ok, [v.kind for v in c.report.violations]
    lim = c.plan.limits
    curve = c.trajectory.curve
    ext = piece_extremes(curve.coeffs, curve.durations, 3)
    jerk = np.maximum(np.abs(ext.lo), np.abs(ext.hi)) / lim.jerk
    assert 0.9 < jerk.max() <= 1 + TOLERANCE
    # and the report says where it binds
    active = [
        a for seg in c.trajectory.segments if seg.time_optimal for a in seg.time_optimal.active
    ]
    assert any(label.startswith("jerk ") for _, _, label in active)
    # the run passes the via
    q = c.trajectory.sample(np.array([c.plan.times[1]]))[0]
    assert np.allclose(q, c.plan.positions[1], atol=1e-9)


MOVING_END = (
    f"robot: {ROBOTS / 'panda.urdf'}\n"
    "start: {joints: [0, -45deg, 0, -135deg, 0, 90deg, 45deg]}\n"
    "limits: {acceleration: [6, 4, 6, 5, 8, 8, 8], jerk: 2000, velocity_scale: 0.8}\n"
    "waypoints:\n"
    "  - name: a\n"
    "    joints: [0.5, -0.5, 0.2, -2.0, 0.1, 1.2, 0.5]\n"
    "    scheme: time-optimal\n"
    "    velocity: [0.4, 0.2, 0.0, 0.3, 0.0, 0.2, 0.1]\n"
    "  - name: b\n"
    "    joints: [1.0, 0.0, 0.0, -1.5, 0.0, 1.8, 0.9]\n"
    "    scheme: quintic\n"
    "    duration: 1.5\n"
)


def test_a_jerk_limited_run_ending_moving_hands_its_acceleration_to_the_next(tmp_path):
    """At a moving end s̈ = 0 but the curved path still accelerates the joints (q''·ṡ²): the
    quintic after it starts with that acceleration, so nothing steps at the way-point."""
    task = tmp_path / "moving.yaml"
    task.write_text(MOVING_END)
    c = compile_task(task)
    assert c.report.ok, [v.message(True) for v in c.report.violations]
    t = float(c.plan.times[1])
    left, right = c.trajectory.sample(np.array([t - 1e-12, t]), 2)
    assert np.abs(left).max() > 0.1  # the path bends there
    assert np.abs(left - right).max() <= 1e-8  # 1e-12 s before it: the jerk (≤ 2000) moves it
    speed = c.trajectory.sample(np.array([t]), 1)[0]
    assert speed == pytest.approx([0.4, 0.2, 0.0, 0.3, 0.0, 0.2, 0.1], abs=1e-9)


def test_a_joint_without_a_jerk_limit_is_left_unbounded_in_jerk_only():
    points = np.array([[0.0, 0.0, 0.0], [0.6, -0.4, 0.3], [1.1, 0.2, -0.2]])
    path = timeopt.chord_path(points)
    lim = limits([2.0, 2.0, 2.5], [15.0, 7.5, 10.0], [200.0, np.inf, 300.0])
    profile, margin = optimal.verified_jerk_profile(path, lim, NAMES)
    assert margin >= 1.0 and np.isfinite(margin)
    assert_within(profile.lower(path, 0.0), lim)
