"""The library API: a task (a file, a YAML string or a dict) → Task → Plan → Trajectory +
Report, each stage inspectable; the result samples its set-points, gives its curves and runs
the writers. Nothing here prints or exits: that is the CLI's part.

    import trajc
    result = trajc.compile_task("examples/craig_7_1.yaml")
    result.report.ok, result.setpoints().position, result.to_bytes("json")
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from trajc import dynamics, inputs, limits, lowering, plan, retime, robot, task, validate
from trajc._frozen import readonly
from trajc.errors import Span, TaskError, TrajcError
from trajc.joint_values import off_chain_values
from trajc.sampling import TIME_TOLERANCE_S, grid, hold_time

if TYPE_CHECKING:
    from trajc.writers import OutputOptions


@dataclass(frozen=True, slots=True)
class SetPoints:
    """The controller's set-points, as the CSV holds them: time (n,) s at exactly k / rate
    (k = 0 … the first whole period at or past the end, where the final state is held);
    position, velocity, acceleration (n, n_joints) rad or m per joint and its derivatives
    per s, s²; effort (n, n_joints) N·m or N, None unless asked for. Read-only arrays."""

    joints: tuple[str, ...]
    rate: float  # Hz
    time: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    effort: np.ndarray | None = None

    def __post_init__(self) -> None:
        for name in ("time", "position", "velocity", "acceleration", "effort"):
            value = getattr(self, name)
            if value is not None:
                object.__setattr__(self, name, readonly(value))


@dataclass(frozen=True, slots=True)
class Compiled:
    """Every stage's result. trajectory: None where the plan is infeasible (the report says
    why: `report.infeasible`); a trajectory whose set-points are infeasible is kept for
    inspection, but its limits are not checked and it is never written. inputs: the files
    the compile read (task, URDF, joint_limits.yaml, profiles), in the order first read."""

    task: task.Task
    robot: robot.Robot
    plan: plan.Plan
    trajectory: lowering.Trajectory | None
    report: validate.Report
    model: dynamics.Model
    inputs: tuple[Path, ...] = ()
    avoided: tuple = ()  # trajc.avoidance.Avoided per `avoid:` segment: the vias generated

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

    def setpoints(self, effort: bool = False) -> SetPoints:
        """Every set-point at the controller rate (the CSV's rows, the same float64 values);
        effort: also the joint torques (inverse dynamics at each set-point)."""
        traj = self._trajectory()
        t = grid(traj.duration, traj.rate)
        q, qd, qdd = (traj.sample(t, order) + 0.0 for order in (0, 1, 2))
        tau = self.torques(t) + 0.0 if effort else None
        return SetPoints(traj.joints, traj.rate, t, q, qd, qdd, tau)

    def curves(self) -> dict:
        """The curves document (what `--format json` writes): per segment its pieces'
        polynomial coefficients, and the Cartesian and time-optimal details."""
        from trajc import writers

        return writers.curves_document(self)

    def to_bytes(self, fmt: str = "csv", options: OutputOptions | None = None) -> bytes:
        """The bytes the writer `fmt` (a key of `trajc.WRITERS`) writes."""
        return b"".join(self._chunks(fmt, options))

    def write(
        self, target: str | Path, fmt: str = "csv", options: OutputOptions | None = None
    ) -> None:
        """Write format `fmt` to `target` ("-": stdout) atomically (`trajc.writers.write`)."""
        from trajc import writers

        writers.write(target, self._chunks(fmt, options))

    def _chunks(self, fmt: str, options: OutputOptions | None):
        from trajc import writers

        if fmt not in writers.WRITERS:
            raise ValueError(f"unknown format {fmt!r}; choose from {', '.join(writers.WRITERS)}")
        self._trajectory()
        return writers.WRITERS[fmt](self, options or writers.OutputOptions())

    def _trajectory(self) -> lowering.Trajectory:
        if self.trajectory is None or not self.feasible:
            raise ValueError("an infeasible program has no trajectory: see report.infeasible")
        return self.trajectory


class Session:
    """Compiles in one process share what does not depend on the task: each URDF's chain and
    each robot's IK kinematics (torch, pytorch-kinematics) are built once. Outputs are the
    same bytes as with a fresh session; a URDF changed on disk (size or mtime) is re-read.
    package_paths: where `package://` meshes are looked for before ROS_PACKAGE_PATH."""

    def __init__(self, package_paths: tuple[Path, ...] = ()) -> None:
        self.package_paths = tuple(package_paths)
        self._robots: dict[tuple, robot.Robot] = {}
        self._kinematics: dict[tuple, Any] = {}

    def robot_of(self, t: task.Task) -> robot.Robot:
        key = self._key(t)
        if key not in self._robots:
            self._robots[key] = load_robot(t)
        else:
            inputs.record(t.robot)  # type: ignore[arg-type]  # read earlier, a dependency all the same
        return self._robots[key]

    def solver_of(self, t: task.Task, r: robot.Robot):
        """The IK solver of a task that needs one (imports torch and pytorch-kinematics)."""
        from trajc import ik

        key = self._key(t)
        if key not in self._kinematics:
            self._kinematics[key] = ik.Kinematics.of(r)
        return ik.Solver(self._kinematics[key], np.asarray(t.tool_offset, np.float64), t.ik)

    @staticmethod
    def _key(t: task.Task) -> tuple:
        if t.robot is None or not t.robot.is_file():
            return (None, id(t))  # load_robot says what is wrong
        st = t.robot.stat()
        base = t.base.value if t.base else None
        tool = t.tool_link.value if t.tool_link else None
        return (str(t.robot.resolve()), st.st_mtime_ns, st.st_size, base, tool)


def compile_task(
    path: Path | str,
    robot_path: Path | None = None,
    rate: float | None = None,
    retime: bool = False,
    package_paths: tuple[Path, ...] = (),
    *,
    session: Session | None = None,
) -> Compiled:
    """Compile the task file at `path` (relative paths in it resolve from its folder).
    robot_path, rate, retime, package_paths: the `--robot`, `--rate`, `--retime`,
    `--package-path` overrides (package_paths only where no session is given). Raises
    TrajcError (TaskError, RobotError) for bad input; returns a Compiled whose report holds
    what cannot be carried out (infeasibilities) and the limit checks."""
    path = Path(path)
    session = session or Session(package_paths)
    return _compile(lambda: read_task(path, robot_path, rate, retime), session)


def compile_text(
    text: str,
    base: Path | str = ".",
    name: str = "<string>",
    robot_path: Path | None = None,
    rate: float | None = None,
    retime: bool = False,
    *,
    session: Session | None = None,
) -> Compiled:
    """Compile a task given as YAML text; its relative paths resolve from `base`, and its
    messages call it `name` (`<string>:3:5: error: …`)."""

    def read() -> task.Task:
        parsed = task.parse(text, Path(name), Path(base))
        return task.with_overrides(parsed, robot_path, rate, retime)

    return _compile(read, session)


def compile_document(
    document: Mapping[str, Any],
    base: Path | str = ".",
    name: str = "<document>",
    robot_path: Path | None = None,
    rate: float | None = None,
    retime: bool = False,
    *,
    session: Session | None = None,
) -> Compiled:
    """Compile a task given as a dict of plain Python values (what `yaml.safe_load` of a
    task file gives). It is checked as the YAML `yaml.safe_dump(document, sort_keys=False)`,
    and a message's line:col points into that text."""
    import yaml

    try:
        text = yaml.safe_dump(dict(document), sort_keys=False, allow_unicode=True)
    except yaml.YAMLError as exc:
        raise TrajcError(f"{name}: not plain YAML values: {exc}") from None
    return compile_text(text, base, name, robot_path, rate, retime, session=session)


def _compile(read: Callable[[], task.Task], session: Session | None) -> Compiled:
    session = session or Session()
    with inputs.recording() as read_files:
        compiled = _stages(read(), session)
    return replace(compiled, inputs=tuple(read_files))


def read_task(
    path: Path, robot_path: Path | None = None, rate: float | None = None, retime: bool = False
) -> task.Task:
    """Parse a task file and apply the command-line overrides."""
    inputs.record(path)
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
    inputs.record(t.robot)
    urdf = robot.load(t.robot)
    base = t.base.value if t.base else None
    tool = t.tool_link.value if t.tool_link else None
    try:
        chain = robot.select_chain(urdf, base, tool)
    except TrajcError as exc:
        # point at the task line that chose the link the message is about
        named = [
            n for n in (t.base, t.tool_link) if n is not None and f"'{n.value}'" in exc.message
        ]
        if not named:
            raise
        raise TaskError(named[0].span, exc.message, exc.hint) from None
    if not chain.actuated:  # nothing to move: every stage after this assumes a joint
        chosen = t.tool_link or t.base
        where = chosen.span if chosen is not None else Span(str(t.path), 1, 1)
        if all(j.kind == "fixed" for j in urdf.joints.values()):  # hector's quadrotor
            links = len(urdf.inertials)
            raise TaskError(
                t.robot_span if chosen is None else where,
                f"the robot {t.robot} has no joints that move ({links} link"
                f"{'s' if links != 1 else ''}, {len(urdf.joints)} fixed joint"
                f"{'s' if len(urdf.joints) != 1 else ''})",
                "trajc moves a manipulator's joints: give a URDF with revolute, continuous "
                "or prismatic joints",
            )
        raise TaskError(
            where,
            f"the chain {chain.base} → {chain.tool} moves no joint",
            f"choose a base and tool with joints between them (trajc info {t.robot})",
        )
    return chain


def dynamic_model(t: task.Task, r: robot.Robot) -> dynamics.Model:
    """The chain's rigid-body model with the task's payload and gravity."""
    payload = None
    if t.payload is not None:
        ixx, iyy, izz, ixy, ixz, iyz = t.payload.inertia
        inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        payload = dynamics.Body(t.payload.mass, np.array(t.payload.com), inertia)
    gravity = None if t.gravity is None else np.array(t.gravity)
    return dynamics.model(r, payload, gravity, off_chain_values(t.off_chain, r))


def located(t: task.Task, package_paths: tuple[Path, ...]) -> task.Task:
    """The task with its `robot: package://…` found as a mesh's would be (`--package-path`,
    ROS_PACKAGE_PATH, a folder of the package's name above the task file)."""
    if t.robot_package is None:
        return t
    from trajc.geometry import resolve_mesh

    uri, folder = t.robot_package
    found = resolve_mesh(uri, folder / "task", package_paths)  # a file in the task's folder
    if found is None:
        package = uri[len("package://") :].partition("/")[0]
        raise TaskError(
            t.robot_span,
            f"robot {uri}: package '{package}' not found",
            "pass --package-path DIR (the folder that holds it) or set ROS_PACKAGE_PATH",
        )
    return replace(t, robot=found, robot_package=None)


def _stages(t: task.Task, session: Session) -> Compiled:
    """Run every stage after parsing: chain, dynamics, plan, lowering, retiming, checks."""
    t = located(t, session.package_paths)
    r = session.robot_of(t)
    model = dynamic_model(t, r)
    if any(w.avoid for w in t.waypoints):  # way-points around obstacles first
        from trajc.avoidance import compile_avoiding

        return compile_avoiding(t, r, model, session, _stages)
    p = plan.resolve(t, r, lambda: session.solver_of(t, r), model)
    if p.infeasible:
        return Compiled(t, r, p, None, validate.Report((), (), infeasible=p.infeasible), model)
    lowered = lowering.build(p)
    if lowered.infeasible:
        report = validate.Report((), (), infeasible=lowered.infeasible)
        return Compiled(t, r, p, lowered.trajectory, report, model)
    traj = lowered.trajectory
    retimed: tuple[validate.Retiming, ...] = ()
    if any(run.retime for run in p.runs):
        p, traj, retimed = retime_plan(p, traj, model)
    report = validate.check(traj, p.limits, _inverse_dynamics(model, p), p.rate)
    report = replace(report, retimed=retimed, violations=_with_hints(report, p, traj, model))
    report = replace(report, notes=(*limits.unknown_notes(p.limits, r.actuated), *report.notes))
    if t.collision is not None:  # obstacles or `collision:`: check the geometry too
        from trajc.collision import check_task

        report = replace(report, collision=check_task(t, r, traj, p.station, session.package_paths))
    held = hold_time(traj.duration, p.rate)
    if held > TIME_TOLERANCE_S:
        note = f"the final state is held {held:.6g} s to the next whole period at {p.rate:g} Hz"
        report = replace(report, notes=(*report.notes, note))
    return Compiled(t, r, p, traj, report, model)


#: rounds of retiming at most: a stretch is exact where the run's joint path is fixed, but a
#: Cartesian run is tracked again at its stretched set-point times (its pieces between them
#: move), so its peaks scale as 1/k only to the pieces' accuracy: the stretched run is checked
#: again and stretched again while it is still short (a second round suffices in practice)
RETIME_ROUNDS = 4


def retime_plan(
    p: plan.Plan, traj, model
) -> tuple[plan.Plan, lowering.Trajectory, tuple[validate.Retiming, ...]]:
    """The plan with every `retime: on` run stretched until its limits hold (or
    RETIME_ROUNDS are spent: the check then reports what is left), its trajectory, and one
    record per stretched run (its first duration, its last)."""
    records: tuple[validate.Retiming, ...] = ()
    failing: dict[tuple[int, ...], float] = {}  # per run, its last duration that failed
    for _ in range(RETIME_ROUNDS):
        p, more = retime.apply(p, traj, model)
        if not more:
            if records:  # every run holds: back toward the least sufficient stretch
                p, traj, records = retime.shrink(p, traj, model, failing, records, _lowered)
            break
        failing.update({r.segments: r.before for r in more})
        traj = lowering.build(p).trajectory
        records = retime.merged(records, more)
    return p, traj, records


def _lowered(p: plan.Plan) -> lowering.Trajectory | None:
    lowered = lowering.build(p)
    return None if lowered.infeasible else lowered.trajectory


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


def _static_point(
    s: retime.Stretch, v: validate.Violation, p: plan.Plan, joints: tuple[str, ...]
) -> tuple[str, float]:
    """Where a run's static torque exceeds its limit, for the hint of violation v: the worst
    such point of v's own joint in v's own segment, else of any joint there, else the run's
    worst (a velocity violation beside it, or a torque one the static part alone does not
    explain)."""
    assert s.static_infeasible is not None
    if s.static_excess is None:
        return s.static_infeasible
    t, joint, ratio = s.static_excess
    t0, t1 = float(p.times[v.segment]), float(p.times[v.segment + 1])
    here = (t >= t0 - 1e-12) & (t <= t1 + 1e-12)
    for mine in (here & (joint == joints.index(v.joint)), here):
        if np.any(mine):
            k = np.flatnonzero(mine)[int(np.argmax(ratio[mine]))]
            return joints[int(joint[k])], float(t[k])
    return s.static_infeasible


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
            joint, time = _static_point(s, v, p, traj.joints)
            hint = (
                f"the static (gravity and friction) torque of {joint} at t={time:.6g} s alone "
                "exceeds its limit: no timing can satisfy it; reduce the payload or change the path"
            )
        else:
            before = float(p.times[run.last] - p.times[run.first])
            hint = (
                f"stretch '{first.start}'→'{last.end}' from {before:.6g} s to ≥ "
                f"{before * s.factor:.6g} s (×{s.factor:.4g})"
                + (
                    f" (retime: on did not reach it in {RETIME_ROUNDS} rounds)"
                    if run.retime
                    else ", or set 'retime: on'"
                )
            )
            if p.station.moving:  # the path moves with the timing: no exact factor
                hint = (
                    f"lengthen '{first.start}'→'{last.end}' ({before:.6g} s; on this path "
                    f"about ×{s.factor:.4g}, but on a moving station the path changes with "
                    "the timing)"
                )
        out.append(replace(v, hint=hint))
    return tuple(out)
