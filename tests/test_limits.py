"""Limits from every layer: URDF, a joint_limits.yaml (next to the URDF or named in the task),
the task's `limits:`; each value with its source; unknown limits said once, never divided by."""

from __future__ import annotations

import math
import shutil

import numpy as np
import pytest
from conftest import DATA, ROBOTS
from typer.testing import CliRunner

from trajc import joint_limits_file
from trajc.cli import ExitCode, app
from trajc.compiler import compile_task
from trajc.errors import TaskError
from trajc.limits import joint_range
from trajc.robot import load_robot

MOVEIT = """\
# as MoveIt's setup assistant writes it
default_velocity_scaling_factor: 0.1
default_acceleration_scaling_factor: 0.1
joint_limits:
  joint1:
    has_velocity_limits: true
    max_velocity: 2.0
    has_acceleration_limits: true
    max_acceleration: 7.5
    has_jerk_limits: false
    max_jerk: 0
    has_effort_limits: true
    max_effort: 20
    has_position_limits: true
    min_position: -1.5
    max_position: 1.5
  joint2:
    has_velocity_limits: false
    max_velocity: 0
    has_acceleration_limits: true
    max_acceleration: 4
  gripper_joint:
    has_velocity_limits: true
    max_velocity: 0.1
"""


def cli(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


@pytest.fixture
def arm(tmp_path):
    """planar2r copied to a folder of its own, so a file can sit next to it."""
    urdf = tmp_path / "arm.urdf"
    shutil.copy(ROBOTS / "planar2r.urdf", urdf)
    return urdf


def task_text(robot: str, limits: str = "", scheme: str = "quintic") -> str:
    return (
        f"robot: {robot}\n"
        + (f"limits: {limits}\n" if limits else "")
        + "start: {joints: [0, 0]}\n"
        + f"waypoints:\n  - {{joints: [0.5, 0.3], duration: 2, scheme: {scheme}}}\n"
    )


def test_a_moveit_file_next_to_the_urdf_is_read(arm, tmp_path):
    (tmp_path / "arm.joint_limits.yaml").write_text(MOVEIT)
    task = tmp_path / "t.yaml"
    task.write_text(task_text("arm.urdf"))
    lim = compile_task(task).plan.limits
    np.testing.assert_array_equal(lim.lower, [-1.5, -math.pi])
    np.testing.assert_array_equal(lim.upper, [1.5, math.pi])
    np.testing.assert_array_equal(lim.velocity, [2.0, math.pi])  # joint2: has_… false
    np.testing.assert_array_equal(lim.acceleration, [7.5, 4.0])
    np.testing.assert_array_equal(lim.jerk, [np.inf, np.inf])  # has_jerk_limits: false
    np.testing.assert_array_equal(lim.effort, [20.0, 30.0])
    assert lim.source("acceleration", "joint1") == "arm.joint_limits.yaml:9"
    assert lim.source("velocity", "joint2") == "arm.urdf"
    assert lim.source("position", "joint1") == "arm.joint_limits.yaml:15"
    assert lim.source("jerk", "joint1") == ""


def test_task_file_and_task_limits_override_in_rising_precedence(arm, tmp_path):
    (tmp_path / "arm.joint_limits.yaml").write_text(MOVEIT)
    (tmp_path / "cell.yaml").write_text(
        "joint_limits:\n  joint2:\n    has_acceleration_limits: true\n    max_acceleration: 3\n"
        "    has_jerk_limits: true\n    max_jerk: 100\n"
    )
    task = tmp_path / "t.yaml"
    task.write_text(
        task_text(
            "arm.urdf",
            "{file: cell.yaml, acceleration: {joint1: 5}, velocity: [1, 1.5], "
            "effort: {joint2: 10}, lower: {joint2: -2}, velocity_scale: 0.5}",
        )
    )
    lim = compile_task(task).plan.limits
    np.testing.assert_array_equal(lim.acceleration, [5.0, 3.0])
    np.testing.assert_array_equal(lim.jerk, [np.inf, 100.0])
    np.testing.assert_array_equal(lim.velocity, [0.5, 0.75])  # the scale applies on top
    np.testing.assert_array_equal(lim.effort, [20.0, 10.0])
    np.testing.assert_array_equal(lim.lower, [-1.5, -2.0])
    assert lim.source("acceleration", "joint1") == "t.yaml:2"
    assert lim.source("acceleration", "joint2") == "cell.yaml:4"
    assert lim.source("velocity", "joint2") == "t.yaml:2 × velocity_scale 0.5"
    assert lim.source("position", "joint2") == "lower t.yaml:2, upper arm.urdf"


@pytest.mark.parametrize(
    ("text", "where", "message"),
    [
        ("joint_limits:\n  joint1: {max_velocity: [1\n", "3:1", "invalid YAML"),
        ("joint_limits:\n  joint1: {max_speed: 1}\n", "2:12", "unknown key 'max_speed'"),
        (
            "joint_limits:\n  joint1: {has_jerk_limits: true}\n",
            "2:29",
            "has_jerk_limits is true but max_jerk is missing",
        ),
        (
            "joint_limits:\n  joint1: {has_velocity_limits: true, max_velocity: 0}\n",
            "2:53",
            "max_velocity 0.0 must be > 0",
        ),
        ("limits: {}\n", "1:1", "unknown key 'limits'; did you mean 'joint_limits'?"),
    ],
)
def test_a_bad_limits_file_is_one_line_at_its_place(arm, tmp_path, text, where, message):
    (tmp_path / "cell.yaml").write_text(text)
    task = tmp_path / "t.yaml"
    task.write_text(task_text("arm.urdf", "{file: cell.yaml}"))
    result = cli("compile", task)
    assert result.exit_code == ExitCode.BAD_INPUT
    line = result.stderr.strip()
    assert line.startswith(f"{tmp_path / 'cell.yaml'}:{where}: error: {message}"), line


def test_a_missing_limits_file_points_at_the_task(arm, tmp_path):
    task = tmp_path / "t.yaml"
    task.write_text(task_text("arm.urdf", "{file: nowhere.yaml}"))
    with pytest.raises(TaskError) as err:
        compile_task(task)
    assert str(err.value).startswith(f"{task}:2:16: error: cannot read joint limits file")


def test_the_double_pendulum_with_placeholder_limits_compiles_with_task_limits(tmp_path):
    task = tmp_path / "p.yaml"
    task.write_text(
        task_text(
            str(DATA / "double_pendulum.urdf"),
            "{velocity: 3, effort: [2, 1], acceleration: 10, jerk: {joint1: 500, joint2: 500}}",
        )
    )
    compiled = compile_task(task)
    assert compiled.report.ok and compiled.report.notes == ()
    np.testing.assert_array_equal(compiled.plan.limits.velocity, [3.0, 3.0])
    result = cli("check", task)
    assert result.exit_code == 0, result.output
    assert "joint1  effort" in result.stdout and "p.yaml:2" in result.stdout


def test_unknown_limits_are_one_note_each_and_no_ratio(tmp_path):
    task = tmp_path / "p.yaml"
    task.write_text(task_text(str(DATA / "double_pendulum.urdf")))
    compiled = compile_task(task)
    assert compiled.report.ok
    assert compiled.report.notes == (
        "no acceleration limit for joint1..2: peaks not checked; give limits.acceleration "
        "or a joint_limits.yaml",
        "no jerk limit for joint1..2: peaks not checked; give limits.jerk or a joint_limits.yaml",
    )
    result = cli("check", task)
    assert result.exit_code == 0
    assert "inf" not in result.stderr and "0.0000" not in result.stdout
    row = next(r for r in result.stdout.splitlines() if r.startswith("joint1  acceleration"))
    assert row.split()[-2:] == ["-", "-"]  # no source, no ratio
    assert result.stderr.count("note: no acceleration limit") == 1


def test_an_lspb_blend_takes_its_acceleration_from_the_limits_file(arm, tmp_path):
    (tmp_path / "arm.joint_limits.yaml").write_text(MOVEIT)
    task = tmp_path / "t.yaml"
    task.write_text(task_text("arm.urdf", scheme="lspb"))
    assert compile_task(task).report.ok


@pytest.mark.parametrize("name", ["panda", "ur5e", "planar2r", "so101"])
def test_every_bundled_robot_has_acceleration_and_jerk_figures(name):
    robot = load_robot(ROBOTS / f"{name}.urdf")
    got = joint_limits_file.read(ROBOTS / f"{name}.joint_limits.yaml", robot.actuated)
    for joint in robot.actuated:
        assert got[("acceleration", joint)].value[0] > 0
        assert got[("jerk", joint)].value[0] > 0


def test_the_panda_carries_frankas_published_figures():
    robot = load_robot(ROBOTS / "panda.urdf")
    got = joint_limits_file.read(ROBOTS / "panda.joint_limits.yaml", robot.actuated)
    acc = [got[("acceleration", j)].value[0] for j in robot.actuated]
    jerk = [got[("jerk", j)].value[0] for j in robot.actuated]
    assert acc == [15, 7.5, 10, 12.5, 15, 20, 20]
    assert jerk == [7500, 3750, 5000, 6250, 7500, 10000, 10000]


def test_joint_ranges_are_shortened_only_where_they_count():
    assert joint_range([f"panda_joint{i}" for i in range(1, 8)]) == "panda_joint1..7"
    assert joint_range(["joint2"]) == "joint2"
    assert joint_range(["joint1", "joint3"]) == "joint1, joint3"
    assert joint_range(["elbow_joint", "wrist_1_joint"]) == "elbow_joint, wrist_1_joint"
