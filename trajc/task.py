"""The task language: `parse` through its grammar (`task_grammar`, also the JSON Schema).

`parse(text, path) -> Task` validates everything that can be checked without the robot;
per-joint values stay as written (`Node`s with spans) until `plan.resolve` knows the joints.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from trajc import rotations
from trajc.cell import CollisionSettings, Obstacle, RoadmapSettings
from trajc.errors import Span, TaskError
from trajc.geometry import Box, Cylinder, MeshFile, Placed, Sphere
from trajc.grammar import Node, compose
from trajc.modes import Constraint, Orientation, Space
from trajc.sampling import MAX_SETPOINTS
from trajc.schemes import Scheme, rules
from trajc.station import Conveyor, Fixed, Station, Turntable, read_profile
from trajc.task_grammar import AUTO_ANGLE_RAD, AUTO_DISTANCE_M, DEFAULT_RATE_HZ, TASK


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
    avoid: str = ""  # "graph" | "potential": generate vias (trajc.avoidance)
    avoid_span: Span | None = None
    # `stop:` as written (None: not given); the run ends here when on (trajc.runs.stops_at)
    stop: Node | None = None
    stop_why: str = ""  # set where trajc decides to stop here (a reversal, trajc.stops)
    blend_radius: Node | None = None  # `blend: {radius}`: m, at this way-point's blend
    blend_max: Node | None = None  # `blend: {max_acceleration}`: m/s²


@dataclass(frozen=True, slots=True)
class Payload:
    """kg; com (3,) m and inertia (ixx, iyy, izz, ixy, ixz, iyz) kg·m², tool link frame."""

    mass: float
    com: tuple[float, ...]  # (3,)
    inertia: tuple[float, ...]  # (6,)
    shape: Placed | None = None  # its solid, in the tool link frame (collision checking)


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
    obstacles: tuple[Obstacle, ...] = ()
    collision: CollisionSettings | None = None  # None: no collision check (no obstacles either)
    roadmap: RoadmapSettings = field(default_factory=RoadmapSettings)  # `avoid: graph`
    off_chain: Node | None = None  # values of joints off the chain: a MapOf node, SI Quantities
    # `robot: package://pkg/path.urdf` as written, and the task's folder: found where meshes
    # are (the session's package paths, ROS_PACKAGE_PATH, a folder of that name above the
    # task's folder); `robot` None until then
    robot_package: tuple[str, Path] | None = None


def schema() -> dict[str, Any]:
    """The JSON Schema (draft 2020-12) of the task language, from the grammar itself."""
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": "trajc task",
        **TASK.schema(),
    }


def parse(text: str, path: Path, base: Path | None = None) -> Task:
    """Parse and validate a task's text. path: what messages call it (a file, "<stdin>");
    base: the folder its relative paths resolve against [default: path's folder]."""
    file = str(path)
    folder = path.parent if base is None else base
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
        robot=(folder / robot.value) if robot and not _is_package(robot.value) else None,
        robot_package=(robot.value, folder) if robot and _is_package(robot.value) else None,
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
            Node(folder / limits["file"].value, limits["file"].span) if "file" in limits else None
        ),
        velocity_scale=scale.value.value if scale else 1.0,
        effort_scale=limits["effort_scale"].value.value if "effort_scale" in limits else 1.0,
        gravity=tuple(n.value.value for n in doc["gravity"].value) if "gravity" in doc else None,
        payload=_payload(doc["payload"].value) if "payload" in doc else None,
        station=_station(doc["station"], folder) if "station" in doc else Fixed(np.eye(4)),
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
        obstacles=_obstacles(doc["obstacles"].value, path) if "obstacles" in doc else (),
        collision=_collision(doc),
        roadmap=_roadmap(doc["roadmap"].value) if "roadmap" in doc else RoadmapSettings(),
        off_chain=doc.get("off_chain"),
    )
    check_setpoints(task)
    return task


def _obstacles(nodes: list[Node], path: Path) -> tuple[Obstacle, ...]:
    out: list[Obstacle] = []
    for node in nodes:
        f = node.value
        name = f["name"].value
        if any(o.name == name for o in out):
            raise TaskError(f["name"].span, f"obstacle name {name!r} is used twice")
        pose = _pose(f["pose"])  # FRAME_POSE: always a full rotation
        frame = f["frame"].value if "frame" in f else "station"
        attached = "attached" in f and f["attached"].value == "station"
        if attached and frame == "base":
            raise TaskError(
                f["attached"].span, "an obstacle attached to the station is placed in its frame"
            )
        out.append(Obstacle(name, _shape(f, path), pose.matrix, frame, attached, node.span))
    return tuple(out)


def _shape(f: dict[str, Node], path: Path):
    if "box" in f:
        x, y, z = (n.value.value for n in f["box"].value["size"].value)
        return Box((x, y, z))
    if "cylinder" in f:
        c = f["cylinder"].value
        return Cylinder(c["radius"].value.value, c["length"].value.value)
    if "sphere" in f:
        return Sphere(f["sphere"].value["radius"].value.value)
    return MeshFile(path.parent / f["mesh"].value)


def _roadmap(f: dict[str, Node]) -> RoadmapSettings:
    for key in ("nodes", "neighbours", "seed"):
        if key in f and f[key].value.value != int(f[key].value.value):
            raise TaskError(f[key].span, f"'{key}' must be a whole number")
    d = RoadmapSettings()
    return RoadmapSettings(
        nodes=int(f["nodes"].value.value) if "nodes" in f else d.nodes,
        neighbours=int(f["neighbours"].value.value) if "neighbours" in f else d.neighbours,
        seed=int(f["seed"].value.value) if "seed" in f else d.seed,
        resolution=f["resolution"].value.value if "resolution" in f else d.resolution,
    )


def _collision(doc: dict[str, Node]) -> CollisionSettings | None:
    if "collision" not in doc and "obstacles" not in doc:
        return None
    f = doc["collision"].value if "collision" in doc else {}
    seed = f["seed"].value.value if "seed" in f else 0
    if seed != int(seed):
        raise TaskError(f["seed"].span, "'seed' must be a whole number")

    def pairs(key: str) -> tuple[tuple[str, str], ...]:
        return tuple((p.value[0].value, p.value[1].value) for p in f[key].value) if key in f else ()

    return CollisionSettings(
        margin=f["margin"].value.value if "margin" in f else 0.0,
        self_check=f["self"].value if "self" in f else True,
        ignore=pairs("ignore"),
        check=pairs("check"),
        seed=int(seed),
        span=doc["collision"].span if "collision" in doc else doc["obstacles"].span,
    )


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
        task = replace(task, robot=robot, robot_span=Span(str(robot)), robot_package=None)
    if rate is not None:
        if not rate > 0:
            raise TaskError(Span("--rate"), f"rate must be > 0 Hz, got {rate}")
        task = replace(task, rate=float(rate))
        check_setpoints(task)
    return task


def _is_package(path: str) -> bool:
    return path.startswith("package://")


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
    return _pose(tool["offset"]).matrix  # FRAME_POSE: always a full rotation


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


def _station(node: Node, folder: Path) -> Station:
    """The `station:` record → its motion. Directions are normalised; a zero direction is an
    error (a zero speed is not: it is the fixed station)."""
    f = node.value
    time = f["time"].value.value if "time" in f else 0.0
    if "profile" in f:
        return read_profile(
            folder / f["profile"].value, f["profile"].span, time, f["profile"].value
        )
    pose = _pose(f["pose"])  # FRAME_POSE: always a full rotation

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
    shape = None
    if "shape" in fields:
        f = fields["shape"].value
        pose = np.eye(4)
        pose[:3, 3] = [n.value.value for n in f["pose"].value["xyz"].value]
        if "rpy" in f["pose"].value:
            rpy = np.array([n.value.value for n in f["pose"].value["rpy"].value])
            pose[:3, :3] = rotations.rpy_matrix(rpy)
        shape = Placed(_shape(f, Path(".")), pose)
    return Payload(fields["mass"].value.value, com, inertia, shape)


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
    blend = _blend(fields.get("blend"), defaults.get("blend"))
    chosen = Scheme(scheme.value) if scheme else Scheme.SPLINE
    if not rules(chosen).timed and "at" in fields:
        raise TaskError(
            fields["at"].span,
            f"a {chosen.value} segment's time is computed; 'at' cannot be met",
            "give a 'duration' as the bound it must not exceed, or none"
            if rules(chosen).lower is None
            else "give a 'duration' instead, or none",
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
        blend_acceleration=blend.get("acceleration"),
        blend_angular=blend.get("angular_acceleration"),
        retime=retime.value if retime else task_retime,
        avoid=fields["avoid"].value if "avoid" in fields else "",
        avoid_span=fields["avoid"].span if "avoid" in fields else None,
        stop=fields.get("stop"),
        blend_radius=blend.get("radius"),
        blend_max=blend.get("max_acceleration"),
    )


def _blend(own: Node | None, default: Node | None) -> dict[str, Node]:
    """A way-point's blend keys over those of `defaults` (a way-point that only sets a
    `radius` keeps the run's blend acceleration)."""
    return {**(default.value if default else {}), **(own.value if own else {})}


def _check_names(waypoints: tuple[Waypoint, ...]) -> None:
    seen: dict[str, Span] = {"start": Span("")}
    for wp in waypoints:
        if wp.name in seen:
            raise TaskError(wp.span, f"way-point name {wp.name!r} is used twice")
        seen[wp.name] = wp.span
