"""ROS 2 messages as YAML: a `trajectory_msgs/msg/JointTrajectory`, or the goal of a
`control_msgs/action/FollowJointTrajectory`, in the form `ros2 topic pub` and `ros2 action
send_goal` read (a mapping of the message's fields).

Points are either every controller set-point (k / rate) or the curve's knots: every break of
its pieces, way-points included, with exact positions, velocities and accelerations there, for
a joint_trajectory_controller to interpolate (a quintic spline when all three are given).

Times are `{sec, nanosec}` computed in integers: k / rate with the rate taken as the decimal it
prints as (`repr`, the shortest that reads back: what the task wrote), a knot's time as its
exact binary value; each rounded to the nearest nanosecond, ties to even.
"""

from __future__ import annotations

import json
import re
from collections.abc import Iterable, Iterator, Sequence
from fractions import Fraction

import numpy as np
import orjson

from trajc.piecewise import Piecewise

NS_PER_S = 10**9


def setpoint_nanoseconds(k: Iterable[int], rate: float) -> Iterator[int]:
    """k / rate in nanoseconds, exact then rounded half to even (integers, no float)."""
    p, q = Fraction(repr(float(rate))).as_integer_ratio()  # rate = p / q Hz
    for i in k:
        yield _round_div(int(i) * NS_PER_S * q, p)


def time_nanoseconds(t: float) -> int:
    """A time in s (its exact float64 value) to the nearest nanosecond, ties to even."""
    p, q = Fraction(float(t)).as_integer_ratio()
    return _round_div(p * NS_PER_S, q)


def _round_div(num: int, den: int) -> int:
    quotient, rest = divmod(num, den)
    twice = 2 * rest
    if twice > den or (twice == den and quotient % 2 == 1):
        quotient += 1
    return quotient


def duration(ns: int) -> str:
    """A `builtin_interfaces/msg/Duration` in flow style (sec: int32, nanosec: uint32)."""
    sec, nanosec = divmod(ns, NS_PER_S)
    if not -(2**31) <= sec < 2**31:
        raise ValueError(f"{ns} ns does not fit a ROS 2 Duration")
    return f"{{sec: {sec}, nanosec: {nanosec}}}"


_BARE_EXPONENT = re.compile(rb"(?<![\d.])(-?\d+)e")
_UNSIGNED_EXPONENT = re.compile(rb"e(\d)")


def float_lists(block: np.ndarray) -> list[bytes]:
    """Each row of a (rows, columns) float64 block as a flow sequence `[a, b]` whose numbers
    are the shortest round-trip decimals, spelled so that YAML 1.1 (PyYAML, which ros2 uses)
    reads them as floats: a mantissa with a point and a signed exponent (1.0e-07, not 1e-7);
    −0.0 is written 0.0."""
    if not np.all(np.isfinite(block)):
        raise ValueError("set-points must be finite")
    if block.shape[1] == 0:
        return [b"[]"] * block.shape[0]
    text = orjson.dumps(np.ascontiguousarray(block + 0.0), option=orjson.OPT_SERIALIZE_NUMPY)
    text = _UNSIGNED_EXPONENT.sub(rb"e+\1", _BARE_EXPONENT.sub(rb"\1.0e", text))
    return [b"[" + row.replace(b",", b", ") + b"]" for row in text[2:-2].split(b"],[")]


def trajectory_head(joints: Sequence[str], indent: str = "") -> bytes:
    """The JointTrajectory's header (stamp 0: start on receipt) and joint names."""
    names = ", ".join(json.dumps(j) for j in joints)
    return (
        f"{indent}header:\n"
        f"{indent}  stamp: {{sec: 0, nanosec: 0}}\n"
        f"{indent}  frame_id: ''\n"
        f"{indent}joint_names: [{names}]\n"
        f"{indent}points:\n"
    ).encode()


def points(
    nanoseconds: Sequence[int],
    position: np.ndarray,
    velocity: np.ndarray,
    acceleration: np.ndarray,
    effort: np.ndarray | None,
    indent: str = "",
) -> bytes:
    """JointTrajectoryPoints, one per row (values (rows, n_joints) rad or m and per s, s²;
    effort N·m or N, or empty)."""
    columns = [float_lists(a) for a in (position, velocity, acceleration)]
    efforts = float_lists(effort) if effort is not None else [b"[]"] * len(nanoseconds)
    pad = indent.encode()
    out = []
    for ns, p, v, a, e in zip(nanoseconds, *columns, efforts):
        out.append(
            b"%s- positions: %s\n%s  velocities: %s\n%s  accelerations: %s\n"
            b"%s  effort: %s\n%s  time_from_start: %s\n"
            % (pad, p, pad, v, pad, a, pad, e, pad, duration(ns).encode())
        )
    return b"".join(out)


def goal_tail(
    joints: Sequence[str],
    tolerance: tuple[float, float, float] | None,
    time_tolerance: float | None,
) -> bytes:
    """The FollowJointTrajectory goal's fields after `trajectory`: goal_tolerance per joint
    (position, velocity, acceleration; 0 = the controller's default) and goal_time_tolerance
    (s), each only when given (omitted fields keep the message's defaults)."""
    out = ""
    if tolerance is not None:
        out += "goal_tolerance:\n"
        p, v, a = (_plain(x) for x in tolerance)
        for j in joints:
            out += f"- {{name: {json.dumps(j)}, position: {p}, velocity: {v}, acceleration: {a}}}\n"
    if time_tolerance is not None:
        out += f"goal_time_tolerance: {duration(time_nanoseconds(time_tolerance))}\n"
    return out.encode()


def _plain(x: float) -> str:
    return float_lists(np.array([[x]]))[0][1:-1].decode()


#: a knot where the curve's velocity or acceleration jumps (an LSPB blend's start, a cubic
#: via) is written twice: the left piece's end this long before it, then the right piece's
#: start, so that the controller's quintic between the two is 1 µs long and every other
#: quintic meets the values of the one piece it spans
TWIN_NS = 1000
JUMP_TOLERANCE = 1e-9  # relative: below it a derivative is taken as continuous


def knots(curve: Piecewise) -> tuple[np.ndarray, list[int]]:
    """The points of `--ros2-points knots`: times (s) to sample the curve at and their
    nanoseconds, strictly increasing. Every break (way-points included) is one, breaks less
    than a nanosecond apart (a zero-length piece) once; where the velocity or acceleration
    jumps, a twin TWIN_NS before carries the left piece's values."""
    breaks = np.asarray(curve.breaks, dtype=np.float64)
    jumps = np.zeros(len(breaks), dtype=bool)
    for order in (1, 2):
        left = curve.at_ends(order)  # (m, n) at breaks[1:], by each piece's own polynomial
        right = curve.sample(breaks[1:-1], order)
        scale = np.maximum(1.0, np.abs(right))
        jumps[1:-1] |= np.any(np.abs(left[:-1] - right) > JUMP_TOLERANCE * scale, axis=1)
    times: list[float] = []
    nanoseconds: list[int] = []
    for t, jump in zip(breaks, jumps):
        ns = time_nanoseconds(t)
        if nanoseconds and ns <= nanoseconds[-1]:
            continue
        if jump and (not nanoseconds or ns - TWIN_NS > nanoseconds[-1] + TWIN_NS):
            times.append(float(t) - TWIN_NS / NS_PER_S)
            nanoseconds.append(ns - TWIN_NS)
        times.append(float(t))
        nanoseconds.append(ns)
    return np.array(times), nanoseconds
