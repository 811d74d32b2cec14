"""Cartesian segments: the tool's path in SE(3) and its timing law, pure numpy.

A Cartesian segment moves the TCP on a straight line from its start pose to its end pose while
the orientation turns either about one fixed axis, the shortest way (`slerp`,
R(s) = R0·exp(s·ω̂), ω = log(R0ᵀR1)), or by roll-pitch-yaw angles about R0 (`euler`, the notes'
R(s) = R(s·η1)·R0 with R(η1) = R1·R0ᵀ, ω = E(η)·η̇ through the Euler-rate Jacobian E).
Position and orientation share one timing law s(t), 0 → 1, which is the
segment's scheme applied to the scalar s: so they reach the way-point together, and the line
stays a line whatever the scheme. LSPB blends are given as the tool's linear acceleration
(m/s²), or as an angular one (rad/s²) for a pure rotation, and converted to s̈ = a / length.

Here: the path (`CartesianPath`), its timing law (`timing`), the quintic Hermite pieces the
joints follow between IK knots (`hermite`), and the path measure along a curve
(`path_speed`, `path_measure`, `follow_times`). The curves over time, and the run spec that
builds them, are in `trajc.curves`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from trajc.modes import Orientation
from trajc.piecewise import Piecewise
from trajc.rotations import exp, log, matrix_rpy, rpy_matrices, rpy_rate_matrix
from trajc.schemes import RunInput, Scheme, lower, rules
from trajc.schemes.quintic import coefficients as quintic_coefficients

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
    orientation: Orientation = Orientation.SLERP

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
        if self.orientation is Orientation.EULER and not self.free_orientation:
            out[:, :3, :3] = rpy_matrices(s[:, None] * self.euler_angles) @ self.start[:3, :3]
        else:
            out[:, :3, :3] = self.start[:3, :3] @ exp(s[:, None] * self.rotation)
        return out

    def twist(self, s: np.ndarray, s_dot: np.ndarray) -> np.ndarray:
        """TCP twists (N, 6) [v; ω], base frame, at fractions s and path rates ṡ (N,) 1/s.
        slerp: the axis is fixed, ω = ṡ·R0·ω; euler: ω = E(s·η1)·η1·ṡ."""
        s_dot = np.asarray(s_dot, dtype=np.float64)[:, None]
        if self.orientation is Orientation.EULER and not self.free_orientation:
            eta = self.euler_angles
            rates = rpy_rate_matrix(np.asarray(s, dtype=np.float64)[:, None] * eta) @ eta
            return np.hstack([s_dot * self.displacement, s_dot * rates])
        return np.hstack([s_dot * self.displacement, s_dot * (self.start[:3, :3] @ self.rotation)])

    def path_acceleration(self, blend: float, angular: float = math.inf) -> float:
        """s̈ (1/s²) of the tool's blend accelerations: `blend` m/s² along the line and, where
        given, `angular` rad/s² of the rotation (the stricter one holds); a pure rotation uses
        `angular`, else `blend` read as rad/s²."""
        if self.length > 1e-12:
            s_ddot = blend / self.length
            if math.isfinite(angular) and self.angle > 1e-12:
                s_ddot = min(s_ddot, angular / self.angle)
            return s_ddot
        if self.angle > 1e-12:
            return (angular if math.isfinite(angular) else blend) / self.angle
        return math.inf


def timing(
    scheme: Scheme, t0: float, t1: float, path_blend: float, path_jerk: float = math.inf
) -> Piecewise:
    """The timing law s(t) over [t0, t1]: the scheme's curve from rest at 0 to rest at 1;
    path_blend: s̈ of lspb blends (1/s²), path_jerk: the bound on their s⃛ (1/s³, inf:
    parabolic blends). A time-optimal segment's law is found later along its joint path
    (plan): until then its path is followed geometrically, s linear in t."""
    if rules(scheme).lower is None:
        return Piecewise(np.array([t0, t1]), np.array([[[0.0, 1.0 / (t1 - t0)]]]))
    zeros = np.zeros((2, 1))
    run = RunInput(
        np.array([t0, t1]),
        np.array([[0.0], [1.0]]),
        zeros,
        zeros,
        np.full((2, 1), path_blend),
        blend_jerk=np.array([path_jerk]),
    )
    return lower(scheme, run)


def hermite(
    times: np.ndarray, q: np.ndarray, qd: np.ndarray, before: np.ndarray, after: np.ndarray
) -> Piecewise:
    """Quintic Hermite pieces through knots (times (m+1,); q, qd (m+1, n)) with the
    accelerations just before and just after each knot (m+1, n): piece k runs from
    (q_k, q̇_k, after_k) to (q_k+1, q̇_k+1, before_k+1), so the curve is C² at every knot
    where before = after (and C¹ where the path's own acceleration steps). Local time."""
    h = np.diff(times)[:, None]
    return Piecewise(
        times, quintic_coefficients(q[:-1], q[1:], h, qd[:-1], qd[1:], after[:-1], before[1:])
    )


def path_speed(curve, t: np.ndarray, length_scale: float) -> np.ndarray:
    """How fast (1/s) the tool moves along a Cartesian curve at times t: the norm of its
    twist in the base frame, the linear part divided by the arm's reach. Zero where the tool
    stands still (on a moving station it is carried: it moves), smooth wherever it moves."""
    return twist_speed(curve.twist(np.asarray(t, dtype=np.float64)), length_scale)


def twist_speed(twists: np.ndarray, length_scale: float) -> np.ndarray:
    """`path_speed` from the curve's twists (N, 6) at those times."""
    return np.hypot(
        np.linalg.norm(twists[:, :3], axis=1) / length_scale,
        np.linalg.norm(twists[:, 3:], axis=1),
    )


def path_measure(
    curve, t: np.ndarray, length_scale: float, speed: np.ndarray | None = None
) -> np.ndarray:
    """The progress along a Cartesian curve (dimensionless, 0 at t[0]) at increasing times
    t: ∫ path_speed dt by Simpson's rule on each interval. A path coordinate, unlike time,
    stands still while the tool does (trajc.tracking.sample_rates). speed: `path_speed` at
    t, where already known."""
    t = np.asarray(t, dtype=np.float64)
    if len(t) < 2:
        return np.zeros(len(t))
    speed = path_speed(curve, t, length_scale) if speed is None else speed
    middle = path_speed(curve, (t[:-1] + t[1:]) / 2, length_scale)
    steps = np.diff(t) / 6 * (speed[:-1] + 4 * middle + speed[1:])
    return np.concatenate([[0.0], np.cumsum(steps)])


def follow_times(curve, n_dense: int = 2049) -> np.ndarray:
    """Times at which IK follows a timed path geometrically: equally spaced in path measure
    (steps ≤ FOLLOW_STEP_M of travel and ≤ FOLLOW_STEP_RAD of rotation), at least 8."""
    t = np.linspace(curve.t0, curve.t1, n_dense)
    poses = curve.poses(t)
    travel = np.linalg.norm(np.diff(poses[:, :3, 3], axis=0), axis=1) / FOLLOW_STEP_M
    turn = np.zeros_like(travel)
    if not curve.free_orientation:
        turn = (
            np.linalg.norm(log(poses[1:, :3, :3] @ np.swapaxes(poses[:-1, :3, :3], 1, 2)), axis=1)
            / FOLLOW_STEP_RAD
        )
    measure = np.concatenate([[0.0], np.cumsum(np.maximum(travel, turn))])
    n = max(8, math.ceil(measure[-1]))
    if measure[-1] <= 0:
        return np.linspace(curve.t0, curve.t1, n + 1)
    return np.interp(np.linspace(0.0, measure[-1], n + 1), measure, t)
