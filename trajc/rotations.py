"""Rotations in float64 numpy, one convention throughout (DESIGN.md "Rotations"):

- rpy [r, p, y]: URDF fixed axes, R = Rz(y)·Ry(p)·Rx(r);
- quaternions as (w, x, y, z) arrays, unit norm (written in tasks as a map, so no order can be
  misread; pytorch-kinematics also uses wxyz, scipy xyzw);
- axis-angle: unit axis and angle in rad.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike


def axis_angle_matrix(axis: ArrayLike, angle: ArrayLike) -> np.ndarray:
    """Rodrigues' formula: rotation matrices (..., 3, 3) about one axis (need not be unit) by
    angles (...) rad."""
    axis = np.asarray(axis, dtype=np.float64)
    x, y, z = axis / np.linalg.norm(axis)
    k = np.array([[0, -z, y], [z, 0, -x], [-y, x, 0]])
    angle = np.asarray(angle, dtype=np.float64)
    s, c = np.sin(angle)[..., None, None], np.cos(angle)[..., None, None]
    return np.eye(3) + s * k + (1 - c) * (k @ k)


def rpy_matrix(rpy: np.ndarray) -> np.ndarray:
    r, p, y = rpy
    return (
        axis_angle_matrix([0, 0, 1], y)
        @ axis_angle_matrix([0, 1, 0], p)
        @ axis_angle_matrix([1, 0, 0], r)
    )


def quaternion_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrix of a (w, x, y, z) quaternion (normalised first)."""
    w, x, y, z = np.asarray(q, dtype=np.float64) / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def log(r: np.ndarray) -> np.ndarray:
    """Rotation vector (axis · angle, angle in [0, π]) of rotation matrices (..., 3, 3).
    Accurate near 0 and near π (where the antisymmetric part vanishes)."""
    r = np.asarray(r, dtype=np.float64)
    trace = np.trace(r, axis1=-2, axis2=-1)
    cos = np.clip((trace - 1) / 2, -1.0, 1.0)
    angle = np.arccos(cos)
    sin = np.sin(angle)
    small = sin < 1e-6
    # away from π: ω = θ / (2 sin θ) · vee(R − Rᵀ); near 0 the ratio tends to 1/2
    scale = np.where(small, 0.5 + angle**2 / 12, angle / (2 * np.where(small, 1.0, sin)))
    out = np.empty(r.shape[:-1])  # entry by entry: no stacked vee, no (..., 3) broadcast
    out[..., 0] = scale * (r[..., 2, 1] - r[..., 1, 2])
    out[..., 1] = scale * (r[..., 0, 2] - r[..., 2, 0])
    out[..., 2] = scale * (r[..., 1, 0] - r[..., 0, 1])
    near_pi = small & (cos < 0)
    if np.any(near_pi):
        out[near_pi] = _log_near_pi(r[near_pi], angle[near_pi])
    return out


def _log_near_pi(r: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Near θ = π: R ≈ 2·n·nᵀ − I, so n comes from the largest diagonal column of R + I."""
    b = (r + np.eye(3)) / 2
    out = np.empty((len(r), 3))
    for i in range(len(r)):
        k = int(np.argmax(np.diag(b[i])))
        n = b[i][:, k] / np.sqrt(max(b[i][k, k], 1e-300))
        # sign from the small antisymmetric part, so that exp(log R) = R
        vee = np.array([r[i, 2, 1] - r[i, 1, 2], r[i, 0, 2] - r[i, 2, 0], r[i, 1, 0] - r[i, 0, 1]])
        if vee @ n < 0:
            n = -n
        out[i] = n / np.linalg.norm(n) * angle[i]
    return out


def pose(rotation: np.ndarray, translation: np.ndarray) -> np.ndarray:
    out = np.eye(4)
    out[:3, :3] = rotation
    out[:3, 3] = translation
    return out


def inverse(t: np.ndarray) -> np.ndarray:
    """Inverse of rigid transforms (..., 4, 4)."""
    out = np.zeros_like(t)
    rt = np.swapaxes(t[..., :3, :3], -1, -2)
    out[..., :3, :3] = rt
    out[..., :3, 3] = -np.einsum("...ij,...j->...i", rt, t[..., :3, 3])
    out[..., 3, 3] = 1.0
    return out


def skew(v: np.ndarray) -> np.ndarray:
    """Cross-product matrices (..., 3, 3) of vectors (..., 3): skew(a) @ b = a × b."""
    v = np.asarray(v, dtype=np.float64)
    out = np.zeros(v.shape[:-1] + (3, 3))
    out[..., 0, 1], out[..., 0, 2] = -v[..., 2], v[..., 1]
    out[..., 1, 0], out[..., 1, 2] = v[..., 2], -v[..., 0]
    out[..., 2, 0], out[..., 2, 1] = -v[..., 1], v[..., 0]
    return out


def exp(w: np.ndarray) -> np.ndarray:
    """Rotation matrices (..., 3, 3) of rotation vectors (..., 3) (Rodrigues; exact near 0)."""
    w = np.asarray(w, dtype=np.float64)
    angle = np.linalg.norm(w, axis=-1)
    small = angle < 1e-6
    safe = np.where(small, 1.0, angle)
    a = np.where(small, 1 - angle**2 / 6, np.sin(angle) / safe)
    b = np.where(small, 0.5 - angle**2 / 24, (1 - np.cos(angle)) / safe**2)
    # I + a·K + b·K², K² = wwᵀ − |w|²I, entry by entry on (...) arrays: no (..., 3, 3)
    # broadcasts of a and b, no batched K @ K
    x, y, z = w[..., 0], w[..., 1], w[..., 2]
    ax, ay, az = a * x, a * y, a * z
    bx, by, bz = b * x, b * y, b * z
    bxy, bxz, byz = bx * y, bx * z, by * z
    out = np.empty(w.shape[:-1] + (3, 3))
    out[..., 0, 0] = 1 - (by * y + bz * z)
    out[..., 0, 1] = bxy - az
    out[..., 0, 2] = bxz + ay
    out[..., 1, 0] = bxy + az
    out[..., 1, 1] = 1 - (bx * x + bz * z)
    out[..., 1, 2] = byz - ax
    out[..., 2, 0] = bxz - ay
    out[..., 2, 1] = byz + ax
    out[..., 2, 2] = 1 - (bx * x + by * y)
    return out


def slerp(r0: np.ndarray, r1: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Shortest-path interpolation R0·exp(s·log(R0ᵀR1)) at fractions s (...,) → (..., 3, 3).
    On matrices, so a quaternion's sign (q and −q) cannot send it the long way round."""
    w = log(np.asarray(r0).T @ np.asarray(r1))
    return np.asarray(r0) @ exp(np.asarray(s, dtype=np.float64)[..., None] * w)


def matrix_quaternion(r: np.ndarray) -> np.ndarray:
    """The (w, x, y, z) quaternion of a rotation matrix, w ≥ 0 (one of ±q, fixed)."""
    w = log(np.asarray(r, dtype=np.float64)[None])[0]
    angle = float(np.linalg.norm(w))
    if angle < 1e-300:
        return np.array([1.0, 0.0, 0.0, 0.0])
    return np.concatenate([[np.cos(angle / 2)], np.sin(angle / 2) * w / angle])


def pose_error(current: np.ndarray, target: np.ndarray) -> np.ndarray:
    """(N, 6): position error and rotation vector of target·currentᵀ, both in the frame the
    poses (N, 4, 4) are given in."""
    e_p = target[:, :3, 3] - current[:, :3, 3]
    e_r = log(target[:, :3, :3] @ np.swapaxes(current[:, :3, :3], 1, 2))
    return np.concatenate([e_p, e_r], axis=1)


def rpy_matrices(rpy: np.ndarray) -> np.ndarray:
    """Batched rpy_matrix: (..., 3) → (..., 3, 3), R = Rz(y)·Ry(p)·Rx(r)."""
    rpy = np.asarray(rpy, dtype=np.float64)
    cr, sr = np.cos(rpy[..., 0]), np.sin(rpy[..., 0])
    cp, sp = np.cos(rpy[..., 1]), np.sin(rpy[..., 1])
    cy, sy = np.cos(rpy[..., 2]), np.sin(rpy[..., 2])
    out = np.empty(rpy.shape[:-1] + (3, 3))
    out[..., 0, 0], out[..., 0, 1], out[..., 0, 2] = (
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
    )
    out[..., 1, 0], out[..., 1, 1], out[..., 1, 2] = (
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
    )
    out[..., 2, 0], out[..., 2, 1], out[..., 2, 2] = -sp, cp * sr, cp * cr
    return out


def matrix_rpy(r: np.ndarray) -> np.ndarray:
    """Roll, pitch, yaw (3,) of a rotation matrix, pitch in [−π/2, π/2]. Raises ValueError at
    the gimbal singularity (|pitch| = 90°), where roll and yaw are not separable."""
    r = np.asarray(r, dtype=np.float64)
    cos_p = float(np.hypot(r[0, 0], r[1, 0]))
    if cos_p < 1e-9:
        raise ValueError("pitch is ±90°: roll-pitch-yaw angles are singular")
    return np.array(
        [np.arctan2(r[2, 1], r[2, 2]), np.arctan2(-r[2, 0], cos_p), np.arctan2(r[1, 0], r[0, 0])]
    )


def rpy_rate_matrix(rpy: np.ndarray) -> np.ndarray:
    """The Euler-rate Jacobian E (..., 3, 3) of roll-pitch-yaw: ω = E(η)·η̇, ω in the fixed
    frame. Columns: the roll axis Rz(y)Ry(p)·x, the pitch axis Rz(y)·y, and z."""
    rpy = np.asarray(rpy, dtype=np.float64)
    cp, sp = np.cos(rpy[..., 1]), np.sin(rpy[..., 1])
    cy, sy = np.cos(rpy[..., 2]), np.sin(rpy[..., 2])
    out = np.zeros(rpy.shape[:-1] + (3, 3))
    out[..., 0, 0], out[..., 1, 0], out[..., 2, 0] = cy * cp, sy * cp, -sp
    out[..., 0, 1], out[..., 1, 1] = -sy, cy
    out[..., 2, 2] = 1.0
    return out


def rotation_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The smallest rotation (3, 3) that turns direction a onto direction b."""
    a = np.asarray(a, dtype=np.float64) / np.linalg.norm(a)
    b = np.asarray(b, dtype=np.float64) / np.linalg.norm(b)
    cross = np.cross(a, b)
    sin, cos = float(np.linalg.norm(cross)), float(a @ b)
    if sin < 1e-12:
        if cos > 0:
            return np.eye(3)
        helper = np.array([1.0, 0, 0]) if abs(a[0]) < 0.9 else np.array([0, 1.0, 0])
        return axis_angle_matrix(np.cross(a, helper), np.pi)
    return axis_angle_matrix(cross, np.arctan2(sin, cos))


def turn(current: np.ndarray, target: np.ndarray, constraint: str = "full") -> np.ndarray:
    """How far the orientations of poses (N, 4, 4) are apart, rad (N,), as far as a constraint
    sees it: "full" the angle of the relative rotation, "axis" the angle between the z axes,
    "position" nothing (0)."""
    if constraint == "position":
        return np.zeros(len(current))
    if constraint == "axis":
        z, zt = current[:, :3, 2], target[:, :3, 2]
        return np.arctan2(np.linalg.norm(np.cross(z, zt), axis=1), np.einsum("ni,ni->n", z, zt))
    relative = target[:, :3, :3] @ np.swapaxes(current[:, :3, :3], 1, 2)
    return np.linalg.norm(log(relative), axis=1)


def pose_tuple(t: np.ndarray) -> tuple[float, ...]:
    """A pose (4, 4) as xyz (m) followed by the quaternion w, x, y, z."""
    return tuple(float(x) for x in np.concatenate([t[:3, 3], matrix_quaternion(t[:3, :3])]))
