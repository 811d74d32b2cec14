"""Quintic polynomials between way-points (Craig eq. 7.18–7.19): position, velocity and
acceleration given at both ends of each segment."""

from __future__ import annotations

import numpy as np

from trajc.piecewise import Piecewise
from trajc.schemes.cubic import via_velocities
from trajc.schemes.run import RunInput


def coefficients(
    q0: np.ndarray,
    qf: np.ndarray,
    duration: float | np.ndarray,
    v0: np.ndarray,
    vf: np.ndarray,
    a0: np.ndarray,
    af: np.ndarray,
) -> np.ndarray:
    """Quintic through (0, q0, v0, a0) and (T, qf, vf, af) → (n_joints, 6), local time;
    with arrays of shape (m, n_joints) and durations (m, 1), m quintics at once."""
    t = duration
    delta = qf - q0
    c3 = (20 * delta - (8 * vf + 12 * v0) * t - (3 * a0 - af) * t**2) / (2 * t**3)
    c4 = (-30 * delta + (14 * vf + 16 * v0) * t + (3 * a0 - 2 * af) * t**2) / (2 * t**4)
    c5 = (12 * delta - 6 * (vf + v0) * t - (a0 - af) * t**2) / (2 * t**5)
    return np.stack([q0, v0, a0 / 2, c3, c4, c5], axis=-1)


def lower_run(run: RunInput) -> Piecewise:
    """A run of quintic segments: via velocities by Craig's heuristic (as for cubics) and via
    accelerations zero unless given, so the run is C² at every via."""
    v = via_velocities(run.times, run.positions, run.velocities)
    a = np.where(np.isnan(run.accelerations), 0.0, run.accelerations)
    coeffs = [
        coefficients(run.positions[i], run.positions[i + 1], d, v[i], v[i + 1], a[i], a[i + 1])
        for i, d in enumerate(np.diff(run.times))
    ]
    return Piecewise(run.times, np.stack(coeffs))
