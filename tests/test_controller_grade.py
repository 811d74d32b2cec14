"""Motion a controller accepts (issue 13): the examples within their robots' published
acceleration and jerk limits, velocity continuous everywhere, Cartesian joint paths C² and on
the path, retiming that converges, violations summarised."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import EXAMPLES, ROOT, compiled_example
from typer.testing import CliRunner

from trajc.cli import ExitCode, app
from trajc.compiler import compile_task
from trajc.validate import LimitKind

pytest.importorskip("trajc.ik")

#: The bundled robots' published figures, next to their URDFs (the default location).
FIGURES = ROOT / "robots"


plain = compiled_example


#: Every example, on its robot's figures (beside the URDF): within them.
WITHIN_FIGURES = sorted(p.name for p in EXAMPLES.glob("*.yaml"))


def dense(c, per_period: int = 10) -> np.ndarray:
    traj = c.trajectory
    n = int(np.ceil(traj.duration * c.plan.rate * per_period))
    return np.linspace(0.0, traj.duration, n + 1)


@pytest.mark.parametrize("name", WITHIN_FIGURES)
def test_examples_stay_within_their_robots_published_figures(name):
    c = plain(name)
    assert c.report.ok, [v.message(True) for v in c.report.violations]
    limits, traj = c.plan.limits, c.trajectory
    assert np.all(np.isfinite(limits.acceleration)) and np.all(np.isfinite(limits.jerk))
    t = dense(c)
    acc = np.abs(traj.sample(t, 2))
    assert np.all(acc <= limits.acceleration * (1 + 1e-9))
    jerk = np.abs(traj.sample(t, 3))
    assert np.all(jerk <= limits.jerk * (1 + 1e-9))
    # velocity and acceleration continuous at every break (a jerk limit is known)
    curve = traj.curve
    inner = curve.breaks[1:-1]
    for order, tol in ((1, 1e-9), (2, 1e-9)):
        left, right = curve.at_ends(order)[:-1], curve.sample(inner, order)
        assert np.max(np.abs(left - right) / (1 + np.abs(right)), initial=0.0) <= tol * 10


def test_pick_place_panda_peaks_are_far_below_frankas_limits():
    """It used to reach −92 rad/s² (joint 1 still turning at 0.0225 rad/s when the TCP had
    stopped, forced to 0 in one period) and −138,925 rad/s³."""
    c = plain("pick_place_panda.yaml")
    peaks = {(p.kind, p.joint): p for p in c.report.peaks}
    for j, joint in enumerate(c.trajectory.joints):
        assert (
            abs(peaks[LimitKind.ACCELERATION, joint].value) <= 0.5 * c.plan.limits.acceleration[j]
        )
        assert abs(peaks[LimitKind.JERK, joint].value) <= 0.1 * c.plan.limits.jerk[j]


@pytest.mark.parametrize("name", ["pick_place_panda.yaml", "turntable_inspect_panda.yaml"])
def test_cartesian_joint_paths_are_c2_and_on_the_path(name):
    """Quintic Hermite pieces with second-order IK accelerations: acceleration continuous at
    every set-point of a Cartesian segment with a C² law, set-points on the path."""
    c = plain(name)
    traj, curve = c.trajectory, c.trajectory.curve
    for seg in traj.segments:
        if seg.cartesian is None or seg.time_optimal is not None:
            continue
        assert seg.cartesian.position_error <= 1e-9
        assert seg.cartesian.orientation_error <= 1e-9
        assert seg.cartesian.knot_deviation_position <= 1e-9
        inner = curve.breaks[(curve.breaks > seg.t0 + 1e-9) & (curve.breaks < seg.t1 - 1e-9)]
        assert len(inner) > 100
        k = np.searchsorted(curve.breaks, inner)
        left, right = curve.at_ends(2)[k - 1], curve.sample(inner, 2)
        assert np.max(np.abs(left - right)) <= 1e-9 * (1 + np.max(np.abs(right)))
        # the joint velocity there is the one the set-points make: no step at the run's ends
        v_left, v_right = curve.at_ends(1)[k - 1], curve.sample(inner, 1)
        assert np.max(np.abs(v_left - v_right)) <= 1e-9


def test_a_redundant_arm_stops_with_its_tool():
    """The null-space motion follows the path's progress, not time: where the TCP comes to
    rest the joints do too, without a step (the cause of the −92 rad/s² spike)."""
    c = plain("pick_place_panda.yaml")
    traj = c.trajectory
    seg = next(s for s in traj.segments if s.cartesian is not None)
    t = np.linspace(seg.t1 - 0.01, seg.t1, 11)
    speed = np.abs(traj.sample(t, 1))
    assert np.all(np.diff(np.max(speed, axis=1))[-5:] <= 1e-12)  # slowing down to the end
    assert np.max(speed[-2]) < 1e-4


def test_retiming_a_too_fast_cartesian_program_converges(write_task):
    """Durations cut to a quarter: --retime ends in a program within Franka's figures."""
    text = (EXAMPLES / "pick_place_panda.yaml").read_text()
    text = text.replace("../robots/panda.urdf", str(ROOT / "robots" / "panda.urdf"))
    text = text.replace(
        "limits: {velocity_scale: 0.5}",
        f"limits: {{velocity_scale: 0.5, file: {FIGURES / 'panda.joint_limits.yaml'}}}",
    )
    for long, short in (("1.0", "0.25"), ("1.5", "0.4"), ("2.0", "0.5")):
        text = text.replace(f"duration: {long}", f"duration: {short}")
    task = write_task(text)
    assert not compile_task(task).report.ok
    retimed = compile_task(task, retime=True)
    assert retimed.report.ok, [v.message(True) for v in retimed.report.violations]
    assert retimed.report.retimed


CUBIC_RUN = (
    f"robot: {ROOT / 'robots' / 'panda.urdf'}\n"
    "start: {joints: [0, -45deg, 0, -135deg, 0, 90deg, 45deg]}\n"
    "limits: {acceleration: 20, jerk: 5000}\n"
    "defaults: {scheme: cubic}\n"
    "waypoints:\n"
    "  - {name: a, joints: [0.5, -0.5, 0.2, -2.0, 0.1, 1.2, 0.5], duration: 1.0}\n"
    "  - {name: b, joints: [1.0, 0.0, 0.0, -1.5, 0.0, 1.8, 0.9], duration: 1.0}\n"
    "  - {name: c, joints: [0.2, -0.3, 0.4, -1.9, 0.3, 1.4, 0.2], duration: 1.0}\n"
    "  - {name: d, joints: [0, -45deg, 0, -135deg, 0, 90deg, 45deg], duration: 1.0}\n"
)


def test_steps_are_one_violation_per_segment_and_joint_and_compile_prints_at_most_20(
    write_task,
):
    """A cubic run steps its acceleration at every via (lspb blends and time-optimal runs
    are jerk-limited where a jerk limit is known): one violation per segment and joint, and
    `compile` prints 20 lines and a count."""
    jerk = write_task(CUBIC_RUN, "jerk.yaml")
    c = compile_task(jerk)
    steps = [v for v in c.report.violations if v.kind is LimitKind.JERK and v.value == np.inf]
    keys = {(v.segment, v.joint) for v in steps}
    assert len(steps) == len(keys) <= len(c.trajectory.segments) * len(c.trajectory.joints)
    assert steps and all("use a C² scheme" in v.hint for v in steps)
    result = CliRunner().invoke(app, ["compile", str(jerk), "-o", str(jerk.with_suffix(".csv"))])
    assert result.exit_code == ExitCode.INVALID
    lines = [line for line in result.output.splitlines() if ": error: " in line]
    if len(c.report.violations) > 20:
        assert len(lines) == 22  # 20 violations, the count, "nothing written"
        assert "more violation(s)" in lines[20]


CUBIC_FROM_REST = (
    f"robot: {ROOT / 'robots' / 'panda.urdf'}\n"
    "controller: {rate: 1000}\n"
    "start: {joints: [0, -45deg, 0, -135deg, 0, 90deg, 45deg]}\n"
    "defaults: {scheme: SCHEME}\n"
    "waypoints:\n"
    "  - {name: there, joints: [0.9, -45deg, 0, -135deg, 0, 90deg, 45deg], duration: 0.8}\n"
)


def test_a_cubic_from_rest_steps_its_acceleration_in_the_first_and_last_period(write_task):
    """A cubic starts with 6Δ/T² = 8.4375 rad/s² on joint 1: from rest that is 8,437.5 rad/s³
    over the first 1 ms period (and to rest over the last) against Franka's 7,500. The quintic
    starts and ends at zero acceleration; --retime stretches the cubic by √(8437.5/7500)."""
    cubic = compile_task(write_task(CUBIC_FROM_REST.replace("SCHEME", "cubic")))
    found = [(v.kind, v.joint, v.time) for v in cubic.report.violations]
    assert found == [(LimitKind.JERK, "panda_joint1", 0.0), (LimitKind.JERK, "panda_joint1", 0.8)]
    first = cubic.report.violations[0]
    assert first.value == pytest.approx(8437.5, rel=1e-9) and first.limit == 7500.0
    assert "starts from rest with a nonzero acceleration" in first.message(True)
    assert "jerk 8437.5 rad/s^3 at t=0 s exceeds the limit 7500 rad/s^3" in first.message(True)
    # the report's peak jerk is that step too (in the pieces the cubic's jerk is 135 rad/s³)
    peak = next(
        p for p in cubic.report.peaks if (p.kind, p.joint) == (LimitKind.JERK, "panda_joint1")
    )
    assert (peak.value, peak.time, peak.ratio) == pytest.approx((8437.5, 0.0, 1.125), rel=1e-9)
    quintic = compile_task(write_task(CUBIC_FROM_REST.replace("SCHEME", "quintic")))
    assert quintic.report.ok, [v.message(True) for v in quintic.report.violations]
    retimed = compile_task(write_task(CUBIC_FROM_REST.replace("SCHEME", "cubic")), retime=True)
    assert retimed.report.ok, [v.message(True) for v in retimed.report.violations]
    assert retimed.trajectory.duration == pytest.approx(0.8 * (8437.5 / 7500) ** 0.5, rel=1e-3)
