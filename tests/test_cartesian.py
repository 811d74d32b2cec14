"""Station-frame way-points and Cartesian segments, end to end on the bundled arms."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from conftest import EXAMPLES, compiled_example
from typer.testing import CliRunner

from trajc import rotations
from trajc.cli import app
from trajc.compiler import compile_task
from trajc.sampling import grid

pytest.importorskip("trajc.ik")


compiled = compiled_example


def tcp_at(c, t: np.ndarray) -> np.ndarray:
    """TCP poses in the station frame at times t, by trajc's numpy FK of the set-points."""
    q = c.trajectory.sample(t)
    tcp = c.robot.fk(q) @ c.task.tool_offset
    return rotations.inverse(c.task.station.poses(t)) @ tcp


def setpoint_times(c, seg) -> np.ndarray:
    t = grid(c.trajectory.duration, c.plan.rate)
    return t[(t >= seg.t0) & (t <= seg.t1)]


@pytest.mark.parametrize(
    "name", ["pick_place_ur5e.yaml", "pick_place_panda.yaml", "ur5e_weld_seam.yaml"]
)
def test_cartesian_set_points_stay_on_the_line_with_the_slerp_orientation(name):
    c = compiled(name)
    assert c.report.ok
    cartesian = [s for s in c.trajectory.segments if s.space == "cartesian"]
    assert cartesian
    for seg in cartesian:
        t = setpoint_times(c, seg)
        poses = tcp_at(c, t)
        start, end = tcp_at(c, np.array([seg.t0, seg.t1]))
        d = end[:3, 3] - start[:3, 3]
        rel = poses[:, :3, 3] - start[:3, 3]
        s = rel @ d / (d @ d)
        off_line = np.linalg.norm(rel - s[:, None] * d, axis=1)
        assert np.max(off_line) <= 1e-9
        assert np.all(np.diff(s) >= -1e-12)  # moves forward along the line, never back
        want = rotations.slerp(start[:3, :3], end[:3, :3], s)
        err = rotations.log(want @ np.swapaxes(poses[:, :3, :3], 1, 2))
        assert np.max(np.linalg.norm(err, axis=1)) <= 1e-9
        stats = seg.cartesian
        assert stats.position_error <= 1e-9 and stats.orientation_error <= 1e-9
        assert stats.knot_deviation_position <= 1e-9


@pytest.mark.parametrize("name", ["pick_place_ur5e.yaml", "pick_place_panda.yaml"])
def test_pose_way_points_are_reached_and_no_joint_step_exceeds_the_velocity_bound(name):
    c = compiled(name)
    names = c.plan.names
    t = np.asarray(c.plan.times)
    reached = tcp_at(c, t)
    text = (EXAMPLES / name).read_text()
    assert "above_pick" in names and "retreat" in names
    for w in c.task.waypoints:
        k = names.index(w.name)
        err = rotations.pose_error(reached[k : k + 1], w.pose.matrix[None])[0]
        assert np.linalg.norm(err[:3]) <= 1e-9 and np.linalg.norm(err[3:]) <= 1e-9
    times = grid(c.trajectory.duration, c.plan.rate)
    q = c.trajectory.sample(times)
    step = np.max(np.abs(np.diff(q, axis=0)), axis=0)
    assert np.all(step <= c.plan.limits.velocity / c.plan.rate * (1 + 1e-9))
    assert "space: cartesian" in text


def test_the_same_station_program_runs_on_two_arms():
    """The two pick-and-place files differ only in robot, tool, station and start; both put
    the TCP on the same station-frame poses at the same times."""
    marker = "# --- the program"
    a = (EXAMPLES / "pick_place_ur5e.yaml").read_text()
    b = (EXAMPLES / "pick_place_panda.yaml").read_text()
    assert a.split(marker)[1] == b.split(marker)[1]
    ur5e, panda = compiled("pick_place_ur5e.yaml"), compiled("pick_place_panda.yaml")
    assert np.array_equal(ur5e.plan.times, panda.plan.times)
    pa, pb = tcp_at(ur5e, ur5e.plan.times), tcp_at(panda, panda.plan.times)
    assert np.max(np.abs(pa[1:] - pb[1:])) <= 1e-9


def test_weld_seam_runs_at_constant_speed():
    c = compiled("ur5e_weld_seam.yaml")
    seg = c.trajectory.segments[1]
    blend = 0.02 / 0.5 + 5 / 250  # V / a, plus the jerk phase at the UR5e's figures (A / J)
    t = setpoint_times(c, seg)
    t = t[(t > seg.t0 + blend + 0.01) & (t < seg.t1 - blend - 0.01)]
    p = tcp_at(c, t)[:, :3, 3]
    speed = np.linalg.norm(np.diff(p, axis=0), axis=1) * c.plan.rate
    # each set-point within 1e-9 m of the path: speeds from differences within 2e-9·rate
    assert np.allclose(speed, 0.02, rtol=0, atol=2e-9 * c.plan.rate)


def test_planar_arm_reaches_positions_with_orientation_free():
    c = compiled("planar2r_position.yaml")
    assert [w.name for w in c.plan.ik] == ["left"] and c.plan.ik[0].constraint == "position"
    for w in c.task.waypoints:
        if w.pose is None:
            continue
        k = c.plan.names.index(w.name)
        tip = tcp_at(c, c.plan.times[k : k + 1])[0, :3, 3]
        assert np.linalg.norm(tip - w.pose.matrix[:3, 3]) <= 1e-9
    assert c.trajectory.segments[1].cartesian.constraint == "position"


def test_slerp_golden_cases():
    rz = lambda deg: rotations.axis_angle_matrix([0, 0, 1], math.radians(deg))  # noqa: E731
    half = math.radians(10)
    minus_q20 = rotations.quaternion_matrix(-np.array([math.cos(half), 0, 0, math.sin(half)]))
    assert np.allclose(rotations.slerp(rz(0), minus_q20, 0.5), rz(10), atol=1e-15)
    assert np.allclose(rotations.slerp(rz(170), rz(-170), 0.5), rz(180), atol=1e-15)


def run_cli(*args: str):
    return CliRunner().invoke(app, list(args))


def test_unreachable_way_point_is_exit_1_naming_it(tmp_path):
    task = tmp_path / "far.yaml"
    task.write_text(
        f"robot: {EXAMPLES.parent / 'robots' / 'ur5e.urdf'}\n"
        "start: {joints: [0, -90deg, 90deg, -90deg, -90deg, 0]}\n"
        "waypoints:\n"
        "  - name: moon\n"
        "    pose: {xyz: [3.0, 0, 0.3], rpy: [180deg, 0, 0]}\n"
        "    duration: 2\n"
    )
    result = run_cli("compile", str(task), "-o", str(tmp_path / "out.csv"))
    assert result.exit_code == 1, result.output
    line = result.stderr.strip().splitlines()[0]
    assert line.startswith(f"{task}:5:11: error: way-point 'moon' is unreachable: best error")
    assert "beyond the arm's reach" in line
    assert not (tmp_path / "out.csv").exists()


def test_a_way_point_in_plain_millimetres_is_told_so(tmp_path):
    """xyz: [450, 100, 300] is 450 m away; read as millimetres it is within reach, in the
    station's frame as written: the hint says so. A target 3 m away (a few reaches) is not
    taken for millimetres (3 mm lies within reach too)."""
    task = tmp_path / "mm.yaml"
    task.write_text(
        f"robot: {EXAMPLES.parent / 'robots' / 'ur5e.urdf'}\n"
        "station: {pose: {xyz: [0.1, 0, 0], rpy: [0, 0, 90deg]}}\n"
        "start: {joints: [0, -90deg, 90deg, -90deg, -90deg, 0]}\n"
        "waypoints:\n"
        "  - {name: mm, pose: {xyz: [450, 100, 300], rpy: [180deg, 0, 0]}, duration: 2}\n"
        "  - {name: moon, pose: {xyz: [3.0, 0, 0.3], rpy: [180deg, 0, 0]}, duration: 2}\n"
    )
    result = run_cli("check", str(task))
    assert result.exit_code == 1, result.output
    mm, moon = [line for line in result.stderr.splitlines() if "unreachable" in line]
    assert "way-point 'mm'" in mm
    assert mm.endswith("did you mean millimetres, 'xyz: [450mm, 100mm, 300mm]'?")
    assert "way-point 'moon'" in moon and "millimetres" not in moon


def test_check_lists_every_unreachable_way_point_not_only_the_first(tmp_path):
    """Infeasibility is data: the walk goes on past an unreachable pose (from IK's best
    answer), so check reports each one, and writes no table of a motion that does not exist."""
    task = tmp_path / "two.yaml"
    task.write_text(
        f"robot: {EXAMPLES.parent / 'robots' / 'ur5e.urdf'}\n"
        "start: {joints: [0, -90deg, 90deg, -90deg, -90deg, 0]}\n"
        "waypoints:\n"
        "  - {name: far, pose: {xyz: [3.0, 0, 0.3], rpy: [180deg, 0, 0]}, duration: 2}\n"
        "  - {name: home, joints: [0, -90deg, 90deg, -90deg, -90deg, 0], duration: 2}\n"
        "  - {name: farther, pose: {xyz: [0, 4.0, 0.3], rpy: [180deg, 0, 0]}, duration: 2}\n"
    )
    result = run_cli("check", str(task))
    assert result.exit_code == 1, result.output
    lines = result.stderr.strip().splitlines()
    assert [line.split("'")[1] for line in lines] == ["far", "farther"]
    assert all("is unreachable" in line for line in lines)
    assert "result:" not in result.stdout


def test_singular_cartesian_segment_is_refused_with_the_remedy(tmp_path):
    result = run_cli("check", str(EXAMPLES / "failing" / "ur5e_singular.yaml"))
    assert result.exit_code == 1, result.output
    message = result.stderr.strip()
    assert "ur5e_singular.yaml:13:12: error: Cartesian segment 'near_axis'→'across'" in message
    assert "a singularity" in message and "use 'space: joint'" in message


@pytest.mark.xdist_group("ur5e_weld_seam")
def test_json_records_the_cartesian_curve(example_outputs):
    import json

    out = example_outputs(EXAMPLES / "ur5e_weld_seam.yaml")[1]
    seg = json.loads(out.read_text())["segments"][1]
    cart = seg["cartesian"]
    assert seg["space"] == "cartesian" and cart["frame"] == "station"
    assert cart["start"]["xyz"] == pytest.approx([0, 0, 0.02], abs=1e-9)
    assert cart["end"]["xyz"] == pytest.approx([0.3, 0, 0.02], abs=1e-9)
    assert cart["knot_deviation"]["position"] <= 1e-9
    law = cart["timing"]["pieces"]
    # lspb with the UR5e's jerk figure: jerk-limited blends (jerk up, constant acceleration,
    # jerk down), the linear phase, and the same at the end
    assert len(law) == 7
    assert law[3]["coefficients"][1] == pytest.approx(0.02 / 0.3, rel=1e-12)  # ṡ = V / L
    assert not any(law[3]["coefficients"][2:])


def test_seed_without_pose_is_bad_input(tmp_path):
    task = tmp_path / "seed.yaml"
    task.write_text(
        f"robot: {EXAMPLES.parent / 'robots' / 'planar2r.urdf'}\n"
        "start: {joints: [0, 0]}\n"
        "waypoints:\n"
        "  - joints: [0, 1]\n"
        "    seed: [0, 1]\n"
        "    duration: 1\n"
    )
    result = run_cli("compile", str(task), "-o", str(tmp_path / "o.csv"))
    assert result.exit_code == 2
    assert (
        result.stderr.strip()
        == f"{task}:5:11: error: 'seed' chooses among IK solutions and needs a 'pose'"
    )


def test_joint_space_tasks_do_not_import_torch(tmp_path):
    import subprocess
    import sys

    code = (
        "import sys; from trajc.compiler import compile_task; "
        f"compile_task(__import__('pathlib').Path({str(EXAMPLES / 'craig_7_1.yaml')!r})); "
        "print('torch' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_branch_preference_picks_the_elbow_sign(tmp_path):
    task = tmp_path / "branch.yaml"
    body = (
        f"robot: {EXAMPLES.parent / 'robots' / 'ur5e.urdf'}\n"
        "start: {joints: [0, -90deg, 90deg, -90deg, -90deg, 0]}\n"
        "waypoints:\n"
        "  - name: up\n"
        "    pose: {xyz: [0.4, 0.2, 0.3], rpy: [180deg, 0, 0]}\n"
        "    branch: {elbow_joint: positive}\n"
        "    duration: 3\n"
        "  - name: down\n"
        "    pose: {xyz: [0.4, 0.2, 0.3], rpy: [180deg, 0, 0]}\n"
        "    branch: {elbow_joint: BRANCH}\n"
        "    duration: 3\n"
    )
    task.write_text(body.replace("BRANCH", "negative"))
    c = compile_task(task)
    elbow = c.robot.actuated.index("elbow_joint")
    wrap = lambda x: (x + math.pi) % (2 * math.pi) - math.pi  # noqa: E731
    assert wrap(c.plan.positions[1, elbow]) > 0 and wrap(c.plan.positions[2, elbow]) < 0
    tcp = c.robot.fk(c.plan.positions[1:])
    assert np.allclose(tcp[0], tcp[1], atol=1e-9)  # the same pose, on the other branch
    # a branch no solution lies on is refused, exit 1: on the planar arm both IK solutions
    # of (0.3, -0.6) have the shoulder negative (−1.742 and −0.472 rad)
    task.write_text(
        f"robot: {EXAMPLES.parent / 'robots' / 'planar2r.urdf'}\n"
        "start: {joints: [0, 0]}\n"
        "waypoints:\n"
        "  - name: low\n"
        "    pose: {xyz: [0.3, -0.6, 0], orientation: free}\n"
        "    branch: {joint1: positive}\n"
        "    duration: 1\n"
    )
    result = run_cli("check", str(task))
    assert result.exit_code == 1, result.output
    assert result.stderr.startswith(
        f"{task}:6:13: error: no IK solution of 'low' found among 26 starts has joint1 positive"
    )


def test_space_auto_moves_short_approaches_in_cartesian_space(tmp_path):
    text = (EXAMPLES / "pick_place_ur5e.yaml").read_text()
    text = text.replace("space: cartesian", "space: auto")
    text = text.replace("defaults: {scheme: quintic}", "defaults: {scheme: quintic, space: auto}")
    text = text.replace("../robots/", f"{EXAMPLES.parent / 'robots'}/")
    task = tmp_path / "auto.yaml"
    task.write_text(text)
    c = compile_task(task)
    spaces = [s.space for s in c.trajectory.segments]
    # 0.15 m approach/retreat moves ≤ 0.2 m: Cartesian; the transfers travel farther
    assert spaces == ["joint", "cartesian", "cartesian", "joint", "cartesian", "cartesian"]
    assert all(s.space_auto for s in c.trajectory.segments)
    assert "0.35 m > 0.2 m" in c.trajectory.segments[3].space_auto
    task.write_text(text.replace("controller:", "auto: {distance: 100mm}\ncontroller:"))
    assert {s.space for s in compile_task(task).trajectory.segments} == {"joint"}


def test_euler_orientation_follows_roll_pitch_yaw_about_the_start(tmp_path):
    task = tmp_path / "euler.yaml"
    task.write_text(
        f"robot: {EXAMPLES.parent / 'robots' / 'ur5e.urdf'}\n"
        "start: {pose: {xyz: [0.4, 0.1, 0.3], rpy: [180deg, 0, 0]}, "
        "seed: [0, -90deg, 90deg, -90deg, -90deg, 0]}\n"
        "waypoints:\n"
        "  - name: turned\n"
        "    pose: {xyz: [0.4, -0.1, 0.35], rpy: [150deg, 20deg, 40deg]}\n"
        "    duration: 3\n"
        "    space: cartesian\n"
        "    scheme: quintic\n"
        "    orientation: ORIENTATION\n"
    )
    text = task.read_text()
    task.write_text(text.replace("ORIENTATION", "euler"))
    c = compile_task(task)
    seg = c.trajectory.segments[0]
    assert seg.cartesian.orientation == "euler"
    # the joint rates come from ω = E(η)·η̇: wrong rates would show as Hermite deviation
    assert seg.cartesian.knot_deviation_orientation <= 1e-9
    t = setpoint_times(c, seg)
    poses = tcp_at(c, t)
    r0, r1 = poses[0, :3, :3], poses[-1, :3, :3]
    tau = (t - seg.t0) / (seg.t1 - seg.t0)
    s = 10 * tau**3 - 15 * tau**4 + 6 * tau**5  # the quintic timing law, rest to rest
    eta = rotations.matrix_rpy(r1 @ r0.T)
    want = rotations.rpy_matrices(s[:, None] * eta) @ r0
    err = rotations.log(want @ np.swapaxes(poses[:, :3, :3], 1, 2))
    assert np.max(np.linalg.norm(err, axis=1)) <= 1e-9
    # a different path from slerp's: they part in the middle
    task.write_text(text.replace("ORIENTATION", "slerp"))
    slerp = compile_task(task)
    mid = np.array([1.5])
    apart = rotations.log(
        tcp_at(c, mid)[:, :3, :3] @ np.swapaxes(tcp_at(slerp, mid)[:, :3, :3], 1, 2)
    )
    assert np.linalg.norm(apart) > 1e-2


def test_lspb_run_of_lines_is_straight_between_blends_and_smooth_through_them():
    c = compiled("panda_lspb_lines.yaml")
    assert c.report.ok and len(c.plan.runs) == 1  # five segments, one run of lines and blends
    curve = c.plan.cartesian[0].spec.curve(c.plan.times)
    taus, via_t = curve.blend_half_widths, np.array(c.plan.times, dtype=float)
    via_t[0], via_t[-1] = via_t[0] + taus[0], via_t[-1] - taus[-1]
    t = grid(c.trajectory.duration, c.plan.rate)
    poses = tcp_at(c, t)
    points = c.plan.cartesian[0].spec.points[:, :3, 3]  # written in the station frame
    for k in range(len(points) - 1):
        on_line = (t > via_t[k] + taus[k] + 1e-9) & (t < via_t[k + 1] - taus[k + 1] - 1e-9)
        assert np.count_nonzero(on_line) > 100
        a, b = points[k], points[k + 1]
        rel = poses[on_line, :3, 3] - a
        d = b - a
        off = np.linalg.norm(rel - np.outer(rel @ d / (d @ d), d), axis=1)
        assert np.max(off) <= 1e-9
        speed = np.linalg.norm(np.diff(poses[on_line, :3, 3], axis=0), axis=1) * c.plan.rate
        assert np.ptp(speed) <= 4e-9 * c.plan.rate  # constant, to the set-points' accuracy
    # through the blends the TCP velocity changes by at most a·dt per period (a = 0.5 m/s²)
    v = np.diff(poses[:, :3, 3], axis=0) * c.plan.rate
    assert np.max(np.linalg.norm(np.diff(v, axis=0), axis=1)) <= 0.5 / c.plan.rate * 1.01
    # vias are approached, not passed; the report says by how much
    passing = [s.cartesian.via_passing for s in c.trajectory.segments[:-1]]
    assert all(0 < p[0] < 0.02 for p in passing)


def test_lspb_run_too_short_for_its_blend_names_the_least_acceleration(tmp_path):
    text = (EXAMPLES / "panda_lspb_lines.yaml").read_text()
    text = text.replace("blend: {acceleration: 0.5}", "blend: {acceleration: 0.1}")
    text = text.replace("../robots/", f"{EXAMPLES.parent / 'robots'}/")
    task = tmp_path / "short.yaml"
    task.write_text(text)
    result = run_cli("check", str(task))
    assert result.exit_code == 2, result.output
    # the first segment moves 0.3 m in 2 s from rest: its start blend needs a ≥ 2·0.3/2²
    assert "Cartesian lspb segment to 'p1' needs a blend acceleration ≥ 0.15" in result.stderr
    assert "raise 'blend: {acceleration: ...}' or lengthen the segment" in result.stderr


def test_tool_axis_way_points_leave_the_rotation_about_the_axis_free(tmp_path):
    """A symmetric tool (drill, torch): only the direction of the TCP z axis is prescribed.
    The UR5e then has a spare degree of freedom; IK keeps the axis and the position."""
    task = tmp_path / "drill.yaml"
    task.write_text(
        f"robot: {EXAMPLES.parent / 'robots' / 'ur5e.urdf'}\n"
        "tool: {link: flange, offset: {xyz: [0, 0, 0.12], rpy: [0, 0, 0]}}\n"
        "start: {joints: [0, -90deg, 90deg, -90deg, -90deg, 0]}\n"
        "waypoints:\n"
        "  - name: above\n"
        "    pose: {xyz: [0.45, 0.1, 0.3], tool_axis: [0, 0, -1]}\n"
        "    duration: 2.5\n"  # the shoulder turns 3.2 rad: within the UR5e's 5 rad/s²
        "  - name: tilted\n"
        "    pose: {xyz: [0.45, -0.1, 0.2], tool_axis: [0.3, 0, -1]}\n"
        "    duration: 2\n"
        "    space: cartesian\n"
        "    scheme: quintic\n"
    )
    c = compile_task(task)
    assert c.report.ok
    assert [w.constraint for w in c.plan.ik] == ["axis"]
    seg = c.trajectory.segments[1]
    assert seg.cartesian.constraint == "axis"
    t = setpoint_times(c, seg)
    poses = tcp_at(c, t)
    z0, z1 = np.array([0, 0, -1.0]), np.array([0.3, 0, -1.0]) / np.linalg.norm([0.3, 0, -1])
    assert np.allclose(poses[0, :3, 2], z0, atol=1e-9) and np.allclose(
        poses[-1, :3, 2], z1, atol=1e-9
    )
    a, b = np.array([0.45, 0.1, 0.3]), np.array([0.45, -0.1, 0.2])
    s = (poses[:, :3, 3] - a) @ (b - a) / ((b - a) @ (b - a))
    assert np.max(np.linalg.norm(poses[:, :3, 3] - (a + np.outer(s, b - a)), axis=1)) <= 1e-9
    # the axis turns on the great circle from z0 to z1, in step with the position
    angle = math.acos(z0 @ z1)
    want = (np.sin((1 - s) * angle)[:, None] * z0 + np.sin(s * angle)[:, None] * z1) / math.sin(
        angle
    )
    assert np.max(np.linalg.norm(poses[:, :3, 2] - want, axis=1)) <= 1e-9


def test_spline_run_with_euler_orientation_passes_its_vias_smoothly(tmp_path):
    task = tmp_path / "vias.yaml"
    task.write_text(
        f"robot: {EXAMPLES.parent / 'robots' / 'ur5e.urdf'}\n"
        "start: {pose: {xyz: [0.4, 0.15, 0.3], rpy: [180deg, 0, 0]}, "
        "seed: [0, -90deg, 90deg, -90deg, -90deg, 0]}\n"
        "defaults: {space: cartesian, scheme: spline, orientation: euler}\n"
        "waypoints:\n"
        "  - name: a\n"
        "    pose: {xyz: [0.45, 0.05, 0.25], rpy: [170deg, 10deg, 20deg]}\n"
        "    duration: 1.5\n"
        "  - name: b\n"
        "    pose: {xyz: [0.4, -0.05, 0.3], rpy: [180deg, -10deg, 40deg]}\n"
        "    duration: 1.5\n"
        "  - name: c\n"
        "    pose: {xyz: [0.35, -0.15, 0.25], rpy: [175deg, 0, 10deg]}\n"
        "    duration: 2\n"
    )
    c = compile_task(task)
    # within the UR5e's jerk figure: the orientation is C² through the vias too (a cubic in
    # the Euler angles stepped the angular acceleration there: 2,700 rad/s³ on wrist 3)
    assert c.report.ok and len(c.plan.runs) == 1  # one curve through a and b
    reached = tcp_at(c, np.asarray(c.plan.times))
    for k, w in enumerate(c.task.waypoints, start=1):
        err = rotations.pose_error(reached[k : k + 1], w.pose.matrix[None])[0]
        assert np.linalg.norm(err[:3]) <= 1e-9 and np.linalg.norm(err[3:]) <= 1e-9
    assert all(s.cartesian.knot_deviation_position <= 1e-9 for s in c.trajectory.segments)
    # linear and angular velocity continuous through the vias (C¹), from the set-points
    dt = 1 / c.plan.rate
    for tv in c.plan.times[1:-1]:
        p = tcp_at(c, np.array([tv - 2 * dt, tv - dt, tv, tv + dt, tv + 2 * dt]))
        w = rotations.log(p[1:, :3, :3] @ np.swapaxes(p[:-1, :3, :3], 1, 2)) / dt
        v = np.diff(p[:, :3, 3], axis=0) / dt
        assert np.linalg.norm(w[2] - w[1]) < 0.01 and np.linalg.norm(v[2] - v[1]) < 0.002
        assert np.linalg.norm(v[2]) > 0.02 and np.linalg.norm(w[2]) > 0.05  # passes, not stops


def test_a_joint_too_fast_for_its_velocity_limit_is_named_with_units(write_task):
    """A Cartesian line whose joints move far faster than a (tiny) velocity limit allows
    between set-points is refused as a jump; the message gives each number its unit."""
    task = write_task(
        "robot: @ROBOTS@/planar2r.urdf\n"
        "limits: {velocity: 0.05}\n"
        "start: {joints: [30deg, 60deg]}\n"
        "waypoints:\n"
        "  - name: right\n"
        "    pose: {xyz: [0.6, 0.2, 0], orientation: free}\n"
        "    duration: 2.0\n"
        "    space: cartesian\n"
        "    scheme: quintic\n"
    )
    infeasible = compile_task(task).report.infeasible
    assert len(infeasible) == 1
    message = str(infeasible[0])
    speed, t = (
        float(x) for x in re.findall(r"move ([\d.e+-]+) rad/s .* t=([\d.e+-]+) s", message)[0]
    )
    assert speed > 4 * 0.05 and 0 <= t <= 2.0
    assert message.endswith(
        f"Cartesian segment 1 'start'→'right': joint2 would move {speed:.3g} rad/s between "
        f"set-points at t={t:.6g} s, over 4× its velocity limit 0.05 rad/s (an IK branch "
        "change or a singularity); slow the segment, add a way-point, or use 'space: joint' "
        "for this move"
    )


JUNCTION = """\
robot: {robots}/panda.urdf
tool: {{link: panda_link8, offset: {{xyz: [0, 0, 0.1034], rpy: [0, 0, -45deg]}}}}
start: {{joints: [0, -0.3, 0, -2.2, 0, 1.9, 0.785]}}
waypoints:
  - {{name: a, pose: {{xyz: [0.45, 0.1, 0.35], rpy: [180deg, 0, 0]}}, duration: 2, scheme: quintic}}
  - name: b
    pose: {{xyz: [0.45, -0.1, 0.35], rpy: [180deg, 0, 0]}}
    duration: 1.5
    space: cartesian
    scheme: quintic
"""


def test_a_gap_between_the_plans_and_the_tracked_ends_is_not_put_into_one_period(
    tmp_path, monkeypatch
):
    """The plan's configuration at a Cartesian run's ends (the way-point IK's, which the
    neighbouring runs meet) and the tracking's there agree only to the IK tolerance: on
    example-robot-data's Romeo arm (7 joints) by 1.4e-9 rad along the null space. Written
    over the first knot, that gap made the first piece (one period) jerk at 84 rad/s³ (1.5
    along the line) against a 50 rad/s³ limit, and stretching the line did not lower it.
    Here the tracking is shifted by 1e-9 rad: the jerk stays that of the line."""
    from dataclasses import replace

    from trajc import lowering

    track = lowering._track

    def shifted(plan, run, curve, solver):
        knots, tracked = track(plan, run, curve, solver)
        return knots, replace(tracked, q=tracked.q + 1e-9)

    monkeypatch.setattr(lowering, "_track", shifted)
    path = tmp_path / "junction.yaml"
    path.write_text(JUNCTION.format(robots=EXAMPLES.parent / "robots"))
    compiled = compile_task(path)
    assert compiled.report.ok, compiled.report.violations
    curve, (t0, t1) = compiled.trajectory.curve, compiled.plan.times[1:3]
    along = np.abs(curve.sample(np.linspace(t0 + 0.01, t1 - 0.01, 500), 3)).max()
    ends = np.abs(curve.sample(np.array([t0, t0 + 2e-4, t1 - 2e-4]), 3)).max()
    assert ends <= 1.1 * along
    np.testing.assert_array_equal(curve.sample(np.array([t0]))[0], compiled.plan.positions[1])
