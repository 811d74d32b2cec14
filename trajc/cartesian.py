"""Cartesian segments: the tool's path in SE(3) and its timing law, pure numpy.

A Cartesian segment moves the TCP on a straight line from its start pose to its end pose while
the orientation turns either about one fixed axis, the shortest way (`slerp`,
R(s) = R0·exp(s·ω̂), ω = log(R0ᵀR1)), or by roll-pitch-yaw angles about R0 (`euler`, the notes'
R(s) = R(s·η1)·R0 with R(η1) = R1·R0ᵀ, ω = E(η)·η̇ through the Euler-rate Jacobian E).
Position and orientation share one timing law s(t), 0 → 1, which is the
segment's scheme applied to the scalar s: so they reach the way-point together, and the line
stays a line whatever the scheme. LSPB blends are given as the tool's linear acceleration
(m/s²), or as an angular one (rad/s²) for a pure rotation, and converted to s̈ = a / length.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from trajc.piecewise import Piecewise
from trajc.rotations import exp, log, matrix_rpy, rpy_matrices, rpy_rate_matrix
from trajc.schemes import RunInput, Scheme, lower

#: Spacing of the geometric samples IK follows along a path (resolve time).
FOLLOW_STEP_M = 0.02
FOLLOW_STEP_RAD = math.radians(5.0)


@dataclass(frozen=True)
class CartesianPath:
    """Straight line and slerp between TCP poses `start` and `end` (4, 4), base frame.
    free_orientation: only the position is prescribed (the orientation is left to IK)."""

    start: np.ndarray
    end: np.ndarray
    free_orientation: bool = False
    orientation: str = "slerp"  # or "euler"

    @property
    def euler_angles(self) -> np.ndarray:
        """η1 = rpy(R1·R0ᵀ): the roll-pitch-yaw angles the `euler` orientation sweeps."""
        return matrix_rpy(self.end[:3, :3] @ self.start[:3, :3].T)

    @property
    def displacement(self) -> np.ndarray:
        return self.end[:3, 3] - self.start[:3, 3]

    @property
    def rotation(self) -> np.ndarray:
        """Rotation vector ω of R0ᵀR1 (start frame), |ω| ≤ π: the shortest way round."""
        if self.free_orientation:
            return np.zeros(3)
        return log(self.start[:3, :3].T @ self.end[:3, :3])

    @property
    def length(self) -> float:
        return float(np.linalg.norm(self.displacement))

    @property
    def angle(self) -> float:
        return float(np.linalg.norm(self.rotation))

    def poses(self, s: np.ndarray) -> np.ndarray:
        """TCP poses (N, 4, 4) at path fractions s (N,)."""
        s = np.asarray(s, dtype=np.float64)
        out = np.zeros((len(s), 4, 4))
        out[:, 3, 3] = 1.0
        out[:, :3, 3] = self.start[:3, 3] + s[:, None] * self.displacement
        if self.orientation == "euler" and not self.free_orientation:
            out[:, :3, :3] = rpy_matrices(s[:, None] * self.euler_angles) @ self.start[:3, :3]
        else:
            out[:, :3, :3] = self.start[:3, :3] @ exp(s[:, None] * self.rotation)
        return out

    def twist(self, s: np.ndarray, s_dot: np.ndarray) -> np.ndarray:
        """TCP twists (N, 6) [v; ω], base frame, at fractions s and path rates ṡ (N,) 1/s.
        slerp: the axis is fixed, ω = ṡ·R0·ω; euler: ω = E(s·η1)·η1·ṡ."""
        s_dot = np.asarray(s_dot, dtype=np.float64)[:, None]
        if self.orientation == "euler" and not self.free_orientation:
            eta = self.euler_angles
            rates = rpy_rate_matrix(np.asarray(s, dtype=np.float64)[:, None] * eta) @ eta
            return np.hstack([s_dot * self.displacement, s_dot * rates])
        return np.hstack([s_dot * self.displacement, s_dot * (self.start[:3, :3] @ self.rotation)])

    def follow_fractions(self) -> np.ndarray:
        """Fractions at which IK follows the path geometrically (≤ 20 mm and ≤ 5° apart)."""
        n = max(8, math.ceil(self.length / FOLLOW_STEP_M), math.ceil(self.angle / FOLLOW_STEP_RAD))
        return np.linspace(0.0, 1.0, n + 1)

    def path_acceleration(self, blend: float) -> float:
        """s̈ (1/s²) of a tool blend acceleration: m/s² along the line, or rad/s² for a pure
        rotation."""
        if self.length > 1e-12:
            return blend / self.length
        return blend / self.angle if self.angle > 1e-12 else math.inf


def timing(scheme: Scheme, t0: float, t1: float, path_blend: float) -> Piecewise:
    """The timing law s(t) over [t0, t1]: the scheme's curve from rest at 0 to rest at 1."""
    zeros = np.zeros((2, 1))
    run = RunInput(
        np.array([t0, t1]),
        np.array([[0.0], [1.0]]),
        zeros,
        zeros,
        np.full((2, 1), path_blend),
    )
    return lower(scheme, run)


def hermite(times: np.ndarray, q: np.ndarray, qd: np.ndarray) -> Piecewise:
    """Cubic Hermite pieces through knots (times (m+1,), q and qd (m+1, n)), local time."""
    h = np.diff(times)[:, None]
    q0, q1, v0, v1 = q[:-1], q[1:], qd[:-1], qd[1:]
    a2 = (3 * (q1 - q0) / h - 2 * v0 - v1) / h
    a3 = (2 * (q0 - q1) / h + v0 + v1) / h**2
    return Piecewise(times, np.stack([q0, v0, a2, a3], axis=2))
