"""The task language's declarations: every key a task file may hold, its type, unit family,
range and documentation. The single source of the loader (`task.parse` loads a file through
`TASK`) and of the JSON Schema (`task.schema`)."""

from __future__ import annotations

from itertools import combinations
from typing import Any

from trajc.grammar import ListOf, MapOf, Number, PerJoint, Record, Switch, Text
from trajc.modes import Orientation, Space
from trajc.schemes import Scheme

AUTO_DISTANCE_M = 0.2  # `space: auto`: Cartesian up to this TCP travel ...
AUTO_ANGLE_RAD = 0.7853981633974483  # ... and this rotation (45°), joint space beyond
DEFAULT_RATE_HZ = 1000.0

JOINT_POSITION = Number(("angle", "length"), doc="rad or m; or e.g. '90deg', '100mm'")
JOINT_VELOCITY = Number(("angular_velocity", "linear_velocity"), doc="rad/s or m/s")
JOINT_ACCELERATION = Number(("angular_acceleration", "linear_acceleration"), doc="rad/s^2 or m/s^2")
POSITIVE_ACCELERATION = Number(
    ("angular_acceleration", "linear_acceleration"), exclusive_minimum=0, doc="rad/s^2 or m/s^2"
)

BLEND = Record(
    {
        "acceleration": PerJoint(
            POSITIVE_ACCELERATION,
            doc="blend acceleration magnitude (Cartesian segments: of the tool, m/s^2)",
        ),
        "angular_acceleration": Number(
            ("angular_acceleration",),
            exclusive_minimum=0,
            doc="Cartesian segments: the tool's angular blend acceleration, rad/s^2",
        ),
        "radius": Number(
            ("length",),
            minimum=0,
            doc="Cartesian lspb: the farthest the blend at this way-point may pass from it, m "
            "or e.g. '20mm' (Pilz blend_radius, RAPID z20); the blend is shortened, its "
            "acceleration raised, to keep it; 0 stops here",
        ),
        "max_acceleration": Number(
            ("linear_acceleration",),
            exclusive_minimum=0,
            doc="Cartesian lspb: the most a 'radius' may raise the tool's blend acceleration "
            "to, m/s^2 (default: no bound)",
        ),
    },
    doc="parabolic blends of an lspb segment; keys not given here come from 'defaults'",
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
PAYLOAD_SHAPE_KEYS = ("box", "cylinder", "sphere")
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
#: The orientation forms that fix a rotation, and a frame placed by one of them: a tool offset,
#: a station, an obstacle (the orientation a task leaves free, or fixes only about the tool
#: axis, is IK's, so it has no meaning there).
ROTATIONS = ("rpy", "quaternion", "axis_angle")
FRAME_POSE = Record(
    {key: POSE.fields[key] for key in ("xyz", *ROTATIONS)},
    required=("xyz",),
    exclusive=tuple(combinations(ROTATIONS, 2)),
    one_of=(ROTATIONS,),
    doc="a frame: position and one rotation form (rpy: [0, 0, 0] for none)",
)

DIRECTION = ListOf(Number(), 3, 3, doc="a direction in the base frame (need not be unit)")

POSITIVE_LENGTH = Number(("length",), exclusive_minimum=0, doc="m or e.g. '40mm'")
SHAPES = ("box", "cylinder", "sphere", "mesh")
SHAPE_FIELDS: dict[str, Any] = {
    "box": Record(
        {"size": ListOf(POSITIVE_LENGTH, 3, 3, doc="edge lengths along x, y, z, m")},
        required=("size",),
        doc="a box centred at its pose",
    ),
    "cylinder": Record(
        {"radius": POSITIVE_LENGTH, "length": POSITIVE_LENGTH},
        required=("radius", "length"),
        doc="a cylinder along its pose's z axis, centred at its pose",
    ),
    "sphere": Record({"radius": POSITIVE_LENGTH}, required=("radius",), doc="a ball"),
    "mesh": Text(
        path=True, doc="a mesh file (STL, OBJ, DAE, ...; metres), relative to the task file"
    ),
}
OBSTACLE = Record(
    {
        "name": Text(doc="obstacle name used in reports"),
        **SHAPE_FIELDS,
        "pose": FRAME_POSE,
        "frame": Text(
            ("station", "base"),
            doc="the pose is in the station frame (default; a moving station's at its "
            "'time') or the base frame",
        ),
        "attached": Text(
            ("station", "base"),
            doc="what the obstacle is fixed to: the cell (base, default) or the moving station",
        ),
    },
    required=("name", "pose"),
    exclusive=tuple(combinations(SHAPES, 2)),
    one_of=(SHAPES,),
    doc="a solid obstacle the robot must clear",
)
PAYLOAD_SHAPE = Record(
    {
        **{k: SHAPE_FIELDS[k] for k in PAYLOAD_SHAPE_KEYS},
        "pose": Record(
            {"xyz": POSE.fields["xyz"], "rpy": POSE.fields["rpy"]},
            required=("xyz",),
            doc="the shape's frame in the tool link frame",
        ),
    },
    required=("pose",),
    exclusive=tuple(combinations(PAYLOAD_SHAPE_KEYS, 2)),
    one_of=(PAYLOAD_SHAPE_KEYS,),
    doc="the solid the tool carries (gripper and part), checked for collisions as a link "
    "named 'payload' on the tool link",
)
LINK_PAIR = ListOf(Text(doc="link name"), 2, 2, doc="two links")
COLLISION = Record(
    {
        "margin": Number(
            ("length",), minimum=0, doc="least clearance from obstacles, m; default 0"
        ),
        "self": Switch(doc="check self-collision between the robot's links (default on)"),
        "ignore": ListOf(LINK_PAIR, doc="link pairs not checked against each other"),
        "check": ListOf(LINK_PAIR, doc="link pairs checked whatever the sampling rule says"),
        "seed": Number(minimum=0, doc="seed of the random configurations of the sampling rule"),
    },
    doc="collision checking (on when the task has obstacles or this record)",
)
STATION = Record(
    {
        "pose": FRAME_POSE,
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
    "avoid",
    "stop",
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
        "velocity": PerJoint(
            JOINT_VELOCITY,
            doc="velocity when passing this way-point (in a Cartesian run only 0: a stop point)",
        ),
        "acceleration": PerJoint(JOINT_ACCELERATION, doc="acceleration here (quintic)"),
        "avoid": Text(
            ("graph", "potential"),
            doc="generate via points from the previous way-point around the obstacles: "
            "graph (a roadmap of the free joint space, trajc.roadmap) or potential (gradient "
            "descent on attractive and repulsive potentials, trajc.potential)",
        ),
        "stop": Switch(
            doc="on: the motion stops exactly here, ending its run (RAPID fine, a Pilz blend "
            "radius of 0; 'velocity: 0' in a Cartesian run says the same); off: a Cartesian "
            "lspb reversal blends here instead of stopping"
        ),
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
        "robot": Text(
            doc="URDF path, relative to the task file, or package://pkg/path.urdf (found as "
            "package:// meshes are: --package-path, ROS_PACKAGE_PATH, a folder of that name "
            "above the task)",
            path=True,
        ),
        "base": Text(doc="base link of the chain (default: the URDF root)"),
        "tool": Record(
            {"link": Text(doc="tool link"), "offset": FRAME_POSE},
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
            Number(("linear_acceleration",)), 3, 3, doc="gravity in the base frame, m/s^2"
        ),
        "payload": Record(
            {**PAYLOAD.fields, "shape": PAYLOAD_SHAPE}, required=PAYLOAD.required, doc=PAYLOAD.doc
        ),
        "obstacles": ListOf(OBSTACLE, doc="solids in the cell, checked against the robot"),
        "collision": COLLISION,
        "off_chain": MapOf(
            JOINT_POSITION,
            doc="values of moving joints off the chain (a gripper's fingers: "
            "'{panda_finger_joint1: 40mm}'), held through the motion: the links behind them "
            "are checked for collisions there (without a value they are not checked) and "
            "their masses carried there (default: at zero); mimic joints follow their leader",
        ),
        "roadmap": Record(
            {
                "nodes": Number(minimum=1, doc="uniform samples, at most (default 600)"),
                "neighbours": Number(minimum=1, doc="edges per node to its nearest (default 12)"),
                "seed": Number(minimum=0, doc="seed of the samples (default 0)"),
                "resolution": Number(
                    ("length",),
                    exclusive_minimum=0,
                    doc="largest motion of any point between checked configurations of an "
                    "edge, m (default: the margin, at most 5 mm)",
                ),
            },
            doc="way-points with 'avoid: graph': the roadmap of the free joint space",
        ),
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
                    doc="joint jerk limit, rad/s^3 or m/s^3",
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
