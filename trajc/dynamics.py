"""Inverse dynamics by the recursive Newton–Euler algorithm (Craig §6.5, eq. 6.45–6.53),
batched over set-points in numpy float64.

Every link of the chain carries its own inertial plus, lumped rigidly, everything attached to it
off the chain (fixed joints, branches such as fingers at their zero position) and, on the tool
link, the task's payload. Joint torques are

    τ = RNEA(q, q̇, q̈, g) + damping · q̇ + friction · sign(q̇)

(the URDF `<dynamics damping friction>`: viscous and Coulomb). A mimic joint moves with its
leader, so its torque is carried by the leader's actuator: τ_leader += multiplier · τ_mimic.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from trajc._frozen import readonly
from trajc.robot import Inertial, Robot, joint_motion

STANDARD_GRAVITY = np.array([0.0, 0.0, -9.81])  # m/s², base frame


@dataclass(frozen=True, slots=True)
class Body:
    """Rigid-body inertia in some frame: mass kg, com (3,) m, inertia (3, 3) kg·m² about the
    COM, axes of that frame."""

    mass: float
    com: np.ndarray
    inertia: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "com", readonly(self.com))
        object.__setattr__(self, "inertia", readonly(self.inertia))


NO_BODY = Body(0.0, np.zeros(3), np.zeros((3, 3)))


def body_of(inertial: Inertial | None) -> Body:
    """An URDF inertial (COM frame with its own orientation) as a Body in the link frame."""
    if inertial is None:
        return NO_BODY
    rot = inertial.origin[:3, :3]
    return Body(inertial.mass, inertial.origin[:3, 3], rot @ inertial.inertia @ rot.T)


def transformed(body: Body, pose: np.ndarray) -> Body:
    """The same body expressed in a frame in which its own frame sits at `pose` (4, 4)."""
    rot = pose[:3, :3]
    return Body(body.mass, pose[:3, :3] @ body.com + pose[:3, 3], rot @ body.inertia @ rot.T)


def combined(bodies: list[Body]) -> Body:
    """One rigid body equivalent to several in the same frame (parallel-axis theorem)."""
    mass = sum(b.mass for b in bodies)
    if mass == 0:
        return NO_BODY
    com = sum(b.mass * b.com for b in bodies) / mass
    inertia = np.zeros((3, 3))
    for b in bodies:
        d = b.com - com
        inertia += b.inertia + b.mass * (d @ d * np.eye(3) - np.outer(d, d))
    return Body(mass, com, inertia)


@dataclass(frozen=True, slots=True)
class Model:
    """What RNEA needs, per element of the chain (all joints base → tool, fixed included):
    bodies[i] is the lumped body of joint i's child link, in that link's frame."""

    robot: Robot
    bodies: tuple[Body, ...]
    gravity: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "gravity", readonly(self.gravity))


def model(robot: Robot, payload: Body | None = None, gravity: np.ndarray | None = None) -> Model:
    """The dynamic model of a chain; payload in the tool link frame; gravity in the base frame."""
    on_chain = {robot.base} | {robot.joint(n).child for n in robot.chain}
    bodies = []
    for name in robot.chain:
        link = robot.joint(name).child
        parts = [body_of(robot.urdf.inertials[link])] + _off_chain(robot, link, on_chain)
        if link == robot.tool and payload is not None:
            parts.append(payload)
        bodies.append(combined(parts))
    g = STANDARD_GRAVITY if gravity is None else np.asarray(gravity, dtype=np.float64)
    return Model(robot, tuple(bodies), g)


def _off_chain(robot: Robot, link: str, on_chain: set[str]) -> list[Body]:
    """Bodies of every link hanging off `link` but not on the chain, in `link`'s frame, with
    their joints at zero (mimic joints at their offset)."""
    out = []
    stack = [(link, np.eye(4))]
    while stack:
        parent, pose = stack.pop()
        for joint in robot.urdf.joints.values():
            if joint.parent != parent or joint.child in on_chain:
                continue
            value = joint.mimic.offset if joint.mimic else 0.0
            child_pose = pose @ joint.origin @ joint_motion(joint, np.float64(value))
            out.append(transformed(body_of(robot.urdf.inertials[joint.child]), child_pose))
            stack.append((joint.child, child_pose))
    return out


def chain_rates(robot: Robot, qd: np.ndarray) -> np.ndarray:
    """Velocities or accelerations (N, len(chain)) of every chain joint; mimic joints follow
    their leader's rate times the multiplier (the offset does not differentiate)."""
    index = {name: i for i, name in enumerate(robot.actuated)}
    columns = []
    for name in robot.chain:
        joint = robot.joint(name)
        if joint.mimic is not None:
            columns.append(joint.mimic.multiplier * qd[:, index[joint.mimic.leader]])
        elif name in index:
            columns.append(qd[:, index[name]])
        else:
            columns.append(np.zeros(len(qd)))
    return np.stack(columns, axis=-1)


def rnea(
    m: Model,
    q: np.ndarray,
    qd: np.ndarray,
    qdd: np.ndarray,
    gravity: bool = True,
    friction: bool = True,
) -> np.ndarray:
    """Joint forces/torques (N, n_joints) N·m or N for states (N, n_joints) rad(/s, /s²) or m."""
    robot = m.robot
    q, qd, qdd = (np.atleast_2d(np.asarray(a, dtype=np.float64)) for a in (q, qd, qdd))
    values, rates, accels = robot.chain_values(q), chain_rates(robot, qd), chain_rates(robot, qdd)
    n, count = len(q), len(robot.chain)
    w, dw = np.zeros((n, 3)), np.zeros((n, 3))
    a = np.broadcast_to(-m.gravity if gravity else np.zeros(3), (n, 3)).copy()  # base accel
    rot, pos, forces, moments = [], [], [], []
    for i, name in enumerate(robot.chain):  # outward: velocities and accelerations (6.45–6.50)
        joint = robot.joint(name)
        pose = joint.origin @ joint_motion(joint, values[:, i])  # (n, 4, 4) child in parent
        r, p = pose[:, :3, :3], pose[:, :3, 3]
        rt = np.swapaxes(r, 1, 2)
        a = _apply(rt, a + np.cross(dw, p) + np.cross(w, np.cross(w, p)))
        w, dw = _apply(rt, w), _apply(rt, dw)
        z = joint.axis
        if joint.kind in ("revolute", "continuous"):
            dw = dw + np.cross(w, rates[:, i, None] * z) + accels[:, i, None] * z
            w = w + rates[:, i, None] * z
        elif joint.kind == "prismatic":
            a = a + 2 * np.cross(w, rates[:, i, None] * z) + accels[:, i, None] * z
        body = m.bodies[i]
        ac = a + np.cross(dw, body.com) + np.cross(w, np.cross(w, body.com))
        iw = w @ body.inertia.T
        forces.append(body.mass * ac)
        moments.append(dw @ body.inertia.T + np.cross(w, iw))
        rot.append(r)
        pos.append(p)
    tau = np.zeros((n, count))
    f, nm = np.zeros((n, 3)), np.zeros((n, 3))
    for i in range(count - 1, -1, -1):  # inward: forces and moments (6.51–6.53)
        if i + 1 < count:
            f_child = _apply(rot[i + 1], f)
            nm = _apply(rot[i + 1], nm) + np.cross(pos[i + 1], f_child)
            f = f_child
        com = m.bodies[i].com
        nm = nm + moments[i] + np.cross(com, forces[i])
        f = f + forces[i]
        joint = robot.joint(robot.chain[i])
        tau[:, i] = (f if joint.kind == "prismatic" else nm) @ joint.axis
    return _to_actuated(robot, tau, qd if friction else None)


def _apply(r: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Batched matrix-vector product: (n, 3, 3) @ (n, 3) → (n, 3)."""
    return np.einsum("nij,nj->ni", r, v)


def _to_actuated(robot: Robot, tau_chain: np.ndarray, qd: np.ndarray | None) -> np.ndarray:
    index = {name: i for i, name in enumerate(robot.actuated)}
    out = np.zeros((len(tau_chain), robot.n_joints))
    for i, name in enumerate(robot.chain):
        joint = robot.joint(name)
        if joint.mimic is not None:
            out[:, index[joint.mimic.leader]] += joint.mimic.multiplier * tau_chain[:, i]
        elif name in index:
            out[:, index[name]] += tau_chain[:, i]
    if qd is not None:
        for name, j in index.items():
            joint = robot.joint(name)
            out[:, j] += joint.damping * qd[:, j] + joint.friction * np.sign(qd[:, j])
    return out


@dataclass(frozen=True, slots=True)
class TorqueTerms:
    """τ = static + viscous + inertial, each (N, n_joints). Stretching time by k keeps the
    path and scales them as 1, 1/k and 1/k²: static = gravity + Coulomb friction (its sign
    is the velocity's), viscous = damping·q̇, inertial = M(q)q̈ + C(q, q̇)q̇."""

    static: np.ndarray
    viscous: np.ndarray
    inertial: np.ndarray

    def at_scale(self, k: float) -> np.ndarray:
        return self.static + self.viscous / k + self.inertial / k**2


def torque_terms(m: Model, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> TorqueTerms:
    zero = np.zeros_like(qd)
    gravity_only = rnea(m, q, zero, zero, gravity=True, friction=False)
    inertial = rnea(m, q, qd, qdd, gravity=False, friction=False)
    damping = np.array([m.robot.joint(n).damping for n in m.robot.actuated])
    coulomb = np.array([m.robot.joint(n).friction for n in m.robot.actuated])
    return TorqueTerms(gravity_only + coulomb * np.sign(qd), damping * qd, inertial)
