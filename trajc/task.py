"""The task language: its grammar (the single source of the JSON Schema) and `parse`.

`parse(text, path) -> Task` validates everything that can be checked without the robot;
per-joint values stay as written (`Node`s with spans) until `plan.resolve` knows the joints.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from itertools import combinations
from pathlib import Path
from typing import Any

import numpy as np

from trajc import rotations
from trajc.errors import Span, TaskError
from trajc.grammar import ListOf, Node, Number, PerJoint, Record, Switch, Text, compose
from trajc.modes import Constraint, Orientation, Space
from trajc.sampling import MAX_SETPOINTS
from trajc.schemes import Scheme, rules
from trajc.station import Conveyor, Fixed, Station, Turntable, read_profile

AUTO_DISTANCE_M = 0.2  # `space: auto`: Cartesian up to this TCP travel ...
AUTO_ANGLE_RAD = 0.7853981633974483  # ... and this rotation (45°), joint space beyond
DEFAULT_RATE_HZ = 1000.0

JOINT_POSITION = Number(("angle", "length"), doc="rad or m; or e.g. '90deg', '100mm'")
JOINT_VELOCITY = Number(("angular_velocity", "linear_velocity"), doc="rad/s or m/s")
JOINT_ACCELERATION = Number(("angular_acceleration", "linear_acceleration"), doc="rad/s² or m/s²")
POSITIVE_ACCELERATION = Number(
    ("angular_acceleration", "linear_acceleration"), exclusive_minimum=0, doc="rad/s² or m/s²"
)

BLEND = Record(
    {
        "acceleration": PerJoint(
            POSITIVE_ACCELERATION,
            doc="blend acceleration magnitude (Cartesian segments: of the tool, m/s²)",
        ),
        "angular_acceleration": Number(
            ("angular_acceleration",),
            exclusive_minimum=0,
            doc="Cartesian segments: the tool's angular blend acceleration, rad/s²",
        ),
    },
    required=("acceleration",),
    doc="parabolic blends of an lspb segment",
)
SEGMENT_OPTIONS: dict[str, Any] = {
    "space": Text(tuple(s.value for s in Space), doc="interpolation space of the segment"),
    "orientation": Text(
        tuple(o.value for o in Orientation), doc="orientation interpolation of a Cartesian segment"
    ),
    "scheme": Text(tuple(s.value for s in Scheme), doc="interpolation scheme of the segment"),
    "blend": BLEND,
    "retime": Switch(doc="stretch this segment's run in time until every limit holds"),
}
PAYLOAD = Record(
    {
        "mass": Number(minimum=0, doc="kg"),
        "com": ListOf(Number(("length",)), 3, 3, doc="centre of mass in the tool link frame, m"),
        "inertia": Record(
            {
                k: Number(doc="kg·m² about the COM")
                for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")
            },
            doc="inertia about the COM, tool link axes (default: a point mass)",
        ),
    },
    required=("mass",),
    doc="payload rigidly attached to the tool link",
)
JOINTS = PerJoint(JOINT_POSITION, allow_scalar=False, doc="list in chain order or map by name")
ANGLE = Number(("angle",), doc="rad or e.g. '90deg'")
POSE = Record(
    {
        "xyz": ListOf(Number(("length",)), 3, 3, doc="position, m or e.g. '100mm'"),
        "rpy": ListOf(ANGLE, 3, 3, doc="roll, pitch, yaw about fixed x, y, z (URDF)"),
        "orientation": Text(("free",), doc="leave the orientation to the solver"),
        "tool_axis": ListOf(
            Number(), 3, 3, doc="direction the TCP's z axis points (rotation about it free)"
        ),
        "quaternion": Record({k: Number() for k in "wxyz"}, required=tuple("wxyz")),
        "axis_angle": Record(
            {"axis": ListOf(Number(), 3, 3), "angle": ANGLE}, required=("axis", "angle")
        ),
    },
    required=("xyz",),
    exclusive=tuple(
        combinations(("rpy", "quaternion", "axis_angle", "orientation", "tool_axis"), 2)
    ),
    one_of=(("rpy", "quaternion", "axis_angle", "orientation", "tool_axis"),),
    doc="a pose: position and one orientation form",
)

DIRECTION = ListOf(Number(), 3, 3, doc="a direction in the base frame (need not be unit)")
STATION = Record(
    {
        "pose": POSE,
        "time": Number(
            ("time",),
            doc="program time at which a moving station is at 'pose' (a profile: "
            "the program time of its t = 0), s; default 0",
        ),
        "conveyor": Record(
            {"direction": DIRECTION, "speed": Number(("linear_velocity",), doc="m/s")},
            required=("direction", "speed"),
            doc="the station moves at constant velocity (a conveyor belt)",
        ),
        "turntable": Record(
            {
                "axis": DIRECTION,
                "centre": ListOf(
                    Number(("length",)),
                    3,
                    3,
                    doc="a point on the axis, base frame, m; default the station origin",
                ),
                "rate": Number(("angular_velocity",), doc="rad/s, right-handed about the axis"),
            },
            required=("axis", "rate"),
            doc="the station turns at a constant rate about an axis (a turntable)",
        ),
        "profile": Text(
            path=True,
            doc="CSV of station poses in the base frame over time, relative to the task file: "
            "header t,x,y,z,qw,qx,qy,qz or t,x,y,z,roll,pitch,yaw (s, m, rad)",
        ),
    },
    exclusive=(
        ("conveyor", "turntable"),
        ("conveyor", "profile"),
        ("turntable", "profile"),
        ("pose", "profile"),
    ),
    one_of=(("pose", "profile"),),
    doc="station frame in the base frame: fixed, or moving as a conveyor, a turntable or a "
    "sampled profile",
)

BRANCH = PerJoint(
    Text(("positive", "negative", "any")),
    allow_scalar=False,
    doc="IK branch: the sign each joint's value must have, e.g. {elbow_joint: positive}",
)

#: what a `hold` way-point decides itself: it stays at the previous pose for its duration
HOLD_EXCLUDES = (
    "joints",
    "pose",
    "seed",
    "branch",
    "duration",
    "at",
    "velocity",
    "acceleration",
    "space",
    "orientation",
    "scheme",
    "blend",
)

WAYPOINT = Record(
    {
        "name": Text(doc="way-point name used in reports"),
        "joints": JOINTS,
        "pose": POSE,
        "seed": PerJoint(JOINT_POSITION, allow_scalar=False, doc="IK start for this pose"),
        "branch": BRANCH,
        "duration": Number(("time",), exclusive_minimum=0, doc="segment duration, s"),
        "at": Number(("time",), minimum=0, doc="absolute arrival time, s from the start"),
        "hold": Number(
            ("time",),
            exclusive_minimum=0,
            doc="keep the tool still relative to the station for this long, s (on a moving "
            "station it tracks the part)",
        ),
        "velocity": PerJoint(JOINT_VELOCITY, doc="velocity when passing this way-point"),
        "acceleration": PerJoint(JOINT_ACCELERATION, doc="acceleration here (quintic)"),
        **SEGMENT_OPTIONS,
    },
    exclusive=(
        ("duration", "at"),
        ("joints", "pose"),
        *(("hold", k) for k in HOLD_EXCLUDES),
    ),
    one_of=(("joints", "pose", "hold"),),  # and 'duration' or 'at' unless time-optimal (parse)
    doc="a way-point; the segment options apply to the segment that ends here",
)

TASK = Record(
    {
        "robot": Text(doc="URDF path, relative to the task file", path=True),
        "base": Text(doc="base link of the chain (default: the URDF root)"),
        "tool": Record(
            {"link": Text(doc="tool link"), "offset": POSE},
            doc="tool link (default: the deepest leaf) and the TCP as an offset from it",
        ),
        "station": STATION,
        "ik": Record(
            {
                "position_tolerance": Number(("length",), exclusive_minimum=0, doc="m"),
                "orientation_tolerance": Number(("angle",), exclusive_minimum=0, doc="rad"),
                "restarts": Number(minimum=0, doc="random starts per way-point"),
                "seed": Number(minimum=0, doc="seed of the random starts"),
                "singularity_threshold": Number(
                    exclusive_minimum=0,
                    doc="least smallest singular value of the reach-scaled Jacobian along "
                    "Cartesian segments (dimensionless)",
                ),
            },
            doc="inverse kinematics of pose way-points and Cartesian segments",
        ),
        "auto": Record(
            {
                "distance": Number(("length",), minimum=0, doc="m; default 0.2"),
                "angle": Number(("angle",), minimum=0, doc="rad; default 45deg"),
            },
            doc="space: auto moves in Cartesian space when the TCP travels at most this far "
            "and turns at most this much, in joint space otherwise",
        ),
        "controller": Record(
            {"rate": Number(("frequency",), exclusive_minimum=0, doc="set-points per second")}
        ),
        "gravity": ListOf(
            Number(("linear_acceleration",)), 3, 3, doc="gravity in the base frame, m/s²"
        ),
        "payload": PAYLOAD,
        "retime": Switch(doc="default for every segment: stretch time until limits hold"),
        "limits": Record(
            {
                "file": Text(
                    doc="a ros2_control / MoveIt joint_limits.yaml, relative to the task file; "
                    "over the URDF's and the one next to it",
                    path=True,
                ),
                "lower": PerJoint(JOINT_POSITION, doc="joint lower position limit"),
                "upper": PerJoint(JOINT_POSITION, doc="joint upper position limit"),
                "velocity": PerJoint(
                    Number(("angular_velocity", "linear_velocity"), exclusive_minimum=0),
                    doc="joint velocity limit, rad/s or m/s (velocity_scale applies on top)",
                ),
                "effort": PerJoint(
                    Number(exclusive_minimum=0),
                    doc="joint effort limit, N·m or N (effort_scale applies on top)",
                ),
                "acceleration": PerJoint(POSITIVE_ACCELERATION, doc="joint acceleration limit"),
                "jerk": PerJoint(
                    Number(("angular_jerk", "linear_jerk"), exclusive_minimum=0),
                    doc="joint jerk limit, rad/s³ or m/s³",
                ),
                "velocity_scale": Number(
                    exclusive_minimum=0, maximum=1, doc="fraction of the velocity limit"
                ),
                "effort_scale": Number(
                    exclusive_minimum=0,
                    maximum=1,
                    doc="fraction of the effort (torque) limit: a derating",
                ),
            }
        ),
        "defaults": Record(SEGMENT_OPTIONS, doc="segment options for every way-point"),
        "start": Record(
            {
                "joints": JOINTS,
                "pose": POSE,
                "seed": PerJoint(JOINT_POSITION, allow_scalar=False, doc="IK start for the pose"),
                "branch": BRANCH,
            },
            exclusive=(("joints", "pose"),),
            one_of=(("joints", "pose"),),
            doc="start configuration: joints, or a TCP pose in the station frame (the IK "
            "solution closest to 'seed', default all zeros)",
        ),
        "waypoints": ListOf(WAYPOINT, min_items=1),
    },
    required=("start", "waypoints"),
    doc="trajc task file",
)


@dataclass(frozen=True, slots=True)
class Pose:
    """A rigid transform (4, 4) as written (m, rad). constraint: "full"; "axis" (only the
    direction of the TCP's z axis, the matrix's third column, is prescribed); "position"
    (orientation free)."""

    matrix: np.ndarray
    span: Span
    constraint: Constraint = Constraint.FULL


@dataclass(frozen=True, slots=True)
class IkSettings:
    """The `ik:` options, read by trajc.ik: tolerances in m and rad; restarts: random starts
    per way-point; seed of their draws; the least σ_min along Cartesian segments. The last
    three are the solver's own (not in the task language)."""

    position_tolerance: float = 1e-9
    orientation_tolerance: float = 1e-9
    restarts: int = 24
    seed: int = 0
    singularity_threshold: float = 1e-2
    iterations: int = 200
    damping: float = 1e-3  # initial LM damping of random starts, relative to trace(J·Jᵀ)
    near_damping: float = 1e-6  # ... of starts close to the answer (tracking): Gauss–Newton


@dataclass(frozen=True, slots=True)
class Waypoint:
    """A way-point as written, with the options of the segment that ends at it (defaults
    applied). joints, velocity, acceleration, blend: PerJoint nodes, or None."""

    name: str
    span: Span
    joints: Node | None
    pose: Pose | None
    seed: Node | None
    branch: Node | None
    duration: Node | None
    at: Node | None
    space: Space
    space_span: Span
    orientation: Orientation
    scheme: Scheme
    scheme_span: Span
    velocity: Node | None
    acceleration: Node | None
    blend_acceleration: Node | None
    blend_angular: Node | None
    retime: bool
    space_auto: str = ""  # with `space: auto`, why `space` was chosen
    hold: bool = False  # the tool stays at the previous pose (station frame); space cartesian


@dataclass(frozen=True, slots=True)
class Payload:
    """kg; com (3,) m and inertia (ixx, iyy, izz, ixy, ixz, iyz) kg·m², tool link frame."""

    mass: float
    com: tuple[float, ...]  # (3,)
    inertia: tuple[float, ...]  # (6,)


@dataclass(frozen=True, slots=True)
class Task:
    """A validated task. robot: the URDF path (resolved against the task's folder)."""

    path: Path
    robot: Path | None
    robot_span: Span
    base: Node | None
    tool_link: Node | None
    rate: float
    acceleration_limit: Node | None
    jerk_limit: Node | None
    limit_overrides: dict[str, Node]  # limits.{lower, upper, velocity, effort}: PerJoint nodes
    limits_file: Node | None  # limits.file: the path, resolved against the task's folder
    velocity_scale: float
    effort_scale: float
    gravity: tuple[float, float, float] | None
    payload: Payload | None
    station: Station  # the station frame in the base frame, fixed or moving (trajc.station)
    station_span: Span
    tool_offset: np.ndarray  # (4, 4) the TCP in the tool link frame
    ik: IkSettings
    auto_distance: float
    auto_angle: float
    start: Node | None  # joints
    start_pose: Pose | None
    start_seed: Node | None
    start_branch: Node | None
    waypoints: tuple[Waypoint, ...]


def schema() -> dict[str, Any]:
    """The JSON Schema (draft 2020-12) of the task language, from the grammar itself."""
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": "trajc task",
        **TASK.schema(),
    }


def parse(text: str, path: Path) -> Task:
    """Parse and validate a task file's text."""
    file = str(path)
    doc = TASK.load(compose(text, file), file).value
    defaults = doc["defaults"].value if "defaults" in doc else {}
    task_retime = doc["retime"].value if "retime" in doc else False
    waypoints = tuple(
        _waypoint(i, node, defaults, task_retime) for i, node in enumerate(doc["waypoints"].value)
    )
    _check_names(waypoints)
    robot = doc.get("robot")
    limits = doc["limits"].value if "limits" in doc else {}
    rate = doc["controller"].value.get("rate") if "controller" in doc else None
    scale = limits.get("velocity_scale")
    _seed_needs_pose(doc["start"].value)
    task = Task(
        path=path,
        robot=(path.parent / robot.value) if robot else None,
        robot_span=robot.span if robot else Span(file, 1, 1),
        base=doc.get("base"),
        tool_link=doc["tool"].value["link"] if "tool" in doc else None,
        rate=rate.value.value if rate else DEFAULT_RATE_HZ,
        acceleration_limit=limits.get("acceleration"),
        jerk_limit=limits.get("jerk"),
        limit_overrides={
            k: limits[k] for k in ("lower", "upper", "velocity", "effort") if k in limits
        },
        limits_file=(
            Node(path.parent / limits["file"].value, limits["file"].span)
            if "file" in limits
            else None
        ),
        velocity_scale=scale.value.value if scale else 1.0,
        effort_scale=limits["effort_scale"].value.value if "effort_scale" in limits else 1.0,
        gravity=tuple(n.value.value for n in doc["gravity"].value) if "gravity" in doc else None,
        payload=_payload(doc["payload"].value) if "payload" in doc else None,
        station=_station(doc["station"], path) if "station" in doc else Fixed(np.eye(4)),
        station_span=doc["station"].span if "station" in doc else Span(file, 1, 1),
        tool_offset=_tool_offset(doc),
        ik=_ik(doc["ik"].value) if "ik" in doc else IkSettings(),
        auto_distance=_get(doc, "auto", "distance", AUTO_DISTANCE_M),
        auto_angle=_get(doc, "auto", "angle", AUTO_ANGLE_RAD),
        start=doc["start"].value.get("joints"),
        start_pose=_pose(doc["start"].value["pose"]) if "pose" in doc["start"].value else None,
        start_seed=doc["start"].value.get("seed"),
        start_branch=doc["start"].value.get("branch"),
        waypoints=waypoints,
    )
    check_setpoints(task)
    return task


def check_setpoints(task: Task) -> None:
    """The program's set-points at the task's rate stay within MAX_SETPOINTS: the first
    way-point whose written time crosses it is named (time-optimal segments without a
    `duration` count 0 s here; their computed time is checked when it is known)."""
    t = 0.0
    for wp in task.waypoints:
        written = wp.at or wp.duration  # a `hold` way-point keeps its time in `duration`
        if written is None:
            continue
        t = written.value.value if wp.at is not None else t + written.value.value
        count = t * task.rate
        if not count <= MAX_SETPOINTS:
            raise TaskError(
                written.span,
                f"way-point '{wp.name}' at t={t:.6g} s needs {count:.4g} set-points at "
                f"{task.rate:g} Hz, more than the ceiling of {MAX_SETPOINTS:,}",
                "shorten the program, lower the rate, or split the task",
            )


def with_overrides(
    task: Task, robot: Path | None = None, rate: float | None = None, retime: bool = False
) -> Task:
    """Apply command-line overrides (`--robot`, `--rate`, `--retime`): the one place they are
    merged."""
    if retime:
        task = replace(task, waypoints=tuple(replace(w, retime=True) for w in task.waypoints))
    if robot is not None:
        task = replace(task, robot=robot, robot_span=Span(str(robot)))
    if rate is not None:
        if not rate > 0:
            raise TaskError(Span("--rate"), f"rate must be > 0 Hz, got {rate}")
        task = replace(task, rate=float(rate))
        check_setpoints(task)
    return task


def _get(doc: dict[str, Node], record: str, key: str, default: float) -> float:
    fields = doc[record].value if record in doc else {}
    return fields[key].value.value if key in fields else default


def _seed_needs_pose(fields: dict[str, Node]) -> None:
    for key in ("seed", "branch"):
        if key in fields and "pose" not in fields:
            raise TaskError(
                fields[key].span, f"'{key}' chooses among IK solutions and needs a 'pose'"
            )


def _tool_offset(doc: dict[str, Node]) -> np.ndarray:
    tool = doc["tool"].value if "tool" in doc else {}
    if "offset" not in tool:
        return np.eye(4)
    offset = _pose(tool["offset"])
    if offset.constraint is not Constraint.FULL:
        raise TaskError(offset.span, "a tool offset needs an orientation", "give 'rpy: [0, 0, 0]'")
    return offset.matrix


def _ik(fields: dict[str, Node]) -> IkSettings:
    out = IkSettings()
    for key in ("position_tolerance", "orientation_tolerance", "singularity_threshold"):
        if key in fields:
            out = replace(out, **{key: fields[key].value.value})
    for key in ("restarts", "seed"):
        if key in fields:
            value = fields[key].value.value
            if value != int(value):
                raise TaskError(fields[key].span, f"'{key}' must be a whole number")
            out = replace(out, **{key: int(value)})
    return out


def _pose(node: Node) -> Pose:
    """A POSE node → Pose, every orientation form normalised to a rotation matrix."""
    f = node.value
    xyz = np.array([n.value.value for n in f["xyz"].value])
    if "rpy" in f:
        rotation = rotations.rpy_matrix(np.array([n.value.value for n in f["rpy"].value]))
    elif "quaternion" in f:
        q = np.array([f["quaternion"].value[k].value.value for k in "wxyz"])
        if not np.linalg.norm(q) > 1e-9:
            raise TaskError(f["quaternion"].span, "the quaternion has zero length")
        rotation = rotations.quaternion_matrix(q)
    elif "axis_angle" in f:
        aa = f["axis_angle"].value
        axis = np.array([n.value.value for n in aa["axis"].value])
        if not np.linalg.norm(axis) > 1e-9:
            raise TaskError(aa["axis"].span, "the rotation axis has zero length")
        rotation = rotations.axis_angle_matrix(axis, aa["angle"].value.value)
    elif "tool_axis" in f:
        axis = np.array([n.value.value for n in f["tool_axis"].value])
        if not np.linalg.norm(axis) > 1e-9:
            raise TaskError(f["tool_axis"].span, "the tool axis has zero length")
        rotation = rotations.rotation_between(np.array([0.0, 0.0, 1.0]), axis)
        return Pose(rotations.pose(rotation, xyz), node.span, constraint=Constraint.AXIS)
    else:
        return Pose(rotations.pose(np.eye(3), xyz), node.span, constraint=Constraint.POSITION)
    return Pose(rotations.pose(rotation, xyz), node.span)


def _station(node: Node, path: Path) -> Station:
    """The `station:` record → its motion. Directions are normalised; a zero direction is an
    error (a zero speed is not: it is the fixed station)."""
    f = node.value
    time = f["time"].value.value if "time" in f else 0.0
    if "profile" in f:
        return read_profile(
            path.parent / f["profile"].value, f["profile"].span, time, f["profile"].value
        )
    pose = _pose(f["pose"])
    if pose.constraint is not Constraint.FULL:
        raise TaskError(pose.span, "the station pose needs an orientation", "give 'rpy: [0, 0, 0]'")

    def direction(key: str, record: Node) -> np.ndarray:
        v = np.array([n.value.value for n in record.value[key].value])
        if not np.linalg.norm(v) > 1e-9:
            raise TaskError(record.value[key].span, f"the {key} has zero length")
        return v / np.linalg.norm(v)

    if "conveyor" in f:
        belt = f["conveyor"]
        speed = belt.value["speed"].value.value
        return Conveyor(pose.matrix, time, direction("direction", belt) * speed)
    if "turntable" in f:
        table = f["turntable"]
        centre = (
            np.array([n.value.value for n in table.value["centre"].value])
            if "centre" in table.value
            else pose.matrix[:3, 3].copy()
        )
        rate = table.value["rate"].value.value
        return Turntable(pose.matrix, time, direction("axis", table), centre, rate)
    return Fixed(pose.matrix)


def _payload(fields: dict[str, Node]) -> Payload:
    com = tuple(n.value.value for n in fields["com"].value) if "com" in fields else (0.0,) * 3
    written = fields["inertia"].value if "inertia" in fields else {}
    keys = ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")
    inertia = tuple(written[k].value.value if k in written else 0.0 for k in keys)
    return Payload(fields["mass"].value.value, com, inertia)


def _waypoint(index: int, node: Node, defaults: dict[str, Node], task_retime: bool) -> Waypoint:
    fields = node.value
    _seed_needs_pose(fields)
    name = fields["name"].value if "name" in fields else f"wp{index + 1}"
    retime = fields.get("retime") or defaults.get("retime")
    if "hold" in fields:  # a Cartesian segment that stays at the previous pose
        hold = fields["hold"]
        return Waypoint(
            name=name,
            span=node.span,
            joints=None,
            pose=None,
            seed=None,
            branch=None,
            duration=hold,
            at=None,
            space=Space.CARTESIAN,
            space_span=hold.span,
            orientation=Orientation.SLERP,
            scheme=Scheme.CUBIC,
            scheme_span=hold.span,
            velocity=None,
            acceleration=None,
            blend_acceleration=None,
            blend_angular=None,
            retime=retime.value if retime else task_retime,
            hold=True,
        )

    def option(key: str) -> Node | None:
        return fields.get(key) or defaults.get(key)

    scheme = option("scheme")
    space = option("space")
    orientation = option("orientation")
    blend = option("blend")
    chosen = Scheme(scheme.value) if scheme else Scheme.SPLINE
    if not rules(chosen).timed and "at" in fields:
        raise TaskError(
            fields["at"].span,
            f"a {chosen.value} segment's time is computed; 'at' cannot be met",
            "give a 'duration' as the bound it must not exceed, or none",
        )
    if rules(chosen).timed and "duration" not in fields and "at" not in fields:
        raise TaskError(node.span, "missing 'duration' or 'at'")
    return Waypoint(
        name=name,
        span=node.span,
        joints=fields.get("joints"),
        pose=_pose(fields["pose"]) if "pose" in fields else None,
        seed=fields.get("seed"),
        branch=fields.get("branch"),
        duration=fields.get("duration"),
        at=fields.get("at"),
        space=Space(space.value) if space else Space.JOINT,
        space_span=space.span if space else node.span,
        orientation=Orientation(orientation.value) if orientation else Orientation.SLERP,
        scheme=chosen,
        scheme_span=scheme.span if scheme else node.span,
        velocity=fields.get("velocity"),
        acceleration=fields.get("acceleration"),
        blend_acceleration=blend.value["acceleration"] if blend else None,
        blend_angular=blend.value.get("angular_acceleration") if blend else None,
        retime=retime.value if retime else task_retime,
    )


def _check_names(waypoints: tuple[Waypoint, ...]) -> None:
    seen: dict[str, Span] = {"start": Span("")}
    for wp in waypoints:
        if wp.name in seen:
            raise TaskError(wp.span, f"way-point name {wp.name!r} is used twice")
        seen[wp.name] = wp.span
