"""The collision scene of one task as flat arrays, prepared once for many batches of
configurations (`SceneArrays`, built by `prepare`): the robot's spheres (grouped by link)
and their clusters (trajc.sphere_clusters), its links' bounding spheres, the chain's joints
as the forward kinematics steps through them (`JointStep`), the obstacles placed in the base
frame with their primitives' sizes, the checked self-collision pairs, and the (obstacle,
link) pairs left out. The planners' loops (trajc.scene_kernel) pack it once more for
compiled code and compute the sphere model's gaps from it: per link and obstacle, the
bounding sphere's gap, or where that comes within `detail` + DETAIL_BAND, the least of the
link's spheres' gaps; per checked pair, the bounding spheres' gap, or below DETAIL_BAND the
least over all sphere pairs of the two links — the numbers of trajc.sphere_gaps, the
trajectory check's model. Each gap is a lower bound of the exact geometry's (the spheres
contain the links): a configuration the model calls free is free.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from trajc import sphere_clusters
from trajc._frozen import readonly
from trajc.cell import Obstacle
from trajc.collision import obstacle_poses
from trajc.geometry import Box, Cylinder, Sphere
from trajc.link_pairs import Pairs
from trajc.robot import Robot
from trajc.robot_body import Body
from trajc.station import Station


@dataclass(frozen=True, slots=True)
class JointStep:
    """One chain joint of the forward kinematics: its origin's translation `offset` (3,)
    and rotation R₀ (3, 3); for a revolute joint `terms` (3, 3, 3): R₀, R₀·K and R₀·K²
    (the terms of 1, sin θ and 1 − cos θ, Rodrigues; K the axis' cross-product matrix),
    so that one stacked product gives all three, each the (3, 3) product
    robot_body.chain_transforms takes; `axis` (3,) for a prismatic one."""

    offset: np.ndarray
    rotation: np.ndarray
    terms: np.ndarray
    axis: np.ndarray
    revolute: bool
    prismatic: bool


def _joint_step(joint) -> JointStep:
    r0, t0 = joint.origin[:3, :3], joint.origin[:3, 3]
    a = np.asarray(joint.axis, dtype=np.float64)
    k = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    revolute = joint.kind in ("revolute", "continuous")
    return JointStep(
        np.ascontiguousarray(t0, dtype=np.float64),
        np.ascontiguousarray(r0, dtype=np.float64),
        np.ascontiguousarray(np.stack([r0, r0 @ k, r0 @ k @ k]), dtype=np.float64),
        a,
        revolute,
        joint.kind == "prismatic",
    )


def _shape_kind(shape) -> str:
    if isinstance(shape, Box):
        return "box"
    if isinstance(shape, Cylinder):
        return "cylinder"
    if isinstance(shape, Sphere):
        return "sphere"
    return "mesh"


def _shape_size(shape) -> tuple[float, float, float]:
    """`SceneArrays.sizes`' row of a shape (halves: exact in floating point)."""
    if isinstance(shape, Box):
        return (shape.size[0] / 2, shape.size[1] / 2, shape.size[2] / 2)
    if isinstance(shape, Cylinder):
        return (shape.radius, shape.length / 2, 0.0)
    if isinstance(shape, Sphere):
        return (shape.radius, 0.0, 0.0)
    return (0.0, 0.0, 0.0)


def _aligned(frame: np.ndarray) -> bool:
    """Whether an obstacle's frame (4, 4) rotates by exactly the identity: then a point's
    coordinates in it are its base-frame ones less the translation, the floats of the
    product by the rotation (each a sum of one product by 1 and two by 0: exact) but for a
    zero's sign, which no primitive's distance reads (|x|, x·x, hypot)."""
    return bool(np.array_equal(frame[:3, :3], np.eye(3)))


@dataclass(frozen=True, slots=True)
class SceneArrays:
    """A task's collision scene for static configurations. Spheres (S of them) come grouped
    by link in link order: link `link` (S,), `first` (L + 1,) where each link's spheres
    begin; `centres` (S, 3) m in their link frames, `radii` (S,) m; `clusters`: each link's
    spheres in clusters (trajc.sphere_clusters). `frames` (O, 4, 4): each obstacle in the
    base frame (a station-fixed one at the station's reference time); `moving` (O,): it
    moves with a moving station (its frame here is the reference one); `sizes` (O, 3) m: a
    box's half edge lengths, a cylinder's radius and half length (and 0), a sphere's radius
    (and 0, 0), a mesh's 0s. Checked pairs (P): links `pair_a`, `pair_b` (P,). The chain:
    `joints` (JointStep per chain joint), `link_offset` (L,): each link's offset from its
    chain frame (None: the identity), `chain_column` (n_chain,): an actuated joint's column
    of q (−1 else), `mimics`: (chain index, leader column, multiplier, offset). `cleared`
    (O, L): (obstacle, link) pairs left out, their gap +inf (a link that no joint moves,
    kept clear of a still obstacle by the exact geometry: `free_space.cleared_still_links`);
    `any_cleared` (derived)."""

    robot: Robot
    body: Body
    obstacles: tuple[Obstacle, ...]
    pairs: Pairs
    frames: np.ndarray
    moving: np.ndarray
    link: np.ndarray
    first: np.ndarray
    centres: np.ndarray
    radii: np.ndarray
    clusters: sphere_clusters.SphereClusters
    sizes: np.ndarray
    pair_a: np.ndarray
    pair_b: np.ndarray
    joints: tuple[JointStep, ...]
    link_offset: tuple[np.ndarray | None, ...]
    chain_column: np.ndarray
    mimics: tuple[tuple[int, int, float, float], ...]
    cleared: np.ndarray
    any_cleared: bool = field(init=False)

    def __post_init__(self) -> None:
        for name in ("frames", "centres", "radii", "sizes"):
            object.__setattr__(self, name, readonly(getattr(self, name)))
        for name in ("moving", "link", "first", "pair_a", "pair_b", "chain_column", "cleared"):
            index = np.array(getattr(self, name), copy=True)
            index.setflags(write=False)
            object.__setattr__(self, name, index)
        object.__setattr__(self, "any_cleared", bool(np.any(self.cleared)))


def prepare(
    robot: Robot,
    body: Body,
    obstacles: tuple[Obstacle, ...],
    pairs: Pairs,
    station: Station,
    cleared: np.ndarray | None = None,
) -> SceneArrays:
    """The scene's arrays (see SceneArrays), built once per task; `cleared` (O, L): the
    (obstacle, link) pairs left out (none where None)."""
    s = body.spheres
    n_links = len(body.links)
    counts = np.bincount(s.link, minlength=n_links) if len(s.link) else np.zeros(n_links, int)
    first = np.r_[0, np.cumsum(counts)].astype(np.int64)
    if len(s.link) and np.any(np.diff(s.link) < 0):
        raise ValueError("the sphere model's spheres are not grouped by link")
    frames = np.array([obstacle_poses(o, station, np.zeros(1))[0] for o in obstacles])
    moving = np.array([o.attached and station.moving for o in obstacles], dtype=bool)
    offsets = tuple(None if np.array_equal(off, np.eye(4)) else off for off in body.offset)
    index = {name: k for k, name in enumerate(robot.actuated)}
    column, mimics = [], []
    for c, name in enumerate(robot.chain):
        mimic = robot.joint(name).mimic
        column.append(index[name] if mimic is None and name in index else -1)
        if mimic is not None:
            mimics.append((c, index[mimic.leader], mimic.multiplier, mimic.offset))
    return SceneArrays(
        robot,
        body,
        obstacles,
        pairs,
        frames.reshape(len(obstacles), 4, 4),
        moving,
        np.asarray(s.link, dtype=np.int64),
        first,
        s.centres,
        s.radii,
        sphere_clusters.clusters(first, s.centres, s.radii),
        np.array([_shape_size(o.shape) for o in obstacles], dtype=np.float64).reshape(-1, 3),
        np.array([p[0] for p in pairs.checked], dtype=np.int64),
        np.array([p[1] for p in pairs.checked], dtype=np.int64),
        tuple(_joint_step(robot.joint(name)) for name in robot.chain),
        offsets,
        np.array(column, dtype=np.int64),
        tuple(mimics),
        np.zeros((len(obstacles), n_links), dtype=bool) if cleared is None else cleared,
    )
