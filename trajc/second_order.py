"""Second-order kinematics of a serial chain's TCP: how its geometric Jacobian changes along
a joint step (exact, no step size), and a Jacobian and pose known at q carried to q + dq to
first or second order without another FK evaluation — what the IK (`trajc.ik`), the
continuation (`trajc.continuation`) and the tracking (`trajc.tracking`) use to save
pytorch-kinematics calls, and J̇·q̇ for the accelerations."""

from __future__ import annotations

import numpy as np

from trajc.rotations import exp


def jacobian_derivative(jac: np.ndarray, dq: np.ndarray) -> np.ndarray:
    """The derivative (N, 6, n) of a serial chain's geometric TCP Jacobians jac (N, 6, n)
    (rows [v; ω] in the base frame, the twist of the TCP origin; columns the chain's joints
    base to tip) in the direction dq (N, n): Σ_k ∂J/∂q_k·dq_k. A revolute column is
    [z_i × (p − p_i); z_i], a prismatic one [z_i; 0]. Joint i's axis turns with the joints
    before it, ż_i = ω_<i × z_i (ω_<i = Σ_{k<i} J_ω,k·dq_k), and the TCP moves away from it at
    Σ_{k≥i} J_v,k·dq_k + ω_<i × r_i, so (the Jacobi identity folding the two ω_<i terms)

        d J_v,i = ω_<i × J_v,i + J_ω,i × Σ_{k≥i} J_v,k·dq_k,   d J_ω,i = ω_<i × J_ω,i

    one formula for both kinds (a prismatic column has J_ω,i = 0). Exact: no step size.

    Worked component by joint by row (6, n, N): each cross product's terms are then
    contiguous rows and the sums over the joints run along a short middle axis, half the
    time of the same arithmetic on (N, 6, n) (10,001 rows of the Panda 21-26 → 13 ms), with
    the same bits (tests/test_tracking.py)."""
    jt = np.ascontiguousarray(jac.transpose(1, 2, 0))  # (6, n, N)
    d = dq.T
    jv, jw = jt[:3], jt[3:]
    v_of, w_of = jv * d, jw * d  # each joint's share of the twist
    w_before = np.cumsum(w_of, axis=1)
    w_before -= w_of  # ω_<i (3, n, N)
    v_from = np.cumsum(v_of[:, ::-1], axis=1)[:, ::-1]  # Σ_{k≥i} J_v,k·dq_k (3, n, N)
    out = np.empty(jt.shape)
    _cross(w_before, jv, out[:3])
    out[:3] += _cross(jw, v_from, np.empty(v_from.shape))
    _cross(w_before, jw, out[3:])
    # back to (N, 6, n) in memory too: einsum sums a strided axis in another order
    return np.ascontiguousarray(out.transpose(2, 0, 1))


def _cross(a: np.ndarray, b: np.ndarray, out: np.ndarray) -> np.ndarray:
    """a × b along axis 0 of (3, ...) arrays, into `out`: `np.cross(a, b, axis=0)` bitwise
    (the same products and differences) without its axis moves and checks, which cost a
    one-row continuation step more than the products (~3× the whole call)."""
    np.subtract(a[1] * b[2], a[2] * b[1], out=out[0])
    np.subtract(a[2] * b[0], a[0] * b[2], out=out[1])
    np.subtract(a[0] * b[1], a[1] * b[0], out=out[2])
    return out


def jacobian_rate(jac: np.ndarray, qd: np.ndarray) -> np.ndarray:
    """J̇·q̇ (N, 6) of a serial chain's TCP Jacobians jac (N, 6, n) moving at joint rates qd
    (N, n) (`jacobian_derivative` in the direction q̇, applied to q̇)."""
    return np.einsum("nij,nj->ni", jacobian_derivative(jac, qd), qd)


def carried(jac: np.ndarray, pose: np.ndarray, dq: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A serial chain's TCP Jacobians (N, 6, n) and poses (N, 4, 4) at q, carried to q + dq
    (N, n) to first order: J + dJ(dq) (`jacobian_derivative`), the TCP moved by J·dq (its
    rotation by exp of the angular part). The remainder is second order, |dq|² times the
    chain's reach: below float64 rounding for |dq| ≤ CARRY_STEP."""
    twist = np.einsum("nij,nj->ni", jac, dq)
    out = pose.copy()
    out[:, :3, 3] += twist[:, :3]
    out[:, :3, :3] = exp(twist[:, 3:]) @ pose[:, :3, :3]
    return jac + jacobian_derivative(jac, dq), out


def modelled(jac: np.ndarray, pose: np.ndarray, dq: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A serial chain's TCP Jacobians (N, 6, n) and poses (N, 4, 4) at q, carried to q + dq
    (N, n) to second order in the pose: the TCP moves by the twist J·dq + ½·dJ(dq)·dq
    (`jacobian_derivative`), its rotation by exp of the angular part; the Jacobian to first
    order, J + dJ(dq). Along q + ε·dq the TCP origin's second derivative is dJ_v(dq)·dq, and
    the rotation (Magnus) differs from exp(ε·ω + ε²/2·dJ_ω(dq)·dq) only at ε³: the pose's
    remainder is third order, ~|dq|³ × the reach (`carried`'s is second order)."""
    d = jacobian_derivative(jac, dq)
    twist = np.einsum("nij,nj->ni", jac + 0.5 * d, dq)
    out = pose.copy()
    out[:, :3, 3] += twist[:, :3]
    out[:, :3, :3] = exp(twist[:, 3:]) @ pose[:, :3, :3]
    return jac + d, out


#: Largest joint change (rad or m) over which pk's Jacobian and pose are carried (`carried`)
#: instead of evaluated again: the second-order remainder, ~1e-16 × the reach, is rounding.
CARRY_STEP = 1e-8
