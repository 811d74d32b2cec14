"""End to end: the CLI on the bundled robots and examples."""

from __future__ import annotations

import ast
import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import DATA, EXAMPLES, ROOT
from numpy.polynomial import polynomial as P
from typer.testing import CliRunner

from trajc.cli import ExitCode, app

EXAMPLE_TASKS = sorted(EXAMPLES.glob("*.yaml"))
ALL_FIELDS = "position,velocity,acceleration"


def cli(*args: str):
    return CliRunner().invoke(app, [str(a) for a in args])


def read_csv(path: Path) -> tuple[list[str], np.ndarray]:
    lines = path.read_text().splitlines()
    return lines[0].split(","), np.array(
        [[float(x) for x in line.split(",")] for line in lines[1:]]
    )


def compile_to(tmp_path: Path, task: Path, name: str, *extra: str) -> Path:
    out = tmp_path / name
    result = cli("compile", task, "-o", out, *extra)
    assert result.exit_code == 0, result.output
    return out


def test_craig_7_1_golden_values_through_the_cli(tmp_path):
    header, rows = read_csv(
        compile_to(tmp_path, EXAMPLES / "craig_7_1.yaml", "a.csv", "--fields", ALL_FIELDS)
    )
    assert header == [
        "time",
        "joint1",
        "joint2",
        "joint1.velocity",
        "joint2.velocity",
        "joint1.acceleration",
        "joint2.acceleration",
    ]
    assert len(rows) == 301  # 3 s at 100 Hz, both ends
    at = {round(t, 9): r for t, r in zip(rows[:, 0], rows)}
    deg = math.pi / 180
    assert at[1.5][1] == pytest.approx(45 * deg, abs=1e-12)
    assert at[1.5][3] == pytest.approx(30 * deg, abs=1e-12)
    assert at[0.0][5] == pytest.approx(40 * deg, abs=1e-12)
    assert at[3.0][5] == pytest.approx(-40 * deg, abs=1e-12)
    assert rows[:, 0].tolist() == (np.arange(301) / 100).tolist()  # exactly k / rate


def test_craig_lspb_golden_value_through_the_cli(tmp_path):
    """Craig's parabolic blends: on the arm without its jerk figure (a URDF alone), where
    they are not made jerk-limited."""
    shutil.copy(ROOT / "robots" / "planar2r.urdf", tmp_path / "planar2r.urdf")
    text = (EXAMPLES / "craig_lspb.yaml").read_text().replace("../robots/", "")
    (tmp_path / "craig_lspb.yaml").write_text(text)
    _, rows = read_csv(compile_to(tmp_path, tmp_path / "craig_lspb.yaml", "b.csv"))
    row = rows[np.nonzero(rows[:, 0] == 1.0)[0][0]]
    assert row[1] == pytest.approx(math.radians(21.602540378443864), abs=1e-12)


sys.path.insert(0, str(ROOT / "tests" / "golden"))
import digest  # noqa: E402

GOLDEN = json.loads((ROOT / "tests" / "golden" / "outputs.json").read_text())


@pytest.mark.parametrize("task", EXAMPLE_TASKS, ids=lambda p: p.stem)
def test_examples_compile_to_the_recorded_outputs(task, example_outputs):
    """Every example's CSV (all fields) and JSON hold the recorded numbers
    (tests/golden/outputs.json, tests/golden/digest.py): the same structure, strings and
    integers, every recorded number within 1e-6 (absolute and relative) — a refactoring keeps
    outputs. Not their bytes: across machines the last bits differ (OpenBLAS's and torch's
    kernels are chosen per CPU; DESIGN.md), and the record may be taken on another machine
    than the one CI runs on; a planner's search counts within 1e-3. A change that alters
    outputs on purpose regenerates the record and says why;
    `test_a_compile_repeats_its_bytes_in_a_new_process` checks the bytes."""
    for fmt, path in zip(("csv", "json"), example_outputs(task)):
        record = {"csv": digest.csv_record, "json": digest.json_record}[fmt](path.read_bytes())
        off = digest.differences(GOLDEN[f"{task.name}/{fmt}"], record, f"{task.stem}.{fmt}")
        assert not off, "\n".join(off)


def test_the_record_catches_what_moves_more_than_its_tolerance():
    """The comparison is not vacuous: a CSV stretch of ten rows between the sampled ones moved
    by 1e-4 is caught through its column's mean, a spike of 1e-3 in one row through its
    extremes; a JSON coefficient moved by 1e-5 through its kind's numbers, a piece more
    through the skeleton."""
    values = [math.sin(k / 10) for k in range(101)]

    def table(offsets):
        return (
            "time,j\n"
            + "".join(f"{k / 100},{v + offsets.get(k, 0.0)}\n" for k, v in enumerate(values))
        ).encode()

    recorded = digest.csv_record(table({}))
    assert digest.differences(recorded, digest.csv_record(table({}))) == []
    assert digest.differences(recorded, digest.csv_record(table({k: 1e-4 for k in range(1, 11)})))
    peak = max(range(101), key=values.__getitem__)
    assert digest.differences(recorded, digest.csv_record(table({peak: 1e-3})))
    doc = {"segments": [{"pieces": [{"t0": 0.0, "dt": 0.5, "coefficients": [[1.0, 2.0]]}]}]}
    more = json.loads(json.dumps(doc))
    more["segments"][0]["pieces"].append(more["segments"][0]["pieces"][0])
    shifted = json.loads(json.dumps(doc))
    shifted["segments"][0]["pieces"][0]["coefficients"][0][1] += 1e-5
    again = digest.json_record(json.dumps(doc).encode())
    assert digest.differences(again, digest.json_record(json.dumps(doc).encode())) == []
    assert digest.differences(again, digest.json_record(json.dumps(more).encode()))
    assert digest.differences(again, digest.json_record(json.dumps(shifted).encode()))
    # a planner's count of configurations checked may move with the last bit, within 1e-3
    searched = {"vias": [{"search": {"configurations checked": 130516}}]}
    counted = digest.json_record(json.dumps(searched).encode())
    for now, off in ((130533, False), (131000, True)):
        searched["vias"][0]["search"]["configurations checked"] = now
        found = digest.differences(counted, digest.json_record(json.dumps(searched).encode()))
        assert bool(found) is off


@pytest.mark.parametrize("name", ["pick_place_panda", "ur5e_weld_seam", "panda_around_wall"])
def test_a_compile_repeats_its_bytes_in_a_new_process(tmp_path, example_outputs, name):
    """Same input, same machine: the same bytes, in a process of its own (no state carried in
    memory; a planner's disk cache then warm) as in the suite's: a joint-space program, a
    Cartesian one (IK) and one planned around an obstacle."""
    task = EXAMPLES / f"{name}.yaml"
    csv, doc = tmp_path / "a.csv", tmp_path / "a.json"
    command = [sys.executable, "-m", "trajc.cli", "compile", str(task), "--format", "csv,json"]
    command += ["-o", str(csv), "-o", str(doc), "--fields", "position,velocity,acceleration,effort"]
    subprocess.run(command, check=True, capture_output=True)
    here = example_outputs(task)
    assert csv.read_bytes() == here[0].read_bytes()
    assert doc.read_bytes() == here[1].read_bytes()


@pytest.mark.parametrize("name", ["pick_place_panda", "ur5e_weld_seam"])  # joint, Cartesian
def test_one_format_alone_writes_the_bytes_of_several(tmp_path, example_outputs, name):
    """`--format json` alone and `--format csv,json` write the same JSON; and a compile of
    its own through the CLI writes the bytes `example_outputs` writes from the shared one."""
    task = EXAMPLES / f"{name}.yaml"
    alone = compile_to(tmp_path, task, "a.json", "--format", "json").read_bytes()
    assert alone == example_outputs(task)[1].read_bytes()


def hermite_quintic(t0, t1, q0, v0, a0, q1, v1, a1, t):
    """The quintic with q, v, a at t0 and t1, at times t (rows, joints), by the textbook
    basis (an independent reader of the JSON's knots, and of its derivative)."""
    h = (t1 - t0)[:, None]
    s = (t - t0)[:, None] / h
    basis = [
        (1 - 10 * s**3 + 15 * s**4 - 6 * s**5, -30 * s**2 + 60 * s**3 - 30 * s**4),
        (s - 6 * s**3 + 8 * s**4 - 3 * s**5, 1 - 18 * s**2 + 32 * s**3 - 15 * s**4),
        ((s**2 - 3 * s**3 + 3 * s**4 - s**5) / 2, (2 * s - 9 * s**2 + 12 * s**3 - 5 * s**4) / 2),
        ((s**3 - 2 * s**4 + s**5) / 2, (3 * s**2 - 8 * s**3 + 5 * s**4) / 2),
        (-4 * s**3 + 7 * s**4 - 3 * s**5, -12 * s**2 + 28 * s**3 - 15 * s**4),
        (10 * s**3 - 15 * s**4 + 6 * s**5, 30 * s**2 - 60 * s**3 + 30 * s**4),
    ]
    data = (q0, v0 * h, a0 * h**2, a1 * h**2, v1 * h, q1)
    q = sum(b[0] * d for b, d in zip(basis, data))
    qd = sum(b[1] * d for b, d in zip(basis, data)) / h
    return q, qd


def evaluate_curves(doc: dict, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Positions and velocities (rows, joints) of a curves document at times t: pieces by
    numpy.polynomial, knots by the quintic Hermite basis; right-continuous at a break."""
    q, qd = (
        np.full((len(t), len(doc["joints"])), np.nan),
        np.full((len(t), len(doc["joints"])), np.nan),
    )
    segments = doc["segments"]
    for k, seg in enumerate(segments):
        last = k == len(segments) - 1
        inside = (t >= seg["t0"]) & (
            (t <= doc["duration"]) if last else (t < segments[k + 1]["t0"])
        )
        ts = t[inside]
        if "knots" in seg:
            knots = seg["knots"]
            times = np.array(knots["t"])
            qk, vk, ak = (np.array(knots[x]) for x in "qva")
            before = ak.copy()
            for i, a in zip(knots["a_before"]["index"], knots["a_before"]["a"]):
                before[i] = a
            i = np.clip(np.searchsorted(times, ts, "right") - 1, 0, len(times) - 2)
            q[inside], qd[inside] = hermite_quintic(
                times[i], times[i + 1], qk[i], vk[i], ak[i], qk[i + 1], vk[i + 1], before[i + 1], ts
            )
            continue
        starts = np.array([p["t0"] for p in seg["pieces"]])
        i = np.clip(np.searchsorted(starts, ts, "right") - 1, 0, len(starts) - 1)
        for row, (piece, tau) in enumerate(zip(i, ts - starts[i])):
            c = seg["pieces"][piece]["coefficients"]
            q[np.nonzero(inside)[0][row]] = [P.polyval(tau, cj) for cj in c]
            qd[np.nonzero(inside)[0][row]] = [P.polyval(tau, P.polyder(cj)) for cj in c]
    return q, qd


@pytest.mark.parametrize("task", EXAMPLE_TASKS, ids=lambda p: p.stem)
def test_json_curves_reproduce_the_csv(task, example_outputs):
    """An independent reader: evaluate the JSON's pieces (numpy.polynomial) and knots (the
    quintic Hermite basis) at the CSV times; trajc's own reader (`curve_of`) agrees."""
    from trajc.writers import curve_of

    csv, curves = example_outputs(task)
    header, rows = read_csv(csv)
    doc = json.loads(curves.read_text())
    assert doc["format"] == "trajc-curves" and doc["version"] == 1
    n = len(doc["joints"])
    assert header[1 + n].endswith(".velocity") and header[1 + 2 * n].endswith(".acceleration")
    t = np.minimum(rows[:, 0], doc["duration"])
    q, qd = evaluate_curves(doc, t)
    assert np.abs(q - rows[:, 1 : 1 + n]).max() <= 1e-12
    held = rows[:, 0] > doc["duration"]  # the final state held to the next period: at rest
    v = rows[:, 1 + n : 1 + 2 * n]
    assert np.abs(qd[~held] - v[~held]).max() <= 1e-9 * (1 + np.abs(qd).max())
    curve = curve_of(doc)
    assert np.abs(curve.sample(t) - rows[:, 1 : 1 + n]).max() <= 1e-12


def test_default_output_is_beside_the_task_and_stdout_works(tmp_path):
    task = tmp_path / "prog.yaml"
    task.write_text(
        (EXAMPLES / "craig_7_1.yaml").read_text().replace("../robots", str(ROOT / "robots"))
    )
    assert cli("compile", task).exit_code == 0
    assert (tmp_path / "prog.csv").exists()
    assert cli("compile", task, "--format", "json").exit_code == 0
    assert json.loads((tmp_path / "prog.json").read_text())["robot"] == "planar2r"
    result = cli("compile", task, "-o", "-")
    assert result.stdout.encode() == (tmp_path / "prog.csv").read_bytes()


VIOLATING = """\
robot: {robots}/planar2r.urdf
controller: {{rate: 100}}
limits: {{acceleration: 1}}
start: {{joints: [0, 0]}}
waypoints:
  - {{name: fast, joints: [3, 0], duration: 1.0, scheme: cubic}}
"""


def test_violation_exits_1_and_writes_nothing(tmp_path):
    task = tmp_path / "v.yaml"
    task.write_text(VIOLATING.format(robots=ROOT / "robots"))
    out = tmp_path / "v.csv"
    out.write_text("old contents\n")
    result = cli("compile", task, "-o", out)
    assert result.exit_code == ExitCode.INVALID
    assert out.read_text() == "old contents\n"
    lines = result.stderr.strip().splitlines()
    # cubic 0 → 3 rad in 1 s: peak velocity 1.5·3/1 = 4.5 rad/s > π; |θ̈| = 6·3 = 18 > 1
    assert any(
        "segment 1 'start'→'fast': joint1 velocity 4.5 rad/s at t=0.5 s "
        "exceeds the limit 3.14159 rad/s" in x
        for x in lines
    )
    assert any(
        "joint1 acceleration 18 rad/s^2 at t=0 s exceeds the limit 1 rad/s^2" in x for x in lines
    )
    errors = [x for x in lines if ": note: " not in x]  # notes: e.g. no jerk limit
    assert all(x.startswith(f"{task}:6:5: error: ") for x in errors[:-1])
    assert set(tmp_path.iterdir()) == {task, out}  # no temp file left behind


def test_allow_violations_writes_with_warnings(tmp_path):
    task = tmp_path / "v.yaml"
    task.write_text(VIOLATING.format(robots=ROOT / "robots"))
    result = cli("compile", task, "--allow-violations")
    assert result.exit_code == 0
    assert "warning: segment 1" in result.stderr
    assert (tmp_path / "v.csv").exists()


def test_check_prints_the_limit_table(tmp_path):
    result = cli("check", EXAMPLES / "panda_inspect.yaml")
    assert result.exit_code == 0
    assert "panda_joint7  acceleration" in result.stdout and "result: ok" in result.stdout
    task = tmp_path / "v.yaml"
    task.write_text(VIOLATING.format(robots=ROOT / "robots"))
    result = cli("check", task)
    assert result.exit_code == ExitCode.INVALID and "VIOLATED" in result.stdout


def test_hold_to_the_next_period_is_reported(tmp_path):
    out = compile_to(tmp_path, EXAMPLES / "craig_7_1.yaml", "h.csv", "--rate", "7")
    _, rows = read_csv(out)
    assert rows[-1, 0] == 21 / 7 and len(rows) == 22  # 3 s → 21 periods exactly
    result = cli("compile", EXAMPLES / "craig_7_1.yaml", "-o", tmp_path / "h2.csv", "--rate", "8")
    _, rows = read_csv(tmp_path / "h2.csv")
    assert rows[-1, 0] == 3.0 and len(rows) == 25
    result = cli("compile", EXAMPLES / "via_spline.yaml", "-o", tmp_path / "h3.csv", "--rate", "3")
    _, rows = read_csv(tmp_path / "h3.csv")
    assert rows[-1, 0] == 17 / 3  # 5.5 s is 16.5 periods: held to the 17th
    assert rows[-1, 1:] == pytest.approx([0, 0], abs=1e-12)
    assert "held 0.166667 s" in result.stderr


def test_continuous_joint_takes_the_short_way_and_mimic_has_no_column(tmp_path):
    task = tmp_path / "g.yaml"
    task.write_text(f"""\
robot: {DATA}/gripper.urdf
tool: {{link: tcp}}
controller: {{rate: 10}}
start: {{joints: [0.1, 350deg, 0]}}
waypoints:
  - {{joints: [100mm, 10deg, 10mm], duration: 1}}
""")
    header, rows = read_csv(compile_to(tmp_path, task, "g.csv"))
    assert header == ["time", "lift", "spin", "finger_a_joint"]
    spin = rows[:, 2]
    assert spin[-1] == pytest.approx(math.radians(370), abs=1e-12)
    assert np.all(np.diff(spin) >= 0) and np.max(np.abs(np.diff(spin))) < 0.1


def test_info_lists_the_chain():
    result = cli("info", ROOT / "robots" / "ur5e.urdf")
    assert result.exit_code == 0
    assert "chain base_link → flange, 6 actuated joints" in result.stdout
    assert "wrist_3_joint" in result.stdout and "28" in result.stdout
    assert "lower [rad]" in result.stdout and "velocity [rad/s]" in result.stdout
    result = cli("info", DATA / "two_tips.urdf")  # no default tool: the tree, no error
    assert result.exit_code == 0, result.stderr
    assert "candidate tool links: left, right; no unique default" in result.stdout
    result = cli("info", DATA / "two_tips.urdf", "--tool", "right")
    assert result.exit_code == 0 and "chain base → right, 2 actuated" in result.stdout


@pytest.mark.parametrize(
    "urdf",
    [
        *sorted((ROOT / "robots").glob("*.urdf")),
        DATA / "two_tips.urdf",
        DATA / "gripper.urdf",
        DATA / "tree_arm.urdf",
    ],
    ids=lambda p: p.name,
)
def test_info_on_every_robot_exits_0(urdf):
    result = cli("info", urdf)
    assert result.exit_code == 0, result.stderr
    assert "candidate tool links:" in result.stdout


def test_info_json_for_scripts():
    result = cli("info", DATA / "tree_arm.urdf", "--format", "json")
    assert result.exit_code == 0, result.stderr
    doc = json.loads(result.stdout)
    assert doc["format"] == "trajc-robot" and doc["default_tool"] == "tool0"
    assert {leaf["link"] for leaf in doc["leaves"]} >= {"jaw", "camera"}
    joints = {j["name"]: j for j in doc["chain"]["joints"]}
    assert joints["j1"]["lower"] is None and joints["j1"]["velocity"] == 2  # continuous
    assert joints["j1"]["units"] == {"position": "rad", "velocity": "rad/s", "effort": "N·m"}
    result = cli("info", DATA / "two_tips.urdf", "--format", "json")
    doc = json.loads(result.stdout)
    assert doc["default_tool"] is None and "chain" not in doc


def test_internal_error_exit_3_without_traceback(monkeypatch):
    import trajc.compiler

    def boom(*_a, **_k):
        raise RuntimeError("kaboom")

    monkeypatch.setattr(trajc.compiler, "compile_task", boom)
    result = cli("compile", EXAMPLES / "craig_7_1.yaml", "-o", "-")
    assert result.exit_code == ExitCode.INTERNAL
    assert "internal error: RuntimeError: kaboom; rerun with --debug" in result.stderr


def test_bad_fields_is_usage_error():
    result = cli("compile", EXAMPLES / "craig_7_1.yaml", "--fields", "position,jerk", "-o", "-")
    assert result.exit_code == 2 and "unknown field 'jerk'" in result.stderr


def test_plot_writes_an_image(tmp_path):
    out = tmp_path / "p.png"
    result = cli("plot", EXAMPLES / "craig_7_1.yaml", "-o", out)
    assert result.exit_code == 0, result.output
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 10_000


def test_bad_ros2_goal_tolerances_name_their_units():
    args = ["compile", EXAMPLES / "craig_7_1.yaml", "--format", "ros2", "--ros2-goal"]
    result = cli(*args, "--ros2-goal-time-tolerance", "-0.5")
    assert result.exit_code == ExitCode.BAD_INPUT
    assert result.stderr == (
        "trajc: error: --ros2-goal-time-tolerance: expected a time ≥ 0 s, got -0.5 s\n"
    )
    result = cli(*args, "--ros2-goal-tolerance", "0.1,-1")
    assert result.exit_code == ExitCode.BAD_INPUT
    assert result.stderr == (
        "trajc: error: --ros2-goal-tolerance: expected POS[,VEL[,ACC]], numbers ≥ 0 (rad or m, "
        "per s, per s^2), got '0.1,-1'\n"
    )


def _loaded_after(script: str, modules: tuple[str, ...]) -> tuple[list[str], str]:
    """Which of `modules` a fresh interpreter has imported after running `script`, and what
    the script printed."""
    probe = f"\nimport sys\nprint(sorted(m for m in {modules!r} if m in sys.modules))\n"
    out = subprocess.run(
        [sys.executable, "-c", script + probe], capture_output=True, text=True, check=True
    )
    *printed, loaded = out.stdout.strip().splitlines()
    return ast.literal_eval(loaded), "\n".join(printed)


def _cli_run(*args: str) -> str:
    """A script that runs the CLI as `python -m trajc` does before its exit (`_exit`)."""
    return (
        f"import sys\nsys.argv = ['trajc', *{list(args)!r}]\nfrom trajc.cli import app\n"
        "try:\n    app()\nexcept SystemExit as e:\n    assert e.code in (0, None), e.code\n"
    )


def test_help_starts_without_heavy_imports():
    heavy = ("torch", "pytorch_kinematics", "matplotlib", "numpy", "yourdfpy", "rosbags")
    loaded, printed = _loaded_after(_cli_run("--help"), heavy)
    assert loaded == []
    assert "Exit codes: 0 compiled and valid" in printed


def test_a_compile_does_not_import_pydantic(tmp_path):
    """typer < 0.29 (pyproject.toml): 0.29 builds a pydantic TypeAdapter for every parameter
    of the command it runs, ~0.3 s CPU of every `trajc compile` (of 0.8 s for a small joint
    program)."""
    run = _cli_run("compile", str(EXAMPLES / "craig_7_1.yaml"), "-q", "-o", str(tmp_path / "o.csv"))
    assert _loaded_after(run, ("pydantic", "pydantic_core"))[0] == []
    assert (tmp_path / "o.csv").read_text().count("\n") == 302  # header and 301 set-points


def _compile_run(task: Path) -> str:
    """A script that compiles `task` in process."""
    return (
        "from pathlib import Path\nfrom trajc.compiler import compile_task\n"
        f"compile_task(Path({str(task)!r}))"
    )


def test_a_task_without_obstacles_loads_no_collision_or_planning_code():
    """The task's cell data lives in trajc.cell: a task without obstacles imports none of
    the sphere model, scene arrays, edge checks or roadmap (~50–90 ms of a process)."""
    planning = ("trajc.collision", "trajc.roadmap", "trajc.scene_arrays", "trajc.link_pairs")
    loaded, _ = _loaded_after(
        _compile_run(EXAMPLES / "pick_place_ur5e.yaml"), (*planning, "trajc.cell")
    )
    assert loaded == ["trajc.cell"]


def test_numba_is_imported_only_where_a_segment_plans():
    """The planners' compiled loops (trajc.scene_kernel) import numba (~0.3 s) on the
    planning path only: a task checked against obstacles without `avoid:` loads none of
    it; one that plans does."""
    loaded, _ = _loaded_after(_compile_run(EXAMPLES / "table_pick_panda.yaml"), ("numba",))
    assert loaded == []
    loaded, _ = _loaded_after(_compile_run(EXAMPLES / "panda_around_wall.yaml"), ("numba",))
    assert loaded == ["numba"]


@pytest.mark.parametrize(("code", "status", "stderr"), [(3, 3, ""), (None, 0, ""), ("no", 1, "no")])
def test_the_exit_keeps_the_code_the_atexit_handlers_and_buffered_output(code, status, stderr):
    """`python -m trajc` ends by os._exit (no interpreter teardown: torch's takes ~0.5 s):
    the exit status is what the app raised, atexit handlers run, buffered output arrives."""
    script = (
        "import atexit, sys\n"
        "from trajc import cli\n"
        "atexit.register(lambda: print('handler ran'))\n"
        "sys.stdout.write('buffered, no newline')\n"
        f"cli._exit({code!r})\n"
        "print('not reached')\n"
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert done.returncode == status
    assert done.stdout == "buffered, no newlinehandler ran\n"
    assert done.stderr.strip() == stderr


def test_a_cartesian_compile_does_not_import_scipy_interpolate():
    """The set-point IK's seeds are trajc.cubic_spline's: a Cartesian program (position
    way-points, IK and tracking) no longer pays scipy.interpolate's ~0.5 s import (its
    optimize, sparse and special)."""
    modules = ("scipy.interpolate", "scipy.optimize", "scipy.special", "trajc.cubic_spline")
    loaded, _ = _loaded_after(_compile_run(EXAMPLES / "planar2r_position.yaml"), modules)
    assert loaded == ["trajc.cubic_spline"]


@pytest.mark.parametrize("module", ["trajc", "trajc.cli"])
def test_python_dash_m_and_console_script_agree(module):
    out = subprocess.run(
        [sys.executable, "-m", module, "compile", EXAMPLES / "craig_7_1.yaml", "-o", "-"],
        capture_output=True,
        check=True,
    )
    assert out.stdout == cli("compile", EXAMPLES / "craig_7_1.yaml", "-o", "-").stdout.encode()


def test_examples_makefile_builds_every_example(tmp_path):
    """`make -C examples` with pattern rules, on a copy so the tree stays clean: make plans a
    compile of every example (each compiles through the CLI in the tests above) and builds two
    of them for real, a joint and a Cartesian program; then they are up to date."""
    import shutil

    shutil.copytree(EXAMPLES, tmp_path / "examples")
    shutil.copytree(ROOT / "robots", tmp_path / "robots")
    trajc = f"{sys.executable} -m trajc"
    folder = tmp_path / "examples"
    planned = subprocess.run(
        ["make", "-n", "-C", folder, f"TRAJC={trajc}"], check=True, capture_output=True, text=True
    ).stdout
    for task in EXAMPLE_TASKS:
        assert f"compile {task.name} --format csv,json" in planned, task.name
    built = ["craig_7_1", "pick_place_panda"]
    targets = [f"{name}.{ext}" for name in built for ext in ("csv", "json")]
    subprocess.run(
        ["make", "-s", "-j2", "-C", folder, f"TRAJC={trajc}", *targets],
        check=True,
        capture_output=True,
    )
    for name in built:
        for fmt in ("csv", "json"):
            assert (folder / f"{name}.{fmt}").stat().st_size > 1000
        assert (folder / f"{name}.d").read_text().startswith(f"{name}.csv {name}.json:")
    again = subprocess.run(
        ["make", "-C", folder, f"TRAJC={trajc}", *targets],
        check=True,
        capture_output=True,
        text=True,
    )
    assert "is up to date" in again.stdout or "Nothing to be done" in again.stdout
    assert "compile" not in again.stdout  # up to date: make trusts the outputs


def _trajc(*args: str) -> list[str]:
    return [sys.executable, "-m", "trajc", *map(str, args)]


def test_a_reader_that_stops_early_is_not_an_error(bare_robots):
    """`trajc compile ... -o - | head`: the pipe closes under trajc; it ends quietly, exit 0.
    (On the bare URDF: with planar2r's jerk limit the cubic's start from rest would be a
    violation at 20 kHz.)"""
    long = ("compile", EXAMPLES / "craig_7_1.yaml", "--rate", "20000")  # ~2 MB: 30 pipe buffers
    long += ("--robot", bare_robots / "planar2r.urdf")
    for target in ("-", "/dev/stdout"):
        proc = subprocess.Popen(
            _trajc(*long, "-o", target), stdout=subprocess.PIPE, stderr=subprocess.PIPE
        )
        assert proc.stdout.read(100).startswith(b"time,joint1,joint2\n")
        proc.stdout.close()
        assert proc.wait(60) == 0
        notes = proc.stderr.read().splitlines()  # craig_7_1 has no acceleration limit: a note
        assert all(b": note: " in line for line in notes), notes


def test_dev_stdout_is_stdout_not_a_file_to_replace():
    args = ("compile", EXAMPLES / "craig_7_1.yaml")
    via_dev = subprocess.run(_trajc(*args, "-o", "/dev/stdout"), capture_output=True, check=True)
    assert via_dev.stdout == cli(*args, "-o", "-").stdout.encode() and via_dev.stdout


def test_compile_into_a_fifo_and_through_a_symlink(tmp_path):
    import threading

    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    got: list[bytes] = []
    reader = threading.Thread(target=lambda: got.append(fifo.read_bytes()))
    reader.start()
    assert cli("compile", EXAMPLES / "craig_7_1.yaml", "-o", fifo).exit_code == 0
    reader.join(30)
    assert fifo.is_fifo()
    (tmp_path / "real.csv").write_text("stale\n")
    (tmp_path / "link.csv").symlink_to("real.csv")
    assert cli("compile", EXAMPLES / "craig_7_1.yaml", "-o", tmp_path / "link.csv").exit_code == 0
    assert (tmp_path / "link.csv").is_symlink()
    assert (tmp_path / "real.csv").read_bytes() == got[0]
    assert got[0].startswith(b"time,joint1,joint2\n")


def test_version_and_flags_in_help():
    import tomllib

    import trajc

    version = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
    assert trajc.__version__ == version
    result = cli("--version")
    assert result.exit_code == 0 and result.stdout == f"trajc {version}\n"
    text = cli("compile", "--help").stdout
    assert "<bool>" not in text
    assert "--allow-violations" in text and "--debug" in text
    from trajc.cli import FIELD_NAMES
    from trajc.writers import FIELDS

    assert ",".join(FIELDS) == FIELD_NAMES and FIELD_NAMES in " ".join(text.split())


@pytest.mark.parametrize(
    "chain, waypoint",
    [
        ("base: hand\ntool: {link: hand}", "joints: []"),  # base and tool the same link
        ("tool: {link: mount}", "pose: {xyz: [0, 0, 0.1], rpy: [0, 0, 0]}"),  # a fixed joint
    ],
)
def test_a_chain_that_moves_no_joint_is_bad_input(tmp_path, chain, waypoint):
    """A base and tool with only fixed joints between them (example-robot-data's PR2 from
    base_footprint to base_link, or base = tool) crashed a later stage: exit 3 'cannot
    reshape array of size 0' or 'zero-size array to reduction operation maximum'."""
    (tmp_path / "arm.urdf").write_text(
        '<robot name="arm"><link name="base"/><link name="mount"/><link name="hand"/>'
        '<joint name="fix" type="fixed"><parent link="base"/><child link="mount"/></joint>'
        '<joint name="j" type="revolute"><parent link="mount"/><child link="hand"/>'
        '<axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1"/></joint></robot>'
    )
    task = tmp_path / "t.yaml"
    task.write_text(
        f"robot: arm.urdf\n{chain}\nstart: {{joints: []}}\n"
        f"waypoints:\n  - {{name: a, {waypoint}, duration: 1}}\n"
    )
    result = cli("compile", task, "-o", tmp_path / "t.csv")
    assert result.exit_code == 2, result.output
    assert "moves no joint" in result.stderr and "t.yaml:" in result.stderr


def test_a_robot_without_moving_joints_is_told_as_such(tmp_path):
    """example-robot-data's hector quadrotor: one link, no joints. The message said "the chain
    base_link → base_link moves no joint", a chain the user never chose; it now says what the
    URDF lacks, at the task's robot line."""
    (tmp_path / "body.urdf").write_text('<robot name="body"><link name="base_link"/></robot>')
    task = tmp_path / "t.yaml"
    task.write_text(
        "robot: body.urdf\nstart: {joints: []}\n"
        "waypoints:\n  - {name: a, joints: [], duration: 1}\n"
    )
    result = cli("compile", task, "-o", tmp_path / "t.csv")
    assert result.exit_code == 2, result.output
    assert f"{task}:1:8: error: the robot " in result.stderr
    assert "has no joints that move (1 link, 0 fixed joints)" in result.stderr
    assert not (tmp_path / "t.csv").exists()
