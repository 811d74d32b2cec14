"""Per-joint values and way-point times in SI: the first step of `plan.resolve`.

A task keeps its per-joint values as written (`PerJoint` nodes: one number, a list in chain
order, or a map by joint name) until the robot's joints are known; these functions turn them
into (n_joints,) float64 arrays, check each value's unit family against its joint (revolute:
angles, prismatic: lengths), and turn durations and `at:` times into way-point times.

Continuous joints are unwrapped: a way-point value is moved by whole turns to the equivalent
nearest the previous way-point, so the joint takes the short way round and the output never
jumps by 2π.
"""

from __future__ import annotations

import math
from enum import IntEnum

import numpy as np

from trajc import slips
from trajc.errors import TaskError
from trajc.grammar import Node, Quantity
from trajc.robot import ACTUATED, Robot
from trajc.task import Waypoint


class Order(IntEnum):
    """Which derivative a per-joint value is: its unit family follows from it."""

    POSITION = 0
    VELOCITY = 1
    ACCELERATION = 2
    JERK = 3


_FAMILY = {  # unit family of a joint value by (angular?, derivative order)
    True: ("angle", "angular_velocity", "angular_acceleration", "angular_jerk"),
    False: ("length", "linear_velocity", "linear_acceleration", "linear_jerk"),
}


def per_joint(node: Node, robot: Robot, order: Order, partial: bool = False) -> np.ndarray:
    """A PerJoint node → (n_joints,) SI array of derivative `order`, chain order. `partial`:
    a map may leave joints out (overrides); they are NaN."""
    names, value = robot.actuated, node.value
    if isinstance(value, Node):
        items = [value] * len(names)
    elif isinstance(value, list):
        if len(value) != len(names):
            raise TaskError(
                node.span,
                f"expected {len(names)} values (one per joint: {', '.join(names)}), "
                f"got {len(value)}",
            )
        items = value
    else:
        unknown = [k for k in value if k not in names]
        if unknown:
            raise TaskError(
                value[unknown[0]].span,
                f"unknown joint {unknown[0]!r}",
                "joints: " + ", ".join(names),
            )
        missing = [n for n in names if n not in value]
        if missing and not partial:
            raise TaskError(node.span, f"no value for joint(s) {', '.join(missing)}")
        if missing:
            out = np.full(len(names), np.nan)
            for n in (n for n in names if n in value):
                out[names.index(n)] = _si(value[n], robot, n, order)
            return out
        items = [value[n] for n in names]
    slips.check_positions(items, robot, order)
    return np.array([_si(item, robot, names[i], order) for i, item in enumerate(items)])


def or_fill(node: Node | None, robot: Robot, order: Order, fill: float) -> np.ndarray:
    """`per_joint` of a node that may be absent: `fill` for every joint then."""
    if node is None:
        return np.full(robot.n_joints, fill)
    return per_joint(node, robot, order)


def _si(item: Node, robot: Robot, joint: str, order: Order) -> float:
    q: Quantity = item.value
    angular = robot.joint(joint).is_angular
    if q.family is not None and q.family != _FAMILY[angular][order]:
        raise _misfit(item, joint, angular, q.family, _FAMILY[angular][order])
    return q.value


def unwrapped(q: np.ndarray, previous: np.ndarray, robot: Robot) -> np.ndarray:
    """q with each continuous joint moved by whole turns to the value nearest `previous`."""
    q = np.array(q, dtype=np.float64)
    for j, name in enumerate(robot.actuated):
        if robot.joint(name).kind == "continuous":
            q[j] -= np.round((q[j] - previous[j]) / (2 * math.pi)) * 2 * math.pi
    return q


def waypoint_times(
    wps: tuple[Waypoint, ...], computed: dict[int, float] | None = None
) -> np.ndarray:
    """Way-point times (n+1,) s, the start at 0: `computed` durations by segment
    (time-optimal), else as written; a time-optimal segment not computed yet counts 1 s (only
    Cartesian runs, whose own durations are written, use the times before then)."""
    computed = computed or {}
    times = [0.0]
    for i, wp in enumerate(wps):
        if i in computed:
            t = times[-1] + computed[i]
        elif wp.at is not None:
            t = wp.at.value.value
            if t <= times[-1]:
                raise TaskError(
                    wp.at.span,
                    f"way-point '{wp.name}' at {t} s is not after the previous one ({times[-1]} s)",
                    "times must increase",
                )
        elif wp.duration is not None:
            t = times[-1] + wp.duration.value.value
        else:
            t = times[-1] + 1.0
        times.append(t)
    return np.array(times)


def off_chain_values(node: Node | None, robot: Robot) -> dict[str, float]:
    """The task's `off_chain:` map → the value, SI, of every moving joint off the chain that
    it fixes: the joints it names (each moving, off the chain, no mimic, within its limits,
    of its unit family) and the mimic joints that follow one of them (multiplier · leader +
    offset). {} without the map."""
    if node is None:
        return {}
    on_chain = set(robot.chain)
    joints = robot.urdf.joints
    free = [n for n, j in joints.items() if n not in on_chain and _holdable(j)]
    hint = "joints off the chain: " + (", ".join(free) or "none")
    out: dict[str, float] = {}
    for name, item in node.value.items():
        if name not in joints:
            raise TaskError(item.span, f"off_chain: unknown joint {name!r}", hint)
        joint = joints[name]
        if name in on_chain:
            raise TaskError(
                item.span, f"off_chain: joint {name!r} is on the chain: the motion moves it", hint
            )
        if joint.kind not in ACTUATED:
            raise TaskError(
                item.span,
                f"off_chain: joint {name!r} is {joint.kind}: only revolute, continuous and "
                "prismatic joints take a value",
                hint,
            )
        if joint.mimic is not None:
            raise TaskError(
                item.span,
                f"off_chain: joint {name!r} follows {joint.mimic.leader!r}",
                f"give {joint.mimic.leader!r} instead",
            )
        q: Quantity = item.value
        family = _FAMILY[joint.is_angular][Order.POSITION]
        if q.family is not None and q.family != family:
            raise _misfit(item, name, joint.is_angular, q.family, family)
        slips.check_position(item, name, joint, "off_chain: ")  # a plain 90 meant 90deg
        lower, upper = joint.limits.lower, joint.limits.upper
        if not lower <= q.value <= upper:
            raise TaskError(
                item.span,
                f"off_chain: {name} = {q.value:g} is outside its limits [{lower:g}, {upper:g}]",
            )
        out[name] = q.value
    for name, joint in joints.items():
        if joint.mimic is not None and joint.mimic.leader in out and name not in on_chain:
            out[name] = joint.mimic.multiplier * out[joint.mimic.leader] + joint.mimic.offset
    from trajc.robot_body import unplaced_joints  # the tree's own rule, as the body places

    for name, item in node.value.items():
        # a value that places nothing would be taken and ignored: its links hang behind a
        # joint that moves and has none (TIAGo's wheel with the torso not held)
        missing = unplaced_joints(robot, (joints[name].child,), out)
        if missing:
            these = ", ".join(repr(m) for m in missing)
            verb = "moves and has" if len(missing) == 1 else "move and have"
            raise TaskError(
                item.span,
                f"off_chain: joint {name!r} places nothing: its links hang behind {these}, "
                f"which {verb} no value",
                f"give {missing[0]!r} a value too, or leave {name!r} out",
            )
    return out


def _holdable(joint) -> bool:
    """A joint `off_chain:` can hold: one of one moving coordinate, no mimic."""
    return joint.kind in ACTUATED and joint.mimic is None


def _misfit(item: Node, joint: str, angular: bool, given: str, family: str) -> TaskError:
    """A value of the wrong unit family for its joint (a length for a revolute joint)."""
    what = "revolute" if angular else "prismatic"
    return TaskError(
        item.span, f"joint '{joint}' is {what}; {_a(given)} does not fit it", f"give {_a(family)}"
    )


def _a(family: str) -> str:
    """A unit family's name with its indefinite article: 'a length', 'an angular velocity'."""
    noun = family.replace("_", " ")
    return f"{'an' if noun[0] in 'aeiou' else 'a'} {noun}"
