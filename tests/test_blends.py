"""Blends that keep their promises (issue 13 item 4): stop points, blend radii, reversals that
stop by default, passing distances in the report and the JSON, and no IK-branch misreport
for a path that turns back inside a blend."""

from __future__ import annotations

import math
from functools import cache

import numpy as np
import pytest
from conftest import EXAMPLES

from trajc import follow, report, rotations, writers
from trajc.compiler import compile_task, compile_text, load_robot
from trajc.curves import BlendedLines, BlendInfeasible, CartesianRunSpec
from trajc.errors import TaskError
from trajc.joint_values import waypoint_times
from trajc.runs import Run, group, segments_of
from trajc.schemes import Scheme
from trajc.stops import REVERSAL_DEG, mark_reversals
from trajc.task import parse

continuation = pytest.importorskip("trajc.continuation")

EXAMPLE = EXAMPLES / "pick_lspb_stop_panda.yaml"
ROBOTS = EXAMPLES.parent / "robots"

#: the issue's approach and retreat: pick_place_panda's program with its Cartesian moves as
#: lspb lines (0.15 m down, 0.15 m up, 1 s each). With a 0.4 m/s² blend, the blend at the
#: pick reached past the midpoint of the line beyond it, and the curve jumped there:
#: "panda_joint2 would move 8.98/s between set-points … (an IK branch change …)".
APPROACH_RETREAT = f"""
robot: {ROBOTS}/panda.urdf
tool: {{link: panda_link8, offset: {{xyz: [0, 0, 0.1034], rpy: [0, 0, -45deg]}}}}
station: {{pose: {{xyz: [0.30, -0.25, 0.0], rpy: [0, 0, 0]}}}}
start: {{pose: {{xyz: [0.10, 0.10, 0.20], rpy: [180deg, 0, 0]}},
        seed: [0, -45deg, 0, -135deg, 0, 90deg, 45deg]}}
controller: {{rate: 1000}}
limits: {{velocity_scale: 0.5}}
defaults: {{space: cartesian, scheme: lspb, blend: {{acceleration: ACCELERATION}}}}
waypoints:
  - name: pick
    pose: {{xyz: [0.10, 0.10, 0.05], rpy: [180deg, 0, 0]}}
    duration: 1.0
    STOP
  - name: lift
    pose: {{xyz: [0.10, 0.10, 0.20], rpy: [180deg, 0, 0]}}
    duration: 1.0
"""


@cache
def example():
    return compile_task(EXAMPLE)


@cache
def approach_retreat(stop: str, acceleration: float):
    text = APPROACH_RETREAT.replace("STOP", stop).replace("ACCELERATION", str(acceleration))
    return compile_text(text, name="approach.yaml")


def tcp(c, t: np.ndarray) -> np.ndarray:
    """TCP poses (N, 4, 4) in the station frame at times t, by numpy FK of the trajectory."""
    tool = c.robot.fk(c.trajectory.sample(t)) @ c.task.tool_offset
    return rotations.inverse(c.task.station.poses(t)) @ tool


def tcp_speed(c, t: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """|TCP velocity| (m/s) at times t, by central differences of FK."""
    return np.linalg.norm(tcp(c, t + h)[:, :3, 3] - tcp(c, t - h)[:, :3, 3], axis=1) / (2 * h)


def time_of(c, name: str) -> float:
    return float(c.plan.times[c.plan.names.index(name)])


def written(c, name: str) -> np.ndarray:
    return next(w.pose.matrix for w in c.task.waypoints if w.name == name)[:3, 3]


# --- the curve: a blend radius bounds the passing distance ---------------------------------


def _lines(radii=None, limit=math.inf, acceleration=0.5):
    points = np.array([[0, 0, 0], [0.3, 0, 0], [0.3, 0.25, 0.1], [0.0, 0.3, 0.1]], float)
    rotations_ = np.repeat(np.eye(3)[None], 4, axis=0)
    times = np.array([0.0, 1.5, 3.0, 4.5])
    return BlendedLines(
        points, rotations_, times, acceleration, radii=radii, acceleration_limit=limit
    )


def _closest(curve, k: int, samples: int = 20001) -> float:
    """The closest the curve comes to via k, by dense sampling of the whole run."""
    t = np.linspace(curve.t0, curve.t1, samples)
    return float(np.min(np.linalg.norm(curve.poses(t)[:, :3, 3] - curve.points[k], axis=1)))


def test_passing_at_the_via_time_is_the_speed_change_times_a_quarter_of_the_half_width():
    curve = _lines()
    for k in (1, 2):
        tau = curve.blend_half_widths[k]
        t_k = curve.times[k]
        at_via = np.linalg.norm(curve.poses(np.array([t_k]))[0, :3, 3] - curve.points[k])
        dv = np.linalg.norm(
            curve.twist(np.array([t_k + tau + 1e-6]))[0, :3]
            - curve.twist(np.array([t_k - tau - 1e-6]))[0, :3]
        )
        assert at_via == pytest.approx(dv * tau / 4, rel=1e-9)
        # never nearer than the closest approach, which via_passing reports
        assert curve.via_passing()[k - 1][0] <= at_via + 1e-12
        assert _closest(curve, k) == pytest.approx(curve.via_passing()[k - 1][0], abs=2e-6)


def test_blend_radius_holds_and_raises_the_blend_acceleration():
    free = _lines()
    assert free.via_passing()[0][0] > 0.01  # the acceleration alone passes farther
    radii = np.array([math.inf, 0.01, math.inf, math.inf])
    bounded = _lines(radii)
    assert _closest(bounded, 1) <= 0.01 + 1e-9
    assert bounded.blend_half_widths[1] < free.blend_half_widths[1]
    assert bounded.blend_accelerations[1] > 0.5  # raised to keep the radius
    # the same path as a formula: τ = 4R/|Δv|, acceleration |Δv|/(2τ)
    dv = free.blend_accelerations[1] * 2 * free.blend_half_widths[1]
    assert bounded.blend_half_widths[1] == pytest.approx(4 * 0.01 / dv, rel=1e-12)
    assert bounded.blend_accelerations[1] == pytest.approx(dv**2 / (8 * 0.01), rel=1e-12)
    # an untouched via and a radius that does not bind keep the acceleration's blend
    assert bounded.blend_half_widths[2] == free.blend_half_widths[2]
    loose = _lines(np.array([math.inf, 1.0, 1.0, math.inf]))
    assert np.array_equal(loose.blend_half_widths, free.blend_half_widths)


def test_blend_radius_over_the_acceleration_limit_names_the_via():
    radii = np.array([math.inf, 0.001, math.inf, math.inf])
    with pytest.raises(BlendInfeasible) as err:
        _lines(radii, limit=2.0)
    assert err.value.segment == 0  # the via ends segment 0 of the run
    assert "max_acceleration 2 m/s^2" in str(err.value)


def test_blend_curve_is_continuous_where_an_end_window_reaches_past_a_midpoint():
    """A run's end window is 2τ wide; where it reaches past the midpoint between the last
    via and the end, choosing the nearer via made the curve jump (the issue's misreport)."""
    points = np.array([[0, 0, 0.15], [0, 0, 0.05], [0, 0, 0.15]], float)
    curve = BlendedLines(points, np.repeat(np.eye(3)[None], 3, axis=0), np.array([0, 1, 2.0]), 0.4)
    t = np.linspace(0, 2, 200001)
    step = np.linalg.norm(np.diff(curve.poses(t)[:, :3, 3], axis=0), axis=1)
    assert np.max(step) <= 0.2 * (t[1] - t[0]) * 1.01  # at most the top speed × dt
    assert np.allclose(curve.poses(np.array([2.0]))[0, :3, 3], points[-1], atol=1e-15)


# --- the task: stop points, reversals ------------------------------------------------------


def _runs(text: str):
    task = parse(text.replace("ACCELERATION", "0.4"), EXAMPLES / "t.yaml", EXAMPLES)
    task = mark_reversals(task, load_robot(task))
    segments = segments_of(task.waypoints)
    return segments, group(segments, task.waypoints)


def test_reversal_stops_by_default_and_stop_off_keeps_the_blend():
    segments, runs = _runs(APPROACH_RETREAT.replace("STOP", ""))
    assert [(r.first, r.last) for r in runs] == [(0, 1), (1, 2)]
    assert segments[0].stop.startswith("a reversal: 180°")
    assert str(int(REVERSAL_DEG)) in segments[0].stop
    segments, runs = _runs(APPROACH_RETREAT.replace("STOP", "stop: off"))
    assert [(r.first, r.last) for r in runs] == [(0, 2)] and not segments[0].stop


@pytest.mark.parametrize(
    "stop, why",
    [("stop: on", "stop: on"), ("velocity: 0", "velocity: 0"), ("blend: {radius: 0}", "radius 0")],
)
def test_stop_point_forms_end_the_run(stop, why):
    turn = APPROACH_RETREAT.replace(
        "[0.10, 0.10, 0.20], rpy: [180deg, 0, 0]}\n    duration",
        "[0.20, 0.10, 0.05], rpy: [180deg, 0, 0]}\n    duration",
    )
    segments, runs = _runs(turn.replace("STOP", ""))  # a 90° corner: one blended run
    assert len(runs) == 1 and not segments[0].stop
    segments, runs = _runs(turn.replace("STOP", stop))
    assert len(runs) == 2 and why in segments[0].stop


def test_blend_radius_in_joint_space_is_bad_input():
    text = APPROACH_RETREAT.replace("STOP", "blend: {radius: 5mm}").replace(
        "space: cartesian", "space: joint"
    )
    text = text.replace("ACCELERATION", "0.4")
    with pytest.raises(TaskError, match="'radius' blends Cartesian segments only"):
        compile_text(text, name="joint.yaml")


def test_stop_point_has_zero_tcp_velocity_and_is_reached_exactly():
    c = example()
    assert c.report.ok
    t_pick = time_of(c, "pick")
    assert np.linalg.norm(tcp(c, np.array([t_pick]))[0, :3, 3] - written(c, "pick")) <= 1e-9
    assert np.max(np.abs(c.trajectory.curve.sample(np.array([t_pick]), 1))) <= 1e-9
    assert tcp_speed(c, np.array([t_pick]))[0] <= 1e-5  # FK: O(h) of the acceleration
    near = t_pick + np.linspace(-0.2, 0.2, 41)
    assert np.all(tcp_speed(c, near[near != t_pick]) > 1e-4)  # it moves either side


def test_blend_radius_holds_on_the_trajectory_by_dense_fk():
    c = example()
    t_lift = time_of(c, "lift")
    t = np.linspace(t_lift - 0.5, t_lift + 0.5, 100001)  # 10 µs: 100 per controller period
    closest = np.min(np.linalg.norm(tcp(c, t)[:, :3, 3] - written(c, "lift"), axis=1))
    assert closest <= 0.010 + 1e-9
    seg = next(s for s in c.trajectory.segments if s.end == "lift")
    assert seg.cartesian.via_passing[0] == pytest.approx(closest, abs=1e-6)
    assert seg.cartesian.blend_radius == 0.01 and seg.cartesian.blend_acceleration > 0.3


def test_report_and_json_carry_passing_distances_radius_and_stops():
    c = example()
    lines = "\n".join(report.ik_lines(c))
    assert "stops at 'pick' (stop: on)" in lines
    assert "blends past 'above_pick' at" in lines
    assert "blends past 'lift' at 0.00" in lines and "(radius 0.01 m; blend" in lines
    segments = {s["to"]: s for s in writers.curves_document(c)["segments"]}
    assert segments["pick"]["stop"] == "stop: on"
    assert "end_via_passing" not in segments["pick"]["cartesian"]["blends"]
    lift = segments["lift"]["cartesian"]["blends"]
    assert 0 < lift["end_via_passing"]["position"] <= lift["end_via_radius"] == 0.01
    assert lift["end_via_acceleration"] > 0.3
    assert segments["above_pick"]["cartesian"]["blends"]["end_via_passing"]["position"] > 0


def test_approach_and_retreat_stop_at_the_pick_and_never_misreport_a_branch_change():
    # a stop from 0.15 m in 1 s needs 0.6 m/s² at least (the blend alone needed 0.3), a
    # little more with Franka's jerk figures (jerk-limited blends last θ̈/J longer)
    with pytest.raises(TaskError, match=r"needs a blend acceleration ≥ 0\.60\d* m/s\^2") as err:
        approach_retreat("", 0.4)
    assert "give 'pick' 'stop: off' to blend past it (a reversal: 180°" in str(err.value)
    stopped = approach_retreat("", 0.8)
    assert stopped.report.ok and not stopped.report.infeasible
    t_pick = time_of(stopped, "pick")
    assert (
        np.linalg.norm(tcp(stopped, np.array([t_pick]))[0, :3, 3] - written(stopped, "pick"))
        <= 1e-9
    )
    assert np.max(np.abs(stopped.trajectory.curve.sample(np.array([t_pick]), 1))) <= 1e-9
    # kept blended on request: continuous, no jump, and the passing distance is reported
    # (0.41: Franka's jerk figures widen each window by 1/jerk_ratio = 2 ms, and at 0.4 the
    # parabolic windows just touched; the jerk-limited ones fit from 0.4013 m/s²)
    blended = approach_retreat("stop: off", 0.41)
    messages = " ".join(i.message for i in blended.report.infeasible)
    assert "IK branch change" not in messages and not blended.report.infeasible
    seg = next(s for s in blended.trajectory.segments if s.end == "pick")
    t = np.linspace(0.0, 2.0, 20001)
    closest = np.min(np.linalg.norm(tcp(blended, t)[:, :3, 3] - written(blended, "pick"), axis=1))
    assert seg.cartesian.via_passing[0] == pytest.approx(closest, abs=1e-5) and closest > 0.01


def test_a_joint_jump_inside_a_turning_blend_names_the_turn_not_an_ik_branch():
    """Where IK continuation still fails inside a blend that turns back (`stop: off`), the
    message says so and how to stop there, instead of "(an IK branch change)"."""
    text = APPROACH_RETREAT.replace("STOP", "stop: off").replace("ACCELERATION", "0.4")
    task = parse(text, EXAMPLES / "t.yaml", EXAMPLES)
    at = follow.Placement(task, load_robot(task), waypoint_times(task.waypoints))
    points = np.array([task.start_pose.matrix, *(w.pose.matrix for w in task.waypoints)])
    curve = CartesianRunSpec(points, Scheme.LSPB, blend=0.4).curve(at.times)
    run = Run(Scheme.LSPB, 0, 2)
    jump = continuation.FollowFailure(
        s=1.02, position_error=0.0, orientation_error=0.0, jump=0.238, sigma_min=1.0
    )
    found = follow._failure(at, run, jump, points, curve)
    assert "turns back by 180° at 'pick' without stopping" in found.message
    assert "IK branch change" not in found.message and "'stop: on'" in found.hint
    on_line = continuation.FollowFailure(
        s=0.1, position_error=0.0, orientation_error=0.0, jump=0.238, sigma_min=1.0
    )
    assert "(an IK branch change)" in follow._failure(at, run, on_line, points, curve).message


def test_stop_on_ends_a_joint_space_run_and_velocity_zero_keeps_its_joint_meaning():
    joint = APPROACH_RETREAT.replace("space: cartesian", "space: joint")
    assert len(_runs(joint.replace("STOP", ""))[1]) == 1
    segments, runs = _runs(joint.replace("STOP", "stop: on"))
    assert len(runs) == 2 and segments[0].stop == "stop: on"
    assert len(_runs(joint.replace("STOP", "velocity: 0"))[1]) == 1  # a via velocity there


def test_a_joint_lspb_run_after_a_quintic_move_starts_with_its_own_blend_acceleration():
    """The first blend of an lspb run belongs to its first segment, wherever the run starts:
    after a quintic move it ran at the acceleration limit (10), not the 'blend: 1' given."""
    text = (
        f"robot: {ROBOTS}/planar2r.urdf\nlimits: {{acceleration: 10}}\nstart: {{joints: [0, 0]}}\n"
        "waypoints:\n"
        "  - {name: a, joints: [0.5, 0.2], duration: 1, scheme: quintic}\n"
        "  - {name: b, joints: [1.5, 1.0], duration: 2.5, scheme: lspb, blend: {acceleration: 1}}\n"
        "  - {name: c, joints: [2.5, 0.5], duration: 2.5, scheme: lspb, blend: {acceleration: 1}}\n"
    )
    compiled = compile_text(text, ROBOTS, "t.yaml")
    assert compiled.report.ok
    t = np.linspace(1.0, compiled.trajectory.duration, 20001)
    accel = compiled.trajectory.sample(t, 2)
    assert np.abs(accel).max() <= 1 + 1e-9
    assert np.abs(accel[t < 1.6]).max() > 0.99  # the start blend runs at the one given
