"""Unit slips: plain numbers that are most likely degrees written without their unit.

Plain numbers are SI, so `rpy: [180, 0, 0]` reads as 180 rad and compiles to a pose no one
meant. Two checks turn such a slip into bad input with the likely fix: an angle beyond a turn,
and a joint value beyond its range and a turn whose value in degrees would fit (a prismatic
joint's: beyond ten times its range, in millimetres). A unit written out
(`180deg`, or `7rad` for a joint that really turns that far) is always taken as written.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

from trajc.errors import Span, TaskError

if TYPE_CHECKING:
    from trajc.grammar import Node
    from trajc.robot import Joint, Robot

TURN_RAD = 2 * math.pi


def check_turn(value: float, span: Span, key: str = "") -> None:
    """A plain angle (rad) of more than a turn is a slip for degrees."""
    if abs(value) > TURN_RAD:
        named = f"{key}: " if key else ""
        raise TaskError(
            span, f"{named}{value:g} rad is more than a turn", f"did you mean {value:g}deg?"
        )


def check_positions(items: Sequence[Node], robot: Robot, kind: int) -> None:
    """Joint positions (kind 0; other kinds have no range to compare with), one Node of a
    `Quantity` per actuated joint in chain order: a plain value on a revolute joint beyond
    its range and beyond a turn whose value in degrees fits, or beyond a turn on a joint
    without a range, is a slip for degrees; on a prismatic joint, more than ten times its
    farthest limit where its value in millimetres fits, a slip for millimetres (PR2's torso
    at 50 for 50 mm). Other values beyond the range are left to the limit check: within a
    turn a plain value is a likely angle in radians (a mirrored arm's sign, example-robot-
    data's TIAGo Pro left arm at -1.5 on [-0.52, 4.71]), and "did you mean -1.5deg?" led
    to a pose no one meant, accepted."""
    if kind != 0:
        return
    for item, name in zip(items, robot.actuated):
        check_position(item, name, robot.joint(name))


def check_position(item: Node, name: str, joint: Joint, key: str = "") -> None:
    """One joint position (a Node of a `Quantity`) of joint `name`, by the rule of
    `check_positions`; `key` prefixes the message (`off_chain: `)."""
    if item.value.family is not None:
        return
    value, lower, upper = item.value.value, joint.limits.lower, joint.limits.upper
    if not joint.is_angular:  # a prismatic joint: millimetres, as a pose's xyz slip
        reach = max(abs(lower), abs(upper))  # ten reaches away, as a pose's: 0.2 is no slip
        if abs(value) > 10 * reach and lower <= value / 1000 <= upper:
            raise TaskError(
                item.span,
                f"{key}joint '{name}': {value:g} m is outside its range "
                f"[{lower:.4g}, {upper:.4g}] m",
                f"plain numbers are metres: did you mean {value:g}mm?",
            )
        return
    if not math.isfinite(lower) or not math.isfinite(upper):
        check_turn(value, item.span, f"{key}joint '{name}'")
    elif (
        not lower <= value <= upper
        and abs(value) > TURN_RAD  # within a turn a value in radians is likely meant so
        and lower <= math.radians(value) <= upper
    ):
        raise TaskError(
            item.span,
            f"{key}joint '{name}': {value:g} rad is outside its range "
            f"[{lower:.4g}, {upper:.4g}] rad",
            f"did you mean {value:g}deg?",
        )
