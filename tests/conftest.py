from __future__ import annotations

import atexit
import os
import shutil
import tempfile
from functools import cache
from pathlib import Path

import numpy as np
import pytest
from hypothesis import settings

ROOT = Path(__file__).resolve().parent.parent
ROBOTS = ROOT / "robots"
EXAMPLES = ROOT / "examples"
DATA = Path(__file__).resolve().parent / "data"

# Property campaigns run at two sizes: `make test` (locally and in CI) at "quick", `make
# test-long` at "long" (HYPOTHESIS_PROFILE=long). A test that sets its own max_examples scales
# it with `sized(n)`, n being its quick size.
LONG_FACTOR = 5
settings.register_profile("quick", max_examples=50, deadline=None)
settings.register_profile("long", max_examples=50 * LONG_FACTOR, deadline=None)
# tests compute what they check: trajc's on-disk cache (trajc.disk_cache) is one of this
# test process's own, not the user's
os.environ["TRAJC_CACHE_DIR"] = tempfile.mkdtemp(prefix="trajc-test-cache-")
atexit.register(shutil.rmtree, os.environ["TRAJC_CACHE_DIR"], ignore_errors=True)
# CI (CI=true, as .ci/run runs on a submission) draws the same examples every run: a rare
# case that random exploration finds (today's: a subnormal move, a cruise 13 ulps above its
# boundary velocity) is added as an @example where it is found, not found again at random in
# a landing's one run; `make test` elsewhere keeps exploring
settings.register_profile("ci", max_examples=50, deadline=None, derandomize=True)
PROFILE = os.environ.get("HYPOTHESIS_PROFILE") or ("ci" if os.environ.get("CI") else "quick")
settings.load_profile(PROFILE)


def sized(quick: int) -> int:
    """A campaign's number of examples: `quick` in `make test`, LONG_FACTOR times it long."""
    return quick * LONG_FACTOR if PROFILE == "long" else quick


def pytest_collection_modifyitems(items):
    """Property tests are marked `campaign` (`pytest -m campaign` runs them alone). Under
    xdist (`make test` runs `-n auto --dist loadgroup`) the tests of one example go to one
    worker, so that the example compiles once there (compiled_example, example_outputs)."""
    names = {p.name for p in EXAMPLES.glob("*.yaml")} | {p.stem for p in EXAMPLES.glob("*.yaml")}
    for item in items:
        if getattr(getattr(item, "obj", None), "is_hypothesis_test", False):
            item.add_marker(pytest.mark.campaign)
        for value in getattr(getattr(item, "callspec", None), "params", {}).values():
            name = value.name if isinstance(value, Path) else value
            if isinstance(name, str) and name in names:
                item.add_marker(pytest.mark.xdist_group(Path(name).stem))
                break


@pytest.fixture
def write_task(tmp_path):
    """Write a task file next to a copy-free reference to the bundled robots."""

    def write(text: str, name: str = "task.yaml") -> Path:
        path = tmp_path / name
        path.write_text(text.replace("@ROBOTS@", str(ROBOTS)))
        return path

    return write


@pytest.fixture(scope="session")
def bare_robots(tmp_path_factory) -> Path:
    """The bundled URDFs alone, without the acceleration and jerk figures beside them: a
    robot as a URDF describes it (no acceleration or jerk limit known)."""
    import shutil

    folder = tmp_path_factory.mktemp("bare_robots")
    for urdf in ROBOTS.glob("*.urdf"):
        shutil.copy(urdf, folder / urdf.name)
    return folder


@cache
def compiled_example(name: str):
    """The bundled example `name` compiled as `trajc compile` does by default, once per test
    process: the tests that read an example's trajectory share it (a Compiled is frozen)."""
    from trajc.compiler import compile_task

    return compile_task(EXAMPLES / name)


def free_space_of(text: str, path: Path):
    """The free joint space of the task `text` (read as if from `path`) as the planner sees
    it (`free_space.FreeSpace`: its obstacles, self pairs, margin and joint limits)."""
    from trajc import collision, compiler, free_space, link_pairs

    t = compiler.task.parse(text, path)
    r = compiler.Session().robot_of(t)
    b, obstacles = collision.task_scene(t, r)
    pairs = link_pairs.self_pairs(r, b, t.collision)
    lower = np.array([r.joint(j).limits.lower for j in r.actuated])
    upper = np.array([r.joint(j).limits.upper for j in r.actuated])
    return free_space.free_space(
        r, b, obstacles, t.station, pairs, t.collision.margin, lower, upper, t.tool_offset[:3, 3]
    )


@cache
def wall_free_space():
    """The free joint space of examples/panda_around_wall.yaml as the planner sees it
    (`free_space.FreeSpace`: its obstacles, self pairs, margin and joint limits), once per test
    process."""
    path = EXAMPLES / "panda_around_wall.yaml"
    return free_space_of(path.read_text(), path)


@pytest.fixture(scope="session")
def example_outputs(tmp_path_factory):
    """`example_outputs(task)` → (csv, json) paths: one `trajc compile TASK --format csv,json
    --fields position,velocity,acceleration,effort` through the CLI per example and process,
    shared by the tests that read the written bytes. The CLI's compile of a task with the
    default options is `compile_task(task)`, so it reuses `compiled_example`'s (each example
    compiled once per process, not twice); test_cli's one-format test checks on a joint and
    a Cartesian example that a real CLI compile writes the same bytes."""
    from typer.testing import CliRunner

    from trajc import batch
    from trajc.cli import app

    folder = tmp_path_factory.mktemp("example_outputs")
    written: dict[Path, tuple[Path, Path]] = {}
    compile_source = batch.compile_source

    def shared(task, robot, rate, retime, session=None, package_paths=None):
        if task.parent == EXAMPLES and (robot, rate, retime) == (None, None, False):
            return compiled_example(task.name)
        return compile_source(task, robot, rate, retime, session, package_paths)

    def outputs(task: Path) -> tuple[Path, Path]:
        if task not in written:
            csv, doc = folder / f"{task.stem}.csv", folder / f"{task.stem}.json"
            args = ["compile", str(task), "--format", "csv,json", "-o", str(csv), "-o", str(doc)]
            args += ["--fields", "position,velocity,acceleration,effort"]
            with pytest.MonkeyPatch.context() as patch:
                patch.setattr(batch, "compile_source", shared)
                result = CliRunner().invoke(app, args)
            assert result.exit_code == 0, result.output
            written[task] = (csv, doc)
        return written[task]

    return outputs


def pk_rows(solver) -> list[int]:
    """The rows of every pk Jacobian-and-pose call the IK solver makes from now on (the
    IK's currency: tests count them)."""
    rows: list[int] = []
    jacobian = solver.kinematics.jacobian

    def counted(q):
        rows.append(len(q))
        return jacobian(q)

    object.__setattr__(solver.kinematics, "jacobian", counted)
    return rows
