"""The command line: a thin typer layer over `trajc.compiler`: the commands and their
options; `trajc.batch` compiles the tasks (one or many) and prints their messages.

Heavy modules (numpy and the pipeline) are imported inside the commands, so that
`trajc --help` starts fast.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager, suppress
from enum import Enum
from pathlib import Path
from typing import Annotated

import typer

from trajc.batch import (
    Request,
    check_request,
    compile_source,
    compile_tasks,
    error,
    internal_error,
    report,
    task_name,
)
from trajc.errors import ExitCode

EXIT_CODE_HELP = "; ".join(
    f"{c.value} {d}"
    for c, d in zip(
        ExitCode,
        (
            "compiled and valid",
            "a limit is violated (nothing written unless --allow-violations)",
            "bad input or usage",
            "internal error (rerun with --debug)",
        ),
    )
)


class Format(str, Enum):
    """`--format`: the names of `trajc.writers.WRITERS` (kept here so that --help needs no
    numpy; a test keeps the two lists equal)."""

    csv = "csv"
    json = "json"
    ros2 = "ros2"


class Ros2Points(str, Enum):
    """`--ros2-points` (trajc.writers.ROS2_POINTS)."""

    rate = "rate"
    knots = "knots"


FORMAT_NAMES = ",".join(f.value for f in Format)

#: the CSV columns `--fields` offers (trajc.writers.FIELDS; not imported here: numpy)
FIELD_NAMES = "position,velocity,acceleration,effort"


class InfoFormat(str, Enum):
    text = "text"
    json = "json"


app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    # plain help: rich's panels print every flag with a type, `--debug <bool>`
    rich_markup_mode=None,
    help="trajc: compile robot motion tasks (YAML) into controller set-points.\n\n"
    f"Exit codes: {EXIT_CODE_HELP}.",
)


def _print_version(value: bool) -> None:
    if value:
        from trajc import __version__

        print(f"trajc {__version__}")
        raise typer.Exit()


@app.callback()
def _options(
    version: Annotated[
        bool,
        typer.Option(
            "--version", help="print the version and exit", callback=_print_version, is_eager=True
        ),
    ] = False,
) -> None:
    pass


TaskArg = Annotated[
    Path,
    typer.Argument(
        help="task file (YAML); '-' reads it from stdin (relative paths from the current "
        "directory)",
        show_default=False,
    ),
]
RobotOpt = Annotated[Path | None, typer.Option("--robot", help="URDF, overrides the task's robot")]
RateOpt = Annotated[float | None, typer.Option("--rate", help="controller rate, Hz")]
DebugOpt = Annotated[bool, typer.Option("--debug", help="show tracebacks of internal errors")]
PackagePathOpt = Annotated[
    list[Path] | None,
    typer.Option(
        "--package-path",
        help="folder holding ROS packages, for package:// meshes (repeatable; then "
        "ROS_PACKAGE_PATH)",
    ),
]
RetimeOpt = Annotated[
    bool, typer.Option("--retime", help="stretch time wherever limits are exceeded (all runs)")
]

TasksArg = Annotated[
    list[Path],
    typer.Argument(
        help="task files (YAML); '-' reads one from stdin, its relative paths then resolve "
        "from the current directory",
        show_default=False,
        metavar="TASK",
    ),
]


def _quiet_stdout() -> None:
    """Point stdout at /dev/null once its reader went away, so that the flush at exit does
    not fail with a second "Broken pipe"."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError):  # no descriptor behind sys.stdout (a test runner's)
        pass


@contextmanager
def _guard(debug: bool) -> Iterator[None]:
    """Turn errors into one line on stderr and an exit code; never a traceback."""
    from trajc.errors import TrajcError

    try:
        yield
    except TrajcError as exc:
        error(str(exc))
        raise typer.Exit(ExitCode.BAD_INPUT) from None
    except BrokenPipeError:  # the reader stopped early (`| head`): its choice, not an error
        _quiet_stdout()
        raise typer.Exit(ExitCode.OK) from None
    except (typer.Exit, KeyboardInterrupt):
        raise
    except Exception as exc:
        if debug:
            raise
        error(internal_error(exc))
        raise typer.Exit(ExitCode.INTERNAL) from None


@app.command("compile")
def compile_(
    tasks: TasksArg,
    output: Annotated[
        list[str] | None,
        typer.Option(
            "-o",
            "--output",
            metavar="FILE",
            help="output file, one per --format in order; '-' for stdout [default: beside "
            "the task, TASK.csv, TASK.json, TASK.ros2.yaml; stdout for a task from stdin]",
        ),
    ] = None,
    fmt: Annotated[
        str,
        typer.Option(
            "--format",
            metavar="FORMAT[,FORMAT...]",
            help=f"any of {FORMAT_NAMES}: csv set-points, json curves, ros2 a JointTrajectory "
            "as YAML; several from one compile",
        ),
    ] = "csv",
    robot: RobotOpt = None,
    rate: RateOpt = None,
    fields: Annotated[
        str, typer.Option("--fields", help=f"CSV columns, any of {FIELD_NAMES}")
    ] = "position",
    allow_violations: Annotated[
        bool, typer.Option("--allow-violations", help="write even if limits are violated (exit 0)")
    ] = False,
    retime: RetimeOpt = False,
    package_path: PackagePathOpt = None,
    ros2_points: Annotated[
        Ros2Points,
        typer.Option(
            "--ros2-points",
            help="ros2: a point per set-point (rate) or at the curve's knots (way-points and "
            "piece breaks, for the controller's spline)",
        ),
    ] = Ros2Points.rate,
    ros2_goal: Annotated[
        bool,
        typer.Option("--ros2-goal", help="ros2: a control_msgs/action/FollowJointTrajectory goal"),
    ] = False,
    goal_tolerance: Annotated[
        str | None,
        typer.Option(
            "--ros2-goal-tolerance",
            metavar="POS[,VEL[,ACC]]",
            help="with --ros2-goal: every joint's goal tolerance, rad or m (and per s, s^2)",
        ),
    ] = None,
    goal_time_tolerance: Annotated[
        float | None,
        typer.Option(
            "--ros2-goal-time-tolerance",
            metavar="SECONDS",
            help="with --ros2-goal: how late the goal may be reached, s",
        ),
    ] = None,
    quiet: Annotated[
        bool, typer.Option("-q", "--quiet", help="no summary line (errors and notes stay)")
    ] = False,
    depfile: Annotated[
        Path | None,
        typer.Option(
            "--depfile",
            metavar="FILE",
            help="also write a make rule: each task's outputs depend on every file its compile "
            "read (task, URDF, joint_limits.yaml, profiles, meshes), for make's include",
        ),
    ] = None,
    debug: DebugOpt = False,
) -> None:
    """Compile each TASK to set-points (CSV), curves (JSON) or a ROS 2 trajectory (YAML).

    Several tasks compile in one process (robot models and IK loaded once), each with its
    outputs and messages as if alone; the exit code is the worst of theirs.

    \b
    Example: trajc compile examples/ur5e_palletize.yaml --fields position,velocity
    Example: trajc compile examples/*.yaml --format csv,json
    """
    with _guard(debug):
        options = _output_options(
            _fields(fields), ros2_points, ros2_goal, goal_tolerance, goal_time_tolerance
        )
        request = Request(
            _formats(fmt),
            tuple(output or ()),
            options,
            robot,
            rate,
            retime,
            allow_violations,
            quiet,
        )
        check_request(tasks, request)
        worst = compile_tasks(tasks, request, tuple(package_path or ()), debug, depfile)
        if worst is not ExitCode.OK:
            raise typer.Exit(worst)


def _formats(text: str) -> tuple[str, ...]:
    from trajc.errors import TrajcError

    chosen = tuple(f.strip() for f in text.split(",") if f.strip())
    known = [f.value for f in Format]
    bad = [f for f in chosen if f not in known]
    if bad or not chosen or len(set(chosen)) != len(chosen):
        what = f"unknown format {bad[0]!r}" if bad else f"expected distinct formats, got {text!r}"
        raise TrajcError(f"--format: {what}", "choose from " + ",".join(known))
    return chosen


def _output_options(
    fields: tuple[str, ...],
    points: Ros2Points,
    goal: bool,
    tolerance: str | None,
    time_tolerance: float | None,
):
    """The writers' options from the command line; ROS 2 goal options need --ros2-goal."""
    from trajc.errors import TrajcError
    from trajc.writers import OutputOptions

    if not goal and (tolerance is not None or time_tolerance is not None):
        raise TrajcError("--ros2-goal-tolerance and --ros2-goal-time-tolerance need --ros2-goal")
    values: tuple[float, float, float] | None = None
    if tolerance is not None:
        try:
            parts = [float(x) for x in tolerance.split(",")]
        except ValueError:
            parts = []
        if not 1 <= len(parts) <= 3 or not all(x >= 0 and x < float("inf") for x in parts):
            raise TrajcError(
                "--ros2-goal-tolerance: expected POS[,VEL[,ACC]], numbers ≥ 0 (rad or m, per s, "
                f"per s^2), got {tolerance!r}"
            )
        padded = parts + [0.0] * (3 - len(parts))
        values = (padded[0], padded[1], padded[2])
    if time_tolerance is not None and not 0 <= time_tolerance < float("inf"):
        raise TrajcError(
            f"--ros2-goal-time-tolerance: expected a time ≥ 0 s, got {time_tolerance:g} s"
        )
    return OutputOptions(fields, points.value, goal, values, time_tolerance)


def _fields(text: str) -> tuple[str, ...]:
    from trajc.errors import TrajcError
    from trajc.writers import FIELDS

    chosen = tuple(f.strip() for f in text.split(",") if f.strip())
    bad = [f for f in chosen if f not in FIELDS]
    if bad or not chosen:
        raise TrajcError(
            f"--fields: unknown field {bad[0] if bad else text!r}",
            "choose from " + ",".join(FIELDS),
        )
    if "position" not in chosen:
        chosen = ("position",) + chosen
    return tuple(f for f in FIELDS if f in chosen)


@app.command()
def check(
    task: TaskArg,
    robot: RobotOpt = None,
    rate: RateOpt = None,
    retime: RetimeOpt = False,
    package_path: PackagePathOpt = None,
    debug: DebugOpt = False,
) -> None:
    """Validate TASK and print the limit report; writes nothing.

    Example: trajc check examples/panda_inspect.yaml
    """
    with _guard(debug):
        from trajc.report import table

        compiled = compile_source(task, robot, rate, retime, package_paths=package_path)
        if compiled.feasible:
            print(table(compiled))
        if not report(compiled, allow=False, most=None):
            raise typer.Exit(ExitCode.INVALID)


@app.command()
def info(
    urdf: Annotated[Path, typer.Argument(help="URDF file", show_default=False)],
    base: Annotated[str | None, typer.Option(help="base link [default: the URDF root]")] = None,
    tool: Annotated[
        str | None,
        typer.Option(help="tool link: print its chain [default: the tree and its default chain]"),
    ] = None,
    fmt: Annotated[
        InfoFormat, typer.Option("--format", help="text tables or json (for scripts)")
    ] = InfoFormat.text,
    collision: Annotated[
        bool,
        typer.Option(
            "--collision", help="print the collision model: spheres per link, covering error"
        ),
    ] = False,
    package_path: PackagePathOpt = None,
    debug: DebugOpt = False,
) -> None:
    """Print the kinematic tree of a URDF (every leaf, its chain, the candidate tool links)
    and a chain's joints and limits; with --tool, only that chain.

    Example: trajc info robots/ur5e.urdf --format json
    """
    with _guard(debug):
        import json

        from trajc.report import robot_document, robot_table, tree_table
        from trajc.robot import load, select_chain, tree

        model = load(urdf)
        found = None if tool else tree(model, base)
        chosen = tool or (found.default if found else None)
        robot = select_chain(model, base, chosen) if chosen else None
        if collision and robot is not None:
            from trajc.cell import CollisionSettings
            from trajc.collision import load_body
            from trajc.link_pairs import self_pairs

            body = load_body(robot, tuple(package_path or ()))
            pairs = self_pairs(robot, body, CollisionSettings())
        if fmt is InfoFormat.json:
            document = robot_document(model, found, robot)
            if collision and robot is not None:
                from trajc.report import collision_document

                document["collision"] = collision_document(body, pairs)
            print(json.dumps(document, indent=2))
            return
        parts = [] if found is None else [tree_table(model, found)]
        if robot is not None:
            parts.append(robot_table(robot))
        if collision and robot is not None:
            from trajc.report import collision_table

            parts.append(collision_table(body, pairs))
        print("\n\n".join(parts))


@app.command()
def schema() -> None:
    """Print the JSON Schema of the task language (for editors).

    Example: trajc schema > trajc-task.schema.json
    """
    import json

    from trajc.task import schema as task_schema

    with _guard(debug=False):
        print(json.dumps(task_schema(), indent=2))


class PlotFormat(str, Enum):
    """`trajc plot --format` (trajc.plot.FORMATS)."""

    png = "png"
    svg = "svg"
    pdf = "pdf"


@app.command()
def plot(
    task: TaskArg,
    output: Annotated[Path, typer.Option("-o", "--output", help="image file (png, svg, pdf)")],
    fmt: Annotated[
        PlotFormat | None,
        typer.Option("--format", help="image format [default: from the file name, else png]"),
    ] = None,
    robot: RobotOpt = None,
    rate: RateOpt = None,
    effort: Annotated[bool, typer.Option("--effort", help="add the joint torque panel")] = False,
    jerk: Annotated[bool, typer.Option("--jerk", help="add the jerk panel")] = False,
    retime: RetimeOpt = False,
    package_path: PackagePathOpt = None,
    debug: DebugOpt = False,
) -> None:
    """Plot position, velocity and acceleration (and jerk, torque) of every joint against
    time: way-point names on the time axis, segments shaded by scheme (hatched where
    Cartesian), limits as dashed lines with the peak/limit ratio in each panel, and for
    Cartesian tasks the TCP's speed.

    Example: trajc plot examples/craig_7_1.yaml -o craig_7_1.svg --effort
    """
    with _guard(debug):
        from trajc.plot import plot_trajectory

        compiled = compile_source(task, robot, rate, retime, package_paths=package_path)
        report(compiled, allow=True)
        if not compiled.feasible:
            raise typer.Exit(ExitCode.INVALID)
        plot_trajectory(compiled, output, effort, jerk, fmt.value if fmt else None)


@app.command()
def scene(
    task: TaskArg,
    output: Annotated[Path, typer.Option("-o", "--output", help="image file (png, svg, pdf)")],
    time: Annotated[
        float | None, typer.Option("--time", help="program time, s [default: closest approach]")
    ] = None,
    robot: RobotOpt = None,
    rate: RateOpt = None,
    package_path: PackagePathOpt = None,
    debug: DebugOpt = False,
) -> None:
    """Draw the collision scene in 3D: the robot's spheres at one time, the obstacles, the
    TCP path, and the closest approach marked (a task with obstacles or `collision:`).

    Example: trajc scene examples/table_pick_panda.yaml -o scene.png
    """
    with _guard(debug):
        from trajc.errors import TrajcError
        from trajc.scene import plot_scene

        paths = tuple(package_path or ())
        compiled = compile_source(task, robot, rate, False, package_paths=paths)
        report(compiled, allow=True)
        if not compiled.feasible:
            raise typer.Exit(ExitCode.INVALID)
        if compiled.report.collision is None:
            raise TrajcError(
                f"{task_name(task)}: the task checks no collisions",
                "add 'obstacles:' or 'collision:'",
            )
        shown = plot_scene(compiled, output, time, paths)
        name = "<stdout>" if str(output) == "-" else output
        print(f"wrote {name} (t = {shown:.6g} s)", file=sys.stderr)  # stdout may be the image


def main() -> None:
    """The console script and `python -m trajc`: the typer app, then `_exit`."""
    try:
        app()
    except SystemExit as done:
        _exit(done.code)
    _exit(0)


def _exit(code: object) -> None:
    """End the process with `code` once stdout and stderr are flushed, without the
    interpreter's teardown: with torch loaded (every pose or Cartesian task), finalising its
    modules takes ~0.5 s after the work is done (measured on the 10 s Panda program: 0.6 of
    its 5 s). Every output is written and closed by then (`writers` replaces files
    atomically); atexit handlers still run (temporary files, matplotlib's)."""
    import atexit

    if code is None:
        code = 0
    elif not isinstance(code, int):  # sys.exit("message"): Python prints it, exit 1
        print(code, file=sys.stderr)
        code = 1
    atexit._run_exitfuncs()
    try:
        sys.stdout.flush()
    except BrokenPipeError:  # the reader stopped early (`| head`): its choice, not an error
        _quiet_stdout()
    except (OSError, ValueError):
        pass
    with suppress(OSError, ValueError):
        sys.stderr.flush()
    os._exit(code)


if __name__ == "__main__":  # python -m trajc.cli, as python -m trajc
    main()
