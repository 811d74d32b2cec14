"""`trajc compile` with several tasks and several formats: each output and message as if
compiled alone, the exit code the worst; `--format csv,json` from one compile."""

from __future__ import annotations

import shutil

import pytest
from conftest import EXAMPLES, ROOT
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


def test_many_tasks_give_the_bytes_and_messages_of_one_by_one_runs(tree, tmp_path):
    fmt = ("--format", "csv,json,ros2", "--fields", "position,velocity,effort")
    alone = {}
    for name in (*TASKS, "violating.yaml"):
        outs = [tmp_path / f"alone.{name}.{ext}" for ext in ("csv", "json", "ros2")]
        result = cli("compile", tree / name, *fmt, *(a for o in outs for a in ("-o", o)))
        alone[name] = (
            result.exit_code,
            result.stderr,
            [o.read_bytes() if o.exists() else None for o in outs],
        )
    names = [TASKS[0], "violating.yaml", TASKS[1], "bad.yaml", TASKS[2]]
    together = cli("compile", *(tree / n for n in names), *fmt)
    assert together.exit_code == ExitCode.BAD_INPUT  # the worst: bad.yaml's 2 beats 1
    for name in TASKS:
        stem = name.removesuffix(".yaml")
        written = [(tree / f"{stem}{ext}").read_bytes() for ext in (".csv", ".json", ".ros2.yaml")]
        assert alone[name][0] == 0 and written == alone[name][2], name
    assert alone["violating.yaml"][0] == ExitCode.INVALID
    assert not (tree / "violating.csv").exists()  # nothing written for it, as alone
    # every message of every task, in task order, as each one-by-one run printed it
    bad = cli("compile", tree / "bad.yaml")
    assert bad.exit_code == ExitCode.BAD_INPUT
    expected = "".join(alone[n][1] if n in alone else bad.stderr for n in names)
    assert together.stderr == expected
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
