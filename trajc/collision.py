"""Collision checking of a compiled trajectory: the robot's sphere model (trajc.spheres)
against the task's obstacles and against itself, at every set-point and between them, with
each contact the spheres find confirmed or dismissed on the exact geometry.

Frames: link poses come from the numpy FK of trajc.robot (base frame); an obstacle is
placed in the base frame from its pose in the station frame (at the station's reference
time), or moves with the station (`attached`): W(t) = S(t)·P.

Between set-points (conservatively): within half a period τ ≤ dt/2 of set-point k, joint j
moves at most δ_jk = |q̇_j(t_k)|·dt/2 + A_j·dt²/8 (A_j: its largest |q̈| over the whole
trajectory), and a point of a sphere at most Σ_j δ_jk·ρ_j (ρ_j: a bound on the point's
distance from joint j's axis, from the chain's link offsets; 1 for a prismatic joint). Each
sphere is inflated by that, so the set-points' inflated spheres contain every sphere's path
over the whole trajectory. A station-attached obstacle is inflated by (|v| + |ω|·ρ)·dt/2
from the station twist (first order: a conveyor or turntable moves at constant twist; a
sampled profile's acceleration over half a period is neglected).

Self-collision checks the link pairs that MoveIt's Setup Assistant would: adjacent links
(sharing a joint) and links of one rigid body are never checked, and of the others, those in
contact in none of `samples` random configurations (uniform within the joint limits, a fixed
seed) or in at least 95 % of them (by the sphere model, contact meaning spheres overlap) are
left out; `ignore` and `check` override. Self-collision uses no margin (the links' geometry is
their own safety volume); obstacles use `margin`.

Exact confirmation uses coal (hpp-fcl's successor, with pinocchio the reference of the
robotics stack; GJK/EPA on the primitives give signed distances, penetration depth
included; a mesh is a BVH of its triangles) at every set-point where the sphere clearance is
below the margin: the exact distance minus the same swept inflation decides. coal is imported
only on that path.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from trajc._frozen import readonly
from trajc.errors import Span
from trajc.geometry import Mesh, Placed, Shape, bounding_radius, signed_distance
from trajc.robot import Robot
from trajc.spheres import SphereModel, cover, model
from trajc.station import Station
from trajc.trajectory import Trajectory

ALWAYS = 0.95  # fraction of random configurations in contact: "always in contact"
SELF_SAMPLES = 2000
CHUNK = 20_000  # set-points per batch


@dataclass(frozen=True, slots=True)
class Obstacle:
    """A solid in the cell: `shape` at `pose` (4, 4) in the station frame (frame "station",
    at the station's reference time) or the base frame ("base"); `attached`: it moves with
    the station."""

    name: str
    shape: Shape
    pose: np.ndarray
    frame: str
    attached: bool
    span: Span

    def __post_init__(self) -> None:
        object.__setattr__(self, "pose", readonly(self.pose))


@dataclass(frozen=True, slots=True)
class Settings:
    """`collision:` — margin m (obstacles); self: check self-collision; ignore / check: link
    pairs to leave out / to check whatever the sampling says; seed and samples of the
    sampling rule."""

    margin: float = 0.0
    self_check: bool = True
    ignore: tuple[tuple[str, str], ...] = ()
    check: tuple[tuple[str, str], ...] = ()
    seed: int = 0
    samples: int = SELF_SAMPLES
    span: Span | None = None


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
    bound_reach: np.ndarray  # (n_chain, L): ρ of each bound's centre (as `reach`), m


PAYLOAD = "payload"  # the name of the tool's carried solid in reports


def body(
    robot: Robot,
    geometry: dict[str, tuple[Placed, ...]],
    payload: Placed | None = None,
    given: dict[str, tuple[np.ndarray, np.ndarray]] | None = None,
    given_path: str = "",
) -> Body:
    """Place every link rigidly attached to the base or to a chain link (through fixed
    joints); links on other moving branches (a gripper's fingers) are left out. `payload`:
    a solid in the tool link's frame, checked as one more link named 'payload'."""
    urdf = robot.urdf
    owner: dict[str, tuple[int, np.ndarray]] = {robot.base: (0, np.eye(4))}
    for i, name in enumerate(robot.chain):
        owner[robot.joint(name).child] = (i + 1, np.eye(4))
    children: dict[str, list] = {}
    for joint in urdf.joints.values():
        children.setdefault(joint.parent, []).append(joint)
    stack = list(owner)
    while stack:
        link = stack.pop()
        for joint in children.get(link, []):
            if joint.kind == "fixed" and joint.child not in owner:
                index, fixed = owner[link]
                owner[joint.child] = (index, fixed @ joint.origin)
                stack.append(joint.child)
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
    )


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


def _apply(rot: np.ndarray, trans: np.ndarray, local: np.ndarray) -> np.ndarray:
    """Points local (m, 3) placed by rotations (K, 3, 3) and translations (K, 3) → (K, m, 3)."""
    out = trans[:, None, :] + rot[:, None, :, 0] * local[None, :, 0, None]
    out += rot[:, None, :, 1] * local[None, :, 1, None]
    out += rot[:, None, :, 2] * local[None, :, 2, None]
    return out


def sphere_centres(b: Body, poses: np.ndarray) -> np.ndarray:
    """Sphere centres (N, n, 3) in the base frame from link poses (N, L, 4, 4) (the model's
    spheres come grouped by link, in link order)."""
    s = b.spheres
    parts = []
    for link in range(len(b.links)):
        local = s.centres[s.link == link]  # (m, 3)
        parts.append(_apply(poses[:, link, :3, :3], poses[:, link, :3, 3], local))
    return np.concatenate(parts, axis=1)


def _distance(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """|a − b| over the last axis (of length 3), with broadcasting."""
    x, y, z = (a[..., i] - b[..., i] for i in range(3))
    return np.sqrt(x * x + y * y + z * z)


# --- self-collision pairs ----------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Pairs:
    """Link pairs checked for self-collision (indices into Body.links, a < b) and why each
    other pair is not: {(a, b): "adjacent" | "same body" | "never" | "always" | "ignored"}."""

    checked: tuple[tuple[int, int], ...]
    excluded: dict[tuple[int, int], str]


def self_pairs(robot: Robot, b: Body, settings: Settings) -> Pairs:
    """The sampling rule (see the module docstring): deterministic for a seed."""
    links = b.links
    n = len(links)
    index = {link: k for k, link in enumerate(links)}
    excluded: dict[tuple[int, int], str] = {}
    for joint in robot.urdf.joints.values():
        if joint.parent in index and joint.child in index:
            a, c = sorted((index[joint.parent], index[joint.child]))
            excluded[(a, c)] = "adjacent"
    # links of one rigid body (same chain frame) never move relative to each other; links
    # whose frames are joined by fixed joints only are adjacent through them
    for a in range(n):
        for c in range(a + 1, n):
            if b.frame[a] == b.frame[c] and (a, c) not in excluded:
                excluded[(a, c)] = "same body"
            elif abs(int(b.frame[a]) - int(b.frame[c])) == 1 and _joined(robot, b, a, c):
                excluded.setdefault((a, c), "adjacent")
    candidates = [(a, c) for a in range(n) for c in range(a + 1, n) if (a, c) not in excluded]
    rng = np.random.default_rng(settings.seed)
    lower = np.array([robot.joint(j).limits.lower for j in robot.actuated])
    upper = np.array([robot.joint(j).limits.upper for j in robot.actuated])
    lower = np.where(np.isfinite(lower), lower, -math.pi)
    upper = np.where(np.isfinite(upper), upper, math.pi)
    q = rng.uniform(lower, upper, size=(settings.samples, robot.n_joints))
    centres = sphere_centres(b, link_poses(robot, b, q))
    s = b.spheres
    for a, c in candidates:
        ia, ic = np.nonzero(s.link == a)[0], np.nonzero(s.link == c)[0]
        gap = _distance(centres[:, ia, None], centres[:, None, ic])
        gap -= s.radii[ia, None] + s.radii[None, ic]
        hits = float(np.mean(gap.min(axis=(1, 2)) < 0))
        if hits == 0.0:
            excluded[(a, c)] = "never"
        elif hits >= ALWAYS:
            excluded[(a, c)] = "always"
    for names, reason in ((settings.ignore, "ignored"), (settings.check, "")):
        for x, y in names:
            key = tuple(sorted((index[x], index[y])))
            if reason:
                excluded[key] = reason  # type: ignore[index]
            else:
                excluded.pop(key, None)  # type: ignore[arg-type]
    checked = tuple((a, c) for a in range(n) for c in range(a + 1, n) if (a, c) not in excluded)
    return Pairs(checked, excluded)


def _joined(robot: Robot, b: Body, a: int, c: int) -> bool:
    """Whether the chain joint between the two links' frames connects them directly."""
    f = max(int(b.frame[a]), int(b.frame[c]))
    joint = robot.joint(robot.chain[f - 1])
    return {b.links[a], b.links[c]} >= {joint.child} and joint.parent in (b.links[a], b.links[c])


# --- the check ---------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Clearance:
    """The least clearance (m; negative: penetration) of the sphere model within one segment
    from one obstacle (or, `other` = "self", between the checked link pairs), at `time` s,
    of `link` (and `link_b` for a pair), swept inflation included: a lower bound of the true
    clearance."""

    segment: int
    other: str
    value: float
    time: float
    link: str
    link_b: str = ""


@dataclass(frozen=True, slots=True)
class Contact:
    """A confirmed violation: in `segment`, at `time` s, `link` comes within `clearance` m
    (exact geometry, swept inflation subtracted; negative: penetration depth) of obstacle
    `other` (or of link `other` for self-collision), below `margin` m."""

    segment: int
    start: str
    end: str
    time: float
    link: str
    other: str
    self_collision: bool
    clearance: float
    margin: float
    span: Span | None

    def message(self) -> str:
        what = f"link {self.other}" if self.self_collision else f"obstacle '{self.other}'"
        if self.clearance < 0:
            amount = f"penetrates {what} by {-self.clearance * 1e3:.4g} mm"
        else:
            amount = f"comes within {self.clearance * 1e3:.4g} mm of {what}"
        margin = f" (margin {self.margin * 1e3:.4g} mm)" if self.margin > 0 else ""
        return (
            f"segment {self.segment + 1} '{self.start}'→'{self.end}': {self.link} {amount} "
            f"at t={self.time:.6g} s{margin}, exact geometry"
        )


@dataclass(frozen=True, slots=True)
class Report:
    """Collision results: `contacts` (time order), the least `clearances` per segment and
    obstacle (and self), the self-collision pairs checked, and how many set-points the
    spheres flagged that the exact geometry cleared (`dismissed`)."""

    contacts: tuple[Contact, ...]
    clearances: tuple[Clearance, ...]
    pairs: tuple[tuple[str, str], ...]
    margin: float
    spheres: int
    dismissed: int
    notes: tuple[str, ...] = ()

    @property
    def ok(self) -> bool:
        return not self.contacts

    def document(self) -> dict:
        """The JSON form (the curves document's "collision"): m and s."""
        return {
            "model": "spheres containing the URDF collision geometry, swept over each period",
            "margin": self.margin,
            "spheres": self.spheres,
            "self_pairs": [list(p) for p in self.pairs],
            "clearances": [
                {
                    "segment": c.segment,
                    "other": c.other,
                    "clearance": c.value,
                    "time": c.time,
                    "link": c.link,
                    **({"link_b": c.link_b} if c.link_b else {}),
                }
                for c in self.clearances
            ],
        }


def swept_steps(
    traj: Trajectory, robot: Robot, t: np.ndarray, peak: np.ndarray | None = None
) -> np.ndarray:
    """δ (N, n_chain): how far each chain joint can move within half a period of each time
    (rad or m): |q̇|·dt/2 + A·dt²/8, A the joint's largest |q̈| over the trajectory (`peak`
    (n_joints,), computed when not given)."""
    dt = 1.0 / traj.rate
    qd = traj.sample(t, 1)
    if peak is None:
        peak = peak_acceleration(traj)
    per_joint = np.abs(qd) * dt / 2 + peak * dt * dt / 8  # (N, n_joints)
    index = {name: k for k, name in enumerate(robot.actuated)}
    out = np.zeros((len(t), len(robot.chain)))
    for c, name in enumerate(robot.chain):
        joint = robot.joint(name)
        if joint.mimic is not None:
            out[:, c] = abs(joint.mimic.multiplier) * per_joint[:, index[joint.mimic.leader]]
        elif name in index:
            out[:, c] = per_joint[:, index[name]]
    return out


def peak_acceleration(traj: Trajectory) -> np.ndarray:
    """Each joint's largest |q̈| over the trajectory (n_joints,), from the pieces' extremes."""
    from trajc.validate import kinematic_extremes

    ext = kinematic_extremes(traj, 2)
    return np.maximum(np.abs(ext.lo).max(axis=0), np.abs(ext.hi).max(axis=0))


def obstacle_poses(obstacle: Obstacle, station: Station, t: np.ndarray) -> np.ndarray:
    """The obstacle's frame (N, 4, 4) in the base frame at times t."""
    if obstacle.frame == "base":
        return np.broadcast_to(obstacle.pose, (len(t), 4, 4))
    if obstacle.attached:
        return station.poses(t) @ obstacle.pose
    ref = np.array([float(getattr(station, "time", 0.0))])
    return np.broadcast_to(station.poses(ref)[0] @ obstacle.pose, (len(t), 4, 4))


def _obstacle_inflation(obstacle: Obstacle, station: Station, t: np.ndarray, dt: float):
    if obstacle.frame == "base" or not obstacle.attached or not station.moving:
        return np.zeros(len(t))
    twist = station.twists(t)
    rho = float(np.linalg.norm(obstacle.pose[:3, 3])) + bounding_radius(
        Placed(obstacle.shape, np.eye(4))
    )
    speed = np.linalg.norm(twist[:, :3], axis=1) + np.linalg.norm(twist[:, 3:], axis=1) * rho
    return speed * dt / 2


def sphere_obstacle_gaps(
    shape: Shape, frames: np.ndarray, centres: np.ndarray, radii: np.ndarray
) -> np.ndarray:
    """Signed gaps (N, n) m between spheres (centres (N, n, 3), radii (n,) or (N, n), base
    frame) and an obstacle shape at frames (N, 4, 4): closed forms for the primitives; a
    mesh through its own sphere cover (so a gap ≤ the true one)."""
    if frames.strides[0] == 0 or np.all(frames == frames[0]):  # one pose for all set-points
        shifted = (centres - frames[0, :3, 3]).reshape(-1, 3)
        local = (shifted @ frames[0, :3, :3]).reshape(centres.shape)
    else:
        local = (centres - frames[:, None, :3, 3]) @ frames[:, :3, :3]
    if not isinstance(shape, Mesh):
        return signed_distance(shape, local) - radii
    c, r = cover(shape)
    out = np.full(local.shape[:2], np.inf)
    for k in range(0, len(c), 16):
        d = _distance(local[:, :, None, :], c[None, None, k : k + 16])
        out = np.minimum(out, (d - r[k : k + 16]).min(axis=-1))
    return out - radii


def check(
    traj: Trajectory,
    robot: Robot,
    b: Body,
    obstacles: tuple[Obstacle, ...],
    settings: Settings,
    station: Station,
    pairs: Pairs | None = None,
    exact: bool = True,
) -> Report:
    """Check every set-point of `traj` (and the motion between them, see the module
    docstring); contacts the spheres find below the margin are confirmed on the exact
    geometry (`exact`), others are dismissed."""
    from trajc.sampling import grid

    t = grid(traj.duration, traj.rate)
    dt = 1.0 / traj.rate
    if pairs is None:
        pairs = self_pairs(robot, b, settings) if settings.self_check else Pairs((), {})
    owner = _owner(traj, t)
    s = b.spheres
    peak = peak_acceleration(traj)
    per_obstacle = {o.name: np.full(len(t), np.inf) for o in obstacles}
    per_obstacle_link = {o.name: np.zeros(len(t), dtype=np.int64) for o in obstacles}
    self_gap = np.full(len(t), np.inf)
    self_pair = np.zeros(len(t), dtype=np.int64)
    # (set-point, link, link b or -1, obstacle name, sphere gap)
    candidates: list[tuple[int, int, int, str, float]] = []
    for start in range(0, len(t), CHUNK):
        part = slice(start, start + CHUNK)
        tk = t[part]
        q = traj.sample(tk)
        pl = placement(b, *link_transforms(robot, b, q), swept_steps(traj, robot, tk, peak))
        frames = [obstacle_poses(o, station, tk) for o in obstacles]
        extras = [_obstacle_inflation(o, station, tk, dt) for o in obstacles]
        passes = _Passes(robot, b, q, pl, obstacles, frames, extras, pairs, owner[part])
        chosen = passes.obstacle_rows(settings.margin)
        for o, frame, extra, rows in zip(obstacles, frames, extras, chosen):
            if rows is None:  # a moving obstacle: every link at every set-point
                g = obstacle_gaps(b, pl, o, frame, extra, settings.margin)
                n_links, n = g.shape[1], g.shape[0]
                found = LinkGaps(
                    np.repeat(np.arange(n_links), n), np.tile(np.arange(n), n_links), g.T.ravel()
                )
            else:
                found = fixed_obstacle_gaps(b, pl, o, frame, extra, settings.margin, rows)
            least, worst = _least_per_row(found, len(tk), len(b.links))
            per_obstacle[o.name][part] = least
            per_obstacle_link[o.name][part] = worst
            for i in np.nonzero(found.value < settings.margin)[0]:
                k, link, gap = int(found.row[i]), int(found.link[i]), float(found.value[i])
                candidates.append((k + start, link, -1, o.name, gap))
        if pairs.checked:
            rows = passes.pair_rows()
            gaps = pair_gaps(b, pl, pairs, rows, passes.sphere_pairs(rows))
            worst = gaps.argmin(axis=1)
            self_gap[part] = gaps[np.arange(len(tk)), worst]
            self_pair[part] = worst
            for kk, p in zip(*np.nonzero(gaps < 0)):
                a, c = pairs.checked[p]
                candidates.append((int(kk) + start, a, c, "", float(gaps[kk, p])))
    clearances = _clearances(traj, t, owner, b, per_obstacle, per_obstacle_link, obstacles)
    if pairs.checked:
        for seg in traj.segments:
            mask = np.nonzero(owner == seg.index)[0]
            if not len(mask):
                continue
            k = mask[int(np.argmin(self_gap[mask]))]
            a, c = pairs.checked[int(self_pair[k])]
            clearances.append(
                Clearance(
                    seg.index, "self", float(self_gap[k]), float(t[k]), b.links[a], b.links[c]
                )
            )
    contacts, dismissed = _confirm(
        traj, robot, b, obstacles, settings, station, t, owner, candidates, exact
    )
    notes: tuple[str, ...] = ()
    if b.left_out:
        notes = (
            "collision geometry of links not rigidly on the chain is not checked: "
            + ", ".join(b.left_out),
        )
    return Report(
        contacts,
        tuple(clearances),
        tuple((b.links[a], b.links[c]) for a, c in pairs.checked),
        settings.margin,
        len(s.radii),
        dismissed,
        notes,
    )


class _Passes:
    """Which rows of a chunk of set-points each link (per obstacle) and each checked pair
    must be computed at, by trajc.broadphase: a part is left out of a segment where its
    bound there exceeds a gap the target is seen to reach in it (computed exactly at the
    blocks' reference rows) and clears the threshold (margin; 0 for pairs). What is left
    out is then neither a contact nor the segment's least gap, nor tied with it: the
    reported clearances and contacts are those of computing every part everywhere."""

    def __init__(self, robot, b, q, pl, obstacles, frames, extras, pairs, owner) -> None:
        from trajc import broadphase

        self._bp, self.b, self.pl, self.pairs = broadphase, b, pl, pairs
        self.obstacles, self.frames, self.extras = obstacles, frames, extras
        self.segment = owner - owner[0]
        self.n_segments = int(self.segment[-1]) + 1
        self.values = robot.chain_values(q)
        inflation = (pl.radius - b.bound_radii[:, None]).T
        self.bb = broadphase.bounds(
            robot, b, q, inflation, obstacles, frames, extras, pairs, centres=pl.centre
        )

    def _rows(
        self, lower: np.ndarray, seen: np.ndarray, at: np.ndarray, floor: float
    ) -> list[np.ndarray]:
        """Per part, the rows to compute, from its bounds (n_blocks, K) and gaps `seen` of
        the target at rows `at`."""
        bb, bp = self.bb, self._bp
        upper = bp.segment_upper(seen, at, self.segment, self.n_segments)
        cull = bp.culled(lower, self.segment, bb, upper, floor)  # (n_blocks, K)
        keep = np.repeat(~cull, bb.stops - bb.starts, axis=0)  # (N, K)
        return [np.nonzero(keep[:, k])[0] for k in range(lower.shape[1])]

    def _nearest(self, lower: np.ndarray) -> list[np.ndarray]:
        """Per part, the reference rows of the blocks where its bound is the least of all
        parts' (where the target's gap is seen: one part per block)."""
        nearest = lower.argmin(axis=1)
        return [self.bb.ref[nearest == k] for k in range(lower.shape[1])]

    def obstacle_rows(self, margin: float) -> list[list[np.ndarray] | None]:
        """Per obstacle, per link the rows to compute (None: all, a moving obstacle)."""
        out: list[list[np.ndarray] | None] = []
        for k, o in enumerate(self.obstacles):
            lower = self.bb.obstacle[k]
            if not np.isfinite(lower).all():
                out.append(None)
                continue
            seen = fixed_obstacle_gaps(
                self.b, self.pl, o, self.frames[k], self.extras[k], margin, self._nearest(lower)
            )
            out.append(self._rows(lower, seen.value, seen.row, margin))
        return out

    def pair_rows(self) -> list[np.ndarray]:
        """Per checked pair, the rows to compute."""
        at = self._nearest(self.bb.pair)
        gaps = pair_gaps(self.b, self.pl, self.pairs, at)
        seen = np.concatenate([gaps[rows, p] for p, rows in enumerate(at)])
        return self._rows(self.bb.pair, seen, np.concatenate(at), 0.0)

    def sphere_pairs(self, rows: list[np.ndarray]) -> list[tuple[np.ndarray, np.ndarray] | None]:
        """Per checked pair with rows to compute, the sphere pairs that can hold its least
        gap there (trajc.broadphase.sphere_pairs)."""
        return [
            self._bp.sphere_pairs(self.b, self.pl, self.values, self.bb, pair) if len(r) else None
            for pair, r in zip(self.pairs.checked, rows)
        ]


#: gaps below margin + this are computed sphere by sphere (above it, the links' bounding
#: spheres' gap is reported: a lower bound), m
DETAIL_BAND = 0.02


@dataclass(frozen=True, slots=True)
class Placement:
    """The sphere model placed at N configurations, link by link (contiguous arrays, the
    layout the gap passes read fastest): rotations `rot` (N, 3, 3) and positions `pos`
    (N, 3) per link, base frame; its spheres' swept inflations `infl` (N, m) m; each
    link's bounding sphere: `centre` (L, N, 3) base frame and `radius` (L, N) m, inflation
    included."""

    rot: tuple[np.ndarray, ...]
    pos: tuple[np.ndarray, ...]
    infl: tuple[np.ndarray, ...]
    centre: np.ndarray
    radius: np.ndarray


def placement(
    b: Body, rots: list[np.ndarray], poss: list[np.ndarray], steps: np.ndarray
) -> Placement:
    """The body at its links' rotations and positions (`link_transforms`), swept by the
    joint steps δ (N, n_chain)."""
    s = b.spheres
    n, n_links = len(steps), len(b.links)
    mine = [np.nonzero(s.link == link)[0] for link in range(n_links)]
    centre = np.empty((n_links, n, 3))
    radius = np.empty((n_links, n))
    bc = b.bound_centres  # (L, 3), link frames
    infl = []
    for link, (rot, pos) in enumerate(zip(rots, poss)):
        c = pos + rot[..., 0] * bc[link, 0] + rot[..., 1] * bc[link, 1]
        c += rot[..., 2] * bc[link, 2]
        centre[link] = c
        # the link's spheres' inflations (a product per link: the same numbers as the
        # whole product's columns, faster), and their largest, sphere by sphere (a
        # reduction over a short axis is slow in numpy)
        own = _product(steps, b.reach[:, mine[link]])  # (N, m)
        infl.append(own)
        largest = np.zeros(n)
        for i in range(own.shape[1]):
            np.maximum(largest, own[:, i], out=largest)
        radius[link] = b.bound_radii[link] + largest
    return Placement(tuple(rots), tuple(poss), tuple(infl), centre, radius)


def _product(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a @ b for b of one or more columns, each column the number a product with more
    columns gives it (numpy takes a one-column product to BLAS's matrix-vector routine,
    whose sums round otherwise)."""
    if b.shape[1] == 1:
        return (a @ np.repeat(b, 2, axis=1))[:, :1]
    return a @ b


def _spheres_of(
    b: Body, pl: Placement, link: int, rows: np.ndarray, which: np.ndarray | None = None
):
    """Centres (K, m, 3) and inflated radii (K, m) of a link's spheres (`which` of them,
    indices among the link's, default all) at `rows` (placed there only: elementwise, so
    the same numbers as placing them everywhere)."""
    mine = np.nonzero(b.spheres.link == link)[0]
    infl = pl.infl[link][rows]  # (K, m)
    if which is not None:
        mine, infl = mine[which], infl[:, which]
    c = _apply(pl.rot[link][rows], pl.pos[link][rows], b.spheres.centres[mine])
    return c, b.spheres.radii[mine] + infl


def _fixed(frame: np.ndarray) -> bool:
    """Whether an obstacle's frames (N, 4, 4) are one pose for every set-point."""
    return frame.strides[0] == 0 or bool(np.all(frame == frame[0]))


@dataclass(frozen=True, slots=True)
class LinkGaps:
    """Gaps of a fixed obstacle computed for some (link, row) entries, link by link and in
    row order within a link: `link` (K,), `row` (K,) into the placed configurations,
    `value` (K,) m (as `obstacle_gaps` defines them)."""

    link: np.ndarray
    row: np.ndarray
    value: np.ndarray


def fixed_obstacle_gaps(
    b: Body,
    pl: Placement,
    o: Obstacle,
    frame: np.ndarray,
    extra: np.ndarray,
    margin: float,
    rows: list[np.ndarray],
) -> LinkGaps:
    """`obstacle_gaps` of an obstacle at one pose (`frame` (N, 4, 4), all equal) for the
    rows given per link (sorted), computed as a whole: one signed-distance pass over the
    entries' bounding spheres, then the spheres of the entries within margin +
    DETAIL_BAND, link by link."""
    n = pl.radius.shape[1]
    link = np.repeat(np.arange(len(rows)), [len(r) for r in rows])
    row = np.concatenate(rows) if rows else np.zeros(0, dtype=np.int64)
    flat = link * n + row
    centre = pl.centre.reshape(-1, 3)[flat][None]
    value = sphere_obstacle_gaps(o.shape, frame[:1], centre, pl.radius.reshape(-1)[flat][None])
    value = value[0]
    if extra.any():  # a fixed obstacle's zeros change nothing: skip the pass
        value = value - extra[row]
    near = np.nonzero(value < margin + DETAIL_BAND)[0]
    if len(near):
        bounds = np.searchsorted(link[near], np.arange(len(rows) + 1))
        for k in range(len(rows)):
            sel = near[bounds[k] : bounds[k + 1]]
            if len(sel):
                at = row[sel]
                c, r = _spheres_of(b, pl, k, at)
                detail = sphere_obstacle_gaps(o.shape, frame[at], c, r) - extra[at, None]
                value[sel] = detail.min(axis=1)
    return LinkGaps(link, row, value)


def obstacle_gaps(
    b: Body,
    pl: Placement,
    o: Obstacle,
    frame: np.ndarray,
    extra: np.ndarray,
    margin: float,
    rows: list[np.ndarray] | None = None,
) -> np.ndarray:
    """(N, L) per link, m: the gap of its bounding sphere to the obstacle at `frame` (N, 4,
    4), or where that comes within margin + DETAIL_BAND, its spheres' least gap; the
    obstacle's own swept inflation `extra` (N,) subtracted. `rows`: per link, the rows to
    compute (the others are inf; a fixed obstacle only), default all."""
    fixed = _fixed(frame)
    if rows is not None and fixed:
        part = fixed_obstacle_gaps(b, pl, o, frame, extra, margin, rows)
        g = np.full(pl.radius.shape, np.inf)
        g[part.link, part.row] = part.value
        return g.T
    if fixed:
        g = sphere_obstacle_gaps(o.shape, frame[:1], pl.centre, pl.radius)  # (L, N)
    else:  # per set-point poses: (N, L) order
        g = sphere_obstacle_gaps(o.shape, frame, pl.centre.swapaxes(0, 1), pl.radius.T).T
    if extra.any():  # a fixed obstacle's zeros change nothing: skip the pass
        g = g - extra[None, :]
    for link in range(len(b.links)):
        near = np.nonzero(g[link] < margin + DETAIL_BAND)[0]
        if len(near):
            c, r = _spheres_of(b, pl, link, near)
            detail = sphere_obstacle_gaps(o.shape, frame[near], c, r) - extra[near, None]
            g[link, near] = detail.min(axis=1)
    return g.T


def pair_gaps(
    b: Body,
    pl: Placement,
    pairs: Pairs,
    rows: list[np.ndarray] | None = None,
    spheres: list[tuple[np.ndarray, np.ndarray] | None] | None = None,
) -> np.ndarray:
    """(N, P) per checked pair, m: its bounding spheres' gap, or where that is below
    DETAIL_BAND, its spheres' least gap. `rows`: per pair, the rows to compute (the others
    are inf), default all; `spheres`: per pair, the sphere pairs (i, j) (indices among each
    link's spheres) that can hold its least gap at those rows (trajc.broadphase's
    `sphere_pairs`; the others are left out of the least), default (None) all."""
    n = pl.centre.shape[1]
    out = np.full((len(pairs.checked), n), np.inf)
    for p, (la, lc) in enumerate(pairs.checked):
        at = np.arange(n) if rows is None else rows[p]
        if not len(at):
            continue
        pick = slice(None) if rows is None else at  # a view where every row is computed
        ca, cc = pl.centre[la, pick], pl.centre[lc, pick]
        least = _distance(ca, cc) - pl.radius[la, pick] - pl.radius[lc, pick]
        near = np.nonzero(least < DETAIL_BAND)[0]
        if len(near) and spheres is not None and spheres[p] is not None:
            i, j = spheres[p]  # type: ignore[misc]
            used_a, i = np.unique(i, return_inverse=True)
            used_c, j = np.unique(j, return_inverse=True)
            ca, ra = _spheres_of(b, pl, la, at[near], used_a)
            cc, rc = _spheres_of(b, pl, lc, at[near], used_c)
            gap = _distance(ca[:, i], cc[:, j]) - ra[:, i] - rc[:, j]
            least[near] = gap.min(axis=1)
        elif len(near):
            ca, ra = _spheres_of(b, pl, la, at[near])
            cc, rc = _spheres_of(b, pl, lc, at[near])
            gap = _distance(ca[:, :, None], cc[:, None]) - ra[:, :, None] - rc[:, None]
            least[near] = gap.min(axis=(1, 2))
        out[p, at] = least
    return out.T


def sphere_gaps(
    b: Body,
    poses: np.ndarray,
    steps: np.ndarray,
    obstacles: tuple[Obstacle, ...],
    frames: list[np.ndarray],
    moving: list[np.ndarray],
    pairs: Pairs,
    margin: float,
) -> tuple[list[np.ndarray], np.ndarray]:
    """The sphere model's gaps at N configurations: per obstacle (N, L) per link, and (N, P)
    per checked link pair, m, the swept inflation (`steps` δ (N, n_chain), `moving` (N,) per
    obstacle) subtracted. Broad phase: each link's bounding sphere; its spheres are examined
    only where that comes within margin + DETAIL_BAND (else the bound's gap stands, lower)."""
    rots = [np.ascontiguousarray(poses[:, link, :3, :3]) for link in range(len(b.links))]
    poss = [np.ascontiguousarray(poses[:, link, :3, 3]) for link in range(len(b.links))]
    pl = placement(b, rots, poss, steps)
    link_gaps = [
        obstacle_gaps(b, pl, o, frame, extra, margin)
        for o, frame, extra in zip(obstacles, frames, moving)
    ]
    return link_gaps, pair_gaps(b, pl, pairs)


def _least_per_row(found: LinkGaps, n: int, n_links: int) -> tuple[np.ndarray, np.ndarray]:
    """Per row (n,): the least gap of the entries and its link (the first link of the least
    where several tie; inf and 0 where no entry is), as an argmin over the links of the
    (n, L) gaps with inf for entries not computed gives."""
    least = np.full(n, np.inf)
    worst = np.zeros(n, dtype=np.int64)
    bounds = np.searchsorted(found.link, np.arange(n_links + 1))
    for k in range(n_links):
        row, value = found.row[bounds[k] : bounds[k + 1]], found.value[bounds[k] : bounds[k + 1]]
        lower = value < least[row]
        least[row[lower]] = value[lower]
        worst[row[lower]] = k
    return least, worst


def _owner(traj: Trajectory, t: np.ndarray) -> np.ndarray:
    starts = np.array([seg.t0 for seg in traj.segments])
    return np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(starts) - 1)


def _clearances(traj, t, owner, b, per_obstacle, per_link, obstacles) -> list[Clearance]:
    out = []
    for seg in traj.segments:
        mask = np.nonzero(owner == seg.index)[0]
        if not len(mask):
            continue
        for o in obstacles:
            k = mask[int(np.argmin(per_obstacle[o.name][mask]))]
            out.append(
                Clearance(
                    seg.index,
                    o.name,
                    float(per_obstacle[o.name][k]),
                    float(t[k]),
                    b.links[int(per_link[o.name][k])],
                )
            )
    return out


def _confirm(traj, robot, b, obstacles, settings, station, t, owner, candidates, exact):
    """Confirm the candidates (set-point, link, obstacle or link, sphere gap) on the exact
    geometry, per segment, link and other body: in order of the sphere gap, until one is
    confirmed (it becomes the Contact: the deepest set-point by the spheres) or all are
    dismissed. Returns the contacts and how many set-points the exact geometry cleared."""
    if not candidates:
        return (), 0
    groups: dict[tuple[int, int, int, str], list[tuple[float, int]]] = {}
    for k, link, link_b, name, gap in candidates:
        key = (int(owner[k]), link, link_b, name)
        groups.setdefault(key, []).append((gap, k))
    by_name = {o.name: o for o in obstacles}
    peak = peak_acceleration(traj)
    exact_distance = ExactDistance(b) if exact else None
    s = b.spheres
    contacts: list[Contact] = []
    dismissed: set[int] = set()
    for (segment, link, link_b, name), found in sorted(groups.items()):
        for _, k in sorted(found):
            tk = t[k : k + 1]
            poses = link_poses(robot, b, traj.sample(tk))[0]
            inflation = (swept_steps(traj, robot, tk, peak) @ b.reach)[0]
            swept = float(inflation[s.link == link].max())
            if link_b < 0:
                o = by_name[name]
                frame = obstacle_poses(o, station, tk)[0]
                swept += float(_obstacle_inflation(o, station, tk, 1.0 / traj.rate)[0])
                d = (
                    exact_distance.to_obstacle(link, poses[link], o, frame)
                    if exact_distance is not None
                    else -math.inf
                )
                margin, other, is_self = settings.margin, name, False
            else:
                swept += float(inflation[s.link == link_b].max())
                d = (
                    exact_distance.between(link, poses[link], link_b, poses[link_b])
                    if exact_distance is not None
                    else -math.inf
                )
                margin, other, is_self = 0.0, b.links[link_b], True
            clearance = d - swept
            if clearance >= margin:
                dismissed.add(k)
                continue
            seg = traj.segments[segment]
            contacts.append(
                Contact(
                    seg.index,
                    seg.start,
                    seg.end,
                    float(t[k]),
                    b.links[link],
                    other,
                    is_self,
                    float(clearance),
                    margin,
                    seg.span,
                )
            )
            break
    contacts.sort(key=lambda c: (c.time, c.link, c.other))
    return tuple(contacts), len(dismissed)


class ExactDistance:
    """Exact signed distances with coal between a link's collision shapes and an obstacle
    or another link (m; negative: penetration depth)."""

    def __init__(self, b: Body) -> None:
        import coal

        self._coal = coal
        self._links = [
            [(_coal_shape(p.shape), p.pose) for p in b.geometry[link]] for link in b.links
        ]
        self._obstacles: dict[int, object] = {}
        self._request = coal.DistanceRequest()

    def _distance(self, g1, t1: np.ndarray, g2, t2: np.ndarray) -> float:
        coal = self._coal
        result = coal.DistanceResult()
        a = coal.Transform3s(np.ascontiguousarray(t1[:3, :3]), np.ascontiguousarray(t1[:3, 3]))
        c = coal.Transform3s(np.ascontiguousarray(t2[:3, :3]), np.ascontiguousarray(t2[:3, 3]))
        return float(coal.distance(g1, a, g2, c, self._request, result))

    def to_obstacle(self, link: int, pose: np.ndarray, o: Obstacle, frame: np.ndarray) -> float:
        key = id(o)
        if key not in self._obstacles:
            self._obstacles[key] = _coal_shape(o.shape)
        geom = self._obstacles[key]
        return min(self._distance(g, pose @ local, geom, frame) for g, local in self._links[link])

    def between(self, a: int, pose_a: np.ndarray, c: int, pose_c: np.ndarray) -> float:
        return min(
            self._distance(g, pose_a @ la, h, pose_c @ lc)
            for g, la in self._links[a]
            for h, lc in self._links[c]
        )


def _coal_shape(shape: Shape):
    import coal

    from trajc.geometry import Box, Cylinder, Sphere

    if isinstance(shape, Box):
        return coal.Box(*shape.size)
    if isinstance(shape, Cylinder):
        return coal.Cylinder(shape.radius, shape.length)
    if isinstance(shape, Sphere):
        return coal.Sphere(shape.radius)
    model_ = coal.BVHModelOBBRSS()
    model_.beginModel(len(shape.faces), len(shape.vertices))
    model_.addSubModel(np.ascontiguousarray(shape.vertices), np.ascontiguousarray(shape.faces))
    model_.endModel()
    return model_


def load_body(
    robot: Robot, package_paths: tuple[Path, ...] = (), payload: Placed | None = None
) -> Body:
    """The robot's collision body from its URDF's `<collision>` elements (and a payload),
    with the spheres of a `<stem>.spheres.yaml` beside the URDF where there is one."""
    from trajc.geometry import link_geometry
    from trajc.spheres import read_sidecar, sidecar_path

    urdf = Path(robot.urdf.path)
    sidecar = sidecar_path(urdf)
    given = read_sidecar(sidecar) if sidecar.is_file() else None
    return body(robot, link_geometry(urdf, package_paths), payload, given, str(sidecar))


def check_task(task, robot: Robot, traj: Trajectory, station: Station, package_paths=()) -> Report:
    """The collision stage of a compile: the robot's body, the task's obstacles (meshes
    loaded), the settings' link names checked against the body."""
    b, obstacles = task_scene(task, robot, package_paths)
    return check(traj, robot, b, obstacles, task.collision, station)


def task_scene(task, robot: Robot, package_paths=()) -> tuple[Body, tuple[Obstacle, ...]]:
    """The robot's body and the task's obstacles (meshes loaded), the settings' link names
    checked against the body: what the collision stage and way-point generation check."""
    from trajc.errors import TaskError
    from trajc.geometry import MeshFile, load_mesh

    settings = task.collision
    payload = task.payload.shape if task.payload is not None else None
    b = load_body(robot, tuple(package_paths), payload)
    obstacles = []
    for o in task.obstacles:
        if isinstance(o.shape, MeshFile):
            if not o.shape.path.is_file():
                raise TaskError(o.span, f"obstacle '{o.name}': mesh {o.shape.path} not found")
            mesh = load_mesh(o.shape.path, np.ones(3), str(o.span), o.name)
            o = Obstacle(o.name, mesh, o.pose, o.frame, o.attached, o.span)
        obstacles.append(o)
    for x, y in (*settings.ignore, *settings.check):
        for name in (x, y):
            if name not in b.links:
                raise TaskError(
                    settings.span,
                    f"collision: no link {name!r} with collision geometry",
                    "links: " + ", ".join(b.links),
                )
    if not b.links:
        raise TaskError(
            settings.span,
            f"the robot {robot.name} has no <collision> geometry to check",
            "add <collision> elements to the URDF, or remove 'obstacles' and 'collision'",
        )
    return b, tuple(obstacles)
