"""Cubic polynomials between way-points (notes, "Cubic polynomials"; Craig eq. 7.3 and 7.11).

The notes print a3 with the wrong sign; the forms used here are the ones their own Example 7.1
(a3 = −4.44) satisfies:  a2 = 3Δ/T² − 2θ̇0/T − θ̇f/T,  a3 = −2Δ/T³ + (θ̇0 + θ̇f)/T²,  Δ = θf − θ0.
"""

from __future__ import annotations

import numpy as np

from trajc.piecewise import Piecewise
from trajc.schemes.run import RunInput


def coefficients(
    q0: np.ndarray, qf: np.ndarray, duration: float, v0: np.ndarray, vf: np.ndarray
) -> np.ndarray:
    """Cubic through (0, q0, v0) and (T, qf, vf). Arrays (n_joints,) → (n_joints, 4), local time."""
    delta, t = qf - q0, duration
    a2 = 3 * delta / t**2 - 2 * v0 / t - vf / t
    a3 = -2 * delta / t**3 + (v0 + vf) / t**2
    return np.stack([q0, v0, a2, a3], axis=-1)


def via_velocities(times: np.ndarray, positions: np.ndarray, given: np.ndarray) -> np.ndarray:
    """Craig's heuristic for via velocities (Craig §7.3): zero where the slope changes sign,
    else the average of the two adjacent slopes. Values in `given` that are not NaN win;
    the run's first and last points default to rest.

    times (n,), positions and given (n, n_joints) → velocities (n, n_joints), rad/s or m/s.
    """
    slopes = np.diff(positions, axis=0) / np.diff(times)[:, None]
    velocities = np.zeros_like(positions)
    before, after = slopes[:-1], slopes[1:]
    same_sign = np.sign(before) * np.sign(after) > 0
    velocities[1:-1] = np.where(same_sign, 0.5 * (before + after), 0.0)
    return np.where(np.isnan(given), velocities, given)


def lower_run(run: RunInput) -> Piecewise:
    """A run of cubic segments, C¹ at every via."""
    v = via_velocities(run.times, run.positions, run.velocities)
    coeffs = [
        coefficients(run.positions[i], run.positions[i + 1], d, v[i], v[i + 1])
        for i, d in enumerate(np.diff(run.times))
    ]
    return Piecewise(run.times, np.stack(coeffs))
