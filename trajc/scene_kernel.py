"""The planners' collision kernel in compiled loops (numba): the sphere model's gaps at N
static configurations (`gaps`) and whether they are free (`free`), the numbers of the
trajectory check's model (trajc.sphere_gaps: the same model and closed forms, the same
order of operations but for the matrix products' sums, which numpy leaves to BLAS: ~1e-16
m apart).

Why compiled: the array passes that did this before (numpy, a batch at a time) cost ~200
numpy operations a call whatever its size (~0.6-0.8 ms on the Panda), and the planners make
20-45 calls a plan; here a call costs ~50 µs and a configuration is placed and looked at in
one loop, each link's spheres only where its bounding sphere comes within reach, and `free`
stops at a configuration's first contact.

The scene is packed once (`pack`: flat float64 and int64 arrays, `Packed`), and the loops
are compiled on first use and cached on disk (numba's `cache=True`: a later process loads
them). numba is imported here only: the planners' path, never a plain compile's.

A configuration, per row:
- every chain frame (the base's, then each joint's: origin, then rotation about or
  translation along its axis, Rodrigues' R₀ + sin θ·R₀K + (1 − cos θ)·R₀K², as
  trajc.robot_body's link transforms), each link's frame (its chain frame, then its offset), its
  bounding sphere's centre;
- per obstacle and link (not `cleared`): the bounding sphere's signed gap; where it is
  below `obstacle_below`, the least of the link's spheres' gaps, found through the link's
  clusters (trajc.sphere_clusters: only a cluster whose bound can hold a smaller gap than
  the least so far is looked into);
- per checked pair: the bounding spheres' gap; below `pair_below`, the least over the
  pair's sphere pairs, through the cluster pairs and each sphere's gap to the other link's
  bounding sphere in the same way.
Obstacles: a box, cylinder or sphere by its closed form in its frame (an axis-aligned one
by the subtraction alone), a mesh through its sphere cover (trajc.mesh_cover: the least
over the cover's spheres), as trajc.sphere_gaps. Measured on the bench scenes
(benchmarks/bench_waypoints.py, 2,000 configurations): within 9e-16 m of the array passes
it replaced, the same free-or-not answers; 2-3 µs a configuration for the bundled Panda by the wall.
"""

from __future__ import annotations

import itertools
import os
import tempfile
from dataclasses import dataclass, field, fields
from functools import cache
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from trajc.geometry import Mesh
from trajc.mesh_cover import cover
from trajc.scene_arrays import _aligned, _shape_kind
from trajc.sphere_clusters import CLUSTER_SLACK

if TYPE_CHECKING:
    from trajc.scene_arrays import SceneArrays

FIXED, REVOLUTE, PRISMATIC = 0, 1, 2
BOX, CYLINDER, SPHERE, MESH = 0, 1, 2, 3
_KIND = {"box": BOX, "cylinder": CYLINDER, "sphere": SPHERE, "mesh": MESH}
_FLOAT64, _INT64, _BOOL = np.dtype(np.float64), np.dtype(np.int64), np.dtype(bool)


@dataclass(frozen=True, slots=True)
class Packed:
    """A scene (trajc.scene_arrays.SceneArrays) as the loops read it. Chain joints (J):
    `joint_kind` (J,) FIXED, REVOLUTE or PRISMATIC, `offset` (J, 3), `rotation` (J, 3,
    3) R₀, `terms` (J, 3, 3, 3) R₀, R₀K, R₀K², `axis` (J, 3); `column` (J,) each joint's
    column of q (−1: 0, or a mimic's), `mimic` (M, 2) int chain index and leader column,
    `mimic_gain` (M, 2) multiplier and offset. Links (L): `frame` (L,) chain frame
    index, `link_offset` (L, 4, 4) (identity where none), `has_offset` (L,), `first` (L
    + 1,) where each link's spheres begin, `centres` (S, 3), `radii` (S,),
    `bound_centre` (L, 3), `bound_radius` (L,); each link's spheres in clusters
    (trajc.sphere_clusters): `cluster_first` (L + 1,), `members` (C, CLUSTER_SIZE) (a
    short one's padded with its first), `cluster_centre` (C, 3) in the link frame,
    `cluster_radius` (C,). Obstacles (O): `kind` (O,), `aligned` (O,), `rot` (O, 3, 3),
    `trans` (O, 3), `size` (O, 3) (`SceneArrays.sizes`' rows), a mesh's cover spheres
    `cover_first` (O + 1,), `cover_centres` (K, 3) and `cover_radii` (K,) in its frame;
    `cleared` (O, L). Pairs (P): `pair_a`, `pair_b` (P,)."""

    joint_kind: np.ndarray
    offset: np.ndarray
    rotation: np.ndarray
    terms: np.ndarray
    axis: np.ndarray
    column: np.ndarray
    mimic: np.ndarray
    mimic_gain: np.ndarray
    frame: np.ndarray
    link_offset: np.ndarray
    has_offset: np.ndarray
    first: np.ndarray
    centres: np.ndarray
    radii: np.ndarray
    bound_centre: np.ndarray
    bound_radius: np.ndarray
    cluster_first: np.ndarray
    members: np.ndarray
    cluster_centre: np.ndarray
    cluster_radius: np.ndarray
    kind: np.ndarray
    aligned: np.ndarray
    rot: np.ndarray
    trans: np.ndarray
    size: np.ndarray
    cover_first: np.ndarray
    cover_centres: np.ndarray
    cover_radii: np.ndarray
    cleared: np.ndarray
    pair_a: np.ndarray
    pair_b: np.ndarray

    arrays: tuple[tuple[np.ndarray, ...], ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        """`arrays`: the loops' arguments, (chain, spheres, clusters, obstacles, pairs), each
        a tuple of arrays in this class's order (built once: a planner calls the loops
        20-45 times a plan)."""
        names = [f.name for f in fields(self) if f.init]
        at = names.index
        cut = (0, at("first"), at("cluster_first"), at("kind"), at("pair_a"), len(names))
        groups = tuple(
            tuple(getattr(self, n) for n in names[a:b]) for a, b in itertools.pairwise(cut)
        )
        object.__setattr__(self, "arrays", groups)


def _frozen(x, dtype, shape: tuple[int, ...]) -> np.ndarray:
    """A read-only contiguous copy: every packed array alike, so the loops compile once."""
    out = np.array(x, dtype=dtype).reshape(shape)
    out.setflags(write=False)
    return out


def _f64(x, shape: tuple[int, ...]) -> np.ndarray:
    return _frozen(x, np.float64, shape)


def _i64(x) -> np.ndarray:
    return _frozen(x, np.int64, (-1,))


def _flags(x, shape: tuple[int, ...] = (-1,)) -> np.ndarray:
    return _frozen(x, bool, shape)


def pack(scene: SceneArrays) -> Packed:
    """The scene's arrays for the loops (see `Packed`)."""
    joints = scene.joints
    n_links = len(scene.body.links)
    mimic = [(c, leader) for c, leader, _, _ in scene.mimics]
    gain = [(m, off) for _, _, m, off in scene.mimics]
    link_offset = np.tile(np.eye(4), (n_links, 1, 1))
    has_offset = np.zeros(n_links, dtype=bool)
    for link, off in enumerate(scene.link_offset):
        if off is not None:
            link_offset[link], has_offset[link] = off, True
    n_obstacles = len(scene.obstacles)
    kinds, cover_first, cover_c, cover_r = [], [0], [], []
    for obstacle in scene.obstacles:
        kinds.append(_KIND[_shape_kind(obstacle.shape)])
        if isinstance(obstacle.shape, Mesh):
            c, r = cover(obstacle.shape)
            cover_c.append(np.asarray(c, dtype=np.float64).reshape(-1, 3))
            cover_r.append(np.asarray(r, dtype=np.float64).reshape(-1))
        cover_first.append(cover_first[-1] + (len(cover_r[-1]) if kinds[-1] == MESH else 0))
    frames = scene.frames.reshape(n_obstacles, 4, 4)
    return Packed(
        _i64([REVOLUTE if j.revolute else PRISMATIC if j.prismatic else FIXED for j in joints]),
        _f64([j.offset for j in joints], (len(joints), 3)),
        _f64([j.rotation for j in joints], (len(joints), 3, 3)),
        _f64([j.terms for j in joints], (len(joints), 3, 3, 3)),
        _f64([j.axis for j in joints], (len(joints), 3)),
        _i64(scene.chain_column),
        _frozen(mimic, np.int64, (-1, 2)),
        _f64(gain, (len(gain), 2)),
        _i64(scene.body.frame),
        _f64(link_offset, (n_links, 4, 4)),
        _flags(has_offset),
        _i64(scene.first),
        _f64(scene.centres, (-1, 3)),
        _f64(scene.radii, (-1,)),
        _f64(scene.body.bound_centres, (n_links, 3)),
        _f64(scene.body.bound_radii, (n_links,)),
        _i64(scene.clusters.first),
        _frozen(scene.clusters.members, np.int64, scene.clusters.members.shape),
        _f64(scene.clusters.centre, (-1, 3)),
        _f64(scene.clusters.radius, (-1,)),
        _i64(kinds),
        _flags([_aligned(f) and k != MESH for f, k in zip(frames, kinds)]),
        _f64(frames[:, :3, :3], (n_obstacles, 3, 3)),
        _f64(frames[:, :3, 3], (n_obstacles, 3)),
        _f64(scene.sizes, (n_obstacles, 3)),
        _i64(cover_first),
        _f64(np.concatenate(cover_c) if cover_c else np.zeros((0, 3)), (-1, 3)),
        _f64(np.concatenate(cover_r) if cover_r else np.zeros(0), (-1,)),
        _flags(scene.cleared, (n_obstacles, n_links)),
        _i64(scene.pair_a),
        _i64(scene.pair_b),
    )


def gaps(packed: Packed, q: np.ndarray, obstacle_below: float, pair_below: float):
    """(N, O, L) per obstacle and link, (N, P) per checked pair, m, at configurations q (N,
    n_joints): a link's bounding sphere's gap, or below `obstacle_below` the least of its
    spheres'; a pair's bounding spheres' gap, or below `pair_below` the least of their sphere
    pairs' (see the module docstring)."""
    below = (float(obstacle_below), float(pair_below))
    _, obstacle, pair = _loops()._rows(_loop_array(q), *below, False, CLUSTER_SLACK, packed.arrays)
    return obstacle, pair


def free(packed: Packed, q: np.ndarray, margin: float) -> np.ndarray:
    """(N,) bool: whether each configuration keeps `margin` (m) from every obstacle and no
    checked pair's spheres overlap (`gaps(q, margin, 0)`'s answer; joint limits not looked
    at), each configuration looked at until its first contact."""
    ok, _, _ = _loops()._rows(
        _loop_array(q), float(margin), 0.0, True, CLUSTER_SLACK, packed.arrays
    )
    return ok


def tool_travel(
    packed: Packed, start: np.ndarray, end: np.ndarray, tool: np.ndarray, pieces: int
) -> np.ndarray:
    """(K,) m: how far the point `tool` (3,), in the tool link's frame, moves along each
    straight joint-space edge from start[k] to end[k] (K, n_joints): the sum of its
    straight steps between `pieces` + 1 evenly spaced configurations, ends included (the
    chain frames as the gaps' rows place them)."""
    return _loops()._tool_travel(
        _loop_array(start), _loop_array(end), int(pieces), _loop_array(tool), packed.arrays[0]
    )


def _loop_array(q: np.ndarray, dtype: np.dtype = _FLOAT64) -> np.ndarray:
    """An array as the loops take it (contiguous, writable, of `dtype`: one compiled
    version): q itself where it is one already (np.require costs ~2 µs a call even then,
    and a plan makes ~300)."""
    if isinstance(q, np.ndarray) and q.dtype == dtype:
        flags = q.flags
        if flags.c_contiguous and flags.writeable:
            return q
    return np.require(q, dtype, ["C", "W"])


@cache
def _loops() -> Any:
    """The compiled loops (numba imported and the module compiled, or loaded from its
    on-disk cache, on the first call)."""
    cache_dir = cache_folder(os.environ, Path(__file__).parent, _user_cache())
    if cache_dir is not None:
        os.environ["NUMBA_CACHE_DIR"] = cache_dir
    from trajc import _scene_loops

    return _scene_loops


def cache_folder(environ, package: Path, user: Path) -> str | None:
    """Where numba is to cache the loops, where it would refuse to: it caches beside the
    package (`package`/__pycache__) or in the user's cache folder (`user`, …/numba) and,
    where neither is writable (a read-only install run by a user without a home), raises
    RuntimeError ("no locator available") as the loops' module is imported. Then a folder
    of the temp dir, per user; None where numba finds a place itself or NUMBA_CACHE_DIR
    names one."""
    if environ.get("NUMBA_CACHE_DIR") or _writable(package / "__pycache__", package):
        return None
    if _writable(user, user.parent):
        return None
    return str(Path(tempfile.gettempdir()) / f"trajc-numba-{os.getuid()}")


def _writable(folder: Path, parent: Path) -> bool:
    """Whether `folder` is, or can be made in `parent`, a folder this process can write."""
    where = folder if folder.is_dir() else parent
    return where.is_dir() and os.access(where, os.W_OK | os.X_OK)


def _user_cache() -> Path:
    """numba's user-wide cache folder (its appdirs' user_cache_dir for "numba")."""
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "numba"


def walk_edges(
    packed: Packed,
    grid: tuple[np.ndarray, ...],
    coarse: np.ndarray,
    known: np.ndarray,
    known_reach: np.ndarray,
    strides: tuple[int, int],
    limits: tuple[np.ndarray, np.ndarray],
    margin: float,
    certify_slack: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """trajc.edge_checks.edge_looks' walk over edges, in the loops: `grid` (start, span,
    end (E, n_joints), steps (E,), link_step (E, L), pair_step (E, P)); per edge `coarse`
    (its first stride only) and `known` (its first stride's certified steps given, edge
    after edge, in `known_reach`); `limits` (lower, upper). Returns free (E,) bool, the
    first stride's certified steps (−1: not free there) and where each edge's begin (E +
    1,)."""
    start, span, end, steps, link_step, pair_step = grid
    edges = (
        _loop_array(start),
        _loop_array(span),
        _loop_array(end),
        _loop_array(steps, _INT64),
        _loop_array(link_step),
        _loop_array(pair_step),
    )
    return _loops()._walk(
        edges,
        _loop_array(coarse, _BOOL),
        _loop_array(known, _BOOL),
        _loop_array(known_reach),
        (int(strides[0]), int(strides[1])),
        (_loop_array(limits[0]), _loop_array(limits[1])),
        float(margin),
        CLUSTER_SLACK,
        float(certify_slack),
        False,  # the row's stop flag as a value: a constant would compile it again
        packed.arrays,
    )
