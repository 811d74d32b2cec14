"""Inverse dynamics against an independent oracle, pinocchio, on every bundled robot."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from conftest import ROBOTS

from trajc import dynamics
from trajc.robot import load_robot
from trajc.rotations import axis_angle_matrix

BUNDLED = ["planar2r", "ur5e", "panda"]
TOL = 1e-9  # N·m


def setup(name: str, path: Path | None = None):
    path = path or ROBOTS / f"{name}.urdf"
    robot = load_robot(path)
    model = pin.buildModelFromUrdf(str(path))
    index = [model.idx_vs[model.getJointId(n)] for n in robot.actuated]
    return robot, model, model.createData(), index


def states(robot, n=40, seed=3):
    rng = np.random.default_rng(seed)
    lo = np.maximum(robot.limit_array("lower"), -3)
    hi = np.minimum(robot.limit_array("upper"), 3)
    return rng.uniform(lo, hi, (n, robot.n_joints)), rng.normal(size=(2, n, robot.n_joints)) * 2


def full(model, index, x):
    out = np.zeros(model.nv)
    out[index] = x
    return out


@pytest.mark.parametrize("name", BUNDLED)
def test_rnea_matches_pinocchio(name):
    robot, model, data, index = setup(name)
    q, (qd, qdd) = states(robot)
    ours = dynamics.rnea(dynamics.model(robot), q, qd, qdd)
    for k in range(len(q)):
        ref = pin.rnea(
            model,
            data,
            full(model, index, q[k]),
            full(model, index, qd[k]),
            full(model, index, qdd[k]),
        )[index]
        assert np.abs(ours[k] - ref).max() < TOL


@pytest.mark.parametrize("name", BUNDLED)
def test_gravity_velocity_product_and_inertia_terms_separately(name):
    robot, model, data, index = setup(name)
    m = dynamics.model(robot)
    q, (qd, qdd) = states(robot, seed=5)
    zero = np.zeros_like(q)
    gravity = dynamics.rnea(m, q, zero, zero)
    coriolis = dynamics.rnea(m, q, qd, zero, gravity=False)
    inertial = dynamics.rnea(m, q, zero, qdd, gravity=False)
    terms = dynamics.torque_terms(m, q, qd, qdd)
    for k in range(len(q)):
        qq, vv = full(model, index, q[k]), full(model, index, qd[k])
        g = pin.computeGeneralizedGravity(model, data, qq)[index]
        assert np.abs(gravity[k] - g).max() < TOL
        c = pin.nonLinearEffects(model, data, qq, vv)[index] - g
        assert np.abs(coriolis[k] - c).max() < TOL
        mass = pin.crba(model, data, qq)
        mass = np.triu(mass) + np.triu(mass, 1).T
        assert np.abs(inertial[k] - (mass @ full(model, index, qdd[k]))[index]).max() < TOL
        assert np.abs(terms.static[k] - g).max() < TOL
        assert np.abs(terms.inertial[k] - (c + inertial[k])).max() < TOL


@pytest.mark.parametrize("name", ["ur5e", "panda"])
def test_payload_changes_torques_as_the_oracle_says(name):
    robot, model, data, index = setup(name)
    mass, com = 3.5, np.array([0.01, -0.02, 0.08])
    inertia = np.array([[0.02, 0.001, 0.0], [0.001, 0.03, 0.002], [0.0, 0.002, 0.01]])
    ours_model = dynamics.model(robot, dynamics.Body(mass, com, inertia))
    frame = model.frames[model.getFrameId(robot.tool)]
    model.inertias[frame.parentJoint] += frame.placement.act(pin.Inertia(mass, com, inertia))
    data = model.createData()
    q, (qd, qdd) = states(robot, seed=8)
    ours = dynamics.rnea(ours_model, q, qd, qdd)
    bare = dynamics.rnea(dynamics.model(robot), q, qd, qdd)
    assert np.abs(ours - bare).max() > 1.0  # the payload matters
    for k in range(len(q)):
        ref = pin.rnea(
            model,
            data,
            full(model, index, q[k]),
            full(model, index, qd[k]),
            full(model, index, qdd[k]),
        )[index]
        assert np.abs(ours[k] - ref).max() < TOL


def test_gravity_vector_is_configurable():
    robot, model, data, index = setup("panda")
    g = np.array([9.81, 0.0, 0.0])  # wall-mounted
    model.gravity.linear = g
    q, (qd, qdd) = states(robot, n=10)
    ours = dynamics.rnea(dynamics.model(robot, gravity=g), q, qd, qdd)
    for k in range(len(q)):
        ref = pin.rnea(
            model,
            data,
            full(model, index, q[k]),
            full(model, index, qd[k]),
            full(model, index, qdd[k]),
        )[index]
        assert np.abs(ours[k] - ref).max() < TOL


def test_off_chain_links_and_friction(tmp_path):
    text = (ROBOTS / "planar2r.urdf").read_text()
    extra = (
        '  <link name="camera"><inertial><origin xyz="0.1 0.05 0.02" rpy="0 0 0"/>'
        '<mass value="0.8"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.003"/>'
        "</inertial></link>\n"
        '  <joint name="camera_mount" type="fixed"><parent link="link1"/><child link="camera"/>'
        '<origin xyz="0.2 0 0.05" rpy="0.3 0 0"/></joint>\n</robot>'
    )
    path = tmp_path / "arm.urdf"
    path.write_text(text.replace("</robot>", extra))
    robot, model, data, _ = setup("arm", path)
    assert robot.tool == "tip"  # the camera is off the chain
    q, (qd, qdd) = states(robot, n=10)
    m = dynamics.model(robot, gravity=np.array([0.0, -9.81, 0.0]))
    model.gravity.linear = np.array([0.0, -9.81, 0.0])
    ours = dynamics.rnea(m, q, qd, qdd)
    for k in range(len(q)):
        ref = pin.rnea(model, data, q[k], qd[k], qdd[k])
        assert np.abs(ours[k] - ref).max() < TOL
    damped = path.read_text().replace(
        '<joint name="joint2" type="revolute">',
        '<joint name="joint2" type="revolute"><dynamics damping="0.7" friction="0.2"/>',
    )
    path.write_text(damped)
    robot2 = load_robot(path)
    with_friction = dynamics.rnea(dynamics.model(robot2, gravity=m.gravity), q, qd, qdd)
    expected = ours[:, 1] + 0.7 * qd[:, 1] + 0.2 * np.sign(qd[:, 1])
    assert np.abs(with_friction[:, 1] - expected).max() < 1e-12
    assert np.abs(with_friction[:, 0] - ours[:, 0]).max() < 1e-12


def test_the_passes_stop_at_the_last_link_that_carries_something(monkeypatch):
    """The Panda's flange (panda_joint8's link) has neither mass nor inertia: RNEA's passes
    stop before it, and the torques are bitwise those of passes over the whole chain (it
    added exact zeros); a payload on the tool makes the flange carry it again."""
    robot = load_robot(ROBOTS / "panda.urdf")
    q, (qd, qdd) = states(robot, n=200)
    bare = dynamics.model(robot)
    loaded = dynamics.model(robot, dynamics.Body(2.0, np.array([0, 0, 0.1]), np.eye(3) * 1e-3))
    assert dynamics._carrying(bare) == len(robot.chain) - 1
    assert dynamics._carrying(loaded) == len(robot.chain)
    short = [dynamics.rnea(bare, q, qd, qdd, g, f) for g in (True, False) for f in (True, False)]
    monkeypatch.setattr(dynamics, "_carrying", lambda m: len(m.robot.chain))
    whole = [dynamics.rnea(bare, q, qd, qdd, g, f) for g in (True, False) for f in (True, False)]
    for a, b in zip(short, whole):
        np.testing.assert_array_equal(a, b)


def _same_bits_but_zero_signs(a: np.ndarray, b: np.ndarray) -> bool:
    """Equal values, and equal bits wherever they are not zero."""
    a, b = np.broadcast_arrays(np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64))
    nonzero = a != 0
    return np.array_equal(a, b) and np.array_equal(
        a[nonzero].view(np.int64), b[nonzero].view(np.int64)
    )


def test_rotation_entries_and_products_leave_out_only_exact_zeros():
    """RNEA's rotations are nine entries with the exact zeros of their constants left out:
    each entry, Rᵀ·v, R·v and the cross products with (3, 1) constants carrying zeros are
    the dense (3, 3, N) formulas' values bit for bit (the sign of a zero aside), for a
    signed-permutation origin (the Panda's), a general one, and z and oblique axes; and
    the entries are the rotation R0·Rot(axis, θ) to rounding."""
    rng = np.random.default_rng(11)
    n = 64
    theta = rng.uniform(-3, 3, n)
    theta[:4] = 0.0
    v = rng.normal(size=(3, n))
    v[1, :8] = 0.0
    c, s = np.cos(0.7), np.sin(0.7)
    origins = [
        np.array([[1.0, 0, 0], [0, 0, -1], [0, 1, 0]]),
        np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]]),
        np.linalg.qr(rng.normal(size=(3, 3)))[0],
    ]
    axes = [np.array([0.0, 0, 1]), np.array([0.0, 1, 0]), np.array([0.48, 0.6, 0.64])]

    class Joint:
        kind = "revolute"

    for r0 in origins:
        for axis in axes:
            joint = Joint()
            joint.axis, joint.origin = axis, np.eye(4)
            joint.origin[:3, :3] = r0
            a = axis / np.linalg.norm(axis)
            x, y, z = a
            k = np.array([[0, -z, y], [z, 0, -x], [-y, x, 0]])
            along = np.outer(r0 @ a, a)  # cos θ·R0(I − aaᵀ) + sin θ·R0K + R0aaᵀ
            dense = (r0 - along)[:, :, None] * np.cos(theta)
            dense += (r0 @ k)[:, :, None] * np.sin(theta)
            dense += along[:, :, None]
            entries, _ = dynamics._child_in_parent(joint, theta)
            for i in range(3):
                for j in range(3):
                    e = entries[i][j]
                    assert _same_bits_but_zero_signs(0.0 if e is None else e, dense[i, j])
            exact = r0 @ axis_angle_matrix(axis, theta)  # (n, 3, 3)
            assert np.abs(np.moveaxis(dense, 2, 0) - exact).max() < 1e-15
            rt = dense[0] * v[0]
            rt += dense[1] * v[1]
            rt += dense[2] * v[2]
            assert _same_bits_but_zero_signs(dynamics._rt_apply(entries, v), rt)
            ap = dense[:, 0] * v[0]
            ap += dense[:, 1] * v[1]
            ap += dense[:, 2] * v[2]
            assert _same_bits_but_zero_signs(dynamics._apply(entries, v), ap)
    for p in ([0.0, -0.316, 0.0], [0.0825, 0.0, 0.0], [0.0, 0.0, 0.0], [0.1, -0.2, 0.3]):
        col = np.array(p)[:, None]
        for a, b in ((v, col), (col, v)):
            dense = np.stack(
                [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
            )
            assert _same_bits_but_zero_signs(dynamics._cross(a, b), dense)
    assert _same_bits_but_zero_signs(dynamics._cross(v, v[::-1]), np.cross(v.T, v[::-1].T).T)


def test_rate_and_axis_terms_leave_out_only_zero_components_and_unit_products():
    """q̇·(ω × z) and scale·z added component by component, an axis' zero components and
    its products by ±1 left out: bitwise the dense (3, N) formulas (the sign of a zero
    aside), for coordinate, negative and oblique axes."""
    rng = np.random.default_rng(13)
    n = 64
    w, dw, v = rng.normal(size=(3, 3, n))
    w[0, :8] = 0.0
    rate = rng.normal(size=n)
    rate[:4] = 0.0
    for axis in ([0.0, 0, 1], [0.0, -1, 0], [1.0, 0, 0], [0.48, 0.6, 0.64], [0.0, 0.6, -0.8]):
        z = np.array(axis)[:, None]
        cross = np.stack(
            [w[1] * z[2] - w[2] * z[1], w[2] * z[0] - w[0] * z[2], w[0] * z[1] - w[1] * z[0]]
        )
        got = dw.copy()
        dynamics._add_rate_cross(got, rate, w, z)
        assert _same_bits_but_zero_signs(got, dw + rate * cross)
        got = v.copy()
        dynamics._add_along(got, rate, z)
        assert _same_bits_but_zero_signs(got, v + rate * z)
