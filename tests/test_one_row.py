"""The one-row forms of the continuation's step (trajc.one_row) against the batch forms
they stand for, to rounding."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from trajc import one_row, rotations, second_order
from trajc.robot import load, select_chain
from trajc.task import IkSettings

ik = pytest.importorskip("trajc.ik")
ROBOTS = Path(__file__).resolve().parent.parent / "robots"


def rotation_vectors() -> np.ndarray:
    """Rotation vectors (k, 3): random directions at angles from 0 through 1e-9, 1e-6
    (either side of the closed forms' small-angle branch), generic ones, to π − 1e-9."""
    rng = np.random.default_rng(3)
    axes = rng.normal(size=(12, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    angles = np.array([0.0, 1e-9, 9e-7, 1.1e-6, 1e-3, 0.3, 1.0, 2.0, 3.0, 3.1, np.pi - 1e-5])
    return np.concatenate([axes[: len(angles)] * angles[:, None], [[0.0, 0.0, np.pi - 1e-9]]])


@pytest.mark.parametrize("w", rotation_vectors())
def test_log_and_exp_are_the_batch_forms_on_one_rotation(w):
    r = rotations.exp(w[None])[0]
    assert np.max(np.abs(one_row.exp(w) - r)) <= 4e-16
    want = rotations.log(r[None])[0]
    assert np.max(np.abs(one_row.log(r) - want)) <= 1e-15


def panda_solver():
    robot = select_chain(load(ROBOTS / "panda.urdf"), None, None)
    return ik.Solver.of(robot, rotations.pose(np.eye(3), [0, 0, 0.1]), IkSettings())


@pytest.mark.parametrize("constraint", ["full", "axis", "position"])
def test_residual_and_step_are_the_batch_forms_on_one_configuration(constraint):
    solver = panda_solver()
    rng = np.random.default_rng(4)
    q = np.array([0.1, -0.6, 0.2, -2.2, 0.1, 1.7, 0.8]) + rng.normal(0, 0.2, (6, 7))
    jac, pose = solver.jacobian(q)
    targets = solver.tcp(q + rng.normal(0, 0.02, q.shape))
    err, rows = ik.residual(jac, pose, targets, constraint)
    step = ik._damped_step(rows, err, np.full(len(q), 1e-3), np.eye(err.shape[1]))
    for k in range(len(q)):
        e1, r1 = one_row.residual(jac[k], pose[k], targets[k], constraint)
        assert np.max(np.abs(e1 - err[k])) <= 1e-15
        assert np.max(np.abs(r1 - rows[k])) <= 1e-15
        s1 = one_row.damped_step(r1, e1, 1e-3)
        assert np.max(np.abs(s1 - step[k])) <= 1e-13 * np.abs(step[k]).max()


def test_modelled_is_the_batch_form_on_one_configuration():
    solver = panda_solver()
    q = np.array([[0.1, -0.6, 0.2, -2.2, 0.1, 1.7, 0.8]])
    jac, pose = solver.jacobian(q)
    dq = np.array([0.02, -0.01, 0.03, 0.01, -0.02, 0.015, 0.01])
    want_j, want_p = second_order.modelled(jac, pose, dq[None])
    got_j, got_p = one_row.modelled(jac[0], pose[0], dq)
    assert np.max(np.abs(got_j - want_j[0])) <= 1e-15
    assert np.max(np.abs(got_p - want_p[0])) <= 1e-15
