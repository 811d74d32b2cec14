"""The checked self-collision pairs' sphere gaps at static configurations, for the prepared
scene (trajc.scene_arrays): each pair's bounding spheres' gap (`bound_gaps`), the least over
its sphere pairs (`least_pair_gaps`: the whole grid, or for pairs of many spheres, as mesh
covers give, through clusters of them, `SphereClusters`), and whether any sphere pair
touches (`pairs_touch`, for the decision-only pass). The least and the touch are those of
every sphere pair, float for float: sphere_gaps.pair_gaps' numbers."""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from trajc._frozen import readonly
from trajc.entries import expand, first_least, least_per_entry
from trajc.sphere_gaps import distance

if TYPE_CHECKING:
    from trajc.scene_arrays import SceneArrays


@dataclass(frozen=True, slots=True)
class SphereClusters:
    """Each link's spheres in clusters of at most CLUSTER_SIZE, neighbours in space (split
    along the longest extent of their centres until small enough), each in a bounding
    sphere: `members` (C, CLUSTER_SIZE) global sphere indices (a short cluster repeats its
    first member: the same gaps again), `centre` (C, 3) m in the link frame, `radius` (C,)
    m (every member inside: |c_i − centre| + r_i ≤ radius), `first` (L + 1,) where each
    link's clusters begin."""

    members: np.ndarray
    centre: np.ndarray
    radius: np.ndarray
    first: np.ndarray

    def __post_init__(self) -> None:
        for name in ("centre", "radius"):
            object.__setattr__(self, name, readonly(getattr(self, name)))
        for name in ("members", "first"):
            index = np.array(getattr(self, name), dtype=np.int64, copy=True)
            index.setflags(write=False)
            object.__setattr__(self, name, index)


#: spheres per cluster (`SphereClusters`): a mesh link's cover has up to 64
CLUSTER_SIZE = 8
#: a checked pair of more sphere pairs than this has its least gap found through the
#: clusters (`_least_cluster_pair_gaps`); below, the plain grid costs less (the bundled
#: Panda's largest pair, 16 × 11 spheres: 14 ms against 25 ms per 400 configurations;
#: example-robot-data's, 64 × 64 at most: 258 against 152 ms; xArm7's 151 against 87)
CLUSTER_GRID = 512


def clusters(first: np.ndarray, centres: np.ndarray, radii: np.ndarray) -> SphereClusters:
    """The clusters (SphereClusters) of spheres grouped by link (`first` (L + 1,), centres
    (S, 3) m in their link frames, radii (S,) m)."""
    members, centre, radius, starts = [], [], [], [0]
    for lo, hi in itertools.pairwise(first):
        parts = _split(np.arange(lo, hi), centres) if hi > lo else []
        for part in parts:
            c = centres[part]
            middle = (c.min(axis=0) + c.max(axis=0)) / 2
            members.append(np.concatenate([part, np.full(CLUSTER_SIZE - len(part), part[0])]))
            centre.append(middle)
            radius.append(float((np.linalg.norm(c - middle, axis=1) + radii[part]).max()))
        starts.append(starts[-1] + len(parts))
    return SphereClusters(
        np.array(members, dtype=np.int64).reshape(-1, CLUSTER_SIZE),
        np.array(centre, dtype=np.float64).reshape(-1, 3),
        np.array(radius, dtype=np.float64),
        np.array(starts, dtype=np.int64),
    )


def _split(index: np.ndarray, centres: np.ndarray) -> list[np.ndarray]:
    """Spheres `index` in groups of at most CLUSTER_SIZE, halved along the longest extent."""
    if len(index) <= CLUSTER_SIZE:
        return [index]
    c = centres[index]
    axis = int(np.argmax(c.max(axis=0) - c.min(axis=0)))
    order = index[np.argsort(c[:, axis], kind="stable")]
    half = len(order) // 2
    return _split(order[:half], centres) + _split(order[half:], centres)


#: a sphere whose gap to the other link's bounding sphere is at least this (m) touches none
#: of that link's spheres (its gap to each is larger but for rounding, ~1e-16 m)
PAIR_FILTER_SLACK = 1e-9
PAIR_CHUNK = 2048  # (pair, configuration) entries looked at in one pass by `pairs_touch`


def pairs_touch(scene: SceneArrays, placed, centre, radius, p, row, at) -> np.ndarray:
    """Per (pair p, configuration row) entry (placed spheres' row `at`; the links' bounding
    spheres centre (L, N, 3), radius (L, N)): whether some sphere pair's gap is below 0
    (`_least_sphere_pair_gaps`' numbers, so its answer), the sphere pairs looked at only
    between the spheres of either link that come within PAIR_FILTER_SLACK of the other
    link's bounding sphere (it holds all that link's spheres: a sphere farther from it has a
    positive gap to every one of them). PAIR_CHUNK entries at a time."""
    out = np.zeros(len(p), dtype=bool)
    for lo in range(0, len(p), PAIR_CHUNK):
        part = slice(lo, lo + PAIR_CHUNK)
        out[part] = _pairs_touch_chunk(scene, placed, centre, radius, p[part], row[part], at[part])
    return out


def _pairs_touch_chunk(scene: SceneArrays, placed, centre, radius, p, row, at) -> np.ndarray:
    """`pairs_touch` of some entries: each link's spheres near the other's bound, per
    entry, then every pair of one near sphere of each (a checked pair's sphere pairs are
    all of its two links' spheres: scene.sphere_a, sphere_b's grid). Rows gathered by one
    flat index (np.take: the same floats as indexing by two)."""
    n_spheres, n = placed.shape[1], centre.shape[1]
    spheres, bounds = placed.reshape(-1, 3), centre.reshape(-1, 3)
    bound_radius = np.ascontiguousarray(radius).reshape(-1)
    kept = []
    for mine, other in ((scene.pair_a[p], scene.pair_b[p]), (scene.pair_b[p], scene.pair_a[p])):
        entry, sphere = expand(scene.first, mine)
        bound = other[entry] * n + row[entry]
        to_bound = distance(
            np.take(spheres, at[entry] * n_spheres + sphere, axis=0),
            np.take(bounds, bound, axis=0),
        )
        near = to_bound - scene.radii[sphere] - bound_radius[bound] < PAIR_FILTER_SLACK
        entry, sphere = entry[near], sphere[near]  # in entry order
        count = np.bincount(entry, minlength=len(p))
        kept.append((sphere, np.cumsum(count) - count, count))
    (ia, sa, na), (ib, sb, nb) = kept
    pairs = na * nb  # per entry, the near spheres' pairs
    entry = np.repeat(np.arange(len(p)), pairs)
    local = np.arange(len(entry)) - np.repeat(np.cumsum(pairs) - pairs, pairs)
    i = ia[sa[entry] + local // nb[entry]]
    j = ib[sb[entry] + local % nb[entry]]
    base = at[entry] * n_spheres
    gap = distance(np.take(spheres, base + i, axis=0), np.take(spheres, base + j, axis=0))
    out = np.zeros(len(p), dtype=bool)
    out[entry[gap - scene.radii[i] - scene.radii[j] < 0.0]] = True
    return out


def bound_gaps(scene: SceneArrays, centre: np.ndarray, radius: np.ndarray) -> np.ndarray:
    """(P, N): the checked pairs' bounding spheres' gaps (sphere_gaps.pair_gaps' order)."""
    a, b = scene.pair_a, scene.pair_b
    return distance(centre[a], centre[b]) - radius[a] - radius[b]


#: beyond this many entries (pair, configuration), a pair's sphere gaps are computed pair by
#: pair as a grid of its two links' spheres (no gather per sphere pair)
PAIR_BY_PAIR = 512


def _least_sphere_pair_gaps(scene: SceneArrays, placed, p, at) -> np.ndarray:
    """Per (pair, row) entry, the least gap over the pair's sphere pairs (|c_i − c_j| −
    r_i − r_j, sphere_gaps.pair_gaps' numbers)."""
    if len(p) > PAIR_BY_PAIR:
        return _least_sphere_pair_gaps_by_pair(scene, placed, p, at)
    entry, k = expand(scene.pair_first, p)
    i, j = scene.sphere_a[k], scene.sphere_b[k]
    row = at[entry]
    gap = distance(placed[row, i], placed[row, j]) - scene.radii[i] - scene.radii[j]
    return least_per_entry(gap, entry, len(p))


def _least_cluster_pair_gaps(scene: SceneArrays, placed, rot, pos, p, row, at) -> np.ndarray:
    """`_least_sphere_pair_gaps`' answer (the same floats) from fewer sphere pairs, for links
    of many spheres (mesh covers): per (pair p, configuration row) entry, the gap between two
    clusters' bounding spheres (`SphereClusters`) is a lower bound of their members' pair
    gaps (|c_i − c_j| ≥ |C_a − C_b| − (R_a − r_i) − (R_b − r_j)); the least gap of the
    cluster pair with the least bound is an upper bound U of the entry's least, so only the
    cluster pairs whose bound is within U (+ PAIR_FILTER_SLACK for rounding) can hold it,
    and only their members' grids are computed. `rot`, `pos` (L, N, 3, 3), (L, N, 3): the
    links' frames; `placed`: the spheres at the rows `at`. PAIR_CHUNK entries a pass."""
    out = np.empty(len(p))
    for lo in range(0, len(p), PAIR_CHUNK):
        part = slice(lo, lo + PAIR_CHUNK)
        out[part] = _least_cluster_pair_gaps_chunk(
            scene, placed, rot, pos, p[part], row[part], at[part]
        )
    return out


def _least_cluster_pair_gaps_chunk(scene: SceneArrays, placed, rot, pos, p, row, at):
    cl = scene.clusters
    n = len(p)
    sides = []
    for link in (scene.pair_a[p], scene.pair_b[p]):
        entry, cluster = expand(cl.first, link)
        r = rot[link[entry], row[entry]]  # (K, 3, 3)
        local = cl.centre[cluster]
        world = pos[link[entry], row[entry]] + r[:, :, 0] * local[:, 0, None]
        world += r[:, :, 1] * local[:, 1, None]
        world += r[:, :, 2] * local[:, 2, None]
        count = np.bincount(entry, minlength=n)
        sides.append((cluster, world, np.cumsum(count) - count, count))
    (ca, wa, sa, na), (cb, wb, sb, nb) = sides
    pairs = na * nb  # per entry, its cluster pairs
    entry = np.repeat(np.arange(n), pairs)
    local_index = np.arange(len(entry)) - np.repeat(np.cumsum(pairs) - pairs, pairs)
    ia = sa[entry] + local_index // nb[entry]
    ib = sb[entry] + local_index % nb[entry]
    bound = distance(wa[ia], wb[ib]) - cl.radius[ca[ia]] - cl.radius[cb[ib]]
    best = first_least(entry, bound, n)
    upper = _cluster_grid_least(scene, placed, at, ca[ia[best]], cb[ib[best]])
    kept = np.flatnonzero(bound <= upper[entry] + PAIR_FILTER_SLACK)
    least = _cluster_grid_least(scene, placed, at[entry[kept]], ca[ia[kept]], cb[ib[kept]])
    return least_per_entry(least, entry[kept], n)


def _cluster_grid_least(scene: SceneArrays, placed, at, cluster_a, cluster_b) -> np.ndarray:
    """Per (row `at`, cluster a, cluster b): the least gap of the two clusters' member grids,
    computed as `_least_sphere_pair_gaps_by_pair` computes each sphere pair's."""
    ma, mb = scene.clusters.members[cluster_a], scene.clusters.members[cluster_b]  # (K, M)
    pa, pb = placed[at[:, None], ma], placed[at[:, None], mb]  # (K, M, 3)
    gap = distance(pa[:, :, None], pb[:, None]) - scene.radii[ma][:, :, None]
    gap -= scene.radii[mb][:, None, :]
    return gap.min(axis=(1, 2))


def _least_sphere_pair_gaps_by_pair(scene: SceneArrays, placed, p, at) -> np.ndarray:
    """`_least_sphere_pair_gaps`, one checked pair at a time."""
    out = np.empty(len(p))
    for pair in np.unique(p):
        mine = np.nonzero(p == pair)[0]
        a, b = scene.pair_a[pair], scene.pair_b[pair]
        sa = slice(scene.first[a], scene.first[a + 1])
        sb = slice(scene.first[b], scene.first[b + 1])
        ca, cb = placed[at[mine], sa], placed[at[mine], sb]  # (K, m_a, 3), (K, m_b, 3)
        gap = distance(ca[:, :, None], cb[:, None]) - scene.radii[sa, None] - scene.radii[sb]
        out[mine] = gap.min(axis=(1, 2))
    return out


def least_pair_gaps(scene: SceneArrays, placed, rot, pos, p, row, at) -> np.ndarray:
    """Per (pair p, configuration row) entry, the least gap over the pair's sphere pairs
    (|c_i − c_j| − r_i − r_j); `placed`: the spheres at rows `at`, `rot`, `pos`: the links'
    frames (L, N, 3, 3), (L, N, 3). A pair of more than CLUSTER_GRID sphere pairs through
    its clusters, the others by their grids: the same floats either way."""
    out = np.empty(len(p))
    big = np.diff(scene.pair_first)[p] > CLUSTER_GRID
    small = ~big
    out[small] = _least_sphere_pair_gaps(scene, placed, p[small], at[small])
    if big.any():
        out[big] = _least_cluster_pair_gaps(scene, placed, rot, pos, p[big], row[big], at[big])
    return out
