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
from trajc.transform_entries import Entry, motion_entries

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
    com = sum((b.mass * b.com for b in bodies), np.zeros(3)) / mass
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


def model(
    robot: Robot,
    payload: Body | None = None,
    gravity: np.ndarray | None = None,
    held: dict[str, float] | None = None,
) -> Model:
    """The dynamic model of a chain; payload in the tool link frame; gravity in the base frame;
    `held`: values of joints off the chain, SI by name (the task's `off_chain:`)."""
    on_chain = {robot.base} | {robot.joint(n).child for n in robot.chain}
    bodies = []
    for name in robot.chain:
        link = robot.joint(name).child
        parts = [body_of(robot.urdf.inertials[link])] + _off_chain(robot, link, on_chain, held)
        if link == robot.tool and payload is not None:
            parts.append(payload)
        bodies.append(combined(parts))
    g = STANDARD_GRAVITY if gravity is None else np.asarray(gravity, dtype=np.float64)
    return Model(robot, tuple(bodies), g)


def _off_chain(
    robot: Robot, link: str, on_chain: set[str], held: dict[str, float] | None = None
) -> list[Body]:
    """Bodies of every link hanging off `link` but not on the chain, in `link`'s frame, with
    their joints at the `held` values, else at zero (mimic joints at their offset)."""
    held = held or {}
    out = []
    stack = [(link, np.eye(4))]
    while stack:
        parent, pose = stack.pop()
        for joint in robot.urdf.joints.values():
            if joint.parent != parent or joint.child in on_chain:
                continue
            value = held.get(joint.name, joint.mimic.offset if joint.mimic else 0.0)
            child_pose = pose @ joint.origin @ joint_motion(joint, np.float64(value))
            out.append(transformed(body_of(robot.urdf.inertials[joint.child]), child_pose))
            stack.append((joint.child, child_pose))
    return out


def chain_rates(robot: Robot, qd: np.ndarray) -> np.ndarray:
    """Velocities or accelerations (N, len(chain)) of every chain joint; mimic joints follow
    their leader's rate times the multiplier (the offset does not differentiate)."""
    return np.stack(robot.chain_rows(qd, offsets=False), axis=-1)


def rnea(
    m: Model,
    q: np.ndarray,
    qd: np.ndarray,
    qdd: np.ndarray,
    gravity: bool = True,
    friction: bool = True,
) -> np.ndarray:
    """Joint forces/torques (N, n_joints) N·m or N for states (N, n_joints) rad(/s, /s²) or m.

    Vectors are held component-major, (3, N), so that every step is a handful of contiguous
    array operations; rotations are nine entries, cos θ and sin θ times constant matrices
    plus a constant (`Rotation`), and what is constant along the samples (a revolute
    joint's origin, a fixed joint's rotation, a body's COM) stays one (3, 1) column,
    broadcast. The terms that a constant's exact zeros make zero (most entries of a
    joint's rotation, most components of its origin and axis) are not computed, nor the
    products by a constant ±1: the sums of the others, in the same order, are bitwise the
    dense ones' but for the sign of a zero. The base is at rest: its rates are known
    zeros, and the terms they would make are left out until a joint turns. The links past
    the last one with mass or inertia (a massless tool flange) carry nothing: the passes
    stop there, and those joints' torques are the friction terms alone."""
    robot = m.robot
    q, qd, qdd = (np.atleast_2d(np.asarray(a, dtype=np.float64)) for a in (q, qd, qdd))
    # joint-major: each chain joint's samples one contiguous (N,) row
    values, rates, accels = (
        robot.chain_rows(np.ascontiguousarray(x.T), offsets, axis=0)
        for x, offsets in ((q, True), (qd, False), (qdd, False))
    )
    n, count = len(q), _carrying(m)
    w: np.ndarray | None = None  # the base is at rest: its rates are known zeros (None)
    dw: np.ndarray | None = None
    base = -m.gravity if gravity else np.zeros(3)  # base acceleration stands in for gravity
    a = base[:, None]
    rot, pos, forces, moments = [], [], [], []
    for i in range(count):  # outward: velocities and accelerations (6.45–6.50)
        joint = robot.joint(robot.chain[i])
        z = joint.axis[:, None]
        r, p = _child_in_parent(joint, values[i])
        # sums are taken left to right, into the first term's fresh array where it has one;
        # the terms of a known-zero rate (None) would add zeros: they are left out
        if w is not None and dw is not None:  # (both are, once a joint has turned)
            a = a + _cross(dw, p)
            a += _cross(w, _cross(w, p))
        a = _rt_apply(r, a, n)
        if w is not None and dw is not None:
            w, dw = _rt_apply(r, w, n), _rt_apply(r, dw, n)
        if joint.kind in ("revolute", "continuous"):
            if w is None or dw is None:
                w, dw = np.zeros((3, n)), np.zeros((3, n))
            else:
                _add_rate_cross(dw, rates[i], w, z)
            _add_along(dw, accels[i], z)
            _add_along(w, rates[i], z)
        elif joint.kind == "prismatic":
            if w is not None:
                a += 2 * rates[i] * _cross(w, z)
            _add_along(a, accels[i], z)
        force, moment = _body_terms(m.bodies[i], a, w, dw)
        forces.append(force)
        moments.append(moment)
        rot.append(r)
        pos.append(p)
    tau = np.zeros((len(robot.chain), n))
    f, nm = np.zeros((3, n)), np.zeros((3, n))
    for i in range(count - 1, -1, -1):  # inward: forces and moments (6.51–6.53)
        if i + 1 < count:
            f = _apply(rot[i + 1], f)
            nm = _apply(rot[i + 1], nm)
            nm += _cross(pos[i + 1], f)
        nm += moments[i]
        nm += _cross(m.bodies[i].com[:, None], forces[i])
        f += forces[i]
        joint = robot.joint(robot.chain[i])
        tau[i] = joint.axis @ (f if joint.kind == "prismatic" else nm)
    return _to_actuated(robot, tau, qd if friction else None)


def _body_terms(
    body: Body, a: np.ndarray, w: np.ndarray | None, dw: np.ndarray | None
) -> tuple[np.ndarray, np.ndarray]:
    """A link's inertial force m(a + ω̇×c + ω×(ω×c)) and moment Iω̇ + ω×Iω (6.46-6.50, at
    the COM c) for its frame's acceleration a and rates ω, ω̇ (None: known zeros)."""
    c = body.com[:, None]
    if w is None or dw is None:
        force, moment = a.copy(), np.zeros(a.shape)
    else:
        force = a + _cross(dw, c)
        force += _cross(w, _cross(w, c))
        moment = body.inertia @ dw
        moment += _cross(w, body.inertia @ w)
    force *= body.mass
    return force, moment


def _add_rate_cross(dw: np.ndarray, rate: np.ndarray, w: np.ndarray, z: np.ndarray) -> None:
    """dω += q̇·(ω × z) for a constant (3, 1) axis z, component by component: those the
    axis' zeros make zero are left out, and so are the products by a unit component."""
    axis = _components(z)
    for i, j, k in _CYCLIC:  # ω_j z_k − ω_k z_j
        first, second = axis[k], axis[j]
        if first is not None and second is not None:
            dw[i] += rate * (w[j] * first - w[k] * second)
        elif first is not None:
            dw[i] += rate * (w[j] if first == 1 else w[j] * first)
        elif second is not None:
            dw[i] -= rate * (w[k] if second == 1 else w[k] * second)


def _carrying(m: Model) -> int:
    """How many chain elements, from the base, the passes need: up to the last body with
    mass or inertia (the ones past it add exact zeros to every force and moment)."""
    carrying = [i for i, b in enumerate(m.bodies) if b.mass != 0 or np.any(b.inertia != 0)]
    return carrying[-1] + 1 if carrying else 0


#: a rotation (3, 3) along the samples as its nine entries, rows of columns: each a (N,)
#: array, a constant, or None where it is exactly zero (`trajc.transform_entries.Entries`)
Rotation = tuple[tuple[Entry, ...], ...]


def _child_in_parent(joint, value: np.ndarray) -> tuple[Rotation, np.ndarray]:
    """Rotation and origin (3, N) of the child frame in the parent frame; the origin is
    (3, 1) where it does not move with the joint, and the entries of a rotation that does
    not are constants. A revolute joint's are those of `trajc.transform_entries.motion_entries`:
    cos θ·R0(I − aaᵀ) + sin θ·R0[a]× + R0aaᵀ, its zero terms left out (±cos θ, ±sin θ and
    a constant for an axis along a coordinate axis of a right-angle origin)."""
    r0, p0 = joint.origin[:3, :3], joint.origin[:3, 3]
    if joint.kind in ("revolute", "continuous"):
        return motion_entries(joint.origin, joint, value)[0], p0[:, None]
    if joint.kind == "prismatic":
        return _constant(r0), p0[:, None] + (r0 @ joint.axis)[:, None] * value
    return _constant(r0), p0[:, None]


def _constant(r: np.ndarray) -> Rotation:
    return tuple(tuple(float(e) if e != 0 else None for e in row) for row in r)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product of (3, N) (or (3, 1)) component-major vectors; a (3, 1) constant's zero
    components leave out the products they make, and its others multiply as floats."""
    out = np.empty((3, max(a.shape[1], b.shape[1])))
    ra, rb = _components(a), _components(b)
    for i, j, k in _CYCLIC:  # a_j b_k − a_k b_j
        aj, bk, ak, bj = ra[j], rb[k], ra[k], rb[j]
        if aj is not None and bk is not None:
            np.multiply(aj, bk, out=out[i])
            if ak is not None and bj is not None:
                out[i] -= ak * bj
        elif ak is not None and bj is not None:  # −(a_k b_j): a constant's sign flipped
            if isinstance(bj, float):
                np.multiply(ak, -bj, out=out[i])
            elif isinstance(ak, float):
                np.multiply(-ak, bj, out=out[i])
            else:
                np.multiply(ak, bj, out=out[i])
                np.negative(out[i], out=out[i])
        else:
            out[i] = 0.0
    return out


_CYCLIC = ((0, 1, 2), (1, 2, 0), (2, 0, 1))


def _components(v: np.ndarray) -> tuple[Entry, Entry, Entry]:
    """A vector's components: rows (N,) of a (3, N) one; a (3, 1) constant's as floats,
    None where exactly zero."""
    if v.shape[1] != 1:
        return (v[0], v[1], v[2])
    x, y, z = (float(c) if c != 0 else None for c in v[:, 0].tolist())
    return (x, y, z)


def _add_along(v: np.ndarray, scale: np.ndarray, direction: np.ndarray) -> None:
    """v += scale·direction for (3, N) v, (N,) scale and a constant (3, 1) direction,
    component by component, its zero components left out and its unit ones not multiplied."""
    for c, d in enumerate(_components(direction)):
        if d == 1:
            v[c] += scale
        elif d == -1:
            v[c] -= scale
        elif d is not None:
            v[c] += scale * d


def _apply(r: Rotation, v: np.ndarray) -> np.ndarray:
    """R·v for (3, N) vectors: row i is Σ_j R[i][j]·v[j], summed in the order of j."""
    out = np.empty(v.shape)
    for i in range(3):
        _dot_into(out[i], r[i], v)
    return out


def _rt_apply(r: Rotation, v: np.ndarray, n: int | None = None) -> np.ndarray:
    """Rᵀ·v for (3, N) vectors (or a (3, 1) constant, to (3, n)): row i is Σ_j R[j][i]·v[j],
    summed in the order of j."""
    out = np.empty((3, v.shape[1] if n is None else n))
    for i in range(3):
        _dot_into(out[i], (r[0][i], r[1][i], r[2][i]), v)
    return out


def _dot_into(out: np.ndarray, entries: tuple[Entry, ...], v: np.ndarray) -> None:
    """out = Σ_j entries[j]·v[j] left to right, the zero entries left out and the constant
    ±1 entries added or subtracted without a product."""
    started = False
    for e, x in zip(entries, v):
        if e is None:
            continue
        unit = isinstance(e, float) and abs(e) == 1.0
        if started:
            if unit:
                (np.add if e > 0 else np.subtract)(out, x, out=out)
            else:
                out += e * x
        else:
            if unit:
                (np.copyto(out, x) if e > 0 else np.negative(x, out=out))
            else:
                np.multiply(e, x, out=out)
            started = True
    if not started:
        out[...] = 0.0


def _to_actuated(robot: Robot, tau_chain: np.ndarray, qd: np.ndarray | None) -> np.ndarray:
    """Actuated joints' torques (N, n_joints) from the chain's, joint-major (len(chain), N):
    a mimic joint's carried by its leader, then the friction terms where qd is given."""
    index = {name: i for i, name in enumerate(robot.actuated)}
    out = np.zeros((robot.n_joints, tau_chain.shape[1]))
    for i, name in enumerate(robot.chain):
        joint = robot.joint(name)
        if joint.mimic is not None:
            out[index[joint.mimic.leader]] += joint.mimic.multiplier * tau_chain[i]
        elif name in index:
            out[index[name]] += tau_chain[i]
    if qd is not None:
        rates = np.ascontiguousarray(qd.T)
        for name, j in index.items():
            joint = robot.joint(name)
            out[j] += joint.damping * rates[j] + joint.friction * np.sign(rates[j])
    return np.ascontiguousarray(out.T)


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

    def least_stretch(self, cap: np.ndarray, floor: float = 1.0) -> float:
        """The least uniform stretch k ≥ floor of time at which |τ(k)| ≤ cap (n_joints,) at
        every sample: doubling, then 60 bisection steps (the answer is the upper end, which
        fits). Where the static part alone exceeds the cap no k fits; the doubling stops past
        1e9."""

        def fits(k: float) -> bool:
            return bool(np.all(np.abs(self.at_scale(k)) <= cap))

        if fits(floor):
            return floor
        lo, hi = floor, 2.0 * floor
        while not fits(hi):
            lo, hi = hi, hi * 2
            if hi > 1e9:
                break
        for _ in range(60):
            mid = (lo + hi) / 2
            lo, hi = (lo, mid) if fits(mid) else (mid, hi)
        return hi


def torque_terms(m: Model, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> TorqueTerms:
    zero = np.zeros_like(qd)
    gravity_only = rnea(m, q, zero, zero, gravity=True, friction=False)
    inertial = rnea(m, q, qd, qdd, gravity=False, friction=False)
    damping = np.array([m.robot.joint(n).damping for n in m.robot.actuated])
    coulomb = np.array([m.robot.joint(n).friction for n in m.robot.actuated])
    return TorqueTerms(gravity_only + coulomb * np.sign(qd), damping * qd, inertial)
