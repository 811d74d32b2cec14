"""Moving station frames: conveyors, turntables, sampled profiles, and `hold` segments.

The oracle is the definition: at every set-point, FK of the emitted joints expressed in the
station frame at that time, S(t)⁻¹·FK(q(t)), is the relative path the task asks for."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from conftest import EXAMPLES, ROOT, compiled_example
from typer.testing import CliRunner

from trajc import rotations, station, writers
from trajc.cli import app
from trajc.compiler import compile_task
from trajc.errors import Span
from trajc.limits import Limits
from trajc.piecewise import Piecewise
from trajc.sampling import grid
from trajc.schemes import Scheme
from trajc.trajectory import SegmentInfo, Trajectory
from trajc.validate import LimitKind, check

TOL_M = TOL_RAD = 1e-9


compiled = compiled_example


def relative_tcp(c, t: np.ndarray) -> np.ndarray:
    """S(t)⁻¹·TCP(q(t)): the emitted set-points' tool poses in the station frame."""
    tcp = c.robot.fk(c.trajectory.sample(t)) @ c.task.tool_offset
    return rotations.inverse(c.task.station.poses(t)) @ tcp


def setpoints(c, seg) -> np.ndarray:
    t = grid(c.trajectory.duration, c.plan.rate)
    return t[(t >= seg.t0 - 1e-12) & (t <= seg.t1 + 1e-12)]


def pose_errors(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    dp = np.linalg.norm(a[:, :3, 3] - b[:, :3, 3], axis=1)
    dr = np.linalg.norm(rotations.log(np.swapaxes(b[:, :3, :3], 1, 2) @ a[:, :3, :3]), axis=1)
    return float(dp.max()), float(dr.max())


MOVING = ("conveyor_pick_ur5e.yaml", "turntable_inspect_panda.yaml", "belt_profile_ur5e.yaml")


@pytest.mark.parametrize("name", MOVING)
def test_every_cartesian_setpoint_is_on_the_relative_path(name):
    c = compiled(name)
    assert c.report.ok and c.task.station.moving
    checked = 0
    for first, cart in c.plan.cartesian.items():
        run = c.plan.run_of(first)
        times = c.plan.times[run.first : run.last + 1]
        wanted = cart.spec.relative_curve(times)
        for seg in c.trajectory.segments[run.first : run.last]:
            t = setpoints(c, seg)
            dp, dr = pose_errors(relative_tcp(c, t), wanted.poses(t))
            assert dp <= TOL_M and dr <= TOL_RAD, (seg.label, dp, dr)
            checked += len(t)
    assert checked > 1000


@pytest.mark.parametrize("name", MOVING)
def test_pose_waypoints_are_reached_relative_to_the_station_at_their_times(name):
    c = compiled(name)
    for point, wp in enumerate(c.task.waypoints, start=1):
        if wp.pose is None:
            continue
        t = np.array([c.plan.times[point]])
        dp, dr = pose_errors(relative_tcp(c, t), wp.pose.matrix[None])
        assert dp <= TOL_M and dr <= TOL_RAD, wp.name


def test_conveyor_lines_are_straight_in_the_part_frame_and_curved_in_the_base():
    c = compiled("conveyor_pick_ur5e.yaml")
    seg = c.trajectory.segments[1]  # above_part → approach: straight down onto the part
    t = setpoints(c, seg)
    rel = relative_tcp(c, t)
    assert np.abs(rel[:, :2, 3]).max() <= TOL_M  # x = y = 0 on the part
    assert rel[0, 2, 3] == pytest.approx(0.15, abs=TOL_M)
    assert rel[-1, 2, 3] == pytest.approx(0.03, abs=TOL_M)
    down = rotations.rpy_matrix(np.radians([180.0, 0.0, 90.0]))
    turn = np.linalg.norm(rotations.log(np.swapaxes(rel[:, :3, :3], 1, 2) @ down), axis=1)
    assert turn.max() <= TOL_RAD
    base = c.robot.fk(c.trajectory.sample(t)) @ c.task.tool_offset
    travel = base[-1, :3, 3] - base[0, :3, 3]  # the belt carried it 0.2 m along +y meanwhile
    assert travel == pytest.approx([0.0, 0.2, -0.12], abs=1e-9)


def tcp_twist(c, t: np.ndarray) -> np.ndarray:
    """Base-frame TCP twists J(q)·q̇ of the emitted set-points."""
    jac, _ = c.plan.solver.jacobian(c.trajectory.sample(t))
    return np.einsum("nij,nj->ni", jac, c.trajectory.sample(t, 1))


def test_hold_on_a_conveyor_is_still_on_the_part_and_moves_at_the_belt_velocity():
    c = compiled("conveyor_pick_ur5e.yaml")
    hold = c.trajectory.segments[2]
    assert hold.cartesian.path == "hold" and hold.t1 - hold.t0 == pytest.approx(0.5)
    t = setpoints(c, hold)
    rel = relative_tcp(c, t)
    approach = c.task.waypoints[1].pose.matrix
    dp, dr = pose_errors(rel, np.broadcast_to(approach, rel.shape))
    assert dp <= TOL_M and dr <= TOL_RAD
    twist = tcp_twist(c, t)
    assert np.abs(twist[:, :3] - [0.0, 0.2, 0.0]).max() <= 1e-9  # exactly the belt velocity
    assert np.abs(twist[:, 3:]).max() <= 1e-9


def test_hold_on_a_turntable_turns_with_the_table():
    c = compiled("turntable_inspect_panda.yaml")
    hold = c.trajectory.segments[1]
    t = setpoints(c, hold)
    tcp = c.robot.fk(c.trajectory.sample(t)) @ c.task.tool_offset
    table = c.task.station
    omega = table.rate * table.axis
    expected = np.cross(omega, tcp[:, :3, 3] - table.centre)  # v = ω × (p − c)
    twist = tcp_twist(c, t)
    assert np.abs(twist[:, :3] - expected).max() <= 1e-9
    assert np.abs(twist[:, 3:] - omega).max() <= 1e-9
    assert math.degrees(table.rate) == pytest.approx(12.0)


@pytest.mark.parametrize("name", MOVING)
def test_velocity_is_continuous_where_runs_meet_the_moving_station(name):
    """Cartesian runs start and end at rest on the station, i.e. moving with it; the joint
    runs beside them start and end at those joint rates, so nothing steps."""
    c = compiled(name)
    curve = c.trajectory.curve
    inner = curve.breaks[1:-1]
    left = np.array(
        [
            np.polynomial.polynomial.polyval(b - a, np.polynomial.polynomial.polyder(k.T))
            for a, b, k in zip(curve.breaks[:-2], inner, curve.coeffs[:-1])
        ]
    )
    right = curve.sample(inner, 1)
    assert np.abs(left - right).max() <= 1e-9
    # and the junctions really move: joint velocity at the end of the first segment
    end = c.plan.times[1]
    assert np.abs(c.trajectory.sample(np.array([end]), 1)).max() > 0.01


def test_velocity_steps_are_violations():
    """The safety net under the junctions: a velocity step is an unbounded acceleration."""
    coeffs = np.zeros((2, 1, 4))
    coeffs[0, 0, 1] = 1.0  # q = t on [0, 1]
    coeffs[1, 0, :2] = [1.0, 0.5]  # then q = 1 + 0.5 (t − 1): the velocity steps 1 → 0.5
    seg = SegmentInfo(0, "a", "b", 0.0, 2.0, "joint", Scheme.CUBIC)
    traj = Trajectory("r", ("j",), Piecewise(np.array([0.0, 1.0, 2.0]), coeffs), (seg,), 1000.0)
    inf = np.array([np.inf])
    limits = Limits(-inf, inf, inf, inf, inf, inf)
    report = check(traj, limits)
    assert [(v.kind, v.time) for v in report.violations] == [(LimitKind.ACCELERATION, 1.0)]


def with_station(tmp_path: Path, example: str, station_line: str) -> Path:
    """An example with its station line replaced (robot path made absolute)."""
    text = (EXAMPLES / example).read_text()
    lines = [station_line if line.startswith("station:") else line for line in text.splitlines()]
    text = "\n".join(lines).replace("../robots/", f"{ROOT / 'robots'}/")
    path = tmp_path / f"{len(list(tmp_path.iterdir()))}.yaml"
    path.write_text(text + "\n")
    return path


def csv_bytes(path: Path) -> bytes:
    c = compile_task(path)
    fields = ("position", "velocity", "acceleration")
    return b"".join(writers.csv_chunks(c.trajectory, fields, c.torques))


def test_a_station_that_does_not_move_compiles_to_the_bytes_of_a_fixed_one(tmp_path):
    pose = "pose: {xyz: [0.30, -0.25, 0.0], rpy: [0, 0, 0]}"
    fixed = csv_bytes(with_station(tmp_path, "pick_place_ur5e.yaml", f"station: {{{pose}}}"))
    belt = "conveyor: {direction: [1, 2, 0], speed: 0}"
    table = "turntable: {axis: [0, 0, 1], centre: [0.5, 0, 0], rate: 0}"
    for motion in (belt, table):
        line = f"station: {{{pose}, time: 1.5, {motion}}}"
        assert csv_bytes(with_station(tmp_path, "pick_place_ur5e.yaml", line)) == fixed
    assert len(fixed) > 100_000


@pytest.mark.xdist_group("belt_profile_ur5e")
def test_compiles_to_the_same_bytes_twice():
    """A compile of its own writes the bytes of the one the example's other tests share."""
    c = compiled_example("belt_profile_ur5e.yaml")
    fields = ("position", "velocity", "acceleration")
    first = b"".join(writers.csv_chunks(c.trajectory, fields, c.torques))
    assert csv_bytes(EXAMPLES / "belt_profile_ur5e.yaml") == first


# --- the station motions themselves (no robot) ---

POSE0 = rotations.pose(rotations.rpy_matrix(np.array([0.1, -0.2, 0.3])), np.array([0.4, -0.1, 0.2]))


def profile_of(times, positions, rotations_, tmp_path, time=0.0) -> station.Profile:
    path = tmp_path / "p.csv"
    rows = ["t,x,y,z,qw,qx,qy,qz"]
    for t, p, r in zip(times, positions, rotations_):
        q = rotations.matrix_quaternion(r)
        rows.append(",".join(repr(float(x)) for x in (t, *p, *q)))
    path.write_text("\n".join(rows) + "\n")
    return station.read_profile(path, Span(str(path)), time)


def motions(tmp_path):
    times = np.linspace(0.0, 4.0, 41)
    wobble = rotations.rpy_matrices(np.column_stack([0.2 * np.sin(times), 0.1 * times, 0 * times]))
    positions = np.column_stack([0.3 + 0.05 * times**2, np.sin(times), 0.1 * times])
    return [
        station.Conveyor(POSE0, 1.0, np.array([0.1, -0.2, 0.05])),
        station.Turntable(POSE0, 0.5, np.array([0.0, 0.6, 0.8]), np.array([0.5, 0.1, 0.0]), 0.7),
        profile_of(times, positions, wobble, tmp_path, time=-0.5),
    ]


def test_station_twists_are_the_derivatives_of_their_poses(tmp_path):
    t = np.array([0.3, 1.1, 2.7])
    h = 1e-5
    for motion in motions(tmp_path):
        before, after = motion.poses(t - h), motion.poses(t + h)
        v = (after[:, :3, 3] - before[:, :3, 3]) / (2 * h)
        w = rotations.log(after[:, :3, :3] @ np.swapaxes(before[:, :3, :3], 1, 2)) / (2 * h)
        twist = motion.twists(t)
        assert np.abs(twist[:, :3] - v).max() < 1e-8, motion
        assert np.abs(twist[:, 3:] - w).max() < 1e-8, motion


def test_compose_is_the_derivative_of_the_composed_pose(tmp_path):
    def relative(t):
        p = rotations.pose(rotations.exp(np.array([0.2, 0.1, -0.3]) * t), [0.1 * t, -0.2, t**2])
        v = np.concatenate(
            [
                [0.1, 0.0, 2 * t],
                rotations.exp(np.array([0.2, 0.1, -0.3]) * t) @ np.array([0.2, 0.1, -0.3]),
            ]
        )
        return p, v

    h = 1e-5
    for motion in motions(tmp_path):
        for t in (0.4, 1.7):
            p, v = relative(t)
            pose, twist = station.compose(motion, np.array([t]), p[None], v[None])
            a = motion.poses(np.array([t - h])) @ relative(t - h)[0]
            b = motion.poses(np.array([t + h])) @ relative(t + h)[0]
            fd_v = (b[0, :3, 3] - a[0, :3, 3]) / (2 * h)
            fd_w = rotations.log(b[0, :3, :3] @ a[0, :3, :3].T) / (2 * h)
            assert np.abs(twist[0, :3] - fd_v).max() < 1e-8
            assert np.abs(twist[0, 3:] - fd_w).max() < 1e-8
            assert np.abs(pose[0] - motion.poses(np.array([t]))[0] @ p).max() == 0


def test_twists_alone_are_composes_bitwise_and_a_still_station_needs_no_positions(tmp_path):
    """compose_twists gives compose's twists bit for bit; on a still station (the fixed one,
    a zero-speed belt, a stopped turntable) without the path's positions too, zero signs
    included for the fixed station; a moving station refuses to go without them."""
    rng = np.random.default_rng(7)
    t = np.linspace(0.0, 3.0, 9)
    poses = np.stack([rotations.pose(rotations.exp(w), x) for w, x in rng.normal(size=(9, 2, 3))])
    twists = rng.normal(size=(9, 6))
    twists[::2, [1, 4]] = 0.0  # exact zeros (either sign after rotation) where R_S·v_P is 0
    twists[1::2, [2, 5]] = -0.0
    still = [
        station.Fixed(POSE0),
        station.Conveyor(POSE0, 1.0, np.zeros(3)),
        station.Turntable(POSE0, 0.5, np.array([0.0, 0.6, 0.8]), np.array([0.5, 0.1, 0.0]), 0.0),
    ]
    for motion in motions(tmp_path) + still:
        expected = station.compose(motion, t, poses, twists)[1]
        alone = station.compose_twists(motion, t, poses[:, :3, 3], twists)
        assert np.array_equal(alone.view(np.int64), expected.view(np.int64)), motion
        if motion.moving:
            with pytest.raises(ValueError):
                station.compose_twists(motion, t, None, twists)
            continue
        without = station.compose_twists(motion, t, None, twists)
        assert np.array_equal(without, expected), motion
        if isinstance(motion, station.Fixed):
            assert np.array_equal(without.view(np.int64), expected.view(np.int64))


def test_profile_passes_its_samples_and_reproduces_a_constant_belt(tmp_path):
    times = np.linspace(0.0, 3.0, 7)
    velocity = np.array([0.0, 0.2, 0.01])
    positions = POSE0[:3, 3] + times[:, None] * velocity
    belt = profile_of(times, positions, [POSE0[:3, :3]] * 7, tmp_path)
    assert np.abs(belt.poses(times)[:, :3, 3] - positions).max() < 1e-15
    conveyor = station.Conveyor(POSE0, 0.0, velocity)
    t = np.linspace(0.0, 3.0, 101)
    assert np.abs(belt.poses(t) - conveyor.poses(t)).max() < 1e-12
    assert np.abs(belt.twists(t) - conveyor.twists(t)).max() < 1e-12


@pytest.mark.parametrize(
    "text, where, says",
    [
        ("t,x,y\n0,1,2\n", ":1:1:", "unknown header"),
        ("t,x,y,z,qw,qx,qy,qz\n0,0,0,0,1,0,0,0\n1,0,0,0.5,abc,0,0,0\n", ":3:11:", "qw"),
        ("t,x,y,z,qw,qx,qy,qz\n0,0,0,0,1,0,0,0\n0,0,0,0,1,0,0,0\n", ":3:1:", "not after"),
        ("t,x,y,z,roll,pitch,yaw\n0,0,0,0,0,0,0\n", ":1:1:", "at least two"),
        ("t,x,y,z,roll,pitch,yaw\n0,0,0,0,0,0\n", ":2:1:", "expected 7 values"),
    ],
)
def test_profile_errors_name_the_csv_line_and_column(tmp_path, text, where, says):
    (tmp_path / "belt.csv").write_text(text)
    task = tmp_path / "task.yaml"
    task.write_text(
        f"robot: {ROOT / 'robots' / 'planar2r.urdf'}\nstation: {{profile: belt.csv}}\n"
        "start: {joints: [0, 0]}\nwaypoints:\n  - {joints: [0.1, 0.1], duration: 1}\n"
    )
    result = CliRunner().invoke(app, ["compile", str(task), "-o", str(tmp_path / "o.csv")])
    assert result.exit_code == 2
    message = result.stderr.strip()
    assert message.startswith(f"{tmp_path / 'belt.csv'}{where} error:") and says in message
    assert "Traceback" not in result.output


def test_unreachable_waypoint_on_a_belt_names_its_time_and_an_earlier_one(tmp_path):
    text = (EXAMPLES / "conveyor_pick_ur5e.yaml").read_text()
    late = text.replace("../robots/", f"{ROOT / 'robots'}/").replace(
        "    duration: 2.0\n  - name: approach", "    duration: 7.5\n  - name: approach", 1
    )
    task = tmp_path / "late.yaml"
    task.write_text(late)
    result = CliRunner().invoke(app, ["compile", str(task), "-o", str(tmp_path / "o.csv")])
    assert result.exit_code == 1, result.output
    message = result.stderr
    assert "way-point 'above_part' is unreachable at t=7.5 s" in message
    assert "the part is within reach at t=" in message and "earlier" in message


@pytest.mark.xdist_group("conveyor_pick_ur5e")
def test_json_describes_the_station_motion_and_the_hold(example_outputs):
    import json

    out = example_outputs(EXAMPLES / "conveyor_pick_ur5e.yaml")[1]
    doc = json.loads(out.read_text())
    assert doc["station"]["motion"] == "conveyor"
    assert doc["station"]["velocity"] == pytest.approx([0.0, 0.2, 0.0], abs=1e-15)
    assert doc["station"]["pose"]["xyz"] == pytest.approx([0.45, -0.55, 0.0], abs=1e-15)
    paths = [s["cartesian"]["path"] for s in doc["segments"] if "cartesian" in s]
    assert paths == ["line", "hold", "line"]
    hold = doc["segments"][2]["cartesian"]
    assert hold["start"] == hold["end"] and hold["frame"] == "station"
