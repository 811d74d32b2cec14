"""pytorch-kinematics chain in float64, batch IK: accuracy, success and determinism."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import compiled_example, pk_rows

from trajc import rotations
from trajc.robot import load, select_chain
from trajc.task import IkSettings

ROBOTS = Path(__file__).resolve().parent.parent / "robots"

ik = pytest.importorskip("trajc.ik")
kinematics = pytest.importorskip("trajc.kinematics")
continuation = pytest.importorskip("trajc.continuation")


def chain(name: str):
    return select_chain(load(ROBOTS / f"{name}.urdf"), None, None)


def random_q(robot, n: int, seed: int) -> np.ndarray:
    lo, hi = ik.sample_limits(robot)
    # stay inside the limits so the targets are reachable without touching a bound
    return np.random.default_rng(seed).uniform(lo + 0.05, hi - 0.05, (n, len(lo)))


@pytest.mark.parametrize("name", ["planar2r", "ur5e", "panda"])
def test_pk_fk_matches_yourdfpy(name):
    yourdfpy = pytest.importorskip("yourdfpy")
    robot = chain(name)
    kin = kinematics.Kinematics.of(robot)
    model = yourdfpy.URDF.load(str(ROBOTS / f"{name}.urdf"), load_meshes=False)
    q = random_q(robot, 20, 1)
    ours = kin.fk(q)
    for k in range(len(q)):
        model.update_cfg(dict(zip(robot.actuated, q[k])))
        theirs = model.get_transform(robot.tool, robot.base)
        assert np.max(np.abs(ours[k] - theirs)) <= 1e-12


@pytest.mark.parametrize("name", ["ur5e", "panda"])
def test_jacobian_matches_finite_differences(name):
    robot = chain(name)
    solver = ik.Solver.of(robot, rotations.pose(np.eye(3), [0, 0, 0.1]), IkSettings())
    q = random_q(robot, 3, 2)
    jac, pose = solver.jacobian(q)
    h = 1e-6
    for j in range(robot.n_joints):
        dq = np.zeros(robot.n_joints)
        dq[j] = h
        plus, minus = solver.tcp(q + dq), solver.tcp(q - dq)
        v = (plus[:, :3, 3] - minus[:, :3, 3]) / (2 * h)
        w = rotations.log(plus[:, :3, :3] @ np.swapaxes(minus[:, :3, :3], 1, 2)) / (2 * h)
        assert np.allclose(jac[:, :3, j], v, atol=1e-7)
        assert np.allclose(jac[:, 3:, j], w, atol=1e-7)
    assert np.allclose(pose, solver.tcp(q), atol=1e-14)


@pytest.mark.parametrize(("name", "restarts"), [("ur5e", 8), ("panda", 24)])
def test_round_trip_random_reachable_poses(name, restarts):
    robot = chain(name)
    options = IkSettings(restarts=restarts)
    solver = ik.Solver.of(robot, np.eye(4), options)
    targets = solver.tcp(random_q(robot, 60, 3))
    seeds = np.zeros((len(targets), 0, robot.n_joints))
    found = solver.solve(targets, seeds)
    solved = found.ok.any(axis=1)
    assert solved.all(), f"{np.count_nonzero(~solved)} of {len(targets)} unsolved"
    best = np.argmax(found.ok, axis=1)
    rows = np.arange(len(targets))
    q = found.q[rows, best]
    # verified independently: numpy FK of the answer against the target
    err = rotations.pose_error(robot.fk(q), targets)
    assert np.max(np.linalg.norm(err[:, :3], axis=1)) <= 1e-9
    assert np.max(np.linalg.norm(err[:, 3:], axis=1)) <= 1e-9
    lower, upper = robot.limit_array("lower"), robot.limit_array("upper")
    assert np.all((q >= lower) & (q <= upper))


def test_answers_do_not_depend_on_batch_composition():
    robot = chain("panda")
    solver = ik.Solver.of(robot, np.eye(4), IkSettings(restarts=6))
    targets = solver.tcp(random_q(robot, 12, 4))
    keys = np.arange(100, 112)
    none = np.zeros((12, 0, 7))
    together = solver.solve(targets, none, target_key=keys)
    alone = solver.solve(targets[5:6], none[5:6], target_key=keys[5:6])
    assert together.q[5].tobytes() == alone.q[0].tobytes()
    reordered = solver.solve(targets[::-1], none, target_key=keys[::-1])
    assert reordered.q[::-1].tobytes() == together.q.tobytes()


def test_position_only_on_the_planar_arm():
    robot = chain("planar2r")
    solver = ik.Solver.of(robot, np.eye(4), IkSettings(restarts=4))
    target = solver.tcp(np.array([[0.3, 1.1]]))
    target[:, :3, :3] = np.eye(3)  # an orientation the arm cannot take: ignored when free
    found = solver.solve(target, np.zeros((1, 0, 2)), constraint="position")
    assert found.ok.any()
    q = found.q[0, np.argmax(found.ok[0])]
    assert np.linalg.norm(robot.fk(q)[:3, 3] - target[0, :3, 3]) <= 1e-9


def test_pk_core_import_leaves_the_full_package_importable():
    """trajc.kinematics loads pk's chain modules without pk's __init__ (0.7 s of imports);
    a later plain import must still give the whole package, sharing those modules."""
    import subprocess
    import sys

    code = (
        "import sys, trajc.kinematics as k; "
        "assert 'pytorch_kinematics.ik' not in sys.modules; "
        "import pytorch_kinematics as pk; "
        "assert pk.SerialChain is k._pk_chain.SerialChain; "
        "assert callable(pk.build_chain_from_urdf) and hasattr(pk, 'PseudoInverseIK'); "
        "print('ok')"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.stdout.strip() == "ok", out.stderr


# --- 5-DoF arms: the rank the arm has for the constraints, σ of that rank, the range check ---

EXAMPLES = ROBOTS.parent / "examples"
SO101_TASK = """\
robot: {robot}
controller: {{rate: 100}}
{ik}start: {{joints: [0, 0, 0, 0, 0]}}
waypoints:
  - name: above
    pose: {{xyz: [{a}], tool_axis: [{axis}]}}
    duration: 2.0
  - name: there
    pose: {{xyz: [{b}], tool_axis: [{axis}]}}
    duration: 1.5
    space: cartesian
"""
TOLERANCES = "ik: {position_tolerance: 1e-6 m, orientation_tolerance: 1e-5 rad}\n"


def so101_task(tmp_path, a, b, axis="0, 0, -1", ik_line=TOLERANCES):
    path = tmp_path / "so101.yaml"
    path.write_text(SO101_TASK.format(robot=ROBOTS / "so101.urdf", ik=ik_line, a=a, b=b, axis=axis))
    return path


def test_rank_is_the_arms_for_the_constraints():
    so101 = ik.Solver.of(chain("so101"), np.eye(4), IkSettings())
    # its wrist roll turns (nearly) about the tool axis: position + axis is rank 4 of 5
    assert {c: so101.rank(c) for c in ("full", "axis", "position")} == {
        "full": 5,
        "axis": 4,
        "position": 3,
    }
    ur5e = ik.Solver.of(chain("ur5e"), np.eye(4), IkSettings())
    assert (ur5e.rank("full"), ur5e.rank("axis")) == (6, 5)
    assert ik.Solver.of(chain("panda"), np.eye(4), IkSettings()).rank("full") == 6


def test_sigma_of_the_rank_and_the_range_of_the_jacobian():
    solver = ik.Solver.of(chain("so101"), np.eye(4), IkSettings())
    q = np.array([[0.0, 0.6, 0.2, 0.6, 0.0]])
    jac, pose = solver.jacobian(q)
    rows = ik.constrained_rows(jac, pose, "axis")
    scale = solver.length_scale
    assert ik.sigma_min(rows, scale)[0] < 0.02  # the weak fifth direction
    assert ik.sigma_min(rows, scale, 4)[0] > 0.1  # what the arm has: far from singular
    # a twist the joints make is in the range; sideways with the tool axis held is not
    made = ik.constrained_twist(jac @ np.array([0.1, -0.2, 0.3, 0.4, 0.0]), pose, "axis")
    sideways = ik.constrained_twist(np.array([[0.0, 0.1, 0, 0, 0, 0]]), pose, "axis")
    assert ik.off_range(rows, made, 4, scale)[0] < 1e-3
    assert ik.off_range(rows, sideways, 4, scale)[0] > 0.1


def test_so101_example_picks_with_a_tool_axis_along_a_10_cm_line():

    compiled = compiled_example("so101_pick.yaml")
    assert compiled.report.ok, [v.message(True) for v in compiled.report.violations]
    lines = [s for s in compiled.trajectory.segments if s.cartesian is not None]
    assert [round(s.cartesian.length, 12) for s in lines] == [0.1, 0.1]
    for seg in lines:
        assert seg.cartesian.sigma_min > 0.1  # σ of rank 4, not the absent fifth
        assert seg.cartesian.position_error <= 1e-6
        assert seg.cartesian.orientation_error <= 1e-5
    # the wrist roll, free about the axis, stays put instead of wandering
    q = compiled.trajectory.sample(np.linspace(0, compiled.trajectory.duration, 200))
    assert np.ptp(q[:, 4]) < 0.05


def test_a_line_the_5dof_arm_cannot_make_says_so(tmp_path):
    from trajc.compiler import compile_task

    # a tilted tool axis the arm has (its own FK), then sideways: its plane would have to turn
    tcp = chain("so101").fk(np.array([0.0, 0.6, 0.2, 0.6, 0.0]))
    p, z = tcp[:3, 3], tcp[:3, 2]

    def text(v):
        return ", ".join(repr(float(x)) for x in v)

    task = so101_task(
        tmp_path,
        text(p),
        text(p + [0, 0.1, 0]),
        text(z),
    )
    refused = compile_task(task, None, None, False).report.infeasible
    assert len(refused) == 1 and "cannot keep the tool axis along this line" in refused[0].message
    # the same line with a vertical axis is one it can make (the pan turns the plane)
    ok = so101_task(tmp_path, "0.2, -0.05, 0.0", "0.2, 0.05, 0.0")
    assert compile_task(ok, None, None, False).report.ok


def test_a_way_point_missed_by_a_hair_names_the_constraint_and_the_tolerance(tmp_path):
    from trajc.compiler import compile_task

    task = so101_task(tmp_path, "0.2, 0.0, 0.05", "0.2, 0.0, -0.05", ik_line="")  # a vertical axis
    refused = compile_task(task, None, None, False).report.infeasible
    assert refused, "the way-point is missed by a hair: infeasible"
    text = str(refused[0])
    assert "misses the tool axis by 3." in text and "rank 4 for these 5 constraints" in text
    assert "orientation_tolerance: 1e-05 rad" in text


def test_newton_from_a_known_start_gives_the_same_answer_without_computing_it_again():
    """`start` (pk's Jacobian and pose at q, as a previous call returned them) saves the
    first pk call and changes nothing: the continuation relies on both."""
    robot = chain("panda")
    solver = ik.Solver.of(robot, rotations.pose(np.eye(3), [0, 0, 0.1]), IkSettings())
    q0 = random_q(robot, 4, 5)
    targets = solver.tcp(q0 + 0.01)
    plain = solver.newton(targets, q0, near=True)
    calls = pk_rows(solver)
    known = solver.jacobian(q0)
    calls.clear()
    again = solver.newton(targets, q0, near=True, start=known)
    assert all(np.array_equal(a, b) for a, b in zip(plain, again))
    assert len(calls) >= 1
    iterations = len(calls)
    calls.clear()
    solver.newton(targets, q0, near=True)
    assert len(calls) == iterations + 1  # the start's own call, saved above
    # and the pose returned is pk's at the answer
    assert np.array_equal(again[2], solver.jacobian(again[0])[1])


def test_pk_runs_on_one_thread_and_puts_the_callers_setting_back():
    import torch

    robot = chain("ur5e")
    kin = kinematics.Kinematics.of(robot)
    before = torch.get_num_threads()
    seen = []
    forward = kin.chain.forward_kinematics

    def spy(q):
        seen.append(torch.get_num_threads())
        return forward(q)

    kin.chain.forward_kinematics = spy
    try:
        torch.set_num_threads(2)
        kin.fk(random_q(robot, 3, 0))
        assert seen == [kinematics.PK_THREADS] and torch.get_num_threads() == 2
    finally:
        torch.set_num_threads(before)
        kin.chain.forward_kinematics = forward


def test_pk_calls_run_in_inference_mode_with_the_same_answers(monkeypatch):
    """pk's calls skip autograd's bookkeeping (kinematics._pk_calls): the same bits as a
    plain call, and torch's mode is the caller's again after."""
    import torch

    robot = chain("panda")
    kin = kinematics.Kinematics.of(robot)
    q = random_q(robot, 50, 8)
    modes = []
    pk_jacobian = kin.chain.jacobian

    def spy(th, **kwargs):
        modes.append(torch.is_inference_mode_enabled())
        return pk_jacobian(th, **kwargs)

    monkeypatch.setattr(kin.chain, "jacobian", spy)
    jac, pose = kin.jacobian(q)
    assert modes == [True] and not torch.is_inference_mode_enabled()
    plain_jac, plain_pose = pk_jacobian(torch.from_numpy(q), ret_eef_pose=True)
    assert np.array_equal(jac, plain_jac.numpy()) and np.array_equal(pose, plain_pose.numpy())


def test_the_chain_of_own_frames_is_pks_deep_copied_one():
    """build_chain's frames copy shallowly where pk's SerialChain deep-copies them
    (kinematics._OwnFrame): the chain has the same frames, joints and offsets, and its FK
    and Jacobians are the same bits as a chain of pk's own deep-copied frames; the robot's
    chain built twice shares no frame."""
    import torch

    for name in ("panda", "ur5e"):
        robot = chain(name)
        own = kinematics.build_chain(robot)
        deep = kinematics.build_chain(robot, kinematics.pk_frame.Frame)
        assert all(type(f) is kinematics._OwnFrame for f in own._serial_frames)
        assert own.get_joint_parameter_names() == deep.get_joint_parameter_names()
        assert [f.name for f in own._serial_frames] == [f.name for f in deep._serial_frames]
        q = torch.from_numpy(random_q(robot, 64, 9))
        with torch.inference_mode():
            for a, b in zip(
                own.jacobian(q, ret_eef_pose=True), deep.jacobian(q, ret_eef_pose=True)
            ):
                assert torch.equal(a, b)
            fk_own = own.forward_kinematics(q, end_only=False)
            fk_deep = deep.forward_kinematics(q, end_only=False)
        assert fk_own.keys() == fk_deep.keys()
        assert all(torch.equal(fk_own[k].get_matrix(), fk_deep[k].get_matrix()) for k in fk_own)
        again = kinematics.build_chain(robot)
        assert not {id(f) for f in own._serial_frames} & {id(f) for f in again._serial_frames}


def test_pk_in_chunks_of_rows_is_bitwise_one_call(monkeypatch):
    """Long batches go to pk PK_ROWS rows at a time (cache-sized tensors); every row's
    Jacobian and pose are the same bits as from one call over all rows."""
    robot = chain("panda")
    kin = kinematics.Kinematics.of(robot)
    q = random_q(robot, 1000, 6)
    whole = kin.jacobian(q)
    calls = []
    pk_jacobian = kin.chain.jacobian

    def counted(th, **kwargs):
        calls.append(len(th))
        return pk_jacobian(th, **kwargs)

    monkeypatch.setattr(kinematics, "PK_ROWS", 300)
    monkeypatch.setattr(kin.chain, "jacobian", counted)
    chunked = kin.jacobian(q)
    assert calls == [300, 300, 300, 100]
    assert all(np.array_equal(a, b) for a, b in zip(whole, chunked))


def _benchmark_start():
    """bench_cartesian_ik's start pose on the Panda: the solver, the target (1, 4, 4) and
    the seed (1, 1, 7)."""
    robot = chain("panda")
    solver = ik.Solver.of(robot, rotations.pose(np.eye(3), [0, 0, 0.1034]), IkSettings())
    target = rotations.pose(rotations.rpy_matrix([np.pi, 0, 0]), [0.45, -0.15, 0.35])[None]
    return solver, target, np.deg2rad([[[0, -45, 0, -135, 0, 90, 45]]])


def test_crawling_starts_are_let_go_and_the_closest_answer_stays(monkeypatch):
    """The benchmark's start pose: many of the Panda's 25 random starts creep along joint
    limits 0.1-1 off to the last of 200 Newton iterations. Let go (ik.CRAWL_ERROR), the
    multi-start takes a fraction of the iterations; a start that meets the tolerances with
    the rule meets them bitwise the same without it (each start iterates on its own); the
    few late escapes it loses are not the answer closest to the seed."""
    solver, target, seed = _benchmark_start()
    calls = pk_rows(solver)

    def closest(found):
        ok = np.nonzero(found.ok[0])[0]
        return found.q[0, ok[np.argmin(np.linalg.norm(found.q[0, ok] - seed[0], axis=1))]]

    let_go = solver.solve(target, seed, "full", np.array([7]))
    with_rule = len(calls)
    calls.clear()
    monkeypatch.setattr(ik, "CRAWL_ERROR", np.inf)
    kept = solver.solve(target, seed, "full", np.array([7]))
    assert with_rule < len(calls) / 2
    assert np.count_nonzero(let_go.ok) >= 8
    assert np.all(kept.ok[let_go.ok])
    assert np.array_equal(kept.q[let_go.ok], let_go.q[let_go.ok])
    assert np.array_equal(closest(kept), closest(let_go))


def test_starts_held_at_a_limit_and_crawlers_let_go_early_find_the_same_answers(monkeypatch):
    """The benchmark's start pose: two of the Panda's random starts converge with joint 2 at
    its limit, linearly while the limit clips their steps; held there (ik.HOLD_ERROR) they
    converge in a few steps, and the crawlers checked every CRAWL_ITERATIONS after the
    first STALL_ITERATIONS are let go at 35, not 50: far fewer pk calls, the same starts
    meet the tolerances, at the same answers but for the held ones, which the 7-DoF arm's
    self-motion may take a little way along (1.8e-5 rad)."""
    solver, target, seed = _benchmark_start()
    calls = pk_rows(solver)

    now = solver.solve(target, seed, "full", np.array([7]))
    with_rules = len(calls)
    calls.clear()
    monkeypatch.setattr(ik, "HOLD_ERROR", 0.0)
    monkeypatch.setattr(ik, "CRAWL_ITERATIONS", ik.STALL_ITERATIONS)
    before = solver.solve(target, seed, "full", np.array([7]))
    assert with_rules <= len(calls) - 15
    assert np.count_nonzero(now.ok) >= 8
    assert np.array_equal(now.ok, before.ok)
    moved = np.max(np.abs(now.q - before.q), axis=2)[now.ok]
    assert np.count_nonzero(moved) <= 2 and np.max(moved) <= 1e-4


def _line(solver, q0, length, n):
    """TCP poses along a straight line of `length` m from FK of q0, orientation held, at n+1
    equally spaced fractions: (poses(s), fractions)."""
    start = solver.tcp(q0[None])[0]
    direction = np.array([0.3, -0.8, 0.5]) / np.linalg.norm([0.3, -0.8, 0.5])

    def poses(s):
        out = np.repeat(start[None], len(s), axis=0)
        out[:, :3, 3] += np.asarray(s)[:, None] * length * direction
        return out

    return poses, np.linspace(0.0, 1.0, n + 1)


@pytest.mark.parametrize("name", ["ur5e", "panda"])
def test_the_coarse_continuation_takes_one_pk_call_a_block_on_the_same_branch(name):
    """Coarse steps then one batch refinement (`follow` with coarse on) against plain Newton
    at every sample: the same branch (a 6-DoF arm's unique answer to 1e-9; the Panda's null
    space drifts differently by a little), every answer within the tolerances by numpy FK,
    and ~1 pk call per FOLLOW_BLOCK samples where plain Newton takes ~3 per sample."""
    robot = chain(name)
    solver = ik.Solver.of(robot, rotations.pose(np.eye(3), [0, 0, 0.1]), IkSettings())
    q0 = {"ur5e": [0.3, -1.4, 1.6, -1.8, -1.5, 0.4], "panda": [0.1, -0.5, 0.2, -2.2, 0.1, 1.8, 0.8]}
    poses, fractions = _line(solver, np.array(q0[name]), 0.3, 15)
    calls = pk_rows(solver)
    start = np.array(q0[name])
    plain = continuation.follow(solver, poses, start, fractions, "full", 1.0, coarse=False)
    plain_calls = len(calls)
    calls.clear()
    found = continuation.follow(solver, poses, start, fractions, "full", 1.0)
    assert plain.failure is None and found.failure is None
    assert np.array_equal(found.s, plain.s) and np.array_equal(found.q[0], plain.q[0])
    pos, rot = solver.errors(found.q[1:], poses(found.s[1:]))
    assert pos.max() <= 1e-12 and rot.max() <= 1e-12
    assert np.max(np.abs(found.q - plain.q)) <= (1e-9 if name == "ur5e" else 1e-2)
    blocks = -(-(len(fractions) - 1) // continuation.FOLLOW_BLOCK)
    assert len(calls) <= blocks + 4 and len(calls) < plain_calls / 5, len(calls)


def test_a_block_is_taken_up_to_its_first_miss_and_the_next_starts_there(monkeypatch):
    """A coarse block whose third sample misses (its pose error said above FOLLOW_COARSE): the
    two before it are taken, the next block starts at the missed one (from pk's evaluation
    at the second's answer), no sample needs plain Newton, and every answer is within the
    tolerances."""
    robot = chain("panda")
    solver = ik.Solver.of(robot, rotations.pose(np.eye(3), [0, 0, 0.1]), IkSettings())
    q0 = np.array([0.1, -0.5, 0.2, -2.2, 0.1, 1.8, 0.8])
    poses, fractions = _line(solver, q0, 0.3, 15)
    block = continuation._coarse_block
    firsts: list[float] = []  # each block's first target (its x)
    missed: list[float] = []

    def third_misses(solver_, targets, q, known, constraint):
        out = block(solver_, targets, q, known, constraint)
        firsts.append(float(targets[0][0, 3]))
        if len(targets) > 2:
            out[3][2] = False
            missed.append(float(targets[2][0, 3]))
        return out

    plain_rows: list[float] = []
    newton = ik.Solver.newton

    def watched(self, targets, q, constraint="full", iterations=None, near=False, start=None):
        if iterations == 60:  # the plain step's
            plain_rows.extend(float(t[0, 3]) for t in targets)
        return newton(self, targets, q, constraint, iterations, near, start)

    monkeypatch.setattr(continuation, "_coarse_block", third_misses)
    monkeypatch.setattr(ik.Solver, "newton", watched)
    found = continuation.follow(solver, poses, q0, fractions, "full", 1.0)
    assert found.failure is None and np.array_equal(found.s, fractions)
    assert len(missed) >= 3 and plain_rows == []
    assert set(missed) <= set(firsts[1:])
    pos, rot = solver.errors(found.q[1:], poses(found.s[1:]))
    assert pos.max() <= 1e-12 and rot.max() <= 1e-12


def test_a_coarse_step_that_misses_is_plain_newtons_and_a_failure_is_plain_newtons_own(
    monkeypatch,
):
    """A sample the coarse step leaves farther than FOLLOW_COARSE is solved by plain Newton
    from the same start (here every sample: the answers are plain Newton's, bitwise), and a
    path the arm cannot follow (this one leaves the Panda's reach) fails where and as plain
    Newton alone fails."""
    robot = chain("panda")
    solver = ik.Solver.of(robot, rotations.pose(np.eye(3), [0, 0, 0.1]), IkSettings())
    q0 = np.array([0.1, -0.5, 0.2, -2.2, 0.1, 1.8, 0.8])
    poses, fractions = _line(solver, q0, 0.3, 15)
    plain = continuation.follow(solver, poses, q0, fractions, "full", 1.0, coarse=False)
    with monkeypatch.context() as patch:
        patch.setattr(continuation, "FOLLOW_COARSE", -1.0)
        missed = continuation.follow(solver, poses, q0, fractions, "full", 1.0)
    assert np.array_equal(missed.s, plain.s) and np.array_equal(missed.q, plain.q)
    line, fractions = _line(solver, q0, 2.0, 40)
    span = 8e-4  # fractions this short leave few halvings before continuation.FOLLOW_MIN_STEP

    def far(s):
        return line(np.asarray(s) / span)

    plain = continuation.follow(solver, far, q0, span * fractions, "full", 1.0, coarse=False)
    found = continuation.follow(solver, far, q0, span * fractions, "full", 1.0)
    assert len(plain.s) >= 3 and plain.failure is not None  # it gets part of the way
    assert found.failure == plain.failure
    assert np.array_equal(found.s, plain.s) and np.array_equal(found.q, plain.q)
