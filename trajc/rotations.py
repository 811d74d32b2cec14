"""Rotations in float64 numpy, one convention throughout (DESIGN.md "Rotations"):

- rpy [r, p, y]: URDF fixed axes, R = Rz(y)·Ry(p)·Rx(r);
- quaternions as (w, x, y, z) arrays, unit norm (written in tasks as a map, so no order can be
  misread; pytorch-kinematics also uses wxyz, scipy xyzw);
- axis-angle: unit axis and angle in rad.
"""

from __future__ import annotations

import numpy as np


def axis_angle_matrix(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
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
        axis_angle_matrix([0, 0, 1], y) @ axis_angle_matrix([0, 1, 0], p)
        @ axis_angle_matrix([1, 0, 0], r)
    )


def quaternion_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrix of a (w, x, y, z) quaternion (normalised first)."""
    w, x, y, z = np.asarray(q, dtype=np.float64) / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def log(r: np.ndarray) -> np.ndarray:
    """Rotation vector (axis · angle, angle in [0, π]) of rotation matrices (..., 3, 3).
    Accurate near 0 and near π (where the antisymmetric part vanishes)."""
    r = np.asarray(r, dtype=np.float64)
    trace = np.trace(r, axis1=-2, axis2=-1)
    cos = np.clip((trace - 1) / 2, -1.0, 1.0)
    angle = np.arccos(cos)
    vee = np.stack([r[..., 2, 1] - r[..., 1, 2], r[..., 0, 2] - r[..., 2, 0],
                    r[..., 1, 0] - r[..., 0, 1]], axis=-1)
    sin = np.sin(angle)
    small = sin < 1e-6
    # away from π: ω = θ / (2 sin θ) · vee(R − Rᵀ); near 0 the ratio tends to 1/2
    scale = np.where(small, 0.5 + angle**2 / 12, angle / (2 * np.where(small, 1.0, sin)))
    out = scale[..., None] * vee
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
