"""Limit validation of jerk and effort, and automatic time rescaling."""

from __future__ import annotations

import shutil
import tempfile
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from conftest import ROBOTS as BUNDLED
from typer.testing import CliRunner

from trajc import lowering, retime
from trajc.cartesian import hermite
from trajc.cli import ExitCode, app
from trajc.compiler import compile_task
from trajc.errors import TaskError
from trajc.validate import LimitKind, break_steps, break_values, left_limits

FAST = """\
robot: {robots}/planar2r.urdf
controller: {{rate: 100}}
{extra}
start: {{joints: [0, 0]}}
waypoints:
  - {{name: a, joints: [3, -1], duration: 1.0, scheme: cubic}}
  - {{name: b, joints: [0.5, 1], duration: 0.8, scheme: cubic}}
"""
VERTICAL = "gravity: [0, -9.81, 0]"  # the planar arm moving in a vertical plane


def _bare_robots() -> Path:
    """The planar arm's URDF alone, without its acceleration and jerk figures beside it:
    these tests retime cubic runs (their vias step in acceleration) by velocity, acceleration,
    effort or a jerk limit the task gives."""
    folder = Path(tempfile.mkdtemp(prefix="trajc-bare-robots-"))
    shutil.copy(BUNDLED / "planar2r.urdf", folder / "planar2r.urdf")
    return folder


ROBOTS = _bare_robots()


def task(write_task, extra: str = "", name: str = "t.yaml"):
    return write_task(FAST.format(robots=ROBOTS, extra=extra), name)


def dense_ratios(compiled) -> dict[LimitKind, float]:
    """Largest value/limit of each timed quantity on a 20 kHz sampling."""
    traj, limits = compiled.trajectory, compiled.plan.limits
    t = np.linspace(0, traj.duration, int(traj.duration * 20000) + 1)
    out = {}
    for kind, order, limit in (
        (LimitKind.VELOCITY, 1, limits.velocity),
        (LimitKind.ACCELERATION, 2, limits.acceleration),
        (LimitKind.JERK, 3, limits.jerk),
    ):
        out[kind] = float(np.max(np.abs(traj.sample(t, order)) / limit))
    out[LimitKind.EFFORT] = float(np.max(np.abs(compiled.torques(t)) / limits.effort))
    return out


def test_velocity_bound_retime_meets_the_limit_without_needless_slowing(write_task):
    before = compile_task(task(write_task))
    assert {v.kind for v in before.report.violations} >= {LimitKind.VELOCITY}
    after = compile_task(task(write_task, "retime: on"))
    assert after.report.ok
    ratios = dense_ratios(after)
    assert max(ratios.values()) <= 1 + 1e-9
    assert max(ratios.values()) >= 0.99  # the least added time, to a period of rounding
    assert after.trajectory.duration > before.trajectory.duration
    (record,) = after.report.retimed
    assert record.kind is LimitKind.VELOCITY and record.joint == "joint1"
    assert round(record.after * 100) == pytest.approx(record.after * 100, abs=1e-9)  # periods


@pytest.mark.parametrize(
    "extra, kind",
    [
        ("limits: {acceleration: 2}", LimitKind.ACCELERATION),
        ("limits: {jerk: 5}", LimitKind.JERK),
        (VERTICAL + "\npayload: {mass: 0.5, com: [0.05, 0, 0]}", LimitKind.EFFORT),
    ],
)
def test_each_limit_can_bind_the_retime(write_task, extra, kind):
    text = FAST.format(robots=ROBOTS, extra=extra + "\nretime: on")
    if kind is LimitKind.JERK:  # cubic vias step in acceleration: jerk needs a C² scheme
        text = text.replace("scheme: cubic", "scheme: quintic")
    if kind is LimitKind.EFFORT:  # short, quick moves: torque binds before velocity
        text = text.replace("[3, -1], duration: 1.0", "[1, -0.5], duration: 0.5")
        text = text.replace("[0.5, 1], duration: 0.8", "[0.2, 0.3], duration: 0.5")
    compiled = compile_task(write_task(text))
    assert compiled.report.ok, [v.message(True) for v in compiled.report.violations]
    ratios = dense_ratios(compiled)
    assert max(ratios.values()) <= 1 + 1e-9
    assert ratios[kind] >= 0.99
    assert compiled.report.retimed and compiled.report.retimed[0].kind is kind


def test_feasible_task_is_left_untouched(write_task):
    slow = FAST.format(robots=ROBOTS, extra="").replace("1.0, scheme", "5.0, scheme")
    slow = slow.replace("0.8, scheme", "5.0, scheme")
    off = write_task(slow, "off.yaml")
    on = write_task(slow.replace("start:", "retime: on\nstart:"), "on.yaml")
    a, b = compile_task(off), compile_task(on)
    assert a.report.ok and not b.report.retimed
    assert np.array_equal(a.trajectory.curve.coeffs, b.trajectory.curve.coeffs)


def test_violation_message_gives_the_least_duration(write_task):
    result = CliRunner().invoke(app, ["compile", str(task(write_task)), "-o", "-"])
    assert result.exit_code == ExitCode.INVALID
    assert "stretch 'start'→'b' from 1.8 s to ≥ " in result.stderr
    assert "or set 'retime: on'" in result.stderr


def test_cli_retime_flag(write_task):
    result = CliRunner().invoke(app, ["compile", str(task(write_task)), "-o", "-", "--retime"])
    assert result.exit_code == 0, result.stderr
    assert "note: retimed segments 1–2 'start'→'b' from 1.8 s to " in result.stderr
    assert "(bound by joint1 velocity)" in result.stderr


def test_a_retimed_run_of_one_segment_is_named_as_one(write_task):
    one = FAST.format(robots=ROBOTS, extra="").replace("1.0, scheme: cubic", "1.0, scheme: quintic")
    result = CliRunner().invoke(
        app, ["compile", str(write_task(one, "one.yaml")), "-o", "-", "--retime"]
    )
    assert result.exit_code == 0, result.stderr
    assert "note: retimed segment 1 'start'→'a' from 1 s to " in result.stderr


def test_static_torque_above_the_limit_is_infeasible_at_any_speed(write_task):
    heavy = VERTICAL + "\npayload: {mass: 10, com: [0, 0, 0]}\nretime: on"
    result = CliRunner().invoke(app, ["compile", str(task(write_task, heavy)), "-o", "-"])
    assert result.exit_code == ExitCode.INVALID
    assert "effort" in result.stderr and "no timing can satisfy it" in result.stderr


def test_retime_that_would_move_an_at_time_is_an_error(write_task):
    text = FAST.format(robots=ROBOTS, extra="retime: on").replace(
        "duration: 0.8, scheme: cubic}", "at: 1.8, scheme: cubic}"
    )
    moved = r"retiming moves way-point 'b' from its 'at' time 1\.8 s"
    with pytest.raises(TaskError, match=moved):
        compile_task(write_task(text))


def test_segment_retime_must_agree_within_a_run(write_task):
    text = FAST.format(robots=ROBOTS, extra="").replace(
        "duration: 0.8, scheme: cubic}", "duration: 0.8, scheme: cubic, retime: on}"
    )
    with pytest.raises(TaskError, match="'retime' of segment 'a'→'b' differs"):
        compile_task(write_task(text))


def test_effort_columns_and_segment_peaks(write_task, tmp_path):
    path = task(write_task, VERTICAL + "\nretime: on")
    out = tmp_path / "e.csv"
    result = CliRunner().invoke(app, ["compile", str(path), "-o", str(out), "--fields", "effort"])
    assert result.exit_code == 0, result.stderr
    header = out.read_text().splitlines()[0].split(",")
    assert header == ["time", "joint1", "joint2", "joint1.effort", "joint2.effort"]
    compiled = compile_task(path)
    rows = np.loadtxt(out, delimiter=",", skiprows=1)
    assert np.abs(rows[:, 3:] - compiled.torques(rows[:, 0])).max() < 1e-12
    peaks = np.array(compiled.report.segment_effort)
    assert peaks.shape == (2, 2) and np.all(peaks > 0)
    assert peaks.max() == pytest.approx(np.abs(rows[:, 3:]).max(), rel=0.05)


def test_acceleration_step_under_a_jerk_limit_is_reported(write_task):
    compiled = compile_task(task(write_task, "limits: {jerk: 1000}"))
    steps = [v for v in compiled.report.violations if v.kind is LimitKind.JERK]
    inner = [v for v in steps if v.value == np.inf]
    assert inner and all(v.time == 1.0 for v in inner)  # at via 'a'
    assert "use a C² scheme" in inner[0].hint
    # and the cubic's first and last periods, stepping from and to rest
    ends = [v for v in steps if v.value != np.inf]
    assert {v.time for v in ends} == {0.0, compiled.trajectory.duration}
    assert all(v.value > 1000 and "a nonzero acceleration" in v.hint for v in ends)


def test_torque_is_seen_from_both_sides_of_the_cubic_via_where_the_acceleration_steps(
    write_task,
):
    compiled = compile_task(task(write_task, VERTICAL))
    traj = compiled.trajectory
    t_left, state, owner = left_limits(traj)
    assert list(t_left) == [1.0] and list(owner) == [0]  # via 'a' alone, seen from segment 1
    ending = [traj.curve.at_ends(k)[0] for k in range(3)]  # the first cubic's own end
    assert all(np.array_equal(s[0], e) for s, e in zip(state, ending))
    assert np.abs(state[2][0] - traj.sample(np.array([1.0]), 2)[0]).min() > 1.0  # rad/s²
    tau = compiled.inverse_dynamics(*state)[0]
    assert np.all(np.array(compiled.report.segment_effort[0]) >= np.abs(tau))


def test_a_quintic_hermite_knot_steps_only_beyond_the_rounding_of_its_pieces():
    """Knots 1 ms apart at ~2 rad, the same acceleration on both sides: the pieces meet to
    their coefficients' rounding (~eps·|q|/h², far above 1e-12 of the acceleration, which
    marked most knots as steps), and a 1e-6 rad/s² step at one knot is found alone."""
    times = np.arange(401) * 1e-3
    phase = 3 * times[:, None] + np.array([0.0, 1.0, 2.0])  # smooth joint motions
    q, qd, qdd = 2 + 0.5 * np.sin(phase), 1.5 * np.cos(phase), -4.5 * np.sin(phase)
    curve = hermite(times, q, qd, qdd, qdd)
    at_breaks = break_values(curve.sampler((0, 1, 2)))
    right = at_breaks.right[2][1:]
    rounding = np.abs(at_breaks.left[2][:-1] - right) > 1e-12 * (1 + np.abs(right))
    assert rounding.mean() > 0.5  # the input does show the rounding
    assert not np.any(break_steps(at_breaks, 2).stepping)
    before = qdd.copy()
    before[200, 1] += 1e-6
    stepped = hermite(times, q, qd, before, qdd)
    steps = break_steps(break_values(stepped.sampler((0, 1, 2))), 2)
    assert [tuple(x) for x in np.argwhere(steps.stepping)] == [(199, 1)]
    assert steps.step[199, 1] == pytest.approx(1e-6, rel=1e-3)


CARTESIAN_RETIME = """\
robot: {robots}/panda.urdf
tool: {{link: panda_link8, offset: {{xyz: [0, 0, 0.1034], rpy: [0, 0, -45deg]}}}}
start:
  pose: {{xyz: [0.45, -0.20, 0.40], rpy: [180deg, 0, 0]}}
  seed: [-30deg, 30deg, 0, -120deg, 0, 150deg, 45deg]
controller: {{rate: 1000}}
waypoints:
  - name: a
    pose: {{xyz: [0.6, 0.20, 0.40], rpy: [180deg, 0, 0]}}
    duration: 0.4
    space: cartesian
    scheme: quintic
    retime: on
"""


def test_a_cartesian_run_is_stretched_again_until_its_limits_hold(write_task, monkeypatch):
    """A Cartesian run is tracked again at its stretched set-point times, so its peaks scale
    as 1/k only to the accuracy of the pieces between set-points: this run's first stretch
    (whole periods) leaves it short of an acceleration limit, and a second round closes it."""
    from trajc import compiler

    path = write_task(CARTESIAN_RETIME.format(robots=BUNDLED), "line.yaml")
    compiled = compile_task(path)
    assert compiled.report.ok, compiled.report.violations
    (record,) = compiled.report.retimed
    assert record.before == pytest.approx(0.4) and record.after > 0.4
    monkeypatch.setattr(compiler, "RETIME_ROUNDS", 1)  # the first round alone falls short
    once = compile_task(path)
    (short,) = once.report.violations
    assert short.kind is record.kind  # the limit the second round stretched for
    assert once.report.retimed[0].after < record.after
    assert "retime: on did not reach it in 1 rounds" in short.hint


def test_a_cartesian_run_retimed_alone_starts_with_its_own_stretched_acceleration(write_task):
    """A cubic line's path acceleration at its start, which resolve gives the way-point for
    its neighbours to meet, was divided by the neighbouring joint run's stretch (1) when the
    line alone was retimed: the line's first knot kept its unstretched 51 rad/s² and fell
    to its own within one period, and every round of retime: on stretched the 0.3 s line
    again (to 87 s), still exceeding the limit there (found on example-robot-data's UR10)."""
    folder = Path(tempfile.mkdtemp(prefix="trajc-bare-ur5e-"))
    shutil.copy(BUNDLED / "ur5e.urdf", folder / "ur5e.urdf")  # no jerk figures beside it
    text = (
        f"robot: {folder}/ur5e.urdf\nlimits: {{acceleration: 3}}\n"
        "start: {joints: [0, -90deg, 90deg, -90deg, -90deg, 0]}\nwaypoints:\n"
        "  - {name: above, pose: {xyz: [0.4, 0.1, 0.3], rpy: [180deg, 0, 0]}, duration: 3,"
        " scheme: cubic}\n"
        "  - {name: line, pose: {xyz: [0.4, -0.2, 0.3], rpy: [180deg, 0, 0]}, duration: 0.3,"
        " space: cartesian, scheme: cubic, retime: on}\n"
    )
    compiled = compile_task(write_task(text, "junction.yaml"))
    assert compiled.report.ok, compiled.report.violations
    (record,) = compiled.report.retimed
    assert record.before == pytest.approx(0.3) and 1.0 < record.after < 1.5
    t0 = compiled.plan.times[1]
    first, after = compiled.trajectory.curve.sample(np.array([t0, t0 + 1e-4]), 2)
    np.testing.assert_allclose(first, after, atol=2e-3)  # the line's own, from its start


def test_each_torque_violation_lies_in_its_own_segment(write_task):
    """The torques at a segment's end seen from the left (appended after the set-points) once
    fell into the last segment's slice: 'b'→'c' was charged with the torque of t = 1 s."""
    text = (
        f"robot: {ROBOTS}/planar2r.urdf\n{VERTICAL}\nlimits: {{effort: 1}}\n"
        "controller: {rate: 100}\nstart: {joints: [1.5, 0]}\nwaypoints:\n"
        "  - {name: a, joints: [0, 0], duration: 1.0, scheme: quintic}\n"
        "  - {name: b, joints: [1.5, 0], duration: 1.0, scheme: quintic}\n"
        "  - {name: c, joints: [1.4, 0], duration: 1.0, scheme: quintic}\n"
    )
    compiled = compile_task(write_task(text, "owners.yaml"))
    segments = compiled.trajectory.segments
    efforts = [v for v in compiled.report.violations if v.kind is LimitKind.EFFORT]
    assert {v.segment for v in efforts} == {0, 1, 2}
    for v in efforts:
        seg = segments[v.segment]
        assert seg.t0 <= v.time <= seg.t1, (v.segment, v.time)
    # the last segment's worst torque is its own, near the vertical pose (q1 ≈ 1.4 … 1.5)
    (last,) = [v for v in efforts if v.segment == 2]
    assert last.joint == "joint1" and abs(last.value) < 3


def test_a_static_torque_hint_names_a_point_of_its_own_segment_and_joint(tmp_path):
    """Every segment of this run holds the arm against gravity above a 1 N·m limit. The hint
    named the run's worst static point (joint1 at t=0 s) under every violation, those of
    joint2 and of the segments 2–4 s included."""
    from trajc.compiler import compile_text

    task = (
        f"robot: {BUNDLED / 'planar2r.urdf'}\ngravity: [0, -9.81, 0]\nlimits: {{effort: 1}}\n"
        "controller: {rate: 100}\nstart: {joints: [0, 0]}\nwaypoints:\n"
        "  - {name: a, joints: [1.5, 0.2], duration: 1.0, scheme: quintic}\n"
        "  - {name: b, joints: [0.2, -0.2], duration: 1.0, scheme: quintic}\n"
        "  - {name: c, joints: [-1.5, 0.3], duration: 1.0, scheme: quintic}\n"
        "  - {name: d, joints: [0.0, 0.0], duration: 1.0, scheme: quintic}\n"
    )
    compiled = compile_text(task, tmp_path, "t.yaml")
    torque = [v for v in compiled.report.violations if v.kind.value == "effort"]
    assert {(v.segment, v.joint) for v in torque} == {
        (s, j) for s in range(4) for j in ("joint1", "joint2")
    }
    for v in torque:
        said = v.hint.split("static (gravity and friction) torque of ")[1]
        joint, at = said.split(" at t=")[0], float(said.split(" at t=")[1].split(" s")[0])
        assert joint == v.joint
        assert v.segment <= at <= v.segment + 1  # segment k runs from k to k + 1 s


def _over_stretched(write_task, extra: str = "limits: {acceleration: 2}"):
    """The planar arm's cubic run retimed (its least stretch, exact: a joint path), then
    stretched twice as long: the case of a Cartesian run whose first stretch followed a peak
    of its tracking that did not scale."""
    from trajc import plan as plan_module

    compiled = compile_task(task(write_task, extra + "\nretime: on"))
    (record,) = compiled.report.retimed
    p = plan_module.stretched(compiled.plan, {0: 2.0})
    records = (replace(record, after=2 * record.after),)
    return compiled, record, p, lowering.build(p).trajectory, records


def _counting(calls: list):
    def lower(p):
        calls.append(p)
        return lowering.build(p).trajectory

    return lower


def test_an_over_stretched_run_is_brought_back_to_its_least_duration(write_task):
    """From twice its least duration the run's slack (velocity, acceleration and jerk scale
    exactly on a joint path) predicts the least one: one lowering lands on it, to the period,
    and the run holds its limits there; the record names the limit that binds."""
    compiled, record, p, traj, records = _over_stretched(write_task)
    calls: list = []
    failing = {record.segments: record.before}
    p2, traj2, (back,) = retime.shrink(p, traj, compiled.model, failing, records, _counting(calls))
    assert len(calls) == 1
    assert back.after == pytest.approx(record.after, abs=1.5 / p.rate)
    assert back.before == record.before and back.kind is LimitKind.ACCELERATION
    assert float(p2.times[-1]) == pytest.approx(back.after)
    assert retime.run_stretch(traj2, p2, p2.runs[0], compiled.model).factor <= 1 + 1e-12
    assert traj2.duration == pytest.approx(back.after)


def test_a_shrink_stays_above_the_longest_duration_known_to_fail(write_task):
    """Where the predicted duration is not above the longest one known to fail (here told
    1.2× the least), the try is halfway: 1.6×, then 1.4× (two rounds), each checked."""
    compiled, record, p, traj, records = _over_stretched(write_task)
    calls: list = []
    failing = {record.segments: 1.2 * record.after}
    _, _, (back,) = retime.shrink(p, traj, compiled.model, failing, records, _counting(calls))
    assert len(calls) == retime.SHRINK_ROUNDS == 2
    assert back.after == pytest.approx(1.4 * record.after, abs=1.5 / p.rate)


def test_a_shrink_that_cannot_be_lowered_keeps_the_stretch_that_holds(write_task):
    compiled, record, p, traj, records = _over_stretched(write_task)
    failing = {record.segments: record.before}
    p2, traj2, out = retime.shrink(p, traj, compiled.model, failing, records, lambda _: None)
    assert p2 is p and traj2 is traj and out == records


def test_a_first_stretch_beyond_the_need_comes_back_in_the_compile(write_task, monkeypatch):
    """The compile's retime rounds, then the shrink: a first stretch made twice what the
    limits need (as a tracking peak that does not scale makes it) ends at the least duration
    all the same, the limits held, with the record's first duration the task's."""
    least = compile_task(task(write_task, "limits: {acceleration: 2}\nretime: on"))
    (want,) = least.report.retimed
    real, calls = retime.run_stretch, []

    def inflated(*args, **kwargs):
        s = real(*args, **kwargs)
        calls.append(s)
        return replace(s, factor=2 * s.factor) if len(calls) == 1 else s

    monkeypatch.setattr(retime, "run_stretch", inflated)
    compiled = compile_task(task(write_task, "limits: {acceleration: 2}\nretime: on"))
    assert compiled.report.ok
    (record,) = compiled.report.retimed
    assert record.before == want.before
    assert record.after == pytest.approx(want.after, abs=1.5 / compiled.plan.rate)
    assert max(dense_ratios(compiled).values()) <= 1 + 1e-9
