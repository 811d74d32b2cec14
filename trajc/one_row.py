"""One-row forms of the continuation's step (`trajc.continuation._coarse_block`): the pose
error, the rotation vector and its exponential, the constrained residual, the damped
Gauss–Newton step and the second-order model of pk's evaluation, each for a single
configuration.

The batch forms (`trajc.rotations`, `trajc.ik`, `trajc.second_order`) are written for
(N, ...) arrays: masks through np.where, stacks, broadcast (N, 3, 3) products. On one row
that machinery costs as much as the arithmetic many times over — the continuation's coarse
step took ~1 ms of numpy beside pk's ~1 ms call. Here the 3×3 closed forms run on Python
floats and the small linear algebra on 2-D arrays. The formulas are the batch forms', so the
results agree with them to rounding (tests/test_one_row.py), not bitwise: the order of a
3×3 product's sums and libm's acos against numpy's may differ in the last bit.
"""

from __future__ import annotations

import math

import numpy as np

from trajc import rotations
from trajc.ik import axis_basis
from trajc.second_order import jacobian_derivative


def log(r: np.ndarray) -> np.ndarray:
    """`rotations.log` of one rotation matrix (3, 3): its rotation vector (3,), angle in
    [0, π]. Near π (where the antisymmetric part vanishes) the batch form's own branch."""
    (a, b, c), (d, e, f), (g, h, i) = r.tolist()
    cos = min(max((a + e + i - 1) / 2, -1.0), 1.0)
    angle = math.acos(cos)
    sin = math.sin(angle)
    if sin < 1e-6:
        if cos < 0:
            return rotations.log(r[None])[0]
        scale = 0.5 + angle * angle / 12  # θ / (2 sin θ) → 1/2 near 0
    else:
        scale = angle / (2 * sin)
    return np.array([scale * (h - f), scale * (c - g), scale * (d - b)])


def exp(w: np.ndarray) -> np.ndarray:
    """`rotations.exp` of one rotation vector (3,): Rodrigues, I + a·K + b·K², (3, 3)."""
    x, y, z = w.tolist()
    angle = math.sqrt(x * x + y * y + z * z)
    if angle < 1e-6:
        a, b = 1 - angle * angle / 6, 0.5 - angle * angle / 24
    else:
        a, b = math.sin(angle) / angle, (1 - math.cos(angle)) / (angle * angle)
    xx, yy, zz, xy, xz, yz = x * x, y * y, z * z, x * y, x * z, y * z
    return np.array(
        [
            [1 - b * (yy + zz), b * xy - a * z, b * xz + a * y],
            [b * xy + a * z, 1 - b * (xx + zz), b * yz - a * x],
            [b * xz - a * y, b * yz + a * x, 1 - b * (xx + yy)],
        ]
    )


def pose_error(current: np.ndarray, target: np.ndarray) -> np.ndarray:
    """`rotations.pose_error` of one pose (4, 4) against one target: position error and
    rotation vector of target·currentᵀ (6,), base frame."""
    e_r = log(target[:3, :3] @ current[:3, :3].T)
    return np.concatenate([target[:3, 3] - current[:3, 3], e_r])


def residual(
    jac: np.ndarray, pose: np.ndarray, target: np.ndarray, constraint: str
) -> tuple[np.ndarray, np.ndarray]:
    """`ik.residual` of one configuration: the error (r,) a constraint leaves at TCP pose
    (4, 4) against the target (4, 4), and the TCP Jacobian's matching rows (r, n)."""
    e = pose_error(pose, target)
    if constraint == "full":
        return e, jac
    if constraint == "position":
        return e[:3], jac[:3]
    z, zt = pose[:3, 2], target[:3, 2]
    cross = np.cross(z, zt)
    sin = float(np.linalg.norm(cross))
    angle = math.atan2(sin, float(z @ zt))
    rotation = cross * (angle / sin if sin > 1e-12 else 1.0)
    e1, e2 = axis_basis(z[None])
    basis = np.concatenate([e1, e2])  # (2, 3)
    rows = np.concatenate([jac[:3], basis @ jac[3:]])
    return np.concatenate([e[:3], basis @ rotation]), rows


def damped_step(rows: np.ndarray, err: np.ndarray, damping: float) -> np.ndarray:
    """The damped Gauss–Newton step (n,) of rows (r, n) towards an error (r,):
    Jᵀ·(J·Jᵀ + λ·I)⁻¹·e, λ = damping · (1 + trace(J·Jᵀ)) (`ik._damped_step`)."""
    jjt = rows @ rows.T
    lam = damping * (1 + float(np.trace(jjt)))
    return rows.T @ np.linalg.solve(jjt + lam * np.eye(len(jjt)), err)


def modelled(jac: np.ndarray, pose: np.ndarray, dq: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """`second_order.modelled` of one configuration: the TCP Jacobian (6, n) and pose (4, 4)
    at q carried to q + dq (n,), the pose to second order (twist J·dq + ½·dJ(dq)·dq), the
    Jacobian to first (J + dJ(dq))."""
    d = jacobian_derivative(jac[None], dq[None])[0]
    twist = (jac + 0.5 * d) @ dq
    out = pose.copy()
    out[:3, 3] += twist[:3]
    out[:3, :3] = exp(twist[3:]) @ pose[:3, :3]
    return jac + d, out
