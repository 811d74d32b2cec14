"""The library API: task file → Task → Plan → Trajectory + Report, each stage inspectable."""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from trajc import dynamics, limits, lowering, plan, retime, robot, task, validate
from trajc.errors import Span, TaskError, TrajcError
from trajc.sampling import TIME_TOLERANCE_S, hold_time


@dataclass(frozen=True, slots=True)
class Compiled:
    """Every stage's result. trajectory: None where the plan is infeasible (the report says
    why: `report.infeasible`); a trajectory whose set-points are infeasible is kept for
    inspection, but its limits are not checked and it is never written."""

    task: task.Task
    robot: robot.Robot
    plan: plan.Plan
    trajectory: lowering.Trajectory | None
    report: validate.Report
    model: dynamics.Model

    @property
    def feasible(self) -> bool:
        return not self.report.infeasible

    def units(self) -> dict[str, str]:
        """Position unit per joint (rad or m)."""
        return {n: "rad" if self.robot.joint(n).is_angular else "m" for n in self.robot.actuated}

    def torques(self, t: np.ndarray) -> np.ndarray:
        """Joint torques (len(t), n_joints) N·m or N at times t."""
        if self.trajectory is None:
            raise ValueError("an infeasible plan has no trajectory")
        return validate.torques(self.trajectory, t, self.inverse_dynamics)

    def inverse_dynamics(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        return dynamics.rnea(self.model, q, qd, qdd)


def read_task(
    path: Path, robot_path: Path | None = None, rate: float | None = None, retime: bool = False
) -> task.Task:
    """Parse a task file and apply the command-line overrides."""
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise TrajcError(f"cannot read task file {path}: {exc.strerror}") from None
    except UnicodeDecodeError:
        raise TaskError(Span(str(path)), "the task file is not UTF-8 text") from None
    return task.with_overrides(task.parse(text, path), robot_path, rate, retime)


def load_robot(t: task.Task) -> robot.Robot:
    """The task's robot, with its base and tool link; chain errors point at the task."""
    if t.robot is None:
        raise TaskError(
            Span(str(t.path), 1, 1), "no robot given", "add 'robot: PATH' or pass --robot"
        )
    if not t.robot.is_file():
        raise TaskError(
            t.robot_span, f"robot file {t.robot} not found (looked for {t.robot.resolve()})"
        )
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


def dynamic_model(t: task.Task, r: robot.Robot) -> dynamics.Model:
    """The chain's rigid-body model with the task's payload and gravity."""
    payload = None
    if t.payload is not None:
        ixx, iyy, izz, ixy, ixz, iyz = t.payload.inertia
        inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        payload = dynamics.Body(t.payload.mass, np.array(t.payload.com), inertia)
    gravity = None if t.gravity is None else np.array(t.gravity)
    return dynamics.model(r, payload, gravity)


def compile_task(
    path: Path,
    robot_path: Path | None = None,
    rate: float | None = None,
    retime: bool = False,
    package_paths: tuple[Path, ...] = (),
) -> Compiled:
    """Run every stage; raises TrajcError for bad input, returns a Report for what cannot be
    carried out (infeasibilities) and for limit checks."""
    t = read_task(path, robot_path, rate, retime)
    r = load_robot(t)
    model = dynamic_model(t, r)
    p = plan.resolve(t, r, lambda: ik_solver(t, r), model)
    if p.infeasible:
        return Compiled(t, r, p, None, validate.Report((), (), infeasible=p.infeasible), model)
    lowered = lowering.build(p)
    if lowered.infeasible:
        report = validate.Report((), (), infeasible=lowered.infeasible)
        return Compiled(t, r, p, lowered.trajectory, report, model)
    traj = lowered.trajectory
    retimed: tuple[validate.Retiming, ...] = ()
    if any(run.retime for run in p.runs):
        p, retimed = retime_plan(p, traj, model)
        traj = lowering.build(p).trajectory if retimed else traj
    report = validate.check(traj, p.limits, _inverse_dynamics(model, p), p.rate)
    report = replace(report, retimed=retimed, violations=_with_hints(report, p, traj, model))
    report = replace(report, notes=(*limits.unknown_notes(p.limits, r.actuated), *report.notes))
    if t.collision is not None:  # obstacles or `collision:`: check the geometry too
        from trajc.collision import check_task

        report = replace(report, collision=check_task(t, r, traj, p.station, package_paths))
    held = hold_time(traj.duration, p.rate)
    if held > TIME_TOLERANCE_S:
        note = f"the final state is held {held:.6g} s to the next whole period at {p.rate:g} Hz"
        report = replace(report, notes=(*report.notes, note))
    return Compiled(t, r, p, traj, report, model)


def ik_solver(t: task.Task, r: robot.Robot):
    """The IK solver of a task that needs one (imports torch and pytorch-kinematics)."""
    from trajc import ik

    return ik.Solver.of(r, t.tool_offset, t.ik)


def retime_plan(p: plan.Plan, traj, model) -> tuple[plan.Plan, tuple[validate.Retiming, ...]]:
    return retime.apply(p, traj, model)


def _inverse_dynamics(model: dynamics.Model, p: plan.Plan):
    if not np.any(np.isfinite(p.limits.effort)):
        return None  # no effort limits: nothing to check torques against

    def inverse(q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        return dynamics.rnea(model, q, qd, qdd)

    return inverse


_TIMED = (
    validate.LimitKind.VELOCITY,
    validate.LimitKind.ACCELERATION,
    validate.LimitKind.JERK,
    validate.LimitKind.EFFORT,
)


def _with_hints(report: validate.Report, p: plan.Plan, traj, model) -> tuple:
    """Say what to do: the least duration of the violating run that would satisfy its limits,
    or that no timing can (static torque above the limit)."""
    if not report.violations:
        return report.violations
    cache: dict[int, retime.Stretch] = {}
    out = []
    for v in report.violations:
        if v.hint:  # the check already knows what to do
            out.append(v)
            continue
        if v.kind not in _TIMED:
            out.append(
                replace(v, hint="position limits do not depend on timing; move the way-point")
            )
            continue
        index = p.runs.index(p.run_of(v.segment))
        if index not in cache:
            cache[index] = retime.run_stretch(traj, p, p.runs[index], model)
        s = cache[index]
        run = p.runs[index]
        first, last = p.segments[run.first], p.segments[run.last - 1]
        if s.static_infeasible is not None:
            joint, time = s.static_infeasible
            hint = (
                f"the static (gravity and friction) torque of {joint} at t={time:.6g} s alone "
                "exceeds its limit: no timing can satisfy it; reduce the payload or change the path"
            )
        else:
            before = float(p.times[run.last] - p.times[run.first])
            hint = (
                f"stretch '{first.start}'→'{last.end}' from {before:.6g} s to ≥ "
                f"{before * s.factor:.6g} s (×{s.factor:.4g}), or set 'retime: on'"
            )
            if p.station.moving:  # the path moves with the timing: no exact factor
                hint = (
                    f"lengthen '{first.start}'→'{last.end}' ({before:.6g} s; on this path "
                    f"about ×{s.factor:.4g}, but on a moving station the path changes with "
                    "the timing)"
                )
        out.append(replace(v, hint=hint))
    return tuple(out)
