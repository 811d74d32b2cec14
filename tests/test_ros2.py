"""`--format ros2`: the YAML is a JointTrajectory (or a FollowJointTrajectory goal) that the
rosbags message types take field by field, serialise to CDR and read back; times are exact to
the nanosecond; knots carry the curve's exact values."""

from __future__ import annotations

from decimal import ROUND_HALF_EVEN, Decimal, localcontext

import numpy as np
import pytest
import yaml
from conftest import EXAMPLES
from numpy.polynomial import polynomial as P
from typer.testing import CliRunner

import trajc
from trajc import ros2
from trajc.cli import app

rosbags = pytest.importorskip("rosbags.typesys")

# control_msgs (Humble, 4.x) is not in rosbags' stores: its definitions, as control_msgs has
# them (the goal's multi-DOF and per-component fields are left out: they stay at their
# defaults, which is what `ros2 action send_goal` does with fields a YAML omits)
JOINT_TOLERANCE = "string name\nfloat64 position\nfloat64 velocity\nfloat64 acceleration\n"
GOAL = (
    "trajectory_msgs/JointTrajectory trajectory\n"
    "control_msgs/JointTolerance[] path_tolerance\n"
    "control_msgs/JointTolerance[] goal_tolerance\n"
    "builtin_interfaces/Duration goal_time_tolerance\n"
)
TRAJECTORY = "trajectory_msgs/msg/JointTrajectory"
GOAL_TYPE = "control_msgs/action/FollowJointTrajectory_Goal"


@pytest.fixture(scope="module")
def store():
    ts = rosbags.get_typestore(rosbags.Stores.ROS2_HUMBLE)
    ts.register(rosbags.get_types_from_msg(JOINT_TOLERANCE, "control_msgs/msg/JointTolerance"))
    ts.register(rosbags.get_types_from_msg(GOAL, GOAL_TYPE))
    return ts


def build(ts, typename: str, value: dict):
    """The message `value` describes, as ros2's set_message_fields fills one: unknown fields
    are an error, omitted ones keep their defaults, and every value must have its field's
    type (a float field refuses a string: YAML 1.1 reads `1e-7` as one)."""
    fields = ts.fielddefs[typename][1]
    names = [n for n, _ in fields]
    assert set(value) <= set(names), f"{typename}: unknown fields {set(value) - set(names)}"
    kwargs = {}
    for name, (kind, detail) in fields:
        v = value.get(name)
        if kind.name == "NAME":
            kwargs[name] = build(ts, detail, v if v is not None else {})
        elif kind.name == "SEQUENCE":
            (inner_kind, inner), _ = detail
            v = [] if v is None else v
            assert isinstance(v, list), f"{name}: {v!r}"
            if inner_kind.name == "NAME":
                kwargs[name] = [build(ts, inner, x) for x in v]
            elif inner[0] == "string":
                assert all(isinstance(x, str) for x in v)
                kwargs[name] = list(v)
            else:
                assert all(type(x) is float for x in v), f"{name}: {v!r}"
                kwargs[name] = np.array(v, dtype=np.float64)
        else:
            base = detail[0]
            expected = {"string": str, "float64": float}.get(base, int)
            v = expected() if v is None else v
            assert type(v) is expected, f"{name}: {v!r} is not {expected.__name__}"
            kwargs[name] = v
    return ts.types[typename](**kwargs)


def round_trip(ts, text: str, typename: str):
    message = build(ts, typename, yaml.safe_load(text))  # PyYAML: what ros2 parses with
    return ts.deserialize_cdr(ts.serialize_cdr(message, typename), typename)


def exact_ns(k: int, rate_text: str) -> int:
    """k / rate in ns by decimal arithmetic (an oracle independent of trajc.ros2's integers)."""
    with localcontext() as ctx:
        ctx.prec = 60
        value = Decimal(k) * Decimal(10**9) / Decimal(rate_text)
        return int(value.quantize(Decimal(1), rounding=ROUND_HALF_EVEN))


def ns_of(duration) -> int:
    assert 0 <= duration.nanosec < 10**9
    return duration.sec * 10**9 + duration.nanosec


@pytest.mark.parametrize(
    ("name", "rate"),
    [("craig_7_1.yaml", "333.3"), ("planar2r_position.yaml", "250"), ("craig_lspb.yaml", "30")],
)
def test_setpoints_round_trip_with_every_field_and_exact_times(store, name, rate):
    result = trajc.compile_task(EXAMPLES / name, rate=float(rate))
    options = trajc.OutputOptions(fields=("position", "effort"))
    message = round_trip(store, result.to_bytes("ros2", options).decode(), TRAJECTORY)
    sp = result.setpoints(effort=True)
    assert message.joint_names == list(sp.joints)
    assert (message.header.stamp.sec, message.header.stamp.nanosec) == (0, 0)
    assert len(message.points) == len(sp.time)
    for k, point in enumerate(message.points):
        assert ns_of(point.time_from_start) == exact_ns(k, rate)
        assert point.positions.tolist() == sp.position[k].tolist()  # bit for bit
        assert point.velocities.tolist() == sp.velocity[k].tolist()
        assert point.accelerations.tolist() == sp.acceleration[k].tolist()
        assert point.effort.tolist() == sp.effort[k].tolist()


def test_goal_with_tolerances_through_the_cli(store, tmp_path):
    out = tmp_path / "goal.yaml"
    args = ["compile", str(EXAMPLES / "craig_7_1.yaml"), "--format", "ros2", "--ros2-goal"]
    args += ["--ros2-goal-tolerance", "0.01,0.1", "--ros2-goal-time-tolerance", "0.25"]
    result = CliRunner().invoke(app, [*args, "-o", str(out)])
    assert result.exit_code == 0, result.output
    goal = round_trip(store, out.read_text(), GOAL_TYPE)
    assert [(t.name, t.position, t.velocity, t.acceleration) for t in goal.goal_tolerance] == [
        ("joint1", 0.01, 0.1, 0.0),
        ("joint2", 0.01, 0.1, 0.0),
    ]
    assert (goal.goal_time_tolerance.sec, goal.goal_time_tolerance.nanosec) == (0, 250_000_000)
    assert goal.path_tolerance == []
    plain = trajc.compile_task(EXAMPLES / "craig_7_1.yaml").to_bytes("ros2")
    trajectory = round_trip(store, plain.decode(), TRAJECTORY)
    assert store.serialize_cdr(trajectory, TRAJECTORY) == store.serialize_cdr(
        goal.trajectory, TRAJECTORY
    )  # the goal wraps the same trajectory
    bad = CliRunner().invoke(app, [*args[:4], "--ros2-goal-tolerance", "0.1"])
    assert bad.exit_code == 2 and "need --ros2-goal" in bad.output


def quintic_hermite(t0, t1, y0, y1, t):
    """The quintic through (position, velocity, acceleration) at t0 and t1, at times t: the
    joint_trajectory_controller's interpolation between two points that carry all three."""
    h = t1 - t0
    a = np.array(
        [[1, 0, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0], [0, 0, 2, 0, 0, 0],
         [1, h, h**2, h**3, h**4, h**5], [0, 1, 2 * h, 3 * h**2, 4 * h**3, 5 * h**4],
         [0, 0, 2, 6 * h, 12 * h**2, 20 * h**3]],
        dtype=np.float64,
    )  # fmt: skip
    c = np.linalg.solve(a, np.concatenate([y0, y1]))
    return P.polyval(t - t0, c)


@pytest.mark.parametrize("name", ["craig_7_1.yaml", "craig_lspb.yaml"])
def test_knots_carry_the_curve_and_the_controllers_quintic_reproduces_it(store, name, bare_robots):
    """Every break is a point with the curve's own values; where the acceleration jumps (the
    LSPB's parabolic blends, on the URDF alone: no jerk figure) a twin 1 µs before carries
    the left piece's. Between points, the controller's quintic through (p, v, a) at both
    ends then reproduces the program."""
    result = trajc.compile_task(EXAMPLES / name, robot_path=bare_robots / "planar2r.urdf")
    options = trajc.OutputOptions(ros2_points="knots")
    message = round_trip(store, result.to_bytes("ros2", options).decode(), TRAJECTORY)
    ns = [ns_of(p.time_from_start) for p in message.points]
    assert ns == sorted(set(ns))  # strictly increasing
    breaks = {ros2.time_nanoseconds(b) for b in result.trajectory.curve.breaks}
    assert breaks <= set(ns)
    twins = [n for n in ns if n not in breaks]
    assert all(n + ros2.TWIN_NS in breaks for n in twins)
    assert bool(twins) == (name == "craig_lspb.yaml")  # a blend begins where a line ends
    traj = result.trajectory
    for a, b in zip(message.points, message.points[1:]):
        t0, t1 = ns_of(a.time_from_start) / 1e9, ns_of(b.time_from_start) / 1e9
        t = np.linspace(t0, t1, 50)
        for j in range(len(message.joint_names)):
            y0 = [a.positions[j], a.velocities[j], a.accelerations[j]]
            y1 = [b.positions[j], b.velocities[j], b.accelerations[j]]
            got = quintic_hermite(t0, t1, y0, y1, t)
            assert got == pytest.approx(traj.sample(t, 0)[:, j], abs=1e-9)


def test_numbers_read_as_floats_in_yaml_1_1():
    block = np.array([[1e-7, -0.0, 1.5e20, 123.0, -2.5e-300]])
    (text,) = ros2.float_lists(block)
    assert text == b"[1.0e-7, 0.0, 1.5e+20, 123.0, -2.5e-300]"
    assert yaml.safe_load(text) == [1e-7, 0.0, 1.5e20, 123.0, -2.5e-300]


def test_nanoseconds_are_exact_and_round_half_to_even():
    assert list(ros2.setpoint_nanoseconds([0, 1, 3, 10**7], 3.0)) == [
        0, 333_333_333, 10**9, 3_333_333_333_333_333
    ]  # fmt: skip
    assert list(ros2.setpoint_nanoseconds([1, 3], 2e9)) == [0, 2]  # 0.5 → 0, 1.5 → 2
    assert ros2.time_nanoseconds(0.1) == 100_000_000
    assert ros2.duration(-1) == "{sec: -1, nanosec: 999999999}"
