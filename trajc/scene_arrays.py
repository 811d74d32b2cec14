"""The collision scene of one task as flat arrays, prepared once for many batches of
configurations: the robot's spheres (grouped by link), its links' bounding spheres, the
obstacles placed in the base frame, the checked self-collision pairs and every sphere pair
of each (`SceneArrays`, built by `prepare`); and the sphere model's gaps at N static
configurations in a fixed number of array passes whatever the number of links, obstacles
or pairs (`configuration_gaps`), or only whether they are free (`configurations_free`:
each configuration looked at only until it is known to collide), for the planners
(trajc.roadmap, trajc.potential). The body placed at the configurations (link frames,
sphere centres) is trajc.scene_placement's.

The gaps are those of trajc.sphere_gaps, float for float: per link and obstacle, the
bounding sphere's gap, or where that comes within `detail` + DETAIL_BAND, the least of the
link's spheres' gaps; per checked pair, the bounding spheres' gap, or below DETAIL_BAND the
least over all sphere pairs of the two links (trajc.pair_gaps). A link of many spheres
(more than sphere_clusters.CLUSTERED_SPHERES: mesh covers, up to 64 a link) finds those
leasts through clusters of its spheres (trajc.sphere_clusters): a cluster's bounding sphere
bounds its members' gaps from below, so only the clusters (for a pair, the cluster pairs,
then their members near the other cluster) that can hold the least are placed and computed,
each member placed once per batch (`PlacedMembers`); the least is the same float (a least
is exact whatever subset holds it). The other links' spheres are placed link by link, only
for the (link, configuration) entries looked at. The obstacles of one
primitive kind (boxes, cylinders, spheres: `ObstacleGroup`) are looked at together, each
pass over all of them (their points placed in each obstacle's frame by that obstacle's own
product, the distances of the kind's closed form on all at once). Every number is an
elementwise function of one configuration (the same arithmetic, in the same order, as the
link-by-link passes; a least is exact whatever the grouping), so the planners' answers are
those of the trajectory check's model. Each gap is a lower bound of the exact geometry's
(the spheres contain the links): a configuration the model calls free is free.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from trajc import pair_gaps, sphere_clusters
from trajc._frozen import readonly
from trajc.cell import Obstacle
from trajc.collision import obstacle_poses
from trajc.entries import expand, least_per_entry
from trajc.geometry import Box, Cylinder, Sphere
from trajc.link_pairs import Pairs
from trajc.robot import Robot
from trajc.robot_body import Body
from trajc.scene_placement import _sphere_centres, link_frames, spheres_at
from trajc.sphere_clusters import CLUSTER_SLACK, PlacedMembers, place_link_clusters
from trajc.sphere_gaps import DETAIL_BAND, sphere_obstacle_gaps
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


@dataclass(frozen=True, slots=True)
class ObstacleGroup:
    """The scene's obstacles of one primitive kind ("box", "cylinder", "sphere"), their
    gaps computed together (`_group_gaps`), or one mesh obstacle ("mesh": through
    sphere_gaps.sphere_obstacle_gaps). `index` (G,): which of the scene's obstacles;
    `rotation` (G, 3, 3), `translation` (G, 3): their frames in the base frame; `size` (G,
    3) m: a box's half edge lengths, a cylinder's radius and half length (and 0), a sphere's
    radius (and 0, 0). `aligned`: a primitive group whose every rotation is exactly the
    identity (an axis-aligned box, an upright cylinder: the scenes' usual obstacles), whose
    product by it is left out (`_aligned`)."""

    kind: str
    index: np.ndarray
    rotation: np.ndarray
    translation: np.ndarray
    size: np.ndarray
    aligned: bool

    def __post_init__(self) -> None:
        for name in ("index", "rotation", "translation", "size"):
            value = np.array(getattr(self, name), copy=True)
            value.setflags(write=False)
            object.__setattr__(self, name, value)


def _shape_kind(shape) -> str:
    if isinstance(shape, Box):
        return "box"
    if isinstance(shape, Cylinder):
        return "cylinder"
    if isinstance(shape, Sphere):
        return "sphere"
    return "mesh"


def _shape_size(shape) -> tuple[float, float, float]:
    """`ObstacleGroup.size`'s row of a primitive (halves: exact in floating point)."""
    if isinstance(shape, Box):
        return (shape.size[0] / 2, shape.size[1] / 2, shape.size[2] / 2)
    if isinstance(shape, Cylinder):
        return (shape.radius, shape.length / 2, 0.0)
    if isinstance(shape, Sphere):
        return (shape.radius, 0.0, 0.0)
    return (0.0, 0.0, 0.0)


def _obstacle_groups(obstacles: tuple[Obstacle, ...], frames: np.ndarray):
    """The obstacles by kind (primitives of a kind together, in kind order box, cylinder,
    sphere; each mesh alone), each group's obstacles in scene order."""
    kinds = [_shape_kind(o.shape) for o in obstacles]
    groups = []
    for kind in ("box", "cylinder", "sphere"):
        index = [k for k, x in enumerate(kinds) if x == kind]
        if index:
            groups.append((kind, index))
    groups += [("mesh", [k]) for k, x in enumerate(kinds) if x == "mesh"]
    return tuple(
        ObstacleGroup(
            kind,
            np.array(index, dtype=np.int64),
            np.ascontiguousarray(frames[index, :3, :3]),
            np.ascontiguousarray(frames[index, :3, 3]),
            np.array([_shape_size(obstacles[k].shape) for k in index], dtype=np.float64),
            kind != "mesh" and all(_aligned(frames[k]) for k in index),
        )
        for kind, index in groups
    )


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
    begin; `centres` (S, 3) m in their link frames, `radii` (S,) m. `frames` (O, 4, 4): each
    obstacle in the base frame (a station-fixed one at the station's reference time);
    `moving` (O,): it moves with a moving station (its frame here is the reference one).
    Checked pairs (P): links `pair_a`, `pair_b` (P,); every sphere pair of each, grouped by
    pair: spheres `sphere_a`, `sphere_b` (K,) (global indices), `pair_first` (P + 1,).
    `groups`: the obstacles by kind (ObstacleGroup), `group_of` (O,): each obstacle's
    group, `sizes` (O, 3): its `ObstacleGroup.size` row. `clusters`: each link's spheres in
    clusters (trajc.sphere_clusters), `link_clustered` (L,): the links of more than
    sphere_clusters.CLUSTERED_SPHERES, whose gaps (to obstacles, in pairs) go through them.
    `plain`: every obstacle an `ObstacleGroup.aligned` primitive; `clustered` (derived):
    whether some link is `link_clustered`. `cleared` (O, L): (obstacle, link) pairs left
    out, their gap +inf (a link that no joint moves, kept clear of a still obstacle by the
    exact geometry: `free_space.cleared_still_links`); `any_cleared` (derived)."""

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
    pair_a: np.ndarray
    pair_b: np.ndarray
    sphere_a: np.ndarray
    sphere_b: np.ndarray
    pair_first: np.ndarray
    joints: tuple[JointStep, ...]
    link_offset: tuple[np.ndarray | None, ...]
    chain_column: np.ndarray
    mimics: tuple[tuple[int, int, float, float], ...]
    frames_are_links: bool
    groups: tuple[ObstacleGroup, ...]
    group_of: np.ndarray
    sizes: np.ndarray
    clusters: sphere_clusters.SphereClusters
    link_clustered: np.ndarray
    plain: bool
    cleared: np.ndarray
    clustered: bool = field(init=False)
    any_cleared: bool = field(init=False)

    def __post_init__(self) -> None:
        for name in ("frames", "centres", "radii", "sizes"):
            object.__setattr__(self, name, readonly(getattr(self, name)))
        for name in (
            "moving",
            "link",
            "first",
            "pair_a",
            "pair_b",
            "sphere_a",
            "sphere_b",
            "chain_column",
            "group_of",
            "link_clustered",
            "cleared",
        ):
            index = np.array(getattr(self, name), copy=True)
            index.setflags(write=False)
            object.__setattr__(self, name, index)
        pair_first = np.array(self.pair_first, dtype=np.int64, copy=True)
        pair_first.setflags(write=False)
        object.__setattr__(self, "pair_first", pair_first)
        object.__setattr__(self, "clustered", bool(np.any(self.link_clustered)))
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
    a = np.array([p[0] for p in pairs.checked], dtype=np.int64)
    b = np.array([p[1] for p in pairs.checked], dtype=np.int64)
    sphere_a, sphere_b, pair_first = [], [], [0]
    for la, lb in pairs.checked:
        ia = np.arange(first[la], first[la + 1])
        ib = np.arange(first[lb], first[lb + 1])
        sphere_a.append(np.repeat(ia, len(ib)))  # the (i, j) order of an (m_a, m_b) grid
        sphere_b.append(np.tile(ib, len(ia)))
        pair_first.append(pair_first[-1] + len(ia) * len(ib))
    empty = np.zeros(0, dtype=np.int64)
    offsets = tuple(None if np.array_equal(off, np.eye(4)) else off for off in body.offset)
    index = {name: k for k, name in enumerate(robot.actuated)}
    column, mimics = [], []
    for c, name in enumerate(robot.chain):
        mimic = robot.joint(name).mimic
        column.append(index[name] if mimic is None and name in index else -1)
        if mimic is not None:
            mimics.append((c, index[mimic.leader], mimic.multiplier, mimic.offset))
    frames = frames.reshape(len(obstacles), 4, 4)
    groups = _obstacle_groups(obstacles, frames)
    group_of = np.zeros(len(obstacles), dtype=np.int64)
    for g, group in enumerate(groups):
        group_of[group.index] = g
    return SceneArrays(
        robot,
        body,
        obstacles,
        pairs,
        frames,
        moving,
        np.asarray(s.link, dtype=np.int64),
        first,
        s.centres,
        s.radii,
        a,
        b,
        np.concatenate(sphere_a) if sphere_a else empty,
        np.concatenate(sphere_b) if sphere_b else empty,
        np.array(pair_first, dtype=np.int64),
        tuple(_joint_step(robot.joint(name)) for name in robot.chain),
        offsets,
        np.array(column, dtype=np.int64),
        tuple(mimics),
        np.array_equal(body.frame, np.arange(len(robot.chain) + 1))
        and all(off is None for off in offsets),
        groups,
        group_of,
        np.array([_shape_size(o.shape) for o in obstacles], dtype=np.float64).reshape(-1, 3),
        sphere_clusters.clusters(first, s.centres, s.radii),
        counts > sphere_clusters.CLUSTERED_SPHERES,
        all(group.aligned for group in groups),
        np.zeros((len(obstacles), n_links), dtype=bool) if cleared is None else cleared,
    )


@dataclass(frozen=True, slots=True)
class ConfigurationGaps:
    """The sphere model's gaps at N configurations, m: `obstacle` (N, O, L) per obstacle
    and link, `pair` (N, P) per checked pair (see the module docstring)."""

    obstacle: np.ndarray
    pair: np.ndarray


def _placed_bounds(scene: SceneArrays, q: np.ndarray):
    """The links' frames at configurations q (rotations (L, N, 3, 3), positions (L, N, 3))
    and their bounding spheres placed: centres (L, N, 3), radii (L, N)."""
    body = scene.body
    rot, pos = link_frames(scene, q)
    bc = body.bound_centres[:, None, :]  # (L, 1, 3)
    centre = pos + rot[..., 0] * bc[..., 0, None]  # sphere_gaps.placement's order
    centre += rot[..., 1] * bc[..., 1, None]
    centre += rot[..., 2] * bc[..., 2, None]
    radius = np.broadcast_to(body.bound_radii[:, None], (len(body.links), len(q)))
    return rot, pos, centre, radius


def configuration_gaps(
    scene: SceneArrays, q: np.ndarray, obstacle_below: float, pair_below: float = DETAIL_BAND
) -> ConfigurationGaps:
    """The gaps at configurations q (N, n_joints) (see the module docstring): a link's
    spheres are looked at where its bounding sphere's gap to an obstacle is below
    `obstacle_below` (m; the trajectory check's: margin + DETAIL_BAND), a pair's where its
    bounding spheres' gap is below `pair_below` (DETAIL_BAND); elsewhere the bound's gap
    stands (a lower bound of the spheres'). Every obstacle's bound gaps in one pass per
    obstacle kind (`_bound_gaps`), and every obstacle's sphere gaps in one more
    (`_least_obstacle_gaps`). Spheres are placed only where looked at: a link of many
    spheres (mesh covers) through its clusters, only the clusters that can hold its least
    (trajc.sphere_clusters); the others link by link, for the (link, configuration)
    entries looked at."""
    n = len(q)
    rot, pos, centre, radius = _placed_bounds(scene, q)
    bound = _bound_gaps(scene, centre, radius)  # (O, L, N)
    if scene.any_cleared:
        bound[scene.cleared] = np.inf
    o, link, row = np.nonzero(bound < obstacle_below)  # (obstacle, link, row), in that order
    pair = pair_gaps.bound_gaps(scene, centre, radius)  # (P, N)
    p, prow = np.nonzero(pair < pair_below)
    # the (link, configuration) entries whose spheres are placed link by link
    if scene.clustered:
        many = scene.link_clustered[link]
        small = ~pair_gaps.clustered(scene, p)
        keys = [link[~many] * n + row[~many] if many.any() else link * n + row]
        keys += [scene.pair_a[p[small]] * n + prow[small], scene.pair_b[p[small]] * n + prow[small]]
    else:  # no link through clusters: every entry's spheres placed
        many = None
        keys = [link * n + row, scene.pair_a[p] * n + prow, scene.pair_b[p] * n + prow]
    entry = _present(np.concatenate(keys), len(scene.body.links) * n)
    at = entry % n
    rows = _present(at, n)
    placed = _sphere_centres(scene, rot, pos, rows, entry // n, at)  # (S, R, 3)
    members = PlacedMembers(scene.clusters, rot, pos)  # the clustered links', as asked for
    if len(o):
        bound[o, link, row] = _obstacle_least(scene, members, placed, rows, o, link, row, many)
    if len(p):
        pair[p, prow] = pair_gaps.least_pair_gaps(scene, placed, rows, members, p, prow)
    return ConfigurationGaps(bound.transpose(2, 0, 1), pair.T)


def configurations_free(scene: SceneArrays, q: np.ndarray, margin: float) -> np.ndarray:
    """(N,) bool: whether the sphere model keeps `margin` (m) from every obstacle and no
    checked pair's spheres overlap at configurations q (N, n_joints) (joint limits not
    looked at): `configuration_gaps(scene, q, margin, 0.0)`'s answer (every obstacle gap
    ≥ margin, every pair gap ≥ 0), found with less: the obstacles' sphere gaps (all
    obstacles at once) and then the pairs', the pairs' only for the configurations not yet
    known to collide, and of a pair's sphere pairs only those of the spheres near the other
    link's bounding sphere (`pair_gaps.pairs_touch`: the others cannot touch). The same gaps where
    looked at (elementwise), so the same answer."""
    n = len(q)
    rot, pos, centre, radius = _placed_bounds(scene, q)
    free = np.ones(n, dtype=bool)
    members = PlacedMembers(scene.clusters, rot, pos)  # the clustered links', as asked for
    if len(scene.obstacles):
        bound = _bound_gaps(scene, centre, radius)
        if scene.any_cleared:
            bound[scene.cleared] = np.inf
        o, link, row = np.nonzero(bound < margin)
        if len(o):
            many = scene.link_clustered[link] if scene.clustered else None
            key = link * n + row if many is None else link[~many] * n + row[~many]
            entry = _present(key, len(scene.body.links) * n)
            rows = _present(entry % n, n)
            placed = _sphere_centres(scene, rot, pos, rows, entry // n, entry % n)
            gap = _obstacle_least(scene, members, placed, rows, o, link, row, many)
            free[row[gap < margin]] = False
    if len(scene.pair_a):
        pair = pair_gaps.bound_gaps(scene, centre, radius)  # (P, N)
        p, row = np.nonzero((pair < 0.0) & free)
        if len(p):
            small = ~pair_gaps.clustered(scene, p)
            ps, rs = p[small], row[small]
            link = np.concatenate([scene.pair_a[ps], scene.pair_b[ps]])
            entry = _present(link * n + np.concatenate([rs, rs]), len(scene.body.links) * n)
            rows = _present(rs, n)
            placed = _sphere_centres(scene, rot, pos, rows, entry // n, entry % n)
            touch = pair_gaps.pairs_touch(scene, placed, rows, members, centre, radius, p, row)
            free[row[touch]] = False
    return free


def _present(keys: np.ndarray, size: int) -> np.ndarray:
    """The distinct values of `keys` (integers in [0, size)), sorted (np.unique's answer,
    by a mask: no sort)."""
    mask = np.zeros(size, dtype=bool)
    mask[keys] = True
    return np.flatnonzero(mask)


def _primitive_distance(kind: str, size: np.ndarray, x, y, z) -> np.ndarray:
    """geometry.signed_distance's numbers (the same operations in the same order) for
    points of coordinates x, y, z (arrays of one shape) in their obstacle's frame, each
    obstacle's `ObstacleGroup.size` row broadcast against them (`size` (..., 3))."""
    if kind == "sphere":
        return np.sqrt(x * x + y * y + z * z) - size[..., 0]
    if kind == "box":  # in place: outside = √((o₀² + o₁²) + o₂²), + min(max(q₀, q₁, q₂), 0)
        q = [np.abs(c) for c in (x, y, z)]
        for i, c in enumerate(q):
            c -= size[..., i]
        outside = np.maximum(q[0], 0.0)
        outside *= outside
        o = np.empty_like(outside)
        for c in q[1:]:
            np.maximum(c, 0.0, out=o)
            o *= o
            outside += o
        np.sqrt(outside, out=outside)
        inside = np.maximum(q[0], q[1], out=q[0])
        np.maximum(inside, q[2], out=inside)
        np.minimum(inside, 0.0, out=inside)
        outside += inside
        return outside
    radial = np.hypot(x, y) - size[..., 0]
    axial = np.abs(z) - size[..., 1]
    outside = np.hypot(np.maximum(radial, 0.0), np.maximum(axial, 0.0))
    return outside + np.minimum(np.maximum(radial, axial), 0.0)


def _bound_gaps(scene: SceneArrays, centre: np.ndarray, radius: np.ndarray) -> np.ndarray:
    """(O, L, N): each link's bounding sphere's gap (centre (L, N, 3), radius (L, N)) to
    each obstacle, sphere_gaps.sphere_obstacle_gaps' numbers: a primitive group's in one
    pass (the points in every obstacle's frame by one stacked product, each slice the
    single obstacle's product; an `aligned` group's by the subtraction alone, coordinate
    by coordinate on contiguous rows), a mesh's through its cover."""
    out = np.empty((len(scene.obstacles),) + radius.shape)
    flat = centre.reshape(1, -1, 3)
    coords = None
    for group in scene.groups:
        if group.kind == "mesh":
            k = int(group.index[0])
            frame = scene.frames[k][None]
            out[k] = sphere_obstacle_gaps(scene.obstacles[k].shape, frame, centre, radius)
            continue
        if not group.aligned:
            local = (flat - group.translation[:, None, :]) @ group.rotation  # (G, L·N, 3)
            x, y, z = local[..., 0], local[..., 1], local[..., 2]
            gap = _primitive_distance(group.kind, group.size[:, None, :], x, y, z)
            out[group.index] = gap.reshape((len(group.index),) + radius.shape) - radius
            continue
        if coords is None:
            coords = centre.transpose(2, 0, 1).reshape(3, 1, -1)  # (3, 1, L·N)
        step = max(1, BOUND_CHUNK // coords.shape[2])
        for lo in range(0, len(group.index), step):
            part = slice(lo, lo + step)
            x, y, z = (coords[c] - group.translation[part, c, None] for c in range(3))
            gap = _primitive_distance(group.kind, group.size[part, None, :], x, y, z)
            out[group.index[part]] = gap.reshape((-1,) + radius.shape) - radius
    return out


#: an aligned group's bound gaps are computed for this many (obstacle, link, configuration)
#: entries at a time at most (or one obstacle's): each pass's rows stay in cache (the shelf's
#: 7 boxes at 512 configurations: 2.0 ms all at once, 0.42 ms three at a time)
BOUND_CHUNK = 16384


def _obstacle_least(scene: SceneArrays, members, placed, rows, o, link, row, many):
    """Per (obstacle o, link, configuration row) entry (sorted by obstacle), the least gap
    of the link's spheres to the obstacle: a link of many spheres (`many`, per entry:
    `SceneArrays.link_clustered`) through its clusters (`_least_cluster_obstacle_gaps`), the
    others from `placed` (S, R, 3), the spheres at configurations `rows` (R,); `members`
    (sphere_clusters.PlacedMembers): the clusters' members, placed as asked for."""
    if many is None or not many.any():
        return _least_obstacle_gaps(scene, placed, o, link, np.searchsorted(rows, row))
    out = np.empty(len(o))
    plain = ~many
    if plain.any():
        at = np.searchsorted(rows, row[plain])
        out[plain] = _least_obstacle_gaps(scene, placed, o[plain], link[plain], at)
    if many.any():
        out[many] = _least_cluster_obstacle_gaps(scene, members, o[many], link[many], row[many])
    return out


def _obstacle_distances(scene: SceneArrays, points: np.ndarray, owner: np.ndarray) -> np.ndarray:
    """(K,): the signed distances of points (K, 3) m, base frame, each to its obstacle
    `owner` (K,) (sorted): sphere_gaps.sphere_obstacle_gaps' numbers for a zero radius (each
    obstacle's points placed in its frame by its own product, an `aligned` one's by the
    subtraction alone, then each kind's distances in one pass; a mesh's through its
    cover). Coordinates by row (3, K): contiguous passes."""
    local = np.subtract(points.T, scene.frames[owner, :3, 3].T, out=np.empty((3, len(points))))
    if scene.plain:  # every obstacle an aligned primitive: nothing more to place
        groups, meshes = list(range(len(scene.groups))), False
    else:
        groups, meshes = _place_others(scene, points, owner, local)
    if len(groups) == 1 and not meshes:
        return _primitive_distance(scene.groups[groups[0]].kind, scene.sizes[owner], *local)
    gap = local[0].copy()  # a mesh's gaps, written there; the primitives' below
    which = scene.group_of[owner]
    for g in groups:
        mine = np.flatnonzero(which == g)
        if len(mine):
            gap[mine] = _primitive_distance(
                scene.groups[g].kind, scene.sizes[owner[mine]], *local[:, mine]
            )
    return gap


def _place_others(scene: SceneArrays, points, owner, local) -> tuple[list[int], bool]:
    """`_obstacle_distances`' obstacles not aligned primitives: a rotated primitive's
    points placed in its frame by its own product (into `local` (3, K)), a mesh's gaps
    through its cover (into `local[0]`); the primitive groups of the points, in order, and
    whether a mesh is among their obstacles."""
    bounds = np.searchsorted(owner, np.arange(len(scene.obstacles) + 1))
    present = np.flatnonzero(bounds[1:] > bounds[:-1])
    found = sorted({int(g) for g in scene.group_of[present]})
    for k in present:
        lo, hi = bounds[k], bounds[k + 1]
        group = scene.groups[scene.group_of[k]]
        if group.kind == "mesh":  # its radii subtracted by the caller (x − 0 is x)
            local[0, lo:hi] = sphere_obstacle_gaps(
                scene.obstacles[k].shape,
                scene.frames[k][None],
                points[None, lo:hi],
                np.zeros((1, hi - lo)),
            )[0]
        elif not group.aligned:
            shifted = np.ascontiguousarray(local[:, lo:hi].T)  # points − t, as (K, 3) rows
            local[:, lo:hi] = (shifted @ scene.frames[k, :3, :3]).T
    primitive = [g for g in found if scene.groups[g].kind != "mesh"]
    return primitive, len(primitive) < len(found)


def _least_obstacle_gaps(scene: SceneArrays, placed, o, link, at) -> np.ndarray:
    """Per (obstacle, link, row) entry (sorted by obstacle; `at`: rows into `placed` (S, R,
    3)), the least gap of the link's spheres to the obstacle (sphere_gaps'
    sphere_obstacle_gaps numbers: `_obstacle_distances` less the radii)."""
    entry, sphere = expand(scene.first, link)
    gap = _obstacle_distances(scene, spheres_at(placed, sphere, at[entry]), o[entry])
    gap -= scene.radii[sphere]
    return least_per_entry(gap, entry, len(link))


def _least_cluster_obstacle_gaps(scene: SceneArrays, members, o, link, row) -> np.ndarray:
    """`_least_obstacle_gaps`' answer (the same floats) from fewer spheres, for links of
    many spheres (mesh covers): per (obstacle o, link, configuration row) entry (sorted by
    obstacle), a cluster's bounding sphere's gap (trajc.sphere_clusters) is a lower bound of
    its members' (a point's signed distance to a primitive, or to a mesh's cover, changes
    by at most how far it moves: d(c_i) − r_i ≥ d(C) − |c_i − C| − r_i ≥ d(C) − R); the
    least of the cluster with the least bound is an upper bound U of the entry's least, so
    only the clusters whose bound is within U (+ CLUSTER_SLACK for rounding) can hold it,
    and only their members are placed and computed."""
    cl = scene.clusters
    n = len(o)
    width = cl.table.shape[1]
    world = np.stack(place_link_clusters(cl, members.rot, members.pos, link, row), axis=-1)
    distances = _obstacle_distances(scene, world.reshape(-1, 3), np.repeat(o, width))
    bound = distances.reshape(n, width) - cl.table_radius[link]  # +inf at unused places
    best = bound.argmin(axis=1)  # the first least
    least = _cluster_obstacle_least(scene, members, o, row, cl.table[link, best])  # U
    keep = bound <= least[:, None] + CLUSTER_SLACK
    keep[np.arange(n), best] = False  # the best's members are U's
    entry, k = np.nonzero(keep)
    if len(entry):
        gap = _cluster_obstacle_least(
            scene, members, o[entry], row[entry], cl.table[link[entry], k]
        )
        np.minimum.at(least, entry, gap)
    return least


def _cluster_obstacle_least(scene: SceneArrays, members: PlacedMembers, o, row, cluster):
    """Per (obstacle o, configuration row, cluster) (sorted by obstacle), the least gap of
    the cluster's members to the obstacle, each `_least_obstacle_gaps`' float."""
    cl = scene.clusters
    key = members.at(cluster, row)
    m = cl.members.shape[1]
    points = np.stack([members.coords[c][key] for c in range(3)], axis=-1).reshape(-1, 3)
    gap = _obstacle_distances(scene, points, np.repeat(o, m))
    gap -= cl.member_radii[cluster].reshape(-1)
    return gap.reshape(-1, m).min(axis=1)
