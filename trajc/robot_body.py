"""The robot's collision body: the links that carry geometry, how the chain places them
(each link rigidly in one chain frame, through fixed joints and the joints off the chain that
a task holds at a value, `off_chain:`), their sphere model
(trajc.spheres), and the levers ρ that bound how far a joint's motion moves a sphere's points
(what the checks' swept inflation and the planners' edge certification multiply); and the
links' poses for N configurations from the chain's joint values (base frame, numpy: the same
arithmetic wherever a check places spheres).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from trajc.geometry import Placed
from trajc.robot import ACTUATED, Robot, joint_motion
from trajc.rotations import inverse
from trajc.spheres import SphereModel, model


@dataclass(frozen=True, slots=True)
class Body:
    """The links that carry geometry, how to place them: `frame` index into the chain's
    frames (0: the base link, i + 1: the child of chain joint i) and `offset` (L, 4, 4), the
    link in that frame; `geometry` per link; `spheres` their sphere model (same link order);
    `reach` (n_chain, n_spheres): ρ, m (0 where the joint does not move the sphere)."""

    links: tuple[str, ...]
    frame: np.ndarray
    offset: np.ndarray
    geometry: dict[str, tuple[Placed, ...]]
    spheres: SphereModel
    reach: np.ndarray
    left_out: tuple[str, ...]  # links with geometry that the chain does not place
    bound_centres: np.ndarray  # (L, 3) per link, a ball containing its spheres: centre, link frame
    bound_radii: np.ndarray  # (L,) its radius, m
    bound_reach: np.ndarray  # (n_chain, L): ρ of each bound's centre (`_axis_lever`), m
    # the moving joints off the chain, with no value given, that leave links out (leaders:
    # a mimic joint named by the joint it follows)
    left_out_behind: tuple[str, ...] = ()


PAYLOAD = "payload"  # the name of the tool's carried solid in reports


def body(
    robot: Robot,
    geometry: dict[str, tuple[Placed, ...]],
    payload: Placed | None = None,
    given: dict[str, tuple[np.ndarray, np.ndarray]] | None = None,
    given_path: str = "",
    held: dict[str, float] | None = None,
) -> Body:
    """Place every link rigidly attached to the base or to a chain link: through fixed
    joints, and through moving joints off the chain that `held` gives a value (SI, by joint
    name: the task's `off_chain:`, mimic joints included), placed there; above the base as
    well as below it (an arm's torso and pedestal when the arm's mount is the base, in the
    base's frame). Links behind other moving joints off the chain (a gripper's fingers with
    no value given, the other arm) are left out. `payload`: a solid in the tool link's
    frame, checked as one more link named 'payload'."""
    urdf = robot.urdf
    held = held or {}
    owner: dict[str, tuple[int, np.ndarray]] = {robot.base: (0, np.eye(4))}
    for i, name in enumerate(robot.chain):
        owner[robot.joint(name).child] = (i + 1, np.eye(4))
    children: dict[str, list] = {}
    for joint in urdf.joints.values():
        children.setdefault(joint.parent, []).append(joint)
    parent_joint = urdf.parent_joints()
    stack = list(owner)
    while stack:
        link = stack.pop()
        index, pose = owner[link]
        for joint in children.get(link, []):
            placed = _held_origin(joint, held)
            if joint.child not in owner and placed is not None:
                owner[joint.child] = (index, pose @ placed)
                stack.append(joint.child)
        # up: only above the base is a placed link's parent not placed before it
        above = parent_joint.get(link)
        if above is not None and above.parent not in owner:
            placed = _held_origin(above, held)
            if placed is not None:
                owner[above.parent] = (index, pose @ inverse(placed))
                stack.append(above.parent)
    links = tuple(link for link in urdf.inertials if link in geometry and link in owner)
    if payload is not None:
        geometry = {**geometry, PAYLOAD: (payload,)}
        owner[PAYLOAD] = owner[robot.tool]
        links = (*links, PAYLOAD)
    spheres = model(geometry, links, given, given_path)
    frames = np.array([owner[link][0] for link in spheres.links], dtype=np.int64)
    offset = np.array([owner[link][1] for link in spheres.links]).reshape(-1, 4, 4)
    reach = _reach(robot, frames, offset, spheres)
    left_out = tuple(link for link in geometry if link not in owner)
    behind = unplaced_joints(robot, left_out, held)
    centres = np.zeros((len(spheres.links), 3))
    radii = np.zeros(len(spheres.links))
    for k in range(len(spheres.links)):
        c, r = spheres.centres[spheres.link == k], spheres.radii[spheres.link == k]
        centres[k] = (c.min(axis=0) + c.max(axis=0)) / 2
        radii[k] = (np.linalg.norm(c - centres[k], axis=1) + r).max()
    local = np.einsum("nij,nj->ni", offset[:, :3, :3], centres) + offset[:, :3, 3]
    bound_reach = _axis_lever(
        robot, frames, local, _lever(robot, frames, np.linalg.norm(local, axis=1))
    )
    return Body(
        spheres.links,
        frames,
        offset,
        geometry,
        spheres,
        reach,
        left_out,
        centres,
        radii,
        bound_reach,
        behind,
    )


def _held_origin(joint, held: dict[str, float]) -> np.ndarray | None:
    """The child's pose in the parent's frame where it is constant: a fixed joint's origin,
    a held joint's origin times its motion by the held value; None for a moving joint."""
    if joint.kind == "fixed":
        return joint.origin
    if joint.name in held:
        return joint.origin @ joint_motion(joint, np.float64(held[joint.name]))
    return None


def unplaced_joints(
    robot: Robot, left_out: tuple[str, ...], held: dict[str, float]
) -> tuple[str, ...]:
    """The moving joints off the chain with no held value on the tree's path between each
    left-out link and the base (by the joint a mimic follows), in URDF order: what a task
    gives values to place those links (`off_chain:`; only joints it can hold)."""
    urdf = robot.urdf
    joints, up = urdf.joints, urdf.joints_above
    from_base = up(robot.base)
    chain, base_side = set(robot.chain), {j.name for j in from_base}
    named: set[str] = set()
    for link in left_out:
        mine = up(link)
        own = {j.name for j in mine}
        path = [j for j in mine if j.name not in base_side]
        path += [j for j in from_base if j.name not in own]
        for joint in path:
            if joint.kind == "fixed" or joint.name in chain or joint.name in held:
                continue
            leader = joint.mimic.leader if joint.mimic is not None else joint.name
            # a mimic of a chain joint moves with the arm, and a floating or planar joint has
            # no one value: no value given places those links
            if leader not in chain and joints[leader].kind in ACTUATED:
                named.add(leader)
    return tuple(n for n in joints if n in named)


def _reach(robot: Robot, frame: np.ndarray, offset: np.ndarray, s: SphereModel) -> np.ndarray:
    """ρ (n_chain, n_spheres) of the spheres' points (see `_lever`)."""
    local = np.einsum("nij,nj->ni", offset[s.link, :3, :3], s.centres) + offset[s.link, :3, 3]
    return _lever(robot, frame[s.link], np.linalg.norm(local, axis=1) + s.radii)


def _axis_lever(
    robot: Robot, frame: np.ndarray, local: np.ndarray, lever: np.ndarray
) -> np.ndarray:
    """`lever` (n_chain, n) of points `local` (n, 3) in their chain frames, the revolute
    joint that moves each frame itself taking the point's distance from its axis (which
    passes through the frame's origin, in that frame: exact, where `_lever` bounds it by
    the distance from the origin)."""
    out = lever.copy()
    for i, f in enumerate(frame):
        if f < 1:
            continue
        joint = robot.joint(robot.chain[int(f) - 1])
        if joint.kind in ("revolute", "continuous"):
            a = np.asarray(joint.axis, dtype=np.float64)
            a = a / np.linalg.norm(a)
            p = local[i]
            out[int(f) - 1, i] = min(out[int(f) - 1, i], float(np.linalg.norm(p - (p @ a) * a)))
    return out


def _lever(robot: Robot, frame: np.ndarray, own: np.ndarray) -> np.ndarray:
    """ρ (n_chain, n) for n balls, each of radius `own` about its chain frame's origin
    (`frame`: index into the chain's frames): for a revolute chain joint j before the
    ball's frame f, the sum of the joint offsets from j + 1 to f − 1 (plus prismatic
    travel) and `own`, a bound on any of its points' distance from the joint's axis; 1 for
    a prismatic joint; 0 where the joint does not move the ball."""
    chain = [robot.joint(n) for n in robot.chain]
    out = np.zeros((len(chain), len(own)))
    for j, joint in enumerate(chain):
        if joint.kind == "fixed":
            continue
        for i in range(len(own)):
            f = int(frame[i])
            if f <= j:
                continue
            if joint.kind == "prismatic":
                out[j, i] = 1.0
                continue
            between = 0.0
            for m in range(j + 1, f):
                between += float(np.linalg.norm(chain[m].origin[:3, 3]))
                if chain[m].kind == "prismatic":
                    travel = max(abs(chain[m].limits.lower), abs(chain[m].limits.upper))
                    between += travel if math.isfinite(travel) else math.inf
            out[j, i] = between + own[i]
    return out


def chain_transforms(robot: Robot, q: np.ndarray) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """Rotations (N, 3, 3) and positions (N, 3) in the base frame, one pair per frame: the
    base link's and every chain joint's child link's, for joint values q (N, n_joints). A
    revolute joint's origin rotation times its motion is A + sin θ·B + (1 − cos θ)·C with
    A = R₀, B = R₀·K, C = R₀·K² (K the axis' cross-product matrix: Rodrigues); R·A, R·B,
    R·C are (3N, 3) @ (3, 3) products. Kept as separate contiguous arrays per frame: no
    (N, F, 4, 4) array is written on the checking path."""
    values = robot.chain_values(q)
    n = len(q)
    sin, versin = np.sin(values.T), 1.0 - np.cos(values.T)  # (n_chain, N), contiguous rows
    rot = np.broadcast_to(np.eye(3), (n, 3, 3)).copy()
    pos = np.zeros((n, 3))
    rots, poss = [rot], [pos]
    for i, name in enumerate(robot.chain):
        joint = robot.joint(name)
        r0, t0 = joint.origin[:3, :3], joint.origin[:3, 3]
        flat = rot.reshape(-1, 3)
        pos = pos + (flat @ t0).reshape(n, 3)
        if joint.kind in ("revolute", "continuous"):
            a = joint.axis
            k = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
            rot = (flat @ r0).reshape(n, 3, 3)
            rb = (flat @ (r0 @ k)).reshape(n, 3, 3)
            rb *= sin[i, :, None, None]
            rot += rb  # A + sin θ·B, then + (1 − cos θ)·C: the sum's order
            rc = (flat @ (r0 @ k @ k)).reshape(n, 3, 3)
            rc *= versin[i, :, None, None]
            rot += rc
        else:
            rot = (flat @ r0).reshape(n, 3, 3)
            if joint.kind == "prismatic":
                pos = pos + values[:, i, None] * (rot.reshape(-1, 3) @ joint.axis).reshape(n, 3)
        rots.append(rot)
        poss.append(pos)
    return rots, poss


def _homogeneous(rots: list[np.ndarray], poss: list[np.ndarray]) -> np.ndarray:
    out = np.zeros((len(rots[0]), len(rots), 4, 4))
    for f, (rot, pos) in enumerate(zip(rots, poss)):
        out[:, f, :3, :3] = rot
        out[:, f, :3, 3] = pos
    out[:, :, 3, 3] = 1.0
    return out


def chain_frames(robot: Robot, q: np.ndarray) -> np.ndarray:
    """Poses (N, n_chain + 1, 4, 4) in the base frame of the base link and of every chain
    joint's child link (see `chain_transforms`)."""
    return _homogeneous(*chain_transforms(robot, q))


def link_transforms(
    robot: Robot, b: Body, q: np.ndarray
) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """Rotations (N, 3, 3) and positions (N, 3) in the base frame of the body's links."""
    frames, positions = chain_transforms(robot, q)
    n = len(q)
    rots, poss = [], []
    for link in range(len(b.links)):
        f, off = int(b.frame[link]), b.offset[link]
        rot, pos = frames[f], positions[f]
        if not np.array_equal(off, np.eye(4)):
            flat = rot.reshape(-1, 3)
            rot, pos = (
                (flat @ off[:3, :3]).reshape(n, 3, 3),
                pos + (flat @ off[:3, 3]).reshape(n, 3),
            )
        rots.append(rot)
        poss.append(pos)
    return rots, poss


def link_poses(robot: Robot, b: Body, q: np.ndarray) -> np.ndarray:
    """Poses (N, L, 4, 4) in the base frame of the body's links."""
    if not len(b.links):
        return np.zeros((len(q), 0, 4, 4))
    return _homogeneous(*link_transforms(robot, b, q))
