"""IK along a sampled path (trajc.tracking): the coarse-to-fine predictor."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import compiled_example, pk_rows

from trajc import rotations, second_order
from trajc.robot import load, select_chain
from trajc.task import IkSettings

ROBOTS = Path(__file__).resolve().parent.parent / "robots"

ik = pytest.importorskip("trajc.ik")
tracking = pytest.importorskip("trajc.tracking")


def panda_path(n: int):
    """A solver for the Panda with a 10 cm tool, a smooth joint path of n samples at path
    coordinates s, the TCP poses along it, and seeds as a continuation gives them: the C²
    spline through nine of its configurations, off by ~1e-5 between them."""
    robot = select_chain(load(ROBOTS / "panda.urdf"), None, None)
    solver = ik.Solver.of(robot, rotations.pose(np.eye(3), [0, 0, 0.1]), IkSettings())
    s = np.linspace(0.0, 1.0, n)
    q0 = np.array([0.1, -0.6, 0.2, -2.2, 0.1, 1.7, 0.8])
    amplitude = np.array([0.5, 0.3, -0.4, 0.4, 0.6, -0.3, 0.7])
    path = q0 + amplitude * np.sin(np.pi * s)[:, None] + 0.2 * np.sin(5 * s)[:, None]
    every = np.r_[np.arange(0, n - 1, max(n // 8, 1)), n - 1]
    seeds = tracking._through(s[every], path[every], s)
    return solver, s, solver.tcp(path), seeds


def test_coarse_to_fine_meets_the_tolerances_with_fewer_pk_rows():
    solver, s, poses, seeds = panda_path(801)
    seed_pos, seed_rot = solver.errors(seeds, poses)
    assert np.median(np.maximum(seed_pos, seed_rot)) > 1e-6  # Newton alone needs several steps
    rows = pk_rows(solver)
    plain = solver.newton(poses, seeds, near=True)
    plain_rows = sum(rows)
    rows.clear()
    q, jac, pk_pose = tracking.solve_samples(solver, poses, seeds, s, "full")
    pos, rot = solver.errors(q, poses)  # numpy FK, the verifier
    assert pos.max() <= 1e-9 and rot.max() <= 1e-9
    assert sum(rows) <= 0.85 * plain_rows
    # the same branch and, for this redundant arm, the same null-space answer to ~1e-7 rad
    assert np.max(np.abs(q - plain[0])) <= 1e-6
    # pk's Jacobians and poses are those at the answers: evaluated there, or carried there
    # from the start over a step of ≤ CARRY_STEP (`second_order.carried`), to rounding
    again = solver.jacobian(q)
    assert np.max(np.abs(jac - again[0])) <= 1e-14 and np.max(np.abs(pk_pose - again[1])) <= 1e-14


def test_short_paths_and_holds_are_solved_directly_or_collapsed():
    solver, s, poses, seeds = panda_path(20)  # under 4 strides: Newton alone
    direct = solver.newton(poses, seeds, near=True)
    short = tracking.solve_samples(solver, poses, seeds, s, "full")
    assert all(np.array_equal(a, b) for a, b in zip(direct, short))
    # a hold: repeated path coordinates (and poses) collapse to one knot of the spline
    solver, s, poses, seeds = panda_path(200)
    hold = np.r_[np.arange(100), np.full(40, 100), np.arange(100, 200)]
    q = tracking.solve_samples(solver, poses[hold], seeds[hold], s[hold], "full")[0]
    pos, rot = solver.errors(q, poses[hold])
    assert pos.max() <= 1e-9 and rot.max() <= 1e-9
    assert np.ptp(q[100:141], axis=0).max() <= 1e-12


def test_no_spline_spans_a_break():
    """Where the path's derivatives may jump (a blend edge), the answers' spline would ring:
    each stretch between breaks has its own, and one too short for four coarse samples is
    solved from its seeds."""
    coarse, stretches = tracking._coarse_samples(200, np.array([50, 60]))
    assert stretches == [(0, 50), (60, 199)]
    assert coarse[50:61].all()
    assert coarse[[0, 8, 48, 68, 196, 199]].all()
    assert not coarse[1:8].any() and not coarse[61:68].any()
    assert np.count_nonzero(coarse) == 7 + 11 + 17 + 1  # 0..48, 50..60, 68..196, 199


def test_two_stretches_meet_at_a_break_with_one_slope(monkeypatch):
    """Where two stretches meet at a break, their splines share the slope there (the mean
    of their own: tracking._joined_slopes): a redundant arm's answers keep their seeds'
    null-space part, and with a slope of each its own the samples turned with a kink at
    the break (TIAGo's 497 rad/s³ jerk at a blend's jerk-phase end, ~30 beside it). On a
    smooth Panda path split at sample 400, the split's kink in the answers (their second
    difference from the unsplit ones' about the break) is a quarter of each spline on its
    own's (a slope jump gone; the curvature one a C¹ join leaves stays)."""
    solver, s, poses, seeds = panda_path(801)
    breaks = np.array([400])
    assert tracking._coarse_samples(len(s), breaks)[1] == [(0, 400), (400, 800)]
    unsplit = tracking.solve_samples(solver, poses, seeds, s, "full")[0]

    def kink() -> float:
        """The largest second difference, about the break, of how the split answers differ
        from the unsplit ones (the path is smooth: the split alone makes it)."""
        q = tracking.solve_samples(solver, poses, seeds, s, "full", breaks)[0]
        pos, rot = solver.errors(q, poses)
        assert pos.max() <= 1e-9 and rot.max() <= 1e-9
        return float(np.abs(np.diff(q - unsplit, 2, axis=0))[397:402].max())

    joined = kink()
    monkeypatch.setattr(tracking, "_joined_slopes", lambda *args: {})
    alone = kink()
    assert alone > 1e-10 and joined < alone / 3  # a slope jump gone, a curvature one left


def test_five_point_slopes_are_exact_for_quartics_on_each_side_of_a_break():
    """On uneven spacing, the slope of the quartic through five samples is exact for a
    quartic; none crosses a break, so a function whose second derivative jumps there (as a
    path's does at a blend edge) is exact on both sides and its two sides there agree; a
    stretch too short for five takes the three-point difference across its ends."""
    rng = np.random.default_rng(3)
    x = np.cumsum(rng.uniform(0.5, 1.5, 60)) * 1e-3
    xb = x[30]
    u = x - xb
    left, right = 2 + 3 * u - u**2 + 4 * u**3 - u**4, 2 + 3 * u + 5 * u**2 - 2 * u**3 + u**4
    y = np.where(x <= xb, left, right)[:, None] * [1.0, -2.0]
    slope = np.where(x <= xb, 3 - 2 * u + 12 * u**2 - 4 * u**3, 3 + 10 * u - 6 * u**2 + 4 * u**3)
    before, after = tracking.five_point_sides(y, x, np.array([30]))
    np.testing.assert_allclose(before, slope[:, None] * [1.0, -2.0], rtol=0, atol=1e-9)
    np.testing.assert_allclose(after, before, rtol=0, atol=1e-9)
    # across the break the three-point difference is off by ~h·Δy″: what a break keeps out
    assert np.abs(np.gradient(y[:, 0], x)[30] - 3) > 1e-3
    # a stretch of three samples between two breaks: the centred differences, both sides
    before, after = tracking.five_point_sides(y, x, np.array([30, 32]))
    three = np.gradient(y, x, axis=0)
    np.testing.assert_array_equal(before[30:33], three[30:33])
    np.testing.assert_array_equal(after[30:33], three[30:33])
    np.testing.assert_allclose(before[:29], slope[:29, None] * [1.0, -2.0], atol=1e-9)


def test_a_redundant_arms_pieces_move_as_its_set_points_do():
    """The rates' null-space part is the samples' own motion to fourth order: the quintic
    pieces between a Panda's 1 ms knots then carry the motion of the set-points, not a
    swing of their own. The three-point differences left 4e-6 rad/s of the samples' motion
    out of the rates (h²·q‴/6), and the pieces met it with a jerk swinging by 110 rad/s³
    (p99 within a piece, panda_shelf; its peak 175 rad/s³ where the set-points' accelerations
    change at 24); now 0.8 and 39."""
    compiled = compiled_example("panda_shelf.yaml")
    traj = compiled.trajectory
    from trajc.validate import kinematic_extremes

    jerk = kinematic_extremes(traj, 3)
    cartesian = np.zeros(len(traj.curve.durations), dtype=bool)
    for run in compiled.plan.runs:
        if run.first in compiled.plan.cartesian:
            t0, t1 = compiled.plan.times[run.first], compiled.plan.times[run.last]
            starts = traj.curve.breaks[:-1]
            cartesian |= (starts >= t0) & (starts < t1)
    assert cartesian.sum() > 1000
    spread = (jerk.hi - jerk.lo)[cartesian]
    assert np.percentile(spread, 99) < 5.0
    t = np.arange(0, traj.duration, 1e-3)
    set_point_jerk = np.abs(np.diff(traj.sample(t, 2), axis=0) / 1e-3).max()
    peak = np.maximum(np.abs(jerk.hi), np.abs(jerk.lo))[cartesian].max()
    assert peak < 2.5 * set_point_jerk


DATA = Path(__file__).resolve().parent / "data"


def solver_for(urdf: Path, tool: str | None = None):
    robot = select_chain(load(urdf), None, tool)
    offset = rotations.pose(rotations.rpy_matrix(np.array([0.3, -0.2, 0.5])), [0.02, -0.01, 0.1])
    return ik.Solver.of(robot, offset, IkSettings())


def moving(solver, n: int, seed: int):
    lo, hi = ik.sample_limits(solver.robot)
    rng = np.random.default_rng(seed)
    inside = 0.1 * (hi - lo)
    return rng.uniform(lo + inside, hi - inside, (n, len(lo))), rng.uniform(-1.5, 1.5, (n, len(lo)))


def rate_by_differences(solver, q, qd, h=1e-4):
    """d/dε J(q + ε·q̇)·q̇ at ε = 0, fourth order in h: the oracle for J̇·q̇."""
    twist = [
        np.einsum("nij,nj->ni", solver.jacobian(q + e * h * qd)[0], qd) for e in (-2, -1, 1, 2)
    ]
    return (twist[0] - 8 * twist[1] + 8 * twist[2] - twist[3]) / (12 * h)


@pytest.mark.parametrize(
    "urdf, tool",
    [
        (ROBOTS / "panda.urdf", None),
        (ROBOTS / "ur5e.urdf", None),
        (DATA / "gripper.urdf", "finger_a"),  # prismatic, continuous, prismatic
        (DATA / "gripper.urdf", "tcp"),  # a mimic finger: the differences
    ],
)
def test_jacobian_rate_is_the_derivative_of_the_twist_along_the_motion(urdf, tool):
    solver = solver_for(urdf, tool)
    q, qd = moving(solver, 6, 3)
    jac = solver.jacobian(q)[0]
    got = solver.jacobian_rate(q, qd, jac)
    want = rate_by_differences(solver, q, qd)
    scale = np.linalg.norm(want, axis=1, keepdims=True) + 1e-3
    assert np.max(np.abs(got - want) / scale) <= 1e-8
    # the TCP origin's acceleration at q̈ = 0, by the verifying numpy FK (second differences:
    # coarser), so the linear rows are those of the TCP point and not of the tool link's
    h = 1e-4
    p = [solver.tcp(q + e * h * qd)[:, :3, 3] for e in (-1, 0, 1)]
    accel = (p[0] - 2 * p[1] + p[2]) / h**2
    assert np.max(np.abs(got[:, :3] - accel)) <= 1e-5 * (1 + np.abs(accel).max())


def test_the_pure_rate_needs_no_pk_call_where_the_columns_are_the_chain():
    plain = solver_for(ROBOTS / "panda.urdf")
    mimic = solver_for(DATA / "gripper.urdf", "tcp")
    assert plain.kinematics.serial_columns and not mimic.kinematics.serial_columns
    for solver, calls in ((plain, 0), (mimic, 2)):
        q, qd = moving(solver, 4, 5)
        jac = solver.jacobian(q)[0]
        rows = pk_rows(solver)
        solver.jacobian_rate(q, qd, jac)
        assert len(rows) == calls


def held_by_differences(solver, q, qd, times, twists_at, constraint, length_scale, steps):
    """Second-order IK as trajc did it before J̇·q̇ was analytic (the oracle): b = d/dt of
    V_c(t) − J_c(q)·q̇ by differences along (q ± h·q̇, t ± h), one-sided at steps and ends
    with a second pass on the first pass's q̈."""
    n = len(times)
    h = np.full(n, 1e-6)
    quarter = 0.25 * np.diff(times)
    h[:-1], h[1:] = np.minimum(h[:-1], quarter), np.minimum(h[1:], quarter)
    h = (times + h) - times

    def held(offsets, index, qdd=None):
        qq = q[index] + offsets[:, None] * qd[index]
        if qdd is not None:
            qq = qq + 0.5 * offsets[:, None] ** 2 * qdd
        jac, pose = solver.jacobian(qq)
        r = ik.constrained_rows(jac, pose, constraint)
        c = ik.constrained_twist(twists_at(times[index] + offsets), pose, constraint)
        return c - np.einsum("nij,nj->ni", r, qd[index])

    everywhere = np.arange(n)
    central = (held(h, everywhere) - held(-h, everywhere)) / (2 * h[:, None])
    after, before = central.copy(), central.copy()
    k = np.nonzero(steps | (everywhere == 0) | (everywhere == n - 1))[0]
    jac, pose = solver.jacobian(q)
    rows = ik.constrained_rows(jac, pose, constraint)
    rank = solver.rank(constraint)
    hk = h[k]
    at = held(np.zeros_like(hk), k)
    qdd_after = qdd_before = None
    for _ in range(2):
        ahead1, behind1 = held(hk, k, qdd_after), held(-hk, k, qdd_before)
        ahead2, behind2 = held(2 * hk, k, qdd_after), held(-2 * hk, k, qdd_before)
        after[k] = (-3 * at + 4 * ahead1 - ahead2) / (2 * hk[:, None])
        before[k] = (3 * at - 4 * behind1 + behind2) / (2 * hk[:, None])
        zero = np.zeros((len(k), q.shape[1]))
        qdd_after = tracking._rates(rows[k], after[k], zero, rank, length_scale)[0]
        qdd_before = tracking._rates(rows[k], before[k], zero, rank, length_scale)[0]
    before[0], after[-1] = after[0], before[-1]
    # the null-space part: the rates' own change, five samples a side (tracking's estimate)
    null_sides = tracking.five_point_sides(qd, times, np.nonzero(steps)[0])
    for null in null_sides:
        null[[0, -1]] = 0.0
    return tuple(
        tracking._rates(rows, b, null, rank, length_scale)[0]
        for b, null in zip((before, after), null_sides, strict=True)
    )


@pytest.mark.parametrize(
    "urdf, tool, constraint",
    [
        (ROBOTS / "panda.urdf", None, "full"),
        (ROBOTS / "panda.urdf", None, "axis"),
        (ROBOTS / "panda.urdf", None, "position"),
        (ROBOTS / "ur5e.urdf", None, "full"),
        (ROBOTS / "so101.urdf", None, "axis"),  # rank 4 for 5 rows: truncated pseudo-inverse
        (DATA / "gripper.urdf", "tcp", "position"),  # a mimic finger: J̇·q̇ by differences
    ],
)
def test_second_order_ik_agrees_with_differences_along_the_motion(urdf, tool, constraint):
    """The path: a smooth joint motion q(t); its TCP twists V(t) = J(q(t))·q̇(t). The knots'
    rates are that motion's own, so J·q̈ = b holds with the motion's q̈ wherever the rows
    determine it; the accelerations must match the differences of before at 1e-8."""
    solver = solver_for(urdf, tool)
    lo, hi = ik.sample_limits(solver.robot)
    span = np.minimum(hi - lo, 2.0)  # well inside the limits and away from singularities
    mid, half = (lo + hi) / 2 + 0.3 * span, 0.2 * span
    phase = np.arange(len(lo))

    def motion(t, order):
        w = 1.3 + 0.2 * phase
        return [
            mid + half * np.sin(w * t[:, None] + phase),
            half * w * np.cos(w * t[:, None] + phase),
        ][order]

    def twists_at(t):
        return np.einsum("nij,nj->ni", solver.jacobian(motion(t, 0))[0], motion(t, 1))

    times = np.linspace(0.0, 0.4, 41)
    q, qd = motion(times, 0), motion(times, 1)
    steps = np.zeros(len(times), dtype=bool)
    steps[17] = True  # one-sided there: both sides of a smooth path agree
    args = (solver, q, qd, times, twists_at, constraint, solver.length_scale, steps)
    got = tracking.track_accelerations(*args)
    want = held_by_differences(*args)
    for g, w in zip(got, want, strict=True):
        scale = np.linalg.norm(w, axis=1, keepdims=True) + 1e-6
        assert np.max(np.abs(g - w) / scale) <= 1e-8
    assert np.max(np.abs(got[0][17] - got[1][17])) <= 1e-6 * np.abs(got[1][17]).max()


def test_the_columns_cross_product_is_numpys_bitwise():
    """`second_order._cross` (the derivative's cross products without np.cross's axis moves) gives
    np.cross's bits, one row and many."""
    rng = np.random.default_rng(3)
    for shape in ((3, 7, 1), (3, 6, 500)):
        a, b = rng.normal(size=shape), rng.normal(size=shape)
        assert np.array_equal(second_order._cross(a, b, np.empty(shape)), np.cross(a, b, axis=0))


def test_the_jacobian_derivative_is_the_column_formula_bitwise():
    """`second_order.jacobian_derivative` works joint by row (6, n, N) for speed; its bits are those
    of the column formula written on (N, 6, n) with np.cross and cumulative sums."""
    rng = np.random.default_rng(4)
    for rows in (1, 300):
        jac, dq = rng.normal(size=(rows, 6, 7)), 1e-3 * rng.normal(size=(rows, 7))
        jv, jw = jac[:, :3], jac[:, 3:]
        v_of, w_of = jv * dq[:, None, :], jw * dq[:, None, :]
        w_before = np.cumsum(w_of, axis=2) - w_of
        v_from = np.cumsum(v_of[:, :, ::-1], axis=2)[:, :, ::-1]
        dv = np.cross(w_before, jv, axis=1) + np.cross(jw, v_from, axis=1)
        want = np.concatenate([dv, np.cross(w_before, jw, axis=1)], axis=1)
        got = second_order.jacobian_derivative(jac, dq)
        assert np.array_equal(got, want) and np.array_equal(np.signbit(got), np.signbit(want))


def test_jacobian_and_pose_carried_over_a_small_step_are_pks_there():
    solver = solver_for(ROBOTS / "panda.urdf")
    q, direction = moving(solver, 5, 7)
    jac, pose = solver.jacobian(q)
    for size in (1e-8, 1e-5):
        dq = size * direction / np.abs(direction).max(axis=1, keepdims=True)
        got_jac, got_pose = second_order.carried(jac, pose, dq)
        want_jac, want_pose = solver.jacobian(q + dq)
        # first order: the remainder is size² (times the reach), rounding at CARRY_STEP
        bound = 1e-14 + 2 * size**2
        assert np.max(np.abs(got_jac - want_jac)) <= bound
        assert np.max(np.abs(got_pose - want_pose)) <= bound


def _as_if_pk_evaluated_every_step(solver, poses, starts, carried, rows, monkeypatch):
    """The carried answers, Jacobians and poses are pk's at every step, to rounding, which
    costs two pk rows a start; numpy FK verifies them."""
    q, jac, pose = carried
    rows.clear()
    monkeypatch.setattr(ik, "CARRY_STEP", 0.0)  # every step evaluated by pk, as before
    q_pk, jac_pk, pose_pk = solver.newton(poses, starts, near=True)
    assert sum(rows) == 2 * len(starts)
    assert np.max(np.abs(q - q_pk)) <= 1e-15
    assert np.max(np.abs(jac - jac_pk)) <= 1e-14 and np.max(np.abs(pose - pose_pk)) <= 1e-14
    pos, rot = solver.errors(q, poses)  # numpy FK verifies
    assert pos.max() <= 1e-12 and rot.max() <= 1e-12


def test_a_close_start_takes_its_one_step_without_a_second_pk_evaluation(monkeypatch):
    """Samples whose starts are already inside the goal (the predictor's, ~1e-11 off) take
    the one step every close start takes; their Jacobian and pose are carried there, not
    evaluated again: the same answers as with the evaluation, for half the pk rows."""
    solver, _, poses, seeds = panda_path(200)
    answers = solver.newton(poses, solver.newton(poses, seeds, near=True)[0], near=True)[0]
    rng = np.random.default_rng(0)
    starts = answers + 1e-12 * rng.standard_normal(answers.shape)  # inside the goal
    rows = pk_rows(solver)
    q, jac, pose = solver.newton(poses, starts, near=True)
    assert sum(rows) == len(starts)  # pk at the starts only
    assert np.all(q != starts)  # every row stepped
    _as_if_pk_evaluated_every_step(solver, poses, starts, (q, jac, pose), rows, monkeypatch)


def test_a_small_step_from_outside_the_goal_is_judged_at_its_carried_pose(monkeypatch):
    """Starts a few 1e-9 off (outside the goal, as a coarse sample's last step or a fine
    sample beside a break) step at most CARRY_STEP: pk's Jacobian and pose are carried
    there and the step judged by the error at the carried pose, no second pk evaluation;
    the same answers, Jacobians and poses as with it, to rounding."""
    solver, _, poses, seeds = panda_path(200)
    answers = solver.newton(poses, solver.newton(poses, seeds, near=True)[0], near=True)[0]
    rng = np.random.default_rng(1)
    # every joint 3e-9 off: a step no longer than |dq| = 8e-9 (the least-norm step)
    starts = answers + 3e-9 * rng.choice([-1.0, 1.0], answers.shape)
    err = ik.residual(*solver.jacobian(starts), poses, "full")[0]
    outside = np.linalg.norm(err, axis=1) > 0.5 * solver.options.position_tolerance
    assert np.mean(outside) >= 0.9  # outside the goal, most of them
    rows = pk_rows(solver)
    q, jac, pose = solver.newton(poses, starts, near=True)
    assert sum(rows) == len(starts)  # pk at the starts only
    _as_if_pk_evaluated_every_step(solver, poses, starts, (q, jac, pose), rows, monkeypatch)


@pytest.mark.parametrize("rows", [3, 6, 7])
def test_rates_by_one_solve_are_the_pseudo_inverses(rows):
    """`tracking._rates` (one solve with the Gram matrix, no inverse): J⁺·V + (I − J⁺J)·fd
    by numpy's pseudo-inverse, for a redundant (3, 6 rows of 7 joints), square and tall J."""
    rng = np.random.default_rng(rows)
    n = 6 if rows == 7 else 7
    j = rng.normal(size=(50, rows, n))
    twist, fd = rng.normal(size=(50, rows)), rng.normal(size=(50, n))
    pinv = np.linalg.pinv(j)
    want = np.einsum("nij,nj->ni", pinv, twist)
    want += fd - np.einsum("nij,nj->ni", pinv @ j, fd)
    got, manip = tracking._rates(j, twist, fd, min(rows, n), 1.0)
    assert np.max(np.abs(got - want)) <= 1e-10 * np.abs(want).max()
    sv = np.linalg.svd(j, compute_uv=False)
    assert np.allclose(manip, np.prod(sv, axis=1), rtol=1e-10)


@pytest.mark.parametrize("threshold", [1e-2, 0.15, 0.3])
def test_path_sigma_min_is_sigma_min_wherever_a_window_or_the_threshold_reads_it(threshold):
    """`ik.path_sigma_min` computes σ at a few samples and bounds the rest (Weyl): each
    window's least, where it lies, and every comparison with the threshold are bitwise those
    of `sigma_min` at every sample, and no bound exceeds the σ it stands for. Thresholds
    below, inside and above the path's range of σ; windows that share their ends, as
    segments do, one shorter than the stride, the whole path, and one that leaves most of
    it to the path's own least."""
    robot = select_chain(load(ROBOTS / "panda.urdf"), None, None)
    solver = ik.Solver.of(robot, rotations.pose(np.eye(3), [0, 0, 0.1]), IkSettings())
    s = np.linspace(0.0, 1.0, 1201)
    q = np.array([0.1, -0.6, 0.2, -2.2, 0.1, 1.7, 0.8]) + np.outer(
        np.sin(2 * np.pi * s), [0.5, 0.9, -0.4, 1.2, 0.6, -0.9, 0.7]
    )
    jac = solver.jacobian(q)[0]
    scale = solver.length_scale
    everywhere = ik.sigma_min(jac, scale, 6)
    assert everywhere.min() < 0.15 < everywhere.max()
    windows = [(0, 400), (400, 405), (405, 1000), (1000, 1200)]
    for given in (windows, [(0, 1200)], [(100, 300)]):  # the last leaves most uncovered
        got = ik.path_sigma_min(jac, scale, 6, given, threshold)
        assert np.all(got <= everywhere)
        assert np.argmin(got) == np.argmin(everywhere) and got.min() == everywhere.min()
        assert np.array_equal(got < threshold, everywhere < threshold)
        for a, b in given:
            assert np.argmin(got[a : b + 1]) == np.argmin(everywhere[a : b + 1])
            assert got[a : b + 1].min() == everywhere[a : b + 1].min()
        if threshold < everywhere.min():  # below it every sample must be exact
            assert np.count_nonzero(got == everywhere) < 0.6 * len(s)  # most spared
