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

The exact confirmation of the contacts the spheres find: trajc.exact; the sphere-gap passes:
trajc.sphere_gaps; which of them are computed where: trajc.broadphase.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from trajc._frozen import readonly
from trajc.blas import one_blas_thread
from trajc.errors import Span
from trajc.geometry import Placed, Shape, bounding_radius
from trajc.robot import Robot
from trajc.sphere_gaps import (
    LinkGaps,
    distance,
    fixed_obstacle_gaps,
    least_per_row,
    obstacle_gaps,
    pair_gaps,
    placement,
    sphere_centres,
)
from trajc.spheres import SphereModel, model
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
    bound_reach: np.ndarray  # (n_chain, L): ρ of each bound's centre (`_axis_lever`), m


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


# --- self-collision pairs ----------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Pairs:
    """Link pairs checked for self-collision (indices into Body.links, a < b) and why each
    other pair is not: {(a, b): "adjacent" | "same body" | "never" | "always" | "ignored"}."""

    checked: tuple[tuple[int, int], ...]
    excluded: dict[tuple[int, int], str]


@one_blas_thread()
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
    poses = link_poses(robot, b, q)
    centres = sphere_centres(b, poses)
    bounds = np.einsum("nlij,lj->nli", poses[..., :3, :3], b.bound_centres) + poses[..., :3, 3]
    for (a, c), hits in zip(candidates, _contact_shares(b, centres, bounds, candidates)):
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


def _contact_shares(
    b: Body, centres: np.ndarray, bounds: np.ndarray, candidates: list[tuple[int, int]]
) -> np.ndarray:
    """The share of the sampled configurations in which each candidate pair is in contact
    (len(candidates),): a mesh robot's sampling costs seconds, so the shares are kept on
    disk (`trajc.disk_cache`) under the digest of everything `_in_contact` reads."""
    from trajc import disk_cache

    pairs = np.array(candidates, dtype=np.int64).reshape(-1, 2)
    s = b.spheres
    name = disk_cache.digest(
        "self-pairs", s.link, s.radii, b.bound_radii, centres, bounds, pairs, CONTACT_BATCH
    )
    kept = disk_cache.load("self-pairs", name)
    if kept is not None and kept["shares"].shape == (len(pairs),):
        return kept["shares"]
    shares = np.array([np.mean(_in_contact(b, centres, bounds, a, c)) for a, c in candidates])
    disk_cache.store("self-pairs", name, shares=shares)
    return shares


#: sphere gaps computed at once at most in `_in_contact` (memory: 8 bytes each, ×4)
CONTACT_BATCH = 1 << 20


def _in_contact(b: Body, centres: np.ndarray, bounds: np.ndarray, a: int, c: int) -> np.ndarray:
    """(S,) bool: whether any sphere of link a overlaps one of link c, at S configurations
    (sphere centres (S, n, 3), links' bounding-sphere centres (S, L, 3), base frame). A
    sphere farther from the other link's bounding sphere than both radii overlaps none of
    its spheres: only the spheres near the other link are paired, a batch of configurations
    at a time (a mesh link has hundreds of spheres: all pairs at 2000 configurations would
    be GBs)."""
    s = b.spheres
    ia, ic = np.nonzero(s.link == a)[0], np.nonzero(s.link == c)[0]
    ca, cc = centres[:, ia], centres[:, ic]
    near_a = distance(ca, bounds[:, c, None]) - s.radii[ia] - b.bound_radii[c] <= 1e-9
    near_c = distance(cc, bounds[:, a, None]) - s.radii[ic] - b.bound_radii[a] <= 1e-9
    out = np.zeros(len(centres), dtype=bool)
    rows = np.nonzero(near_a.any(axis=1) & near_c.any(axis=1))[0]
    step = max(1, CONTACT_BATCH // max(1, len(ia) * len(ic)))
    for start in range(0, len(rows), step):
        at = rows[start : start + step]
        i = np.nonzero(near_a[at].any(axis=0))[0]
        j = np.nonzero(near_c[at].any(axis=0))[0]
        gap = distance(ca[at][:, i, None], cc[at][:, None, j])
        gap -= s.radii[ia[i], None] + s.radii[None, ic[j]]
        out[at] = gap.min(axis=(1, 2)) < 0
    return out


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
        """The JSON form (the curves document's "collision"): m and s; a clearance's
        `segment` is the `index` of its segment in the document's "segments" (from 1)."""
        return {
            "model": "spheres containing the URDF collision geometry, swept over each period",
            "margin": self.margin,
            "spheres": self.spheres,
            "self_pairs": [list(p) for p in self.pairs],
            "clearances": [
                {
                    "segment": c.segment + 1,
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


def obstacle_inflation(obstacle: Obstacle, station: Station, t: np.ndarray, dt: float):
    if obstacle.frame == "base" or not obstacle.attached or not station.moving:
        return np.zeros(len(t))
    twist = station.twists(t)
    rho = float(np.linalg.norm(obstacle.pose[:3, 3])) + bounding_radius(
        Placed(obstacle.shape, np.eye(4))
    )
    speed = np.linalg.norm(twist[:, :3], axis=1) + np.linalg.norm(twist[:, 3:], axis=1) * rho
    return speed * dt / 2


@one_blas_thread()  # its products are small: one thread is faster (trajc.blas)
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
    from trajc.broadphase import Passes
    from trajc.exact import confirm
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
        extras = [obstacle_inflation(o, station, tk, dt) for o in obstacles]
        passes = Passes(robot, b, q, pl, obstacles, frames, extras, pairs, owner[part])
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
            least, worst = least_per_row(found, len(tk), len(b.links))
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
    contacts, dismissed = confirm(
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
