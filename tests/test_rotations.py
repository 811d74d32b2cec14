"""The rotation maps against scipy's: exp of rotation vectors (small, general and near-π
angles) and the log map's round trip."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from trajc import rotations


def _vectors() -> np.ndarray:
    rng = np.random.default_rng(11)
    unit = rng.normal(size=(600, 3))
    unit /= np.linalg.norm(unit, axis=1)[:, None]
    angles = np.concatenate(
        [
            rng.uniform(0, np.pi, 300),
            10.0 ** rng.uniform(-12, -5, 200),
            np.pi - 1e-9 * rng.random(100),
        ]
    )
    return np.concatenate([unit * angles[:, None], np.zeros((1, 3))])


def test_exp_is_scipys_rotation_of_each_vector_in_every_shape():
    w = _vectors()
    ours = rotations.exp(w)
    assert np.abs(ours - Rotation.from_rotvec(w).as_matrix()).max() < 2e-15
    assert np.array_equal(rotations.exp(w[:6].reshape(2, 3, 3)), ours[:6].reshape(2, 3, 3, 3))
    assert np.array_equal(rotations.exp(w[7]), ours[7])  # one vector alone


def test_log_inverts_exp_up_to_pi():
    w = _vectors()
    back = rotations.log(rotations.exp(w))
    assert np.abs(back - w).max() < 1e-7  # near π the axis is found from R + I, to ~√eps
    away = np.linalg.norm(w, axis=1) < 3  # from π: the antisymmetric part gives the axis
    assert np.abs(back[away] - w[away]).max() < 1e-13
