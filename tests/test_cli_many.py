"""`trajc compile` with several tasks and several formats: each output and message as if
compiled alone, the exit code the worst; `--format csv,json` from one compile."""

from __future__ import annotations

import shutil

import pytest
from conftest import EXAMPLES, ROBOTS, ROOT
from typer.testing import CliRunner

from trajc.cli import ExitCode, app

# a joint-space program, a Cartesian one (IK: the solver is built once and shared) and a
# second program on the same robot
TASKS = ("craig_7_1.yaml", "planar2r_position.yaml", "via_spline.yaml")
VIOLATING = """\
robot: ../robots/planar2r.urdf
limits: {acceleration: 1}
start: {joints: [0, 0]}
waypoints:
  - {name: fast, joints: [3, 0], duration: 1.0, scheme: cubic}
"""
BAD = "robot: ../robots/planar2r.urdf\nstart: {joints: [0, 0]}\nwaypoints: []\n"


def cli(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


@pytest.fixture
def tree(tmp_path):
    """A copy of the examples used here beside a copy of the robots (paths as in the repo)."""
    shutil.copytree(ROOT / "robots", tmp_path / "robots")
    (tmp_path / "ex").mkdir()
    for name in TASKS:
        shutil.copy(EXAMPLES / name, tmp_path / "ex" / name)
    (tmp_path / "ex" / "violating.yaml").write_text(VIOLATING)
    (tmp_path / "ex" / "bad.yaml").write_text(BAD)
    return tmp_path / "ex"


def test_many_tasks_give_the_bytes_and_messages_of_one_by_one_runs(tree):
    fmt = ("--format", "csv,json,ros2", "--fields", "position,velocity,effort")
    suffixes = (".csv", ".json", ".ros2.yaml")

    def outputs(name: str) -> list[bytes | None]:
        paths = [tree / (name.removesuffix(".yaml") + s) for s in suffixes]
        found = [p.read_bytes() if p.exists() else None for p in paths]
        for path in paths:
            path.unlink(missing_ok=True)
        return found

    names = [TASKS[0], "violating.yaml", TASKS[1], "bad.yaml", TASKS[2]]
    alone = {}
    for name in names:
        result = cli("compile", tree / name, *fmt)
        alone[name] = (result.exit_code, result.stderr, outputs(name))
    together = cli("compile", *(tree / n for n in names), *fmt)
    assert together.exit_code == ExitCode.BAD_INPUT  # the worst: bad.yaml's 2 beats 1
    for name in names:
        assert outputs(name) == alone[name][2], name
    assert [alone[n][0] for n in names] == [0, ExitCode.INVALID, 0, ExitCode.BAD_INPUT, 0]
    assert alone["violating.yaml"][2] == [None] * 3 and all(alone[TASKS[0]][2])
    # every message of every task, in task order, as each one-by-one run printed it
    assert together.stderr == "".join(alone[n][1] for n in names)
    ok_and_violating = cli("compile", tree / TASKS[0], tree / "violating.yaml")
    assert ok_and_violating.exit_code == ExitCode.INVALID


def test_two_formats_from_one_compile_equal_two_runs(tree, tmp_path):
    task = tree / TASKS[0]
    one = cli(
        "compile", task, "--format", "csv,json", "-o", tmp_path / "a.csv", "-o", tmp_path / "a.json"
    )
    assert one.exit_code == 0, one.output
    for fmt in ("csv", "json"):
        assert cli("compile", task, "--format", fmt, "-o", tmp_path / f"b.{fmt}").exit_code == 0
        assert (tmp_path / f"a.{fmt}").read_bytes() == (tmp_path / f"b.{fmt}").read_bytes()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("--format", "csv,json", "-o", "x.csv"), "1 -o for 2 formats"),
        (("--format", "csv,xml"), "unknown format 'xml'"),
        (("--format", "csv,csv"), "distinct formats"),
    ],
)
def test_usage_errors_exit_2(tree, args, message):
    result = cli("compile", tree / TASKS[0], *args)
    assert result.exit_code == ExitCode.BAD_INPUT and message in result.stderr


def test_o_with_several_tasks_is_a_usage_error(tree):
    result = cli("compile", tree / TASKS[0], tree / TASKS[2], "-o", "x.csv")
    assert result.exit_code == ExitCode.BAD_INPUT and "beside its task" in result.stderr


def test_a_task_from_stdin_resolves_paths_from_the_cwd_and_writes_to_stdout(
    tree, monkeypatch, tmp_path
):
    task = tree / TASKS[0]
    expected = cli("compile", task, "-o", "-").stdout_bytes
    monkeypatch.chdir(tree)  # the task's `../robots/...` now resolves from here
    result = CliRunner().invoke(app, ["compile", "-"], input=task.read_bytes())
    assert result.exit_code == 0, result.output
    assert result.stdout_bytes == expected
    both = CliRunner().invoke(
        app, ["compile", "-", "--format", "csv,json", "-o", "a.csv", "-o", "a.json"],
        input=task.read_bytes(),
    )  # fmt: skip
    assert both.exit_code == 0 and (tree / "a.csv").read_bytes() == expected
    monkeypatch.chdir(tmp_path)  # elsewhere the robot is not found, and the error says <stdin>
    result = CliRunner().invoke(app, ["compile", "-"], input=task.read_bytes())
    assert result.exit_code == ExitCode.BAD_INPUT
    assert result.stderr.startswith("<stdin>:") and "not found" in result.stderr
    bad = CliRunner().invoke(app, ["compile", "-"], input=b"waypoint: []\n")
    assert bad.exit_code == ExitCode.BAD_INPUT and bad.stderr.startswith("<stdin>:1:1: error:")
    check = CliRunner().invoke(
        app, ["check", "-"], input=task.read_bytes().replace(b"../", b"ex/../")
    )
    assert check.exit_code == 0 and "velocity" in check.stdout


def test_a_summary_line_ends_each_compile_and_q_silences_it(tree, tmp_path):
    import trajc

    out = tmp_path / "a.csv"
    result = cli("compile", tree / TASKS[0], "-o", out, "--format", "csv")
    report = trajc.compile_task(tree / TASKS[0]).report
    v, a, j, tau = (
        max(p.ratio for p in report.peaks if p.kind.value == kind)
        for kind in ("velocity", "acceleration", "jerk", "effort")
    )
    line = result.stderr.splitlines()[-1]
    peaks = f"peaks v {v:.2f} a {a:.2f} j {j:.2f} τ {tau:.2f} of limits"  # planar2r's figures
    assert line == f"wrote {out}: 301 set-points, 3.000 s, 2 joints, {peaks}"
    assert "\x1b" not in result.stderr  # no progress bar off a terminal
    quiet = cli("compile", tree / TASKS[0], "-o", out, "-q")
    assert quiet.exit_code == 0 and "wrote" not in quiet.stderr
    assert quiet.stderr.splitlines() == result.stderr.splitlines()[:-1]  # notes stay


def test_a_progress_bar_only_on_a_terminal(tree):
    import os
    import pty
    import subprocess
    import sys

    master, slave = pty.openpty()
    env = {k: v for k, v in os.environ.items() if k != "CI"}
    proc = subprocess.Popen(
        [sys.executable, "-m", "trajc", "compile", tree / TASKS[0], tree / TASKS[2]],
        stdout=subprocess.DEVNULL, stderr=slave, env=env,
    )  # fmt: skip
    os.close(slave)
    seen = b""
    while True:
        try:
            chunk = os.read(master, 4096)
        except OSError:  # the child closed the terminal
            break
        if not chunk:
            break
        seen += chunk
    assert proc.wait(60) == 0
    os.close(master)
    assert b"compiling craig_7_1.yaml" in seen and b"compiling via_spline.yaml" in seen
    assert b"2/2" in seen and b"\x1b[" in seen  # the bar, drawn, counting the tasks
    assert b"wrote " in seen  # messages print above it, unwrapped


def test_a_robot_named_by_package_is_found_as_meshes_are(tmp_path):
    """`robot: package://pkg/urdf/arm.urdf` (as ROS launch files write it) had been read as
    a path relative to the task ('package:/pkg/…' not found)."""
    package = tmp_path / "ws" / "arm_description"
    (package / "urdf").mkdir(parents=True)
    (package / "urdf" / "arm.urdf").write_text((ROBOTS / "planar2r.urdf").read_text())
    limits = (ROBOTS / "planar2r.joint_limits.yaml").read_text()
    (package / "urdf" / "arm.joint_limits.yaml").write_text(limits)  # read beside the URDF
    task = tmp_path / "t.yaml"
    task.write_text(
        "robot: package://arm_description/urdf/arm.urdf\nstart: {joints: [0, 0]}\n"
        "waypoints:\n  - {name: a, joints: [0.5, 0.5], duration: 1}\n"
    )
    out = tmp_path / "t.csv"
    found = cli("compile", task, "-o", out, "--package-path", tmp_path / "ws")
    assert found.exit_code == 0, found.output
    reference = cli("compile", task, "-o", tmp_path / "r.csv", "--robot", ROBOTS / "planar2r.urdf")
    assert reference.exit_code == 0 and out.read_bytes() == (tmp_path / "r.csv").read_bytes()
    missed = cli("compile", task, "-o", out)
    assert missed.exit_code == 2
    assert "t.yaml:1:8: error: robot package://arm_description/urdf/arm.urdf: package " in (
        missed.output
    )
    assert "--package-path" in missed.output
    # a task inside the package finds it above itself, as a URDF's meshes are
    inside = package / "tasks" / "t.yaml"
    inside.parent.mkdir()
    inside.write_text(task.read_text())
    assert cli("compile", inside, "-o", out).exit_code == 0
    # the text's own base folder (compile_text), not the current directory, is looked above
    from trajc.compiler import compile_text

    compiled = compile_text(task.read_text(), inside.parent, "t.yaml")
    assert compiled.task.robot == package / "urdf" / "arm.urdf"
