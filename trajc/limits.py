"""The joint limits a task is compiled against: one `Limits` per task, per joint in SI.

Each value is resolved in rising precedence (DESIGN.md, Limits): the URDF's `<limit>` (a zero
or missing value is unknown), a `<urdf stem>.joint_limits.yaml` next to the URDF (the
bundled robots' published figures use the same mechanism), the joint_limits.yaml the task
names (`limits: {file: ...}`), and the task's own `limits:` (a scalar, a list in chain order
or a map by joint, which may name only some joints). `velocity_scale` and `effort_scale`
then apply on top. `inf` means unknown, so unchecked (STYLE §4). Every value remembers where
it came from (`sources`) for the report. Every later stage — the schemes that need a limit,
the time-optimal solver, validation and retiming — reads this object and nothing else.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType

import numpy as np

from trajc import joint_limits_file
from trajc._frozen import readonly
from trajc.errors import Span, TaskError
from trajc.grammar import Node
from trajc.joint_values import Order, per_joint
from trajc.robot import Robot
from trajc.task import Task

FIELDS = ("lower", "upper", "velocity", "acceleration", "jerk", "effort")
_ORDER = {
    "lower": Order.POSITION,
    "upper": Order.POSITION,
    "velocity": Order.VELOCITY,
    "acceleration": Order.ACCELERATION,
    "jerk": Order.JERK,
    # effort has no unit family (plain N·m or N); any order but POSITION, whose values are
    # checked for a slip for degrees against the joint's range
    "effort": Order.VELOCITY,
}


@dataclass(frozen=True, slots=True)
class Limits:
    """Per actuated joint, chain order, SI; inf = unchecked. velocity and effort already
    scaled. sources: {(field, joint): where the value came from}; absent = unknown."""

    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    jerk: np.ndarray
    effort: np.ndarray
    sources: Mapping[tuple[str, str], str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for name in FIELDS:
            object.__setattr__(self, name, readonly(getattr(self, name)))
        object.__setattr__(self, "sources", MappingProxyType(dict(self.sources)))

    def source(self, kind: str, joint: str) -> str:
        """Where the limit of `kind` (a field, or "position": both ends) of `joint` came
        from; "" where it is unknown."""
        if kind != "position":
            return self.sources.get((kind, joint), "")
        lower, upper = (
            self.sources.get(("lower", joint), ""),
            self.sources.get(("upper", joint), ""),
        )
        return lower if lower == upper else f"lower {lower or '-'}, upper {upper or '-'}"


def jerk_ratio(limits: Limits) -> float:
    """min_j J_j/A_j (1/s) over the joints with both limits known, inf where none: how fast a
    timing law's jerk may grow with its acceleration. A Cartesian law s(t) moves joint j
    with acceleration q_j'·s̈ and jerk q_j'·s⃛ (the terms its blends step; q' = dq/ds), so
    s⃛ ≤ jerk_ratio·s̈ keeps each joint's jerk within J_j wherever its acceleration is within
    A_j: the law ramps its acceleration over max_j A_j/J_j, as fast as the slowest joint
    may ramp to its limit."""
    known = np.isfinite(limits.jerk) & np.isfinite(limits.acceleration)
    known &= limits.acceleration > 0
    if not np.any(known):
        return math.inf
    return float(np.min(limits.jerk[known] / limits.acceleration[known]))


def of_task(task: Task, robot: Robot) -> Limits:
    """The limits of `task` on `robot`, each from the highest layer that gives it."""
    joints = robot.actuated
    urdf = Path(robot.urdf.path)
    values = {
        "lower": robot.limit_array("lower"),
        "upper": robot.limit_array("upper"),
        "velocity": robot.limit_array("velocity"),
        "acceleration": np.full(len(joints), np.inf),
        "jerk": np.full(len(joints), np.inf),
        "effort": robot.limit_array("effort"),
    }
    sources: dict[tuple[str, str], str] = {
        (name, joint): urdf.name
        for name in ("lower", "upper", "velocity", "effort")
        for j, joint in enumerate(joints)
        if np.isfinite(values[name][j])
    }
    files: list[tuple[Path, Span | None]] = []
    if joint_limits_file.beside(urdf).is_file():
        files.append((joint_limits_file.beside(urdf), None))
    if task.limits_file is not None:
        files.append((task.limits_file.value, task.limits_file.span))
    for path, span in files:
        for (kind, joint), v in joint_limits_file.read(path, joints, span).items():
            j = joints.index(joint)
            if kind == "position":
                if robot.joint(joint).kind != "continuous":
                    for name, x in zip(("lower", "upper"), v.value):
                        values[name][j] = x
                        sources[(name, joint)] = v.source
                continue
            values[kind][j] = v.value[0]
            sources[(kind, joint)] = v.source
    given = {
        **task.limit_overrides,
        **({"acceleration": task.acceleration_limit} if task.acceleration_limit else {}),
        **({"jerk": task.jerk_limit} if task.jerk_limit else {}),
    }
    for name, node in given.items():
        override = per_joint(node, robot, _ORDER[name], partial=True)
        for j, joint in enumerate(joints):
            if not np.isnan(override[j]):
                values[name][j] = override[j]
                sources[(name, joint)] = f"{task.path.name}:{_line(node, joint, j)}"
    if values["lower"].size and np.any(values["lower"] > values["upper"]):
        _inverted(task, robot, values)
    for name, scale in (("velocity", task.velocity_scale), ("effort", task.effort_scale)):
        values[name] = values[name] * scale
        if scale != 1.0:
            for key in [k for k in sources if k[0] == name]:
                sources[key] += f" × {name}_scale {scale:g}"
    return Limits(**values, sources=sources)


def _line(node: Node, joint: str, j: int) -> int:
    """The line a PerJoint node gives `joint`'s value on."""
    if isinstance(node.value, dict):
        return node.value[joint].span.line
    if isinstance(node.value, list):
        return node.value[j].span.line
    return node.span.line


def _inverted(task: Task, robot: Robot, values: dict[str, np.ndarray]) -> None:
    j = int(np.argmax(values["lower"] > values["upper"]))
    joint = robot.actuated[j]
    node = task.limit_overrides.get("lower") or task.limit_overrides.get("upper")
    span = node.span if node is not None else task.robot_span
    raise TaskError(
        span,
        f"joint '{joint}': lower limit {values['lower'][j]:.6g} > upper limit "
        f"{values['upper'][j]:.6g}",
    )


def unknown_notes(limits: Limits, joints: tuple[str, ...]) -> tuple[str, ...]:
    """One line per kind whose limit is unknown for some joint (acceleration and jerk: a URDF
    cannot give them): those peaks are shown but not checked."""
    out = []
    for kind in ("acceleration", "jerk"):
        names = [n for n, x in zip(joints, getattr(limits, kind)) if np.isinf(x)]
        if names:
            out.append(
                f"no {kind} limit for {joint_range(names)}: peaks not checked; give "
                f"limits.{kind} or a joint_limits.yaml"
            )
    return tuple(out)


def joint_range(names: list[str]) -> str:
    """Joint names, shortened to `prefix1..7` where they are one prefix and counting numbers."""
    prefix = os.path.commonprefix(names).rstrip("0123456789")  # noqa: RUF071 (names, not paths)
    tails = [n[len(prefix) :] for n in names]
    if len(names) > 1 and all(t.isdigit() for t in tails):
        numbers = [int(t) for t in tails]
        if numbers == list(range(numbers[0], numbers[0] + len(numbers))):
            return f"{prefix}{tails[0]}..{tails[-1]}"
    return ", ".join(names)
