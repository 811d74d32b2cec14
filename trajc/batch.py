"""Compiling task files from the command line: one or many in one run, each read, reported
and written as if compiled alone, and the exit code the worst of theirs.

`trajc.cli` parses the options into a `Request`; this module runs it over the tasks (one
`Session`, so robot models and IK load once), prints each task's messages on stderr (above
the progress bar while one is shown), writes each task's outputs and the make rules of all.
Nothing heavy is imported at module level: `trajc --help` imports this module.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from trajc.errors import ExitCode, Span, TaskError, TrajcError

#: the progress bar's console while one is shown: messages print above the bar through it
_LIVE: list[Any] = []


def error(message: str) -> None:
    """Print one diagnostic line on stderr (above the progress bar while one is shown)."""
    if _LIVE:
        _LIVE[-1].print(message, markup=False, highlight=False, soft_wrap=True)
    else:
        print(message, file=sys.stderr)


def internal_error(exc: Exception) -> str:
    """The one line an unexpected exception becomes (the traceback only with --debug)."""
    return (
        f"trajc: internal error: {type(exc).__name__}: {exc}; rerun with --debug for the traceback"
    )


#: violation lines printed per task; the rest are counted in one line
MAX_VIOLATION_LINES = 20


def report(compiled, allow: bool, most: int | None = MAX_VIOLATION_LINES) -> bool:
    """Print what cannot be carried out (always errors), violations (errors, or warnings
    with --allow-violations; the first `most`, then a count) and notes; True if ok."""
    for infeasible in compiled.report.infeasible:
        error(str(infeasible))
    level = "warning" if allow else "error"
    violations = compiled.report.violations
    shown = violations if most is None else violations[:most]
    for v in shown:
        angular = compiled.robot.joint(v.joint).is_angular
        error(f"{v.span or compiled.task.path}: {level}: {v.message(angular)}")
    if len(shown) < len(violations):
        rest = violations[len(shown) :]
        joints = len({v.joint for v in rest})
        error(
            f"{compiled.task.path}: {level}: … and {len(rest)} more violation(s) of "
            f"{joints} joint(s) ('trajc check' lists every one)"
        )
    collision = compiled.report.collision
    for c in collision.contacts if collision is not None else ():
        error(f"{c.span or compiled.task.path}: {level}: {c.message()}")
    for note in collision.notes if collision is not None else ():
        error(f"{compiled.task.path}: note: {note}")
    for r in compiled.report.retimed:
        first, last = r.segments[0] + 1, r.segments[-1] + 1
        which = f"segment {first}" if first == last else f"segments {first}–{last}"
        error(
            f"{compiled.task.path}: note: retimed {which} "
            f"'{r.start}'→'{r.end}' from {r.before:.6g} s to {r.after:.6g} s "
            f"(bound by {r.joint} {r.kind.value})"
        )
    for note in compiled.report.notes:
        error(f"{compiled.task.path}: note: {note}")
    return compiled.report.ok


@dataclass(frozen=True)
class Request:
    """What `trajc compile` was asked for, the same for every task."""

    formats: tuple[str, ...]
    outputs: tuple[str, ...]
    options: Any
    robot: Path | None
    rate: float | None
    retime: bool
    allow_violations: bool
    quiet: bool


STDIN = Path("-")


def check_request(tasks: list[Path], request: Request) -> None:
    if request.outputs and len(tasks) > 1:
        raise TrajcError(
            "-o names one task's outputs; with several tasks each is written beside its task"
        )
    if request.outputs and len(request.outputs) != len(request.formats):
        raise TrajcError(
            f"{len(request.outputs)} -o for {len(request.formats)} formats "
            f"({','.join(request.formats)}): give one -o per format, in order"
        )
    if tasks.count(STDIN) > 1:
        raise TrajcError("stdin ('-') can be read once")
    if STDIN in tasks and not request.outputs and len(request.formats) > 1:
        raise TrajcError("a task from stdin writes to stdout: give one -o per format")


def _targets(task: Path, request: Request) -> list[str]:
    """Where each format goes: -o in order, stdout for stdin, else beside the task."""
    from trajc.writers import SUFFIXES

    if request.outputs:
        return list(request.outputs)
    if task == STDIN:
        return ["-"]
    return [str(task.with_name(task.stem + SUFFIXES[f])) for f in request.formats]


def compile_tasks(
    tasks: list[Path],
    request: Request,
    package_paths: tuple[Path, ...],
    debug: bool,
    depfile: Path | None,
) -> ExitCode:
    """Compile, report and write each task as if alone, then write the make rules of all
    to `depfile` (where given: always, so that make never includes a stale one; empty where
    no task wrote a file); the worst exit code."""
    from trajc.compiler import Session

    session = Session(package_paths)
    worst = ExitCode.OK
    rules: list[str] | None = None if depfile is None else []
    with _progress(tasks, request) as step:
        for task in tasks:
            with step(task):
                worst = max(worst, _compile_one(task, request, session, debug, rules))
    if depfile is not None and rules is not None:
        _write_depfile(depfile, rules)
    return worst


def _compile_one(
    task: Path, request: Request, session, debug: bool, rules: list[str] | None
) -> ExitCode:
    """One task: compile, report, write, and add its make rule to `rules` (None: no
    --depfile; a task whose outputs all went to streams has none, and a note says so); its
    exit code.
    Bad input and internal errors end this task only (a broken stdout ends the run, as for
    one task)."""
    try:
        compiled = compile_source(task, request.robot, request.rate, request.retime, session)
        ok = report(compiled, request.allow_violations)
        if not compiled.feasible:
            return ExitCode.INVALID  # no motion to write, whatever is allowed
        if not ok and not request.allow_violations:
            name = task_name(task)
            error(f"{name}: error: nothing written; fix the task or pass --allow-violations")
            return ExitCode.INVALID
        targets = _targets(task, request)
        for target, fmt in zip(targets, request.formats):
            try:
                compiled.write(target, fmt, request.options)
            except BrokenPipeError:
                raise
            except OSError as exc:
                raise TrajcError(f"cannot write {target}: {exc.strerror}") from None
        if not request.quiet:
            from trajc.report import summary

            error(summary(compiled, targets))
        files = [t for t in targets if t != "-" and not _is_stream(t)]
        if rules is not None and files:
            from trajc.inputs import make_rule

            rules.append(make_rule(files, list(compiled.inputs), compiled.task.path))
        elif rules is not None:
            error(
                f"{compiled.task.path}: note: --depfile: no make rule, its outputs went to streams"
            )
        return ExitCode.OK
    except TrajcError as exc:
        error(str(exc))
        return ExitCode.BAD_INPUT
    except (BrokenPipeError, KeyboardInterrupt):
        raise
    except Exception as exc:
        if debug:
            raise
        error(internal_error(exc))
        return ExitCode.INTERNAL


@contextmanager
def _progress(tasks: list[Path], request: Request) -> Iterator[Callable]:
    """On a terminal, a progress bar over the tasks (the current one named, with a spinner
    and the time elapsed, so a long IK or time-optimal compile shows it is working); erased
    when done. Nothing unless stderr is a terminal, and never in CI, with -q, or while stdout
    carries an output."""
    to_stdout = "-" in request.outputs or (STDIN in tasks and not request.outputs)
    show = sys.stderr.isatty() and not (request.quiet or to_stdout or os.environ.get("CI"))
    if not show:

        @contextmanager
        def silent(task: Path) -> Iterator[None]:
            yield

        yield silent
        return
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        SpinnerColumn,
        TextColumn,
        TimeElapsedColumn,
    )

    columns = (SpinnerColumn(), TextColumn("{task.description}"), BarColumn())
    with Progress(
        *columns,
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        console=Console(stderr=True),
        transient=True,
        redirect_stdout=False,
        redirect_stderr=False,
    ) as bar:
        job = bar.add_task("compiling", total=len(tasks))
        _LIVE.append(bar.console)

        @contextmanager
        def step(task: Path) -> Iterator[None]:
            bar.update(job, description=f"compiling {Path(task_name(task)).name}")
            bar.refresh()  # named now, not at the next tick: a short task is named too
            try:
                yield
            finally:
                bar.advance(job)

        try:
            yield step
        finally:
            _LIVE.pop()


def _is_stream(target: str) -> bool:
    """A target that is not a file make could check (stdout, a descriptor, a device)."""
    path = Path(target)
    return target.startswith(("/dev/", "/proc/")) or (path.exists() and not path.is_file())


def _write_depfile(depfile: Path, rules: list[str]) -> None:
    from trajc.writers import write

    try:
        write(depfile, ["".join(rules).encode()])
    except OSError as exc:
        raise TrajcError(f"cannot write {depfile}: {exc.strerror}") from None


def task_name(task: Path) -> str:
    """How messages name a task: its path, or <stdin> for '-'."""
    return "<stdin>" if task == STDIN else str(task)


def compile_source(task: Path, robot, rate, retime, session=None, package_paths=None):
    """Compile a task file, or with '-' the task on stdin (relative paths from the cwd)."""
    from trajc.compiler import Session, compile_task, compile_text

    session = session or Session(tuple(package_paths or ()))
    if task != STDIN:
        return compile_task(task, robot, rate, retime, session=session)
    try:
        text = sys.stdin.buffer.read().decode("utf-8")
    except UnicodeDecodeError:
        raise TaskError(Span("<stdin>"), "the task is not UTF-8 text") from None
    return compile_text(text, ".", "<stdin>", robot, rate, retime, session=session)
