"""LSPB with jerk-limited blends (trajc.schemes.jerk_blends): Craig's lines, with every blend's
acceleration trapezoidal within the blend acceleration and the jerk limit."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from conftest import DATA, sized
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq

from trajc.schemes import RunInput, Scheme, jerk_blends, lower, lspb

#: Craig's via-point example (DESIGN.md), degrees
TIMES, Q, ACC = np.array([0, 2, 3, 6.0]), np.array([10, 35, 25, 10.0]), 50.0


def run(times, q, acc, jerk) -> RunInput:
    q = np.asarray(q, float).reshape(len(times), -1)
    nan = np.full(q.shape, np.nan)
    jerks = None if jerk is None else np.full(q.shape[1], jerk)
    return RunInput(np.asarray(times, float), q, nan, nan, np.full(q.shape, acc), None, jerks)


def linear_phases(times: np.ndarray, b: lspb.JointBlends) -> list[tuple[float, float]]:
    """(start, end) of each linear phase, s."""
    n = len(times)
    out = []
    for k in range(n - 1):
        lo = times[k] + (b.blend[k] if k == 0 else b.blend[k] / 2)
        hi = times[k + 1] - (b.blend[k + 1] if k == n - 2 else b.blend[k + 1] / 2)
        out.append((lo, hi))
    return out


def check_bounds(curve, acc: float, jerk: float, times, q, samples: int = 20001) -> None:
    """Rest at both ends on the end points; position, velocity and acceleration continuous
    at every break; |q̈| ≤ θ̈ and |q⃛| ≤ J on a dense sampling."""
    size = 1 + float(np.max(np.abs(q)))
    assert np.allclose(curve.sample(times[[0, -1]]), q[[0, -1]], atol=1e-9 * size)
    for order in (1, 2):
        assert np.allclose(curve.sample(times[[0, -1]], order), 0.0, atol=1e-9 * (size + acc))
    inner = curve.breaks[1:-1]
    for order, tol in ((0, 1e-9 * size), (1, 1e-9 * (size + acc)), (2, 1e-9 * acc)):
        left, right = curve.at_ends(order)[:-1], curve.sample(inner, order)
        assert np.all(np.abs(left - right) <= tol + 1e-7 * np.abs(right)), order
    t = np.linspace(curve.start, curve.end, samples)
    t = np.unique(np.concatenate([t, curve.breaks]))
    assert np.max(np.abs(curve.sample(t, 2))) <= acc * (1 + 1e-9)
    assert np.max(np.abs(curve.sample(t, 3))) <= jerk * (1 + 1e-9)


def test_without_a_jerk_limit_the_blends_are_craigs():
    b = lspb.joint_blends(TIMES, Q, np.full(4, ACC))
    assert b.blend[[0, 3]] == pytest.approx([2 - math.sqrt(3), 3 - math.sqrt(8.4)], abs=1e-9)
    assert np.all(b.jerk_time == 0.0)
    parabolic = lower(Scheme.LSPB, run(TIMES, Q, ACC, None))
    unbounded = lower(Scheme.LSPB, run(TIMES, Q, ACC, math.inf))
    assert parabolic.degree == 2
    assert np.array_equal(parabolic.breaks, unbounded.breaks)
    assert np.array_equal(parabolic.coeffs, unbounded.coeffs)


@pytest.mark.parametrize("jerk", [500.0, 100.0, 60.0])
def test_craig_vias_with_a_jerk_limit(jerk):
    """Full ramps at 500°/s³, triangular ones among them at 100 and 60°/s³."""
    b = lspb.joint_blends(TIMES, Q, np.full(4, ACC), jerk)
    assert lspb.infeasible_segment(b) is None
    curve = lower(Scheme.LSPB, run(TIMES, Q, ACC, jerk))
    assert curve.degree == 3
    check_bounds(curve, ACC, jerk, TIMES, Q)
    # interior lines are Craig's, Δq/t_d through their way-points
    assert b.velocity[1] == -10.0
    # the first and last lines pass the vias at their times (eq. 7.27, 7.30) at the velocity
    # that covers the distance with the longer end blends
    assert b.velocity[0] * (2 - b.blend[0] / 2) == pytest.approx(25, abs=1e-9)
    assert b.velocity[-1] * (3 - b.blend[-1] / 2) == pytest.approx(-15, abs=1e-9)
    anchors = [(TIMES[1], Q[1]), (TIMES[1], Q[1]), (TIMES[2], Q[2])]
    for k, (lo, hi) in enumerate(linear_phases(TIMES, b)):
        assert hi > lo
        t = np.linspace(lo, hi, 11)
        line = anchors[k][1] + b.velocity[k] * (t - anchors[k][0])
        assert curve.sample(t)[:, 0] == pytest.approx(line, abs=1e-9)
    # each blend grows by θ̈/J where its ramp is full, else takes 2√(|Δv|/J)
    dv = np.abs(np.diff(np.concatenate([[0.0], b.velocity, [0.0]])))
    full = dv >= ACC**2 / jerk
    expected = np.where(full, dv / ACC + ACC / jerk, 2 * np.sqrt(dv / jerk))
    assert b.blend == pytest.approx(expected, rel=1e-12)
    if jerk < 100.5:
        assert not np.all(full)


def test_a_jerk_limited_blend_ends_where_the_parabolic_one_of_its_duration_does():
    """Point symmetry: same Δv, same duration ⇒ same end position (so the lines stay)."""
    q0, v0, dv, tb = 0.3, -1.2, 2.5, 0.8
    for tj in (0.0, 0.1, 0.4):
        pieces = jerk_blends.pieces(1.0, q0, v0, dv, jerk_blends.Ramp(tb, tj))
        ends = [t for t, _ in pieces[1:]] + [1.0 + tb]
        start, c = pieces[-1]
        tau = ends[-1] - start
        end_q = sum(ck * tau**k for k, ck in enumerate(c))
        end_v = sum(k * ck * tau ** (k - 1) for k, ck in enumerate(c) if k)
        assert end_q == pytest.approx(q0 + (v0 + dv / 2) * tb, abs=1e-14)
        assert end_v == pytest.approx(v0 + dv, abs=1e-14)


def _covered(v: float, duration: float, acc: float, jerk: float, share: float) -> float:
    return v * (duration - share * jerk_blends.ramp(v, acc, jerk).duration)


@pytest.mark.parametrize("share", [0.5, 1.0])
@pytest.mark.parametrize(
    "delta, duration, acc, jerk",
    [
        (1.0, 2.0, 2.0, 20.0),  # full ramp
        (0.01, 2.0, 2.0, 20.0),  # triangular (v < θ̈²/J)
        (0.2, 1.0, 5.0, 10.0),  # triangular, jerk-bound
        (-0.8, 1.5, 3.0, 100.0),  # downward
    ],
)
def test_end_velocity_against_a_numeric_root(delta, duration, acc, jerk, share):
    v = jerk_blends.end_velocity(delta, duration, acc, jerk, share)
    # the bracket: from rest to the velocity whose end blend fills its room, t_b = T/(2·share)
    top = brentq(
        lambda x: jerk_blends.ramp(x, acc, jerk).duration - duration / (2 * share),
        1e-15,
        acc * duration,
    )
    assert _covered(top, duration, acc, jerk, share) >= abs(delta)
    root = brentq(lambda x: _covered(x, duration, acc, jerk, share) - abs(delta), 0.0, top)
    assert v == pytest.approx(math.copysign(root, delta), rel=1e-10)


def test_end_velocity_is_nan_where_no_blend_fits():
    assert math.isnan(jerk_blends.end_velocity(10.0, 1.0, 2.0, 20.0, 0.5))
    assert math.isnan(jerk_blends.end_velocity(0.5, 1.0, 100.0, 1.0, 1.0))


def test_single_segment_with_a_jerk_limit():
    """15° → 75° in 3 s at 40°/s² (t_b = 0.633975 s parabolic) and 200°/s³."""
    curve = lower(Scheme.LSPB, run([0, 3], [15, 75], 40.0, 200.0))
    check_bounds(curve, 40.0, 200.0, np.array([0, 3.0]), np.array([[15], [75.0]]))
    b = lspb.joint_blends(np.array([0, 3.0]), np.array([15, 75.0]), np.full(2, 40.0), 200.0)
    assert b.blend[0] > 0.633975 + 0.2 - 1e-6  # grown by at least θ̈/J… (a higher V)
    assert b.velocity[0] * (3 - b.blend[0]) == pytest.approx(60, abs=1e-9)
    mid = curve.sample(np.array([1.5]))[0, 0]
    assert mid == pytest.approx(45, abs=1e-9)  # the line passes the midpoint


def test_infeasible_with_a_jerk_limit_names_what_fits():
    times, q = np.array([0, 0.5, 1.0]), np.array([0, 10, 0.0])
    with pytest.raises(lspb.LspbInfeasible) as exc:
        lower(Scheme.LSPB, run(times, q, 120.0, 2000.0))
    need, stretch = exc.value.acceleration, exc.value.stretch
    assert stretch is not None and stretch > 1
    fits = lspb.joint_blends(times * stretch * (1 + 1e-9), q, np.full(3, 120.0), 2000.0)
    assert lspb.infeasible_segment(fits) is None
    short = lspb.joint_blends(times * stretch * (1 - 1e-6), q, np.full(3, 120.0), 2000.0)
    assert lspb.infeasible_segment(short) is not None
    assert need == pytest.approx(137.548907, rel=1e-6)  # parabolic: 106.67 (test_schemes)
    ok = lspb.joint_blends(times, q, np.full(3, need * (1 + 1e-9)), 2000.0)
    assert lspb.infeasible_segment(ok) is None
    low = lspb.joint_blends(times, q, np.full(3, need * (1 - 1e-6)), 2000.0)
    assert lspb.infeasible_segment(low) is not None
    # a jerk limit so low that no blend acceleration helps: only longer durations
    with pytest.raises(lspb.LspbInfeasible) as exc:
        lower(Scheme.LSPB, run(times, q, 120.0, 50.0))
    assert exc.value.acceleration == math.inf and math.isfinite(exc.value.stretch)


@st.composite
def jerk_runs(draw):
    n = draw(st.integers(2, 6))
    durations = draw(st.lists(st.floats(0.2, 4.0), min_size=n - 1, max_size=n - 1))
    times = np.concatenate([[0.0], np.cumsum(durations)])
    q = np.array(draw(st.lists(st.floats(-2.0, 2.0), min_size=n, max_size=n)))
    acc = draw(st.floats(0.5, 20.0))
    jerk = draw(st.floats(1.0, 500.0))
    return times, q, acc, jerk


@settings(max_examples=sized(40), deadline=None)
@given(jerk_runs())
def test_random_vias_stay_within_acceleration_and_jerk(data):
    times, q, acc, jerk = data
    try:
        curve = lower(Scheme.LSPB, run(times, q, acc, jerk))
    except lspb.LspbInfeasible as exc:
        assert exc.stretch is not None
        stretched = times * exc.stretch * (1 + 1e-9)
        curve = lower(Scheme.LSPB, run(stretched, q, acc, jerk))  # the remedy fits
        times = stretched
    check_bounds(curve, acc, jerk, times, q[:, None], samples=4001)
    b = lspb.joint_blends(times, q, np.full(len(q), acc), jerk)
    interior = [(times[k], q[k]) for k in range(len(q) - 1)]
    for k, (lo, hi) in enumerate(linear_phases(times, b)):
        if hi - lo < 1e-9 or len(q) == 2 or k in (0, len(q) - 2):
            continue
        t = np.linspace(lo, hi, 5)  # an interior line: Craig's, through its way-point
        line = interior[k][1] + b.velocity[k] * (t - interior[k][0])
        assert curve.sample(t)[:, 0] == pytest.approx(line, abs=1e-9 * (1 + np.max(np.abs(q))))


def test_unit_ramp_is_the_blend_of_a_unit_velocity_change():
    d, tj = 0.9, 0.2
    x = np.linspace(0, d, 2001)
    f, fd = jerk_blends.unit_ramp(x, d, tj)
    curve_pieces = jerk_blends.pieces(0.0, 0.0, 0.0, 1.0, jerk_blends.Ramp(d, tj))
    starts = np.array([t for t, _ in curve_pieces])
    i = np.clip(np.searchsorted(starts, x, side="right") - 1, 0, len(starts) - 1)
    tau = x - starts[i]
    exact = np.array(
        [sum(c * t**k for k, c in enumerate(curve_pieces[j][1])) for j, t in zip(i, tau)]
    )
    assert f == pytest.approx(exact, abs=1e-14)
    assert f[-1] == pytest.approx(d / 2, abs=1e-15) and fd[[0, -1]] == pytest.approx([0, 1])
    assert f[1000] <= d / 8  # passes its corner nearer than the parabolic blend (d/8)
    assert np.all(np.diff(fd) >= 0)


def test_jerk_ratio_is_the_slowest_joints_jerk_over_acceleration():
    from trajc.limits import Limits, jerk_ratio

    inf = np.inf
    limits = Limits(
        *(np.full(3, x) for x in (-1.0, 1.0, 2.0)),
        np.array([10.0, 5.0, inf]),
        np.array([500.0, 100.0, 50.0]),
        np.full(3, inf),
    )
    assert jerk_ratio(limits) == 20.0  # joint 2: 100/5; joint 3 has no acceleration limit
    unknown = Limits(*(np.full(2, x) for x in (-1.0, 1.0, 2.0, 1.0, inf, inf)))
    assert jerk_ratio(unknown) == inf


def _corner_run(ratio: float):
    from trajc.curves import BlendedLines
    from trajc.rotations import exp

    points = np.array([[0, 0, 0], [0.2, 0, 0], [0.2, 0.2, 0], [0.35, 0.2, 0.1], [0.35, 0, 0.1]])
    rotations = exp(np.array([[0, 0, 0], [0, 0, 0.3], [0, 0.2, 0.3], [0, 0, 0], [0.1, 0, 0]]))
    times = np.array([0, 1.0, 2.0, 3.0, 4.0])
    return BlendedLines(points, rotations, times, 0.8, 2.0, jerk_ratio=ratio)


def test_jerk_limited_windows_keep_the_interior_lines_and_bound_the_tools_jerk():
    parabolic, limited = _corner_run(np.inf), _corner_run(40.0)
    assert parabolic.blend_jerk_times is None
    assert np.all(limited.blend_jerk_times > 0)
    assert np.all(limited.blend_half_widths > parabolic.blend_half_widths)
    assert len(limited.acceleration_steps()) == 0
    # the interior lines (between vias 1–2 and 2–3) are the same lines
    for k in (1, 2):
        lo = max(w.times[k] + w.blend_half_widths[k] for w in (parabolic, limited))
        hi = min(w.times[k + 1] - w.blend_half_widths[k + 1] for w in (parabolic, limited))
        t = np.linspace(lo, hi, 7)
        assert limited.poses(t) == pytest.approx(parabolic.poses(t), abs=1e-12)
    # the tool's acceleration is continuous, within the blend acceleration, its jerk within
    # 40 times it (differences of the exact twist, 0.1 ms apart)
    h = 1e-4
    t = np.arange(0, 4.0 + h / 2, h)
    v = limited.twist(t)[:, :3]
    acc = np.diff(v, axis=0) / h
    jerk = np.diff(acc, axis=0) / h
    assert np.max(np.linalg.norm(acc, axis=1)) <= 0.8 * (1 + 1e-6)
    assert np.max(np.abs(jerk)) <= 0.8 * 40.0 * (1 + 1e-3)


def test_a_single_lines_law_is_jerk_limited():
    from trajc.cartesian import timing

    law = timing(Scheme.LSPB, 0.0, 2.0, 1.5, 1.5 * 25.0)
    check_bounds(law, 1.5, 1.5 * 25.0, np.array([0, 2.0]), np.array([[0.0], [1.0]]))
    assert law.degree == 3


CRAIG_TASK = """robot: @ROBOTS@/planar2r.urdf
controller: {rate: 500}
limits: {jerk: JERK}
defaults: {scheme: lspb, blend: {acceleration: 50deg/s^2}}
start: {joints: [10deg, 0deg]}
waypoints:
  - {name: via1, joints: [35deg, 20deg], duration: 2}
  - {name: via2, joints: [25deg, 30deg], duration: 1}
  - {name: goal, joints: [10deg, 0deg], duration: 3}
"""


def test_a_task_with_a_jerk_limit_compiles_within_it(write_task):
    import json

    from numpy.polynomial import polynomial as P

    from trajc import compile_task, writers
    from trajc.validate import LimitKind

    compiled = compile_task(write_task(CRAIG_TASK.replace("JERK", "500deg/s^3")))
    assert compiled.report.ok, compiled.report.violations
    jerk = max(abs(p.value) for p in compiled.report.peaks if p.kind is LimitKind.JERK)
    assert jerk == pytest.approx(math.radians(500), rel=1e-9)
    doc = json.loads(compiled.to_bytes("json", writers.OutputOptions()))
    pieces = [p for s in doc["segments"] for p in s["pieces"]]
    assert {len(p["coefficients"][0]) for p in pieces} == {4}  # the blends' cubic terms
    for p in pieces:
        for j, c in enumerate(p["coefficients"]):
            assert P.polyval(p["dt"], c) == pytest.approx(p["q1"][j], abs=1e-12)


def test_a_jerk_limit_too_low_for_the_durations_names_the_least_stretch(write_task):
    from trajc import compile_task
    from trajc.errors import TaskError

    with pytest.raises(TaskError) as exc:
        compile_task(write_task(CRAIG_TASK.replace("JERK", "2deg/s^3")))
    message = str(exc.value) + " " + (exc.value.hint or "")
    assert "segment 1 'start'→'via1'" in message and "jerk limit" in message
    assert "lengthen the run's durations by ≥ ×" in message


#: the gripper's prismatic lift (0.1 m in 1 s; the spin and finger stay): its lspb messages
#: give metres, its limits m/s² and m/s³
GRIPPER_LSPB = """robot: @DATA@/gripper.urdf
tool: {link: tcp}
LIMITS
defaults: {scheme: lspb, blend: {acceleration: 0.2}}
start: {joints: [0, 0, 0]}
waypoints:
  - {joints: [0.1, 0, 0], duration: 1}
"""


def _lspb_message(write_task, text: str) -> str:
    from trajc import compile_task
    from trajc.errors import TaskError

    with pytest.raises(TaskError) as exc:
        compile_task(write_task(text.replace("@DATA@", str(DATA))))
    return f"{exc.value.message}; {exc.value.hint}"


def test_an_infeasible_lspb_message_gives_every_number_its_unit(write_task):
    # revolute joints, jerk-limited blends: rad/s² and rad/s³ (2°/s³ = 0.0349066 rad/s³)
    message = _lspb_message(write_task, CRAIG_TASK.replace("JERK", "2deg/s^3"))
    stretch = float(re.findall(r"×([\d.e+-]+)$", message)[0])
    assert message == (
        "segment 1 'start'→'via1': lspb blend acceleration 0.872665 rad/s^2 of joint1 leaves "
        "no time for the linear phase; the jerk limit 0.0349066 rad/s^3 of joint1 leaves its "
        f"blends too little time: lengthen the run's durations by ≥ ×{stretch:.6g}"
    )
    # a prismatic joint: m/s² and m/s³; parabolic blends need 4·0.1 m/(1 s)² = 0.4 m/s²
    parabolic = _lspb_message(write_task, GRIPPER_LSPB.replace("LIMITS", ""))
    assert parabolic == (
        "segment 1 'start'→'wp1': lspb blend acceleration 0.2 m/s^2 of lift leaves no time for "
        "the linear phase; needs θ̈ ≥ 4|Δθ|/t² = 0.4 m/s^2; raise the blend acceleration or "
        "lengthen the duration to ≥ 1.41421 s"
    )
    limited = _lspb_message(write_task, GRIPPER_LSPB.replace("LIMITS", "limits: {jerk: 5}"))
    least, longer = (float(x) for x in re.findall(r"≥ ([\d.e+-]+)", limited))
    assert limited == (
        "segment 1 'start'→'wp1': lspb blend acceleration 0.2 m/s^2 of lift leaves no time for "
        f"the linear phase; with the jerk limit 5 m/s^3 of lift, raise its blend acceleration "
        f"to ≥ {least:.6g} m/s^2 or lengthen the duration to ≥ {longer:.6g} s"
    )
    assert least > 0.4 and longer > math.sqrt(4 * 0.1 / 0.2)  # the jerk phases cost time


def _line_points(length: float, n: int) -> np.ndarray:
    """n TCP poses (4, 4) `length` m apart on the x axis, orientation fixed."""
    points = np.tile(np.eye(4), (n, 1, 1))
    points[:, 0, 3] = length * np.arange(n)
    return points


def test_a_jerk_limited_end_window_too_tight_names_the_least_acceleration():
    from trajc.curves import BlendedLines, BlendInfeasible

    points = _line_points(0.3, 3)[:, :3, 3]
    rotations = np.tile(np.eye(3), (3, 1, 1))
    times = np.array([0, 2.0, 4.0])
    with pytest.raises(BlendInfeasible) as exc:
        BlendedLines(points, rotations, times, 0.1, jerk_ratio=500.0)
    text = str(exc.value)
    least = float(text.split("≥ ")[1].split(" ")[0])
    assert least > 0.15  # the parabolic least, 2·|Δ|/T², raised by the jerk phase
    BlendedLines(points, rotations, times, least * (1 + 1e-5), jerk_ratio=500.0)


@pytest.mark.parametrize("ratio", [math.inf, 500.0])
@pytest.mark.parametrize("turning", [False, True])
def test_an_end_window_too_tight_gives_the_least_acceleration_in_its_unit(turning, ratio):
    """The least blend acceleration of an end window is the tool's linear one (m/s²) on a
    line, its angular one (rad/s²) on a pure turn: 0.3 m or 0.3 rad per 2 s segment, so
    2·0.3/2² = 0.15 with parabolic windows, more with jerk-limited ones."""
    from trajc.curves import BlendedLines, BlendInfeasible
    from trajc.rotations import exp

    times = np.array([0, 2.0, 4.0])
    if turning:
        points = np.zeros((3, 3))
        rotations = exp(np.outer([0.0, 0.3, 0.6], [0, 0, 1.0]))
        args: tuple[float, ...] = (math.inf, 0.1)  # only the angular blend acceleration
    else:
        points, rotations = _line_points(0.3, 3)[:, :3, 3], np.tile(np.eye(3), (3, 1, 1))
        args = (0.1,)
    with pytest.raises(BlendInfeasible) as exc:
        BlendedLines(points, rotations, times, *args, jerk_ratio=ratio)
    least = float(re.findall(r"≥ ([\d.e+-]+)", str(exc.value))[0])
    unit = "rad/s^2" if turning else "m/s^2"
    assert str(exc.value) == f"needs a blend acceleration ≥ {least:.6g} {unit} for this duration"
    assert least == pytest.approx(0.15) if math.isinf(ratio) else least > 0.15


def test_a_lines_law_too_weak_for_its_duration_names_the_least_acceleration():
    from trajc.curves import BlendInfeasible, CartesianRunSpec

    def spec(blend: float) -> CartesianRunSpec:
        return CartesianRunSpec(_line_points(0.3, 2), Scheme.LSPB, blend=blend, jerk_ratio=5.0)

    with pytest.raises(BlendInfeasible) as exc:
        spec(0.25).curve(np.array([0.0, 2.0]))
    least = float(str(exc.value).split("≥ ")[1].split(" ")[0])
    assert least > 0.3  # parabolic: 4·|Δ|/T² = 0.3 m/s², raised by the jerk phases
    spec(least * (1 + 1e-5)).curve(np.array([0.0, 2.0]))  # must not raise


#: test_blends' approach and retreat (0.15 m down to 'pick', a reversal it stops at, 0.15 m
#: up, 1 s each) on the Panda with its bundled figures: the laws' jerk phases (2 ms) end
#: 6 µs beside controller samples (0.25100605 s, 0.747 − 6e-6 s, …)
APPROACH_RETREAT = """robot: @ROBOTS@/panda.urdf
tool: {link: panda_link8, offset: {xyz: [0, 0, 0.1034], rpy: [0, 0, -45deg]}}
station: {pose: {xyz: [0.30, -0.25, 0.0], rpy: [0, 0, 0]}}
start: {pose: {xyz: [0.10, 0.10, 0.20], rpy: [180deg, 0, 0]},
        seed: [0, -45deg, 0, -135deg, 0, 90deg, 45deg]}
controller: {rate: 1000}
limits: {velocity_scale: 0.5}
defaults: {space: cartesian, scheme: lspb, blend: {acceleration: 0.8}}
waypoints:
  - {name: pick, pose: {xyz: [0.10, 0.10, 0.05], rpy: [180deg, 0, 0]}, duration: 1.0}
  - {name: lift, pose: {xyz: [0.10, 0.10, 0.20], rpy: [180deg, 0, 0]}, duration: 1.0}
"""


def test_cartesian_lspb_approach_and_retreat_stays_within_the_jerk_figures(write_task):
    """Joint jerk ≤ J·(1 + 1e-9) at 10 samples per controller period and no step
    violations: a quintic Hermite piece 6 µs long between a law break and a controller
    sample made 37463 rad/s³ of panda_joint2 (limit 3750) and false 1e-9 acceleration
    steps from 1e-10 of IK error."""
    pytest.importorskip("trajc.ik")
    from trajc import compile_task

    compiled = compile_task(write_task(APPROACH_RETREAT))
    plan, curve = compiled.plan, compiled.trajectory.curve
    assert np.all(np.isfinite(plan.limits.jerk)) and plan.rate == 1000
    # the case itself: the first law's jerk phases end within 10 µs of controller samples
    law = plan.cartesian[0].spec.curve(plan.times[:2], 1.0).law
    off = np.abs(law.breaks * 1000 - np.round(law.breaks * 1000))
    assert np.any((off > 0) & (off < 1e-2))
    t0, t1 = float(curve.breaks[0]), float(curve.breaks[-1])
    t = np.linspace(t0, t1, round((t1 - t0) * 10_000) + 1)  # 10 per controller period
    ratio = np.abs(curve.sample(t, 3)) / plan.limits.jerk
    assert np.max(ratio) <= 1 + 1e-9, (np.max(ratio), t[np.argmax(np.max(ratio, axis=1))])
    steps = [v for v in compiled.report.violations if "steps by" in v.hint]
    assert not steps, [v.hint for v in steps]
    assert compiled.report.ok, compiled.report.violations


def test_run_knots_keep_every_break_and_no_sample_within_half_a_period_of_one():
    from trajc.lowering import KNOT_GAP_PERIODS, knot_times, run_knots

    rate, period = 1000.0, 1e-3
    breaks = np.array([0.0, 0.002, 0.25100605, 0.25300605, 0.74699395, 0.74899395, 0.998, 1.0])
    knots = run_knots(0.0, 1.0, rate, breaks)
    assert set(breaks) <= set(knots) and knots[0] == 0.0 and knots[-1] == 1.0
    samples = np.setdiff1d(knots, breaks)
    gaps = np.min(np.abs(samples[:, None] - breaks[None, :]), axis=1)
    assert np.all(gaps >= KNOT_GAP_PERIODS * period)
    pieces = np.diff(knots)
    assert np.all(pieces >= KNOT_GAP_PERIODS * period * (1 - 1e-9))
    assert np.all(pieces <= (1 + KNOT_GAP_PERIODS) * period * (1 + 1e-9))
    dropped = np.setdiff1d(knot_times(0.0, 1.0, rate), knots)
    assert np.allclose(dropped, [0.251, 0.253, 0.747, 0.749])  # the four 6 µs beside breaks
    no_breaks = run_knots(0.0, 1.0, rate, np.array([0.0, 1.0]))
    assert np.array_equal(no_breaks, knot_times(0.0, 1.0, rate))


def test_jerk_limited_windows_break_at_the_ends_of_their_jerk_phases():
    lines = _corner_run(25.0)
    tj = lines.blend_jerk_times
    assert tj is not None and np.all(tj > 0)
    lo = lines._via_t - lines._taus
    hi = lines._via_t + lines._taus
    phases = np.concatenate([lo + tj, hi - tj])
    assert np.all(np.min(np.abs(phases[:, None] - lines.breaks[None, :]), axis=1) <= 1e-12)
    assert len(_corner_run(math.inf).breaks) < len(lines.breaks)
