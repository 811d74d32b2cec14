"""IK along a sampled path (trajc.tracking): the coarse-to-fine predictor."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from trajc import rotations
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


def counting(solver):
    rows: list[int] = []
    jacobian = solver.kinematics.jacobian

    def counted(q):
        rows.append(len(q))
        return jacobian(q)

    object.__setattr__(solver.kinematics, "jacobian", counted)
    return rows


def test_coarse_to_fine_meets_the_tolerances_with_fewer_pk_rows():
    solver, s, poses, seeds = panda_path(801)
    seed_pos, seed_rot = solver.errors(seeds, poses)
    assert np.median(np.maximum(seed_pos, seed_rot)) > 1e-6  # Newton alone needs several steps
    rows = counting(solver)
    plain = solver.newton(poses, seeds, near=True)
    plain_rows = sum(rows)
    rows.clear()
    q, jac, pk_pose = tracking.solve_samples(solver, poses, seeds, s, "full")
    pos, rot = solver.errors(q, poses)  # numpy FK, the verifier
    assert pos.max() <= 1e-9 and rot.max() <= 1e-9
    assert sum(rows) <= 0.85 * plain_rows
    # the same branch and, for this redundant arm, the same null-space answer to ~1e-7 rad
    assert np.max(np.abs(q - plain[0])) <= 1e-6
    # pk's Jacobians and poses are those at the answers
    again = solver.jacobian(q)
    assert np.array_equal(jac, again[0]) and np.array_equal(pk_pose, again[1])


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
