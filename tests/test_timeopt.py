"""Time-optimal segments: analytic profiles, limits between grid points, never slower than a
feasible user timing of the same path."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import EXAMPLES, compiled_example
from typer.testing import CliRunner

from trajc import reachability, timeopt
from trajc.cli import app
from trajc.compiler import compile_task

ROBOTS = EXAMPLES.parent / "robots"


@pytest.mark.parametrize(
    ("delta", "v", "a"),
    [(1.0, 0.5, 1.0), (0.1, 0.5, 1.0), (2.0, 3.0, 0.7), (0.37, 0.2, 4.0)],
)
def test_single_joint_is_the_analytic_trapezoid_or_triangle(delta, v, a):
    path = timeopt.chord_path(np.array([[0.2, -0.4], [0.2 + delta, -0.4]]))
    profile = timeopt.solve(path, np.array([v, 9.0]), np.array([a, 9.0]), ("j1", "j2"))
    # trapezoid when the velocity limit is reached, else bang-bang with peak √(aΔ)
    want = delta / v + v / a if delta >= v * v / a else 2 * math.sqrt(delta / a)
    assert profile.duration == pytest.approx(want, abs=1e-6)
    curve = timeopt.lower(path, profile, 0.0)
    t = np.linspace(0, profile.duration, 20001)
    assert np.max(np.abs(curve.sample(t, 1)[:, 0])) <= v * (1 + 1e-9)
    assert np.max(np.abs(curve.sample(t, 2)[:, 0])) <= a * (1 + 1e-9)
    end = curve.sample(np.array([profile.duration]))[0]
    assert end == pytest.approx([0.2 + delta, -0.4], abs=1e-12)


def task_text(scheme: str, extra: str = "") -> str:
    return (
        f"robot: {ROBOTS / 'panda.urdf'}\n"
        "start: {joints: [0, -45deg, 0, -135deg, 0, 90deg, 45deg]}\n"
        "limits: {acceleration: [6, 4, 6, 5, 8, 8, 8], velocity_scale: 0.8}\n"
        f"defaults: {{scheme: {scheme}}}\n"
        "waypoints:\n"
        "  - name: a\n"
        "    joints: [0.5, -0.5, 0.2, -2.0, 0.1, 1.2, 0.5]\n"
        f"    {extra}\n"
        "  - name: b\n"
        "    joints: [1.0, 0.0, 0.0, -1.5, 0.0, 1.8, 0.9]\n"
        f"    {extra}\n"
        "  - name: c\n"
        "    joints: [-0.3, -0.2, 0.4, -1.8, 0.3, 1.5, 0.2]\n"
        f"    {extra}\n"
    )


def test_limits_hold_on_dense_samples_and_the_run_reaches_every_via(tmp_path):
    task = tmp_path / "fast.yaml"
    task.write_text(task_text("time-optimal"))
    c = compile_task(task)
    assert c.report.ok
    t = np.linspace(0, c.trajectory.duration, 100_001)
    lim = c.plan.limits
    assert np.max(np.abs(c.trajectory.sample(t, 1)) / lim.velocity) <= 1 + 1e-6
    ratio = np.max(np.abs(c.trajectory.sample(t, 2)) / lim.acceleration)
    assert 0.99 < ratio <= 1 + 1e-6  # some limit binds: it is time-optimal, and holds
    for k in range(len(c.plan.times)):
        q = c.trajectory.sample(np.array([c.plan.times[k]]))[0]
        assert np.allclose(q, c.plan.positions[k], atol=1e-9)
    assert c.trajectory.duration * c.plan.rate == pytest.approx(
        round(c.trajectory.duration * c.plan.rate), abs=1e-6
    )  # rounded up to whole periods


@pytest.mark.parametrize("scheme", ["cubic", "quintic", "spline"])
def test_never_slower_than_a_feasible_user_timing_of_the_same_path(tmp_path, scheme):
    """Two-point segments are straight lines in joint space for every scheme: the same path."""
    text = (
        f"robot: {ROBOTS / 'panda.urdf'}\n"
        "start: {joints: [0, -45deg, 0, -135deg, 0, 90deg, 45deg]}\n"
        "limits: {acceleration: 5}\n"
        "retime: on\n"
        "waypoints:\n"
        "  - joints: [0.8, -0.2, 0.3, -1.9, 0.2, 1.4, 0.3]\n"
        "    duration: 0.2\n"
        f"    scheme: {scheme}\n"
    )
    task = tmp_path / "user.yaml"
    task.write_text(text)
    user = compile_task(task)
    assert user.report.ok and user.report.retimed
    task.write_text(
        text.replace(f"scheme: {scheme}", "scheme: time-optimal").replace(
            "duration: 0.2", "duration: 10"
        )
    )
    fast = compile_task(task)
    assert fast.report.ok
    assert fast.trajectory.duration <= user.trajectory.duration


def run_cli(*args: str):
    return CliRunner().invoke(app, list(args))


def test_a_bound_below_the_optimum_is_refused(tmp_path):
    task = tmp_path / "bound.yaml"
    task.write_text(task_text("time-optimal", "duration: 0.1"))
    result = run_cli("check", str(task))
    assert result.exit_code == 1
    assert "error: time-optimal segment to 'a' needs" in result.stderr
    assert "more than its bound of 0.1 s" in result.stderr


def test_time_optimal_needs_acceleration_limits(tmp_path, bare_robots):
    task = tmp_path / "nolimits.yaml"
    task.write_text(  # the Panda's URDF alone: no acceleration figure beside it
        task_text("time-optimal")
        .replace("limits: {acceleration: [6, 4, 6, 5, 8, 8, 8], velocity_scale: 0.8}\n", "")
        .replace(str(ROBOTS / "panda.urdf"), str(bare_robots / "panda.urdf"))
    )
    result = run_cli("check", str(task))
    assert result.exit_code == 2
    assert "a time-optimal segment needs acceleration limits for every joint" in result.stderr


# --- torque limits: through the inverse dynamics ---


def planar_path_and_effort(scale: float):
    """The planar arm (no gravity in its plane) on a path with a sharp bend, its torque
    limits derated by `scale`, velocity and acceleration limits out of the way."""
    from trajc import dynamics, robot
    from trajc.optimal import effort_along as _effort

    arm = robot.select_chain(robot.load(ROBOTS / "planar2r.urdf"), None, None)
    model = dynamics.model(arm)
    path = timeopt.chord_path(np.array([[-2.0, 2.0], [0.0, 2.0], [0.0, 0.5], [2.0, 0.5]]))
    s = timeopt.grid(path)
    limit = np.tile(arm.limit_array("effort") * scale, (len(s), 1))
    return arm, model, path, s, limit, _effort(path, s, model, limit)


def torque_mvc(model, path, s, limit, x_cap):
    """The maximum-velocity curve of the torque limits, from RNEA directly: at each grid
    point the largest x ≤ x_cap for which some s̈ keeps every |τ(s̈, x)| within the limit
    (τ is affine in s̈ at fixed x: its value at s̈ = 0 and 1 gives the interval)."""
    from trajc import dynamics

    q, d1, d2 = (path.curve.sample(s, k) for k in range(3))

    def feasible(x: np.ndarray) -> np.ndarray:
        qd = d1 * np.sqrt(x)[:, None]
        t0 = dynamics.rnea(model, q, qd, d2 * x[:, None])
        t1 = dynamics.rnea(model, q, qd, d1 + d2 * x[:, None])
        slope = t1 - t0
        with np.errstate(divide="ignore", invalid="ignore"):
            b1, b2 = (-limit - t0) / slope, (limit - t0) / slope
        lo = np.where(slope != 0, np.minimum(b1, b2), -np.inf).max(axis=1)
        hi = np.where(slope != 0, np.maximum(b1, b2), np.inf).min(axis=1)
        return lo <= hi

    lo, hi = np.zeros(len(s)), np.full(len(s), x_cap)
    top = feasible(hi)
    for _ in range(60):
        mid = (lo + hi) / 2
        ok = feasible(mid)
        lo, hi = np.where(ok, mid, lo), np.where(ok, hi, mid)
    return np.where(top, x_cap, lo)


def test_torque_binds_and_the_profile_touches_its_maximum_velocity_curve_mid_path():
    arm, model, path, s, limit, effort = planar_path_and_effort(0.5)
    v, a = np.full(2, 50.0), np.full(2, 1e3)  # out of the way: torque binds
    profile = timeopt.solve(path, v, a, arm.actuated, effort=effort)
    x = np.interp(s, profile.s, profile.x)
    mvc = torque_mvc(model, path, s, limit, 1e4)
    ratio = x / mvc
    assert ratio.max() <= 1 + 1e-6  # never above the curve
    middle = (s > 0.1 * path.length) & (s < 0.9 * path.length)
    touch = np.argmax(np.where(middle, ratio, 0))
    # ... and touches it mid-path: on the grid to within what one s̈ per step allows at
    # both its ends (the solver keeps each step's arrival admissible too)
    assert ratio[touch] >= 0.99
    assert mvc[touch] < 0.1 * np.min(v**2 / path.curve.sample(s[touch : touch + 1], 1) ** 2)
    assert any(label.startswith("torque") for label in profile.active)


def dense_torque_ratio(c) -> float:
    t = np.linspace(0, c.trajectory.duration, 100_001)
    return float(np.max(np.abs(c.torques(t)) / c.plan.limits.effort))


def test_torque_limits_hold_between_grid_points_and_bind():
    c = compiled_example("panda_time_optimal_torque.yaml")
    assert c.report.ok
    ratio = dense_torque_ratio(c)
    assert 0.999 < ratio <= 1 + 1e-6
    labels = {label for opt in c.plan.optimal.values() for label in opt.profile.active}
    assert any(label.startswith("torque") for label in labels)


def test_a_static_torque_above_the_limit_is_reported_with_position_time_and_joint(tmp_path):
    task = tmp_path / "weak.yaml"
    text = (EXAMPLES / "panda_time_optimal_torque.yaml").read_text()
    task.write_text(
        text.replace("../robots/", f"{ROBOTS}/").replace("effort_scale: 0.4", "effort_scale: 0.25")
    )
    result = run_cli("check", str(task))
    assert result.exit_code == 1, result.output
    message = result.stderr
    assert "time-optimal segment 'reach'→'over' is infeasible at path position s=" in message
    assert "the run starts at t=0 s), joint panda_joint2" in message
    assert "static torque (gravity and friction) of panda_joint2" in message


STICKY = """<robot name="sticky">
  <link name="base"/>
  <link name="arm"><inertial><mass value="0.05"/><origin xyz="0.02 0 0"/>
    <inertia ixx="1e-5" iyy="1e-5" izz="1e-5" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="hinge" type="revolute"><parent link="base"/><child link="arm"/>
    <axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="7" effort="15"/>
    <dynamics damping="10" friction="12"/></joint>
</robot>
"""


@pytest.mark.parametrize("jerk", ["", ", jerk: 1000"])
def test_viscous_friction_slows_the_run_where_tightening_would_reach_the_static_torque(
    tmp_path, jerk
):
    """A hinge with Coulomb 12 N·m and damping 10 N·m·s/rad under a 15 N·m limit (example-
    robot-data's Allegro finger joints): it moves at up to 0.3 rad/s. The solver's rows leave
    viscous friction out, the check between grid points finds it and tightens the torque
    limit there by the overshoot: onto the static 12 N·m and below it, and the run was
    refused, 'no timing can pass this point'. Now the headroom above the static torque is
    what shrinks, and what is left goes by the stretch."""
    (tmp_path / "sticky.urdf").write_text(STICKY)
    text = (
        f"robot: sticky.urdf\nlimits: {{acceleration: 30{jerk}}}\nstart: {{joints: [0]}}\n"
        "waypoints:\n  - {name: turn, joints: [1], scheme: time-optimal}\n"
    )
    (tmp_path / "t.yaml").write_text(text)
    compiled = compile_task(tmp_path / "t.yaml")
    assert compiled.report.ok, compiled.report.infeasible or compiled.report.violations
    t = np.linspace(0, compiled.trajectory.duration, 20001)
    assert np.max(np.abs(compiled.torques(t))) <= 15 * (1 + 1e-6)
    assert 0.29 < np.max(np.abs(compiled.trajectory.sample(t, 1))) <= 0.3


def test_with_torque_never_slower_than_a_feasible_user_timing(tmp_path):
    """A short move: torque, not velocity, sets the retimed quintic's duration."""
    text = (
        f"robot: {ROBOTS / 'panda.urdf'}\n"
        "start: {joints: [0, -45deg, 0, -135deg, 0, 90deg, 45deg]}\n"
        "limits: {acceleration: 100, effort_scale: 0.35}\n"
        "retime: on\n"
        "waypoints:\n"
        "  - joints: [0.05, -0.70, 0.05, -2.30, 0.05, 1.6, 0.8]\n"
        "    duration: 0.01\n"
        "    scheme: quintic\n"
    )
    task = tmp_path / "user.yaml"
    task.write_text(text)
    user = compile_task(task)
    assert user.report.ok and user.report.retimed
    assert user.report.retimed[0].kind.value == "effort"  # torque set the user's timing
    task.write_text(text.replace("scheme: quintic", "scheme: time-optimal").replace("0.01", "10"))
    fast = compile_task(task)
    assert fast.report.ok and dense_torque_ratio(fast) <= 1 + 1e-6
    assert fast.trajectory.duration <= user.trajectory.duration


def vertex_lp(a, b, lo, hi, xmax, delta, nxt_lo, nxt_hi):
    """The reference 2-variable LP: min and max x over {lo ≤ a·u + b·x ≤ hi, 0 ≤ x ≤ xmax,
    nxt_lo ≤ x + 2·delta·u ≤ nxt_hi} by enumerating the vertices of every pair of rows."""
    g = np.vstack(
        [
            np.column_stack([b, a]),
            np.column_stack([-b, -a]),
            [[1.0, 0.0], [-1.0, 0.0], [1.0, 2 * delta], [-1.0, -2 * delta]],
        ]
    )
    h = np.concatenate([hi, -lo, [xmax, 0.0, nxt_hi, -nxt_lo]])
    i, j = np.triu_indices(len(g), 1)
    det = g[i, 0] * g[j, 1] - g[i, 1] * g[j, 0]
    ok = np.abs(det) > 1e-12
    i, j, det = i[ok], j[ok], det[ok]
    xs = (h[i] * g[j, 1] - g[i, 1] * h[j]) / det
    us = (g[i, 0] * h[j] - h[i] * g[j, 0]) / det
    feasible = np.all(g @ np.vstack([xs, us]) - h[:, None] <= 1e-9, axis=0)
    return (xs[feasible].min(), xs[feasible].max()) if np.any(feasible) else None


def test_the_backward_pass_lp_by_elimination_matches_the_vertex_lp():
    """`_Stages` eliminates s̈ (Fourier–Motzkin) instead of enumerating vertices."""
    rng = np.random.default_rng(3)
    checked = 0
    for _ in range(300):
        r = int(rng.integers(1, 6))
        a, b = rng.normal(size=(2, r)), rng.normal(size=(2, r))
        half = rng.uniform(0.5, 3.0, (2, r))
        centre = rng.normal(scale=0.5, size=(2, r))
        rows = reachability.Rows(
            a, b, centre - half, centre + half, ("acceleration",) * r, tuple(range(r)),
            np.array([rng.uniform(1.0, 5.0), rng.uniform(1.0, 5.0)]),
        )  # fmt: skip
        delta = float(rng.uniform(0.01, 0.5))
        nxt_lo = float(rng.uniform(0.0, 1.0))
        nxt_hi = nxt_lo + float(rng.uniform(0.0, 2.0))
        got = reachability._Stages(rows, np.array([delta])).interval(0, nxt_lo, nxt_hi)
        step = [m[0] for m in reachability._steps(rows, np.array([delta]))[:4]]
        want = vertex_lp(*step, rows.xmax[0], delta, nxt_lo, nxt_hi)
        if want is None:
            assert got is None or got[1] - got[0] < 1e-9
            continue
        assert got is not None
        assert got[0] == pytest.approx(max(want[0], 0.0), abs=1e-9)
        assert got[1] == pytest.approx(want[1], abs=1e-9)
        checked += 1
    assert checked > 100


def random_path(seed: int, vias: int) -> timeopt.ChordPath:
    rng = np.random.default_rng(seed)
    return timeopt.chord_path(rng.uniform(-2.0, 2.0, (vias + 2, 4)))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_step_peaks_in_the_path_variable_are_the_extremes_of_the_lowered_pieces(seed):
    """`timeopt.peaks` (closed form in s) against the roots of the degree-6 pieces in t."""
    from trajc.extremes import piece_extremes

    path = random_path(seed, 3)
    v, a = np.array([1.0, 2.0, 1.5, 0.7]), np.array([3.0, 5.0, 2.0, 4.0])
    profile = timeopt.solve(path, v, a, ("a", "b", "c", "d"), grid_points=200)
    peak_v, peak_a = timeopt.peaks(path, profile)
    curve = timeopt.lower(path, profile, 0.0)
    for order, peak in ((1, peak_v), (2, peak_a)):
        ext = piece_extremes(curve.coeffs, curve.durations, order)
        want = np.maximum(np.abs(ext.lo), np.abs(ext.hi))
        assert peak.shape == want.shape
        np.testing.assert_allclose(peak, want, rtol=1e-9, atol=1e-12 * want.max())
    # the solver's own profile keeps both limits between grid points too, and rides them
    assert (peak_v / v).max() <= 1 + 1e-9 and (peak_a / a).max() <= 1 + 1e-9
    assert max((peak_v / v).max(), (peak_a / a).max()) >= 1 - 1e-6


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_pruned_stage_lines_give_the_exact_reachable_intervals(seed):
    """The backward pass keeps per step only lines that can bind: every interval equals
    the elimination over all of the step's lines (the vertex LP of the test above)."""
    path = random_path(seed, 2)
    s = timeopt.grid(path, 150)
    rows = reachability.constraints(
        path, s, np.full((len(s), 4), 1.3), np.tile([3.0, 5.0, 2.0, 4.0], (len(s), 1))
    )
    delta = np.diff(s)
    stages = reachability._Stages(rows, delta)
    kept = sum(len(f) + len(g) for f, g in zip(stages._lower, stages._upper))
    assert kept < 0.5 * stages.alpha.size  # most lines pruned
    rng = np.random.default_rng(seed)
    for i in range(0, len(delta), 3):
        top = float(rows.xmax[i + 1])
        nxt_lo = float(rng.uniform(0.0, 0.3)) * top
        nxt_hi = nxt_lo + float(rng.uniform(0.0, 0.7)) * top
        got = stages.interval(i, nxt_lo, nxt_hi)
        step = [m[i] for m in reachability._steps(rows, delta)[:4]]
        want = vertex_lp(*step, rows.xmax[i], delta[i], nxt_lo, nxt_hi)
        if want is None:
            assert got is None or got[1] - got[0] < 1e-9
            continue
        assert got is not None
        assert got[0] == pytest.approx(max(want[0], 0.0), abs=1e-9 * top)
        assert got[1] == pytest.approx(want[1], abs=1e-9 * top)


# --- time-optimal Cartesian segments: the Cartesian path mapped through IK ---


def test_time_optimal_cartesian_segment_keeps_its_line_and_every_limit():
    from trajc import rotations
    from trajc.sampling import grid

    c = compiled_example("ur5e_time_optimal_line.yaml")
    assert c.report.ok
    seg = c.trajectory.segments[1]
    assert seg.time_optimal is not None and seg.cartesian is not None
    t = grid(c.trajectory.duration, c.plan.rate)
    # the segment's set-points, its ends included (t1 = 2.398 may come out an ulp below the
    # grid's 2.398: the position there is continuous)
    t = t[(t >= seg.t0 - 1e-9) & (t <= seg.t1 + 1e-9)]
    station = c.task.station.poses(t)
    tcp = rotations.inverse(station) @ c.robot.fk(c.trajectory.sample(t)) @ c.task.tool_offset
    a, b = (c.task.waypoints[k].pose.matrix for k in (0, 1))
    # where each set-point is along the line (its projection), and its distance off it:
    # independent of the timing law (bang-bang or, with jerk limits, jerk-limited)
    d = b[:3, 3] - a[:3, 3]
    sigma = (tcp[:, :3, 3] - a[:3, 3]) @ d / (d @ d)
    assert sigma.min() >= -1e-9 and sigma.max() <= 1 + 1e-9 and np.all(np.diff(sigma) > -1e-12)
    on_line = a[:3, 3] + sigma[:, None] * d
    assert np.linalg.norm(tcp[:, :3, 3] - on_line, axis=1).max() <= 1e-9
    omega = rotations.log(a[:3, :3].T @ b[:3, :3])
    slerp = a[:3, :3] @ rotations.exp(sigma[:, None] * omega)
    turn = np.linalg.norm(rotations.log(np.swapaxes(slerp, 1, 2) @ tcp[:, :3, :3]), axis=1)
    assert turn.max() <= 1e-9
    assert sigma[0] == pytest.approx(0.0, abs=1e-12) and sigma[-1] == pytest.approx(1.0, abs=1e-9)
    dense = np.linspace(seg.t0, seg.t1, 50_001)
    lim = c.plan.limits
    assert np.max(np.abs(c.trajectory.sample(dense, 1)) / lim.velocity) <= 1 + 1e-6
    ratio = np.max(np.abs(c.trajectory.sample(dense, 2)) / lim.acceleration)
    assert 0.99 < ratio <= 1 + 1e-6  # it is time-optimal: a limit binds
    assert dense_torque_ratio(c) <= 1 + 1e-6


def test_time_optimal_cartesian_is_never_slower_than_a_feasible_user_timing(tmp_path):
    text = (EXAMPLES / "ur5e_time_optimal_line.yaml").read_text().replace("../", f"{ROBOTS}/../")
    fast = tmp_path / "fast.yaml"
    fast.write_text(text)
    user = tmp_path / "user.yaml"
    user.write_text(
        text.replace(
            "    scheme: time-optimal", "    scheme: quintic\n    duration: 0.6\n    retime: on"
        )
    )
    f, u = compile_task(fast), compile_task(user)
    assert f.report.ok and u.report.ok and u.report.retimed
    took = [c.trajectory.segments[1].t1 - c.trajectory.segments[1].t0 for c in (f, u)]
    assert took[0] <= took[1]


# --- path speeds at the ends of a time-optimal run ---

MOVING_END = (
    f"robot: {ROBOTS / 'panda.urdf'}\n"
    "start: {joints: [0, -45deg, 0, -135deg, 0, 90deg, 45deg]}\n"
    "limits: {acceleration: [6, 4, 6, 5, 8, 8, 8], velocity_scale: 0.8}\n"
    "waypoints:\n"
    "  - name: a\n"
    "    joints: [0.5, -0.5, 0.2, -2.0, 0.1, 1.2, 0.5]\n"
    "    scheme: time-optimal\n"
    "    velocity: VELOCITY\n"
    "  - name: b\n"
    "    joints: [1.0, 0.0, 0.0, -1.5, 0.0, 1.8, 0.9]\n"
    "    scheme: quintic\n"
    "    duration: 1.5\n"
)


def test_a_time_optimal_run_can_end_moving_into_the_next_segment(tmp_path):
    given = np.array([0.4, 0.2, 0.0, 0.3, 0.0, 0.2, 0.1])
    task = tmp_path / "moving_end.yaml"
    task.write_text(MOVING_END.replace("VELOCITY", str(given.tolist())))
    c = compile_task(task)
    assert c.report.ok
    t = float(c.plan.times[1])
    left, right = c.trajectory.sample(np.array([t - 1e-12, t]), 1)
    assert np.abs(right - given).max() <= 1e-9 and np.abs(left - given).max() <= 1e-9
    dense = np.linspace(0, t, 50_001)
    assert np.max(np.abs(c.trajectory.sample(dense, 1)) / c.plan.limits.velocity) <= 1 + 1e-6
    assert np.max(np.abs(c.trajectory.sample(dense, 2)) / c.plan.limits.acceleration) <= 1 + 1e-6
    # faster than starting the quintic from rest: the run does not brake to a stop
    task.write_text(MOVING_END.replace("    velocity: VELOCITY\n", ""))
    assert c.plan.times[1] < compile_task(task).plan.times[1]


def test_an_end_speed_beyond_the_limits_is_infeasible(tmp_path):
    task = tmp_path / "too_fast.yaml"
    task.write_text(MOVING_END.replace("VELOCITY", "[3, 0, 0, 0, 0, 0, 0]"))
    result = run_cli("check", str(task))
    assert result.exit_code == 1, result.output
    assert "end speed" in result.stderr and "exceeds the limits" in result.stderr
