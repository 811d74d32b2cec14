"""`--depfile`: a make rule naming exactly the files a compile read; `examples/Makefile`
includes them, so touching an input rebuilds exactly the tasks that read it."""

from __future__ import annotations

import shutil
import subprocess
import sys

from conftest import EXAMPLES, ROOT
from typer.testing import CliRunner

from trajc.cli import app

TASK = """\
robot: robots/planar2r.urdf
station: {profile: profile.csv}
limits: {file: chosen.joint_limits.yaml}
start: {joints: [0, 0]}
waypoints:
  - {joints: [0.5, 0.2], duration: 1.0}
"""


def test_the_depfile_lists_every_file_read_and_nothing_else(tmp_path, monkeypatch):
    (tmp_path / "robots").mkdir()
    shutil.copy(ROOT / "robots" / "planar2r.urdf", tmp_path / "robots")
    limits = ROOT / "robots" / "planar2r.joint_limits.yaml"
    shutil.copy(limits, tmp_path / "robots" / "planar2r.joint_limits.yaml")  # beside the URDF
    shutil.copy(limits, tmp_path / "chosen.joint_limits.yaml")  # the task's limits.file
    shutil.copy(EXAMPLES / "profiles" / "belt_speedup.csv", tmp_path / "profile.csv")
    (tmp_path / "unread.csv").write_text("t,x\n")
    (tmp_path / "a b.yaml").write_text(TASK)
    monkeypatch.chdir(tmp_path)
    args = ["compile", "a b.yaml", "--format", "csv,json", "-o", "a.csv", "-o", "-"]
    result = CliRunner().invoke(app, [*args, "--depfile", "a.d"])
    assert result.exit_code == 0, result.output
    inputs = [
        "profile.csv",
        "robots/planar2r.urdf",
        "robots/planar2r.joint_limits.yaml",
        "chosen.joint_limits.yaml",
    ]
    rule = "a.csv: \\\n a\\ b.yaml \\\n " + " \\\n ".join(inputs) + "\n"
    assert (tmp_path / "a.d").read_text() == rule + "".join(f"\n{f}:\n" for f in inputs)
    dry = subprocess.run(  # make reads it: the targets depend on each file
        ["make", "-f", "-", "-n", "a.csv"],
        input="include a.d\na.csv:\n\techo build\n",
        capture_output=True, text=True, cwd=tmp_path, check=True,
    )  # fmt: skip
    assert "Nothing to be done" in dry.stdout or "is up to date" in dry.stdout
    (tmp_path / "robots" / "planar2r.joint_limits.yaml").touch()
    dry = subprocess.run(
        ["make", "-f", "-", "-n", "a.csv"],
        input="include a.d\na.csv:\n\techo build\n",
        capture_output=True, text=True, cwd=tmp_path, check=True,
    )  # fmt: skip
    assert "echo build" in dry.stdout


def test_examples_makefile_rebuilds_exactly_the_tasks_whose_inputs_changed(tmp_path):
    """On a copy of three examples: build, then touch one input at a time and ask make
    (dry run) what it would rebuild."""
    ex = tmp_path / "examples"
    (ex / "profiles").mkdir(parents=True)
    shutil.copytree(ROOT / "robots", tmp_path / "robots")
    shutil.copy(EXAMPLES / "Makefile", ex)
    shutil.copy(EXAMPLES / "profiles" / "belt_speedup.csv", ex / "profiles")
    for name in ("craig_7_1.yaml", "ur5e_payload_retime.yaml"):
        shutil.copy(EXAMPLES / name, ex)
    # a task that reads the profile: fast (joint space) on the UR5e
    (ex / "on_belt.yaml").write_text(
        "robot: ../robots/ur5e.urdf\nstation: {profile: profiles/belt_speedup.csv}\n"
        "start: {joints: [0, -1.5, 1.5, -1.5, -1.5, 0]}\n"
        "waypoints:\n  - {joints: [0.2, -1.4, 1.4, -1.5, -1.5, 0], duration: 1.0}\n"
    )
    trajc = f"{sys.executable} -m trajc"
    subprocess.run(["make", "-s", "-C", ex, f"TRAJC={trajc}"], check=True, capture_output=True)

    def rebuilt() -> set[str]:
        out = subprocess.run(
            ["make", "-n", "-C", ex, f"TRAJC={trajc}"],
            check=True, capture_output=True, text=True,
        ).stdout  # fmt: skip
        return {w.removesuffix(".yaml") for line in out.splitlines() for w in line.split()
                if w.endswith(".yaml") and " compile " in line}  # fmt: skip

    assert rebuilt() == set()
    (ex / "profiles" / "belt_speedup.csv").touch()
    assert rebuilt() == {"on_belt"}
    subprocess.run(["make", "-s", "-C", ex, f"TRAJC={trajc}"], check=True, capture_output=True)
    (tmp_path / "robots" / "planar2r.urdf").touch()
    assert rebuilt() == {"craig_7_1"}
    (tmp_path / "robots" / "ur5e.urdf").touch()
    assert rebuilt() == {"craig_7_1", "on_belt", "ur5e_payload_retime"}


def test_a_depfile_is_written_even_where_every_output_goes_to_a_stream(tmp_path, monkeypatch):
    """`-o -` leaves no file for a rule to name: the depfile is written all the same (empty,
    so that make never includes a stale one from an earlier run) and a note says why it
    holds no rule; before, nothing was written and nothing said."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "a.d").write_text("old.csv: gone.yaml\n")
    task = str(EXAMPLES / "craig_7_1.yaml")
    result = CliRunner().invoke(app, ["compile", task, "-o", "-", "--depfile", "a.d"])
    assert result.exit_code == 0, result.output
    assert (tmp_path / "a.d").read_text() == ""
    assert f"{task}: note: --depfile: no make rule, its outputs went to streams" in result.stderr
    assert result.stdout.startswith("time,")
