"""ros2_control / MoveIt `joint_limits.yaml` files: per-joint limits a URDF cannot hold.

    joint_limits:
      <joint>: {has_velocity_limits, max_velocity, has_acceleration_limits, max_acceleration,
                has_jerk_limits, max_jerk, has_effort_limits, max_effort,
                has_position_limits, min_position, max_position}

Values are plain SI numbers (rad, rad/s, rad/s², rad/s³, N·m; m… for prismatic joints). A
value counts only where its `has_*_limits` flag is true (the convention: `max_acceleration: 0`
beside `has_acceleration_limits: false` means "none"). Keys the convention has and trajc does
not use (deceleration, soft limits, scaling factors, Cartesian limits) are read and ignored;
joints not in the robot's chain are ignored (such files cover grippers and whole cells).

A robot's file is found next to its URDF as `<urdf stem>.joint_limits.yaml`; a task names
another with `limits: {file: ...}`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from trajc import inputs
from trajc.errors import Span, TaskError
from trajc.grammar import Node, Number, PerJoint, Record, Switch, compose

#: (kind in Limits, has-flag, value keys): position has two values, the others one.
KINDS = (
    ("velocity", "has_velocity_limits", ("max_velocity",)),
    ("acceleration", "has_acceleration_limits", ("max_acceleration",)),
    ("jerk", "has_jerk_limits", ("max_jerk",)),
    ("effort", "has_effort_limits", ("max_effort",)),
    ("position", "has_position_limits", ("min_position", "max_position")),
)
_IGNORED_NUMBERS = (
    "max_deceleration",
    "k_position",
    "k_velocity",
    "soft_lower_limit",
    "soft_upper_limit",
)
_IGNORED_SWITCHES = ("has_deceleration_limits", "has_soft_limits", "angle_wraparound")

ENTRY = Record(
    {
        **{flag: Switch() for _, flag, _ in KINDS},
        **{key: Number() for _, _, keys in KINDS for key in keys},
        **{key: Number() for key in _IGNORED_NUMBERS},
        **{key: Switch() for key in _IGNORED_SWITCHES},
    },
    doc="one joint's limits (ros2_control / MoveIt convention)",
)
FILE = Record(
    {
        "joint_limits": PerJoint(ENTRY, allow_scalar=False, doc="a map by joint name"),
        "default_velocity_scaling_factor": Number(),
        "default_acceleration_scaling_factor": Number(),
        "cartesian_limits": Record(
            {
                k: Number()
                for k in ("max_trans_vel", "max_trans_acc", "max_trans_dec", "max_rot_vel")
            }
        ),
    },
    required=("joint_limits",),
)


@dataclass(frozen=True, slots=True)
class Value:
    """One limit from a file: SI value(s) (position: (lower, upper)) and where it was written."""

    value: tuple[float, ...]
    source: str  # "panda.joint_limits.yaml:12"


def beside(urdf: Path) -> Path:
    """Where the joint_limits.yaml of a URDF is looked for: `<stem>.joint_limits.yaml`."""
    return urdf.with_name(urdf.stem + ".joint_limits.yaml")


def read(
    path: Path, joints: tuple[str, ...], span: Span | None = None
) -> dict[tuple[str, str], Value]:
    """The limits of `joints` in the file at `path`: {(kind, joint): Value}. Bad YAML or a
    missing file is a TaskError (exit 2) at the file's line, or at `span` (the task's
    `file:` key) when the file cannot be read."""
    file = str(path)
    inputs.record(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        where = span or Span(file)
        raise TaskError(where, f"cannot read joint limits file {file}: {exc}") from None
    node = FILE.load(compose(text, file), file).value["joint_limits"]
    if not isinstance(node.value, dict):
        raise TaskError(node.span, "joint_limits: expected a map by joint name")
    out: dict[tuple[str, str], Value] = {}
    for joint, entry in node.value.items():
        if joint not in joints:
            continue
        for kind, value in _entry(entry, path.name).items():
            out[(kind, joint)] = value
    return out


def _entry(entry: Node, name: str) -> dict[str, Value]:
    fields = entry.value
    out = {}
    for kind, flag, keys in KINDS:
        if flag not in fields or not fields[flag].value:
            continue
        missing = [k for k in keys if k not in fields]
        if missing:
            raise TaskError(fields[flag].span, f"{flag} is true but {missing[0]} is missing")
        values = tuple(fields[k].value.value for k in keys)
        if kind == "position":
            if values[0] > values[1]:
                raise TaskError(
                    fields[keys[0]].span, f"min_position {values[0]} > max_position {values[1]}"
                )
        elif values[0] <= 0:
            raise TaskError(
                fields[keys[0]].span,
                f"{keys[0]} {values[0]} must be > 0",
                f"set {flag}: false where the limit is unknown",
            )
        out[kind] = Value(values, f"{name}:{fields[keys[0]].span.line}")
    return out
