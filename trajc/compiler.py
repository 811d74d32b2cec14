"""The library API: task file → Task → Plan → Trajectory + Report, each stage inspectable."""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

from trajc import lowering, plan, robot, task, validate
from trajc.errors import Span, TaskError, TrajcError
from trajc.sampling import hold_time


@dataclass(frozen=True, slots=True)
class Compiled:
    task: task.Task
    robot: robot.Robot
    plan: plan.Plan
    trajectory: lowering.Trajectory
    report: validate.Report

    def units(self) -> dict[str, str]:
        """Position unit per joint (rad or m)."""
        return {n: "rad" if self.robot.joint(n).is_angular else "m" for n in self.robot.actuated}


def read_task(path: Path, robot_path: Path | None = None, rate: float | None = None) -> task.Task:
    """Parse a task file and apply the command-line overrides."""
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise TrajcError(f"cannot read task file {path}: {exc.strerror}") from None
    except UnicodeDecodeError:
        raise TaskError(Span(str(path)), "the task file is not UTF-8 text") from None
    return task.with_overrides(task.parse(text, path), robot_path, rate)


def load_robot(t: task.Task) -> robot.Robot:
    """The task's robot, with its base and tool link; chain errors point at the task."""
    if t.robot is None:
        raise TaskError(
            Span(str(t.path), 1, 1), "no robot given", "add 'robot: PATH' or pass --robot"
        )
    if not t.robot.is_file():
        raise TaskError(t.robot_span, f"robot file {t.robot} not found")
    urdf = robot.load(t.robot)
    base = t.base.value if t.base else None
    tool = t.tool_link.value if t.tool_link else None
    try:
        return robot.select_chain(urdf, base, tool)
    except TrajcError as exc:
        # point at the task line that chose the link the message is about
        named = [
            n for n in (t.base, t.tool_link) if n is not None and f"'{n.value}'" in exc.message
        ]
        if not named:
            raise
        raise TaskError(named[0].span, exc.message, exc.hint) from None


def compile_task(path: Path, robot_path: Path | None = None, rate: float | None = None) -> Compiled:
    """Run every stage; raises TrajcError for bad input, returns a Report for limit checks."""
    t = read_task(path, robot_path, rate)
    r = load_robot(t)
    p = plan.resolve(t, r)
    traj = lowering.build(p)
    report = validate.check(traj, p.limits)
    held = hold_time(traj.duration, p.rate)
    if held > 0:
        note = f"the final state is held {held:.6g} s to the next whole period at {p.rate:g} Hz"
        report = replace(report, notes=report.notes + (note,))
    return Compiled(t, r, p, traj, report)
