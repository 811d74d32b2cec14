"""Scheme scurve: the double-S of Biagiotti & Melchiorri §3.4 (trajc.double_s), its
synchronisation, lowering, planning and reporting; ruckig as an independent oracle."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from conftest import compiled_example
from hypothesis import example, given
from hypothesis import strategies as st
from typer.testing import CliRunner

from trajc import double_s as ds
from trajc.cli import ExitCode, app
from trajc.piecewise import Piecewise
from trajc.schemes import Scheme, lower
from trajc.schemes.run import RunInput
from trajc.schemes.scurve import segment_curve

#: Franka's published joint limits (panda.urdf velocities, panda.joint_limits.yaml)
PANDA_V = np.array([2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61])
PANDA_A = np.array([15, 7.5, 10, 12.5, 15, 20, 20.0])
PANDA_J = np.array([7500, 3750, 5000, 6250, 7500, 10000, 10000.0])
PANDA = [ds.AxisLimits(*x) for x in zip(PANDA_V, PANDA_A, PANDA_J)]


def closed_form(h: float, v: float, a: float, j: float) -> tuple[float, float, float]:
    """B&M §3.4.1 rest to rest, h > 0: (Ta, Tv, Tj), independently of trajc."""
    if v * j >= a * a:
        tj, ta = a / j, a / j + v / a
    else:
        tj = math.sqrt(v / j)
        ta = 2 * tj
    tv = h / v - ta
    if tv >= 0:
        return ta, tv, tj
    if h >= 2 * a**3 / j**2:  # a reached: Ta ≥ 2Tj
        tj = a / j
        return tj / 2 + math.sqrt((tj / 2) ** 2 + h / a), 0.0, tj
    tj = (h / (2 * j)) ** (1 / 3)
    return 2 * tj, 0.0, tj


# (h, V, A, J) with which phases exist: cruise, constant acceleration
CASES = {
    "cruise, constant acceleration": (10.0, 2.0, 5.0, 50.0),
    "cruise, no constant acceleration (V·J < A²)": (10.0, 0.2, 5.0, 50.0),
    "no cruise, constant acceleration": (0.3, 2.0, 5.0, 50.0),
    "no cruise, no constant acceleration": (0.01, 2.0, 5.0, 50.0),
    "cruise of zero length": (1.0, 2.0, 5.0, 50.0),  # h = V·Ta exactly: Tv = 0
    "Franka joint 2, long": (3.0, 2.175, 7.5, 3750.0),
    "Franka joint 2, tiny": (1e-5, 2.175, 7.5, 3750.0),
}


@pytest.mark.parametrize("case", CASES, ids=list(CASES))
def test_rest_to_rest_matches_the_closed_form(case):
    h, v, a, j = CASES[case]
    for sign in (1.0, -1.0):
        p = ds.least(sign * h, 0.0, 0.0, ds.AxisLimits(v, a, j))
        ta, tv, tj = closed_form(h, v, a, j)
        assert p.duration == pytest.approx(2 * ta + tv, abs=1e-12)
        d = p.durations
        assert d[0] == pytest.approx(tj, abs=1e-12) and d[4] == pytest.approx(tj, abs=1e-12)
        assert d[1] == pytest.approx(ta - 2 * tj, abs=1e-12)
        assert d[3] == pytest.approx(tv, abs=1e-12)
        assert p.end_state() == pytest.approx((sign * h, 0.0, 0.0), abs=1e-12)


def test_phases_vanish_where_the_case_says():
    lim = ds.AxisLimits(2.0, 5.0, 50.0)
    assert ds.least(0.3, 0, 0, lim).binding() == (
        "jerk", "acceleration", "jerk", "", "jerk", "acceleration", "jerk"
    )  # fmt: skip
    assert ds.least(0.01, 0, 0, lim).binding() == ("jerk", "", "jerk", "", "jerk", "", "jerk")
    assert ds.least(10.0, 0, 0, lim).binding()[3] == "velocity"


def test_zero_displacement_at_rest_takes_no_time_and_holds_a_given_one():
    lim = ds.AxisLimits(1.0, 1.0, 1.0)
    assert ds.least(0.0, 0.0, 0.0, lim).duration == 0.0
    p = ds.fitted(0.0, 0.0, 0.0, lim, 2.5)
    assert p.duration == 2.5 and np.all(p.coefficients() == 0.0)


def _curve(profile: ds.Profile) -> Piecewise:
    breaks, c = ds.pieces(profile.durations, profile.coefficients(), 0.0, profile.duration)
    return Piecewise(breaks, c[:, None, :])


def _assert_within(curve: Piecewise, v: float, a: float, j: float) -> None:
    """Peaks on a dense sampling ≤ limits·(1 + 1e-9); acceleration continuous at breaks."""
    t = np.linspace(curve.start, curve.end, 4001)
    t = np.concatenate([t, curve.breaks])
    for order, limit in ((1, v), (2, a), (3, j)):
        assert np.max(np.abs(curve.sample(t, order))) <= limit * (1 + 1e-9)
    left = curve.at_ends(2)[:-1, 0]
    right = curve.coeffs[1:, 0, 2] * 2
    assert np.allclose(left, right, atol=1e-9 * a)


limits_st = st.tuples(st.floats(0.1, 5.0), st.floats(0.1, 50.0), st.floats(1.0, 5000.0)).map(
    lambda x: ds.AxisLimits(*x)
)


def _magnitude(lo: float, hi: float):
    """Floats in [lo, hi], zero included, none of magnitude below 1e-9 (rounding, not motion)."""
    return st.floats(lo, hi).filter(lambda x: x == 0.0 or abs(x) > 1e-9)


@given(
    lim=limits_st,
    h=_magnitude(-5.0, 5.0),
    f0=_magnitude(-1.0, 1.0),
    f1=_magnitude(-1.0, 1.0),
    stretch=st.floats(1.0, 3.0),
)
def test_profiles_keep_the_limits_and_reach_the_target(lim, h, f0, f1, stretch):
    v0, v1 = f0 * lim.velocity, f1 * lim.velocity
    p = ds.least(h, v0, v1, lim)
    assert p.end_state() == pytest.approx((h, v1, 0.0), abs=1e-9 * (1 + abs(h)))
    if p.duration == 0.0:  # nothing to do: no displacement, no change of velocity
        assert h == 0.0 and v0 == v1
        return
    _assert_within(_curve(p), lim.velocity, lim.acceleration, lim.jerk)
    try:
        q = ds.fitted(h, v0, v1, lim, p.duration * stretch)
    except ds.Infeasible as exc:  # a blocked interval: only with moving ends
        assert (v0, v1) != (0.0, 0.0) and exc.least == pytest.approx(p.duration)
        return
    assert q.duration == pytest.approx(p.duration * stretch, rel=1e-12)
    assert q.end_state() == pytest.approx((h, v1, 0.0), abs=1e-9 * (1 + abs(h)))
    _assert_within(_curve(q), lim.velocity, lim.acceleration, lim.jerk)


def test_a_longer_duration_is_the_least_profile_under_uniformly_scaled_limits():
    lim = ds.AxisLimits(2.0, 5.0, 50.0)
    rest = ds.least(1.0, 0.0, 0.0, lim)
    stretched = ds.fitted(1.0, 0.0, 0.0, lim, rest.duration * 1.5)  # rest to rest: exactly
    assert stretched.scale == 1.5
    assert np.array_equal(stretched.durations, rest.durations * 1.5)
    assert np.array_equal(stretched.jerks, rest.jerks / 1.5**3)
    # a retimed segment (boundary velocities / k, duration × k) is the stretch of the one before
    moving = ds.least(1.0, 0.5, -0.3, lim)
    k = 1.7
    retimed = ds.fitted(1.0, 0.5 / k, -0.3 / k, lim, moving.duration * k)
    assert retimed.scale == pytest.approx(k, rel=1e-9)
    assert retimed.durations == pytest.approx(moving.durations * k, rel=1e-9, abs=1e-12)


def test_a_duration_shorter_than_the_least_is_infeasible_with_the_least():
    q0, q1 = np.zeros(7), np.full(7, 0.5)
    least = ds.synchronised(q0, q1, q0, q0, PANDA).duration
    with pytest.raises(ds.Infeasible) as exc:
        ds.synchronised(q0, q1, q0, q0, PANDA, least * 0.99)
    assert exc.value.least == pytest.approx(least, rel=1e-12)


def test_boundary_velocity_over_the_limit_is_infeasible():
    with pytest.raises(ds.Infeasible, match="exceeds the velocity limit"):
        ds.least(1.0, 3.0, 0.0, ds.AxisLimits(2.0, 1.0, 1.0))


def test_phase_synchronised_segment_stays_on_the_line_within_every_joints_limits():
    rng = np.random.default_rng(4)
    q0, q1 = rng.uniform(-2, 2, 7), rng.uniform(-2, 2, 7)
    q1[3] = q0[3]  # a joint that does not move
    sync = ds.synchronised(q0, q1, np.zeros(7), np.zeros(7), PANDA)
    assert sync.sync == "phase"
    curve = segment_curve(sync, q0, 0.0, sync.duration)
    t = np.linspace(0, sync.duration, 3001)
    q = curve.sample(t)
    s = (q - q0) @ (q1 - q0) / ((q1 - q0) @ (q1 - q0))
    assert np.max(np.abs(q - q0 - np.outer(s, q1 - q0))) < 1e-12
    assert np.all(q[:, 3] == q0[3])
    for order, lim in ((1, PANDA_V), (2, PANDA_A), (3, PANDA_J)):
        assert np.all(np.abs(curve.sample(t, order)) <= lim * (1 + 1e-9))
    assert curve.sample(np.array([sync.duration]))[0] == pytest.approx(q1, abs=1e-12)


def test_time_synchronised_segment_keeps_every_joints_limits():
    q0, q1 = np.zeros(3), np.array([1.0, -0.5, 0.2])
    v0, v1 = np.array([0.5, 0.0, -0.3]), np.array([0.0, 0.4, 0.1])  # not along the line
    lims = PANDA[:3]
    sync = ds.synchronised(q0, q1, v0, v1, lims)
    assert sync.sync == "time"
    assert sync.duration == pytest.approx(max(ds.least(*x).duration for x in zip(q1, v0, v1, lims)))
    curve = segment_curve(sync, q0, 0.0, sync.duration)
    end = np.array([sync.duration])
    assert curve.sample(end)[0] == pytest.approx(q1, abs=1e-12)
    assert curve.sample(end, 1)[0] == pytest.approx(v1, abs=1e-12)
    assert curve.sample(np.array([0.0]), 1)[0] == pytest.approx(v0, abs=1e-12)
    t = np.linspace(0, sync.duration, 3001)
    for order, lim in ((1, PANDA_V[:3]), (2, PANDA_A[:3]), (3, PANDA_J[:3])):
        assert np.all(np.abs(curve.sample(t, order)) <= lim * (1 + 1e-9))


# --- ruckig as the oracle -------------------------------------------------------------


def _ruckig(q0, q1, v0, v1, vmax, amax, jmax):
    ruckig = pytest.importorskip("ruckig")
    n = len(q0)
    inp = ruckig.InputParameter(n)
    inp.current_position, inp.current_velocity = list(q0), list(v0)
    inp.current_acceleration = [0.0] * n
    inp.target_position, inp.target_velocity = list(q1), list(v1)
    inp.target_acceleration = [0.0] * n
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = list(vmax), list(amax), list(jmax)
    inp.synchronization = ruckig.Synchronization.Phase
    traj = ruckig.Trajectory(n)
    result = ruckig.Ruckig(n).calculate(inp, traj)
    assert result == ruckig.Result.Working
    return traj


def _on_line(traj, q0, q1) -> bool:
    d = q1 - q0
    for t in np.linspace(0, traj.duration, 41):
        q = np.array(traj.at_time(t)[0])
        if np.max(np.abs(q - q0 - ((q - q0) @ d / (d @ d)) * d)) > 1e-9:
            return False
    return True


@given(
    lim=limits_st,
    h=_magnitude(-5.0, 5.0).filter(lambda x: x != 0.0),
    f0=_magnitude(-1.0, 1.0),
    f1=_magnitude(-1.0, 1.0),
)
# found by hypothesis: cruising at V all along (v0 = v1 = V, Δ = 1e-4) lost to a root whose
# dip below V (7e-11) was found to 1e-15 and so missed Δ by 3e-10 (3e-6 of the duration);
# and v0 = v1 = V/2, Δ = 7.6e-8, whose cruise velocity lies 1.4e-15 (13 ulps) above v0: the
# profile's vc cannot hold it more closely, and its 1.5e-7 s come out 3e-10 s long (a first
# fix, passing over roots that miss Δ by 1e-9 of it, took 4 s there)
@example(lim=ds.AxisLimits(3.0, 1.0, 1.0), h=0.0001, f0=1.0, f1=1.0)
@example(lim=ds.AxisLimits(1.0, 1.0, 1.0), h=7.582503124691215e-08, f0=0.5, f1=0.5)
def test_single_joint_with_boundary_velocities_equals_ruckig(lim, h, f0, f1):
    v0, v1 = f0 * lim.velocity, f1 * lim.velocity
    ours = ds.least(h, v0, v1, lim).duration
    theirs = _ruckig([0.0], [h], [v0], [v1], [lim.velocity], [lim.acceleration], [lim.jerk])
    # within 1e-6, or 1 ns where the cruise velocity is within a few ulps of a boundary one
    # (a duration of ~1e-7 s: see the second example)
    assert ours == pytest.approx(theirs.duration, rel=1e-6, abs=1e-9)


@pytest.mark.parametrize("moving", [False, True], ids=["rest to rest", "along the line"])
def test_panda_lines_equal_ruckig_phase_synchronisation(moving):
    """Where ruckig's phase synchronisation succeeds (its motion stays on the line) the
    durations agree; where it falls back to time synchronisation (off the line) it can only
    be faster than the fastest motion on the line."""
    rng = np.random.default_rng(11 + moving)
    on_line = 0
    for _ in range(40):
        q0, q1 = rng.uniform(-2, 2, 7), rng.uniform(-2, 2, 7)
        d = q1 - q0
        top = float(np.min(PANDA_V / np.abs(d)))
        s0, s1 = (rng.uniform(-1, 1, 2) * top) if moving else (0.0, 0.0)
        v0, v1 = s0 * d, s1 * d
        ours = ds.synchronised(q0, q1, v0, v1, PANDA)
        assert ours.sync == "phase"
        theirs = _ruckig(q0, q1, v0, v1, PANDA_V, PANDA_A, PANDA_J)
        if _on_line(theirs, q0, q1):
            on_line += 1
            assert ours.duration == pytest.approx(theirs.duration, rel=1e-6)
        else:
            assert ours.duration >= theirs.duration * (1 - 1e-9)
    assert on_line >= 10  # the comparison is not vacuous


# --- the scheme in trajc ------------------------------------------------------------


def _run(times, positions, velocities=None, limits=PANDA[:2]):
    n = len(times)
    k = positions.shape[1]
    v = np.full((n, k), np.nan) if velocities is None else velocities
    lim = tuple(
        np.array([getattr(x, f) for x in limits]) for f in ("velocity", "acceleration", "jerk")
    )
    nan = np.full((n, k), np.nan)
    return RunInput(np.asarray(times, float), positions, v, nan, nan, lim)


def test_run_through_vias_is_c2_with_the_cubic_rule_velocities():
    from trajc.schemes.cubic import via_velocities

    positions = np.array([[0.0, 0.0], [0.6, -0.3], [1.0, 0.2], [0.4, 0.2]])
    times = np.array([0.0, 1.0, 1.8, 3.0])
    curve = lower(Scheme.SCURVE, _run(times, positions))
    expected = via_velocities(times, positions, np.full_like(positions, np.nan))
    assert curve.sample(times) == pytest.approx(positions, abs=1e-12)
    assert curve.sample(times, 1) == pytest.approx(expected, abs=1e-12)
    inner = np.searchsorted(curve.breaks, times[1:-1])
    assert curve.at_ends(2)[inner - 1] == pytest.approx(np.zeros((2, 2)), abs=1e-9)
    assert curve.sample(times[1:-1], 2) == pytest.approx(np.zeros((2, 2)), abs=1e-9)
    assert curve.degree == 3


def test_cartesian_timing_law_without_limits_is_a_double_s_of_the_duration():
    from trajc.cartesian import timing

    law = timing(Scheme.SCURVE, 1.0, 4.0, math.nan)
    assert (law.start, law.end) == (1.0, 4.0)
    assert law.sample(np.array([1.0, 4.0]))[:, 0] == pytest.approx([0.0, 1.0], abs=1e-12)
    assert law.sample(np.array([1.0, 4.0]), 1)[:, 0] == pytest.approx([0.0, 0.0], abs=1e-12)
    # B&M's preassigned proportions: accelerating for T/3, each jerk phase T/9
    assert law.breaks[1] - law.breaks[0] == pytest.approx(3.0 / 9, abs=1e-12)
    assert law.sample(np.array([2.0 + 1e-9]), 2)[0, 0] == pytest.approx(0.0, abs=1e-6)


JOINT_TASK = """
robot: @ROBOTS@/panda.urdf
limits: {{file: @ROBOTS@/panda.joint_limits.yaml}}
controller: {{rate: 1000}}
defaults: {{scheme: scurve}}
start: {{joints: [0, -45deg, 0, -135deg, 0, 90deg, 45deg]}}
waypoints:
  - name: a
    joints: [0.5, -0.5, 0.2, -2.0, 0.1, 1.8, 0.9]
  - name: b
    joints: [0.9, -0.3, 0.0, -1.8, 0.3, 1.6, 0.5]
    velocity: 0
  - name: c
    joints: [0.2, -0.6, 0.1, -2.2, 0.0, 1.9, 0.7]
{extra}
"""


def _cli(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


def test_cli_compiles_a_jerk_limited_run_and_reports_its_phases(write_task, tmp_path):
    task = write_task(JOINT_TASK.format(extra="    duration: 1.5"))
    checked = _cli("check", task)
    assert checked.exit_code == 0, checked.output
    assert "phase-synchronised on the straight joint-space line" in checked.output
    assert "time-synchronised" in checked.output  # segment 1 ends at a moving via
    assert "jerk panda_joint" in checked.output and "result: ok" in checked.output
    out = tmp_path / "c.json"
    assert _cli("compile", task, "--format", "json", "-o", out).exit_code == 0
    doc = json.loads(out.read_text())
    first, last = doc["segments"][0], doc["segments"][-1]
    assert last["duration"] == pytest.approx(1.5)
    assert first["duration"] * 1000 == pytest.approx(round(first["duration"] * 1000), abs=1e-6)
    assert last["scurve"]["synchronisation"] == "phase"
    (line,) = last["scurve"]["profiles"]
    assert line["axis"] == "line" and sum(line["phase_durations"]) == pytest.approx(1.5)
    assert len(line["binding"]) == 7 and line["limit_scale"] > 1  # the least one, stretched
    assert first["scurve"]["synchronisation"] == "time"
    assert all(len(p["coefficients"][0]) == 4 for p in first["pieces"])


def test_cli_a_too_short_duration_is_infeasible_naming_the_least(write_task):
    task = write_task(JOINT_TASK.format(extra="    duration: 0.05"))
    result = _cli("check", task)
    assert result.exit_code == ExitCode.INVALID
    assert "the least is" in result.output and "give 'duration' ≥" in result.output


def test_cli_a_missing_jerk_limit_is_a_task_error(write_task, bare_robots):
    task = write_task(
        JOINT_TASK.format(extra="")
        .replace("limits: {file: @ROBOTS@/panda.joint_limits.yaml}", "limits: {acceleration: 5}")
        .replace("@ROBOTS@", str(bare_robots))  # the Panda's URDF alone: no jerk figure
    )
    result = _cli("check", task)
    assert result.exit_code == 2
    assert "needs velocity, acceleration and jerk limits" in result.output
    assert "jerk of panda_joint1" in result.output


def test_cli_a_cartesian_scurve_segment_needs_a_duration(write_task):
    task = write_task(
        """
robot: @ROBOTS@/panda.urdf
start: {pose: {xyz: [0.40, 0.0, 0.35], rpy: [180deg, 0, 0]}}
limits: {acceleration: 10, jerk: 5000}
waypoints:
  - name: down
    pose: {xyz: [0.40, 0.0, 0.20], rpy: [180deg, 0, 0]}
    space: cartesian
    scheme: scurve
"""
    )
    result = _cli("check", task)
    assert result.exit_code == 2
    assert "task.yaml:6:5: error: a Cartesian scurve segment needs a 'duration'" in result.output


def test_the_panda_scurve_example_is_jerk_limited_throughout():
    """The example compiles end to end (one compile: IK dominates) and every segment is a
    double-S within Franka's velocity, acceleration and jerk limits (`check` passes)."""

    from trajc import writers
    from trajc.validate import LimitKind

    compiled = compiled_example("pick_place_panda_scurve.yaml")
    assert compiled.report.ok and compiled.feasible
    assert np.all(np.isfinite(compiled.plan.limits.jerk))  # Franka's, from the limits file
    peaks = [p for p in compiled.report.peaks if p.kind is LimitKind.JERK]
    assert len(peaks) == 7 and all(abs(p.value) <= p.limit * (1 + 1e-9) for p in peaks)
    doc = json.loads(b"".join(writers.WRITERS["json"](compiled, writers.OutputOptions())))
    assert {s["scheme"] for s in doc["segments"]} == {"scurve"}
    # the approach and retreat lines are Cartesian (a double-S timing law on C² joint paths)
    assert sum(s["space"] == "cartesian" for s in doc["segments"]) == 4
    profiles = [p for s in doc["segments"] if "scurve" in s for p in s["scurve"]["profiles"]]
    assert profiles and all(len(p["phase_durations"]) == 7 for p in profiles)
    # every segment reports its phases; a Cartesian one those of its timing law s(t)
    assert all("scurve" in s for s in doc["segments"])
    for s in (s for s in doc["segments"] if s["space"] == "cartesian"):
        assert s["scurve"]["synchronisation"] == "path"
        (law,) = s["scurve"]["profiles"]
        assert sum(law["phase_durations"]) == pytest.approx(s["duration"], abs=1e-12)
        assert law["phase_durations"][0] == pytest.approx(s["duration"] / 9)


def test_cruising_at_the_limit_all_along_is_not_lost_to_a_dip_found_inexactly():
    """v0 = v1 = V: cruising at V the whole way (Δ / V) is the fastest; a profile dipping
    7e-11 below V, its vc found to ~1e-15 of V, missed Δ = 1e-4 by 3e-10 and came out 3e-6
    faster. The cruise is taken, and it ends at Δ."""
    lim = ds.AxisLimits(3.0, 1.0, 1.0)
    p = ds.least(1e-4, 3.0, 3.0, lim)
    assert p.duration == pytest.approx(1e-4 / 3.0, rel=1e-12)
    assert p.end_state() == pytest.approx((1e-4, 3.0, 0.0), rel=1e-12, abs=1e-15)
