"""The checked self-collision pairs' sphere gaps at static configurations, for the prepared
scene (trajc.scene_arrays): each pair's bounding spheres' gap (`bound_gaps`), the least over
its sphere pairs (`least_pair_gaps`: the whole grid, or for pairs of many spheres, as mesh
covers give, through clusters of them, trajc.sphere_clusters), and whether any sphere pair
touches (`pairs_touch`, for the decision-only pass). The least and the touch are those of
every sphere pair, float for float: sphere_gaps.pair_gaps' numbers."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from trajc.entries import expand, least_per_entry
from trajc.scene_placement import spheres_at
from trajc.sphere_clusters import CLUSTER_SLACK, PlacedMembers, place_link_clusters
from trajc.sphere_gaps import distance

if TYPE_CHECKING:
    from trajc.scene_arrays import SceneArrays


#: a sphere whose gap to the other link's bounding sphere is at least this (m) touches none
#: of that link's spheres (its gap to each is larger but for rounding, ~1e-16 m)
PAIR_FILTER_SLACK = 1e-9
PAIR_CHUNK = 2048  # (pair, configuration) entries looked at in one pass by `pairs_touch`


def pairs_touch(scene: SceneArrays, placed, rows, members, centre, radius, p, row) -> np.ndarray:
    """Per (pair p, configuration row) entry: whether some sphere pair's gap is below 0
    (`least_pair_gaps`' numbers, so its answer). A `clustered` pair through its clusters
    (`_cluster_pairs_touch`); the others from `placed` (S, R, 3), the spheres at
    configurations `rows` (R,) (sorted), set for their links, the sphere pairs looked at
    only between the spheres of either link that come within PAIR_FILTER_SLACK of the other
    link's bounding sphere (it holds all that link's spheres: a sphere farther from it has a
    positive gap to every one of them; the links' bounding spheres centre (L, N, 3), radius
    (L, N)). `members` (sphere_clusters.PlacedMembers): the clusters' members, placed as
    asked for. PAIR_CHUNK entries at a time."""
    out = np.zeros(len(p), dtype=bool)
    big = clustered(scene, p)
    for mine in (np.flatnonzero(~big), np.flatnonzero(big)):
        for lo in range(0, len(mine), PAIR_CHUNK):
            part = mine[lo : lo + PAIR_CHUNK]
            if big[part[0]]:
                out[part] = _cluster_pairs_touch(scene, members, p[part], row[part])
            else:
                at = np.searchsorted(rows, row[part])
                out[part] = _pairs_touch_chunk(
                    scene, placed, centre, radius, p[part], row[part], at
                )
    return out


def _pairs_touch_chunk(scene: SceneArrays, placed, centre, radius, p, row, at) -> np.ndarray:
    """`pairs_touch` of some entries: each link's spheres near the other's bound, per
    entry, then every pair of one near sphere of each (a checked pair's sphere pairs are
    all of its two links' spheres: scene.sphere_a, sphere_b's grid). Rows gathered by one
    flat index (np.take: the same floats as indexing by two)."""
    n_rows, n = placed.shape[1], centre.shape[1]
    spheres, bounds = placed.reshape(-1, 3), centre.reshape(-1, 3)
    bound_radius = np.ascontiguousarray(radius).reshape(-1)
    kept = []
    for mine, other in ((scene.pair_a[p], scene.pair_b[p]), (scene.pair_b[p], scene.pair_a[p])):
        entry, sphere = expand(scene.first, mine)
        bound = other[entry] * n + row[entry]
        to_bound = distance(
            np.take(spheres, sphere * n_rows + at[entry], axis=0),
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
    base = at[entry]
    gap = distance(
        np.take(spheres, i * n_rows + base, axis=0), np.take(spheres, j * n_rows + base, axis=0)
    )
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
    gap = distance(spheres_at(placed, i, row), spheres_at(placed, j, row))
    gap -= scene.radii[i]
    gap -= scene.radii[j]
    return least_per_entry(gap, entry, len(p))


def _least_cluster_pair_gaps(scene: SceneArrays, members: PlacedMembers, p, row) -> np.ndarray:
    """`_least_sphere_pair_gaps`' answer (the same floats) from fewer sphere pairs, for links
    of many spheres (mesh covers): per (pair p, configuration row) entry, the gap between two
    clusters' bounding spheres (trajc.sphere_clusters, `_cluster_bounds`) is a lower bound
    of their members' pair gaps (|c_i − c_j| ≥ |C_a − C_b| − (R_a − r_i) − (R_b − r_j)); the
    least gap of the cluster pair with the least bound is an upper bound U of the entry's
    least, so only the cluster pairs whose bound is within U (+ CLUSTER_SLACK for rounding)
    can hold it, and of those only the member pairs near enough to the other cluster's
    bound (`_near_member_gaps`) are computed, their spheres placed where needed, none of
    the two links' others (`members`: placed as asked for). PAIR_CHUNK entries a pass."""
    out = np.empty(len(p))
    for lo in range(0, len(p), PAIR_CHUNK):
        part = slice(lo, lo + PAIR_CHUNK)
        out[part] = _least_cluster_pair_gaps_chunk(scene, members, p[part], row[part])
    return out


def _cluster_bounds(scene: SceneArrays, members: PlacedMembers, link_a, link_b, row):
    """Per entry (links a, b (E,), configuration row (E,)): the gaps (E, W, W) m between
    every cluster of link a and every cluster of link b (`SphereClusters.table`'s places;
    +∞ at unused ones), and each side's clusters' centres placed, by coordinate ((E, W)
    each)."""
    cl = scene.clusters
    a = place_link_clusters(cl, members.rot, members.pos, link_a, row)
    b = place_link_clusters(cl, members.rot, members.pos, link_b, row)
    bound = a[0][:, :, None] - b[0][:, None, :]
    bound *= bound
    for c in (1, 2):
        d = a[c][:, :, None] - b[c][:, None, :]
        d *= d
        bound += d
    np.sqrt(bound, out=bound)
    bound -= cl.table_radius[link_a][:, :, None]
    bound -= cl.table_radius[link_b][:, None, :]
    return bound, a, b


def _least_cluster_pair_gaps_chunk(scene: SceneArrays, members: PlacedMembers, p, row):
    cl = scene.clusters
    n = len(p)
    la, lb = scene.pair_a[p], scene.pair_b[p]
    bound, ca, cb = _cluster_bounds(scene, members, la, lb, row)
    width = bound.shape[2]
    flat = bound.reshape(n, -1)
    best = flat.argmin(axis=1)  # the first least
    least = _cluster_grid_least(  # U, per entry
        scene, members, row, cl.table[la, best // width], cl.table[lb, best % width]
    )
    keep = flat <= least[:, None] + CLUSTER_SLACK
    keep[np.arange(n), best] = False  # the best's grid is U's
    entry, k = np.nonzero(keep)
    if len(entry):
        i, j = k // width, k % width
        gap, at = _near_member_gaps(
            scene,
            members,
            row[entry],
            (cl.table[la[entry], i], cl.table[lb[entry], j]),
            (tuple(c[entry, i] for c in ca), tuple(c[entry, j] for c in cb)),
            least[entry],
        )
        np.minimum.at(least, entry[at], gap)
    return least


def _cluster_pairs_touch(scene: SceneArrays, members: PlacedMembers, p, row) -> np.ndarray:
    """`pairs_touch` of `clustered` pairs: only the cluster pairs whose bound
    (`_cluster_bounds`) is below CLUSTER_SLACK can hold a sphere pair of negative gap, and of
    those only the member pairs near the other's bound (`_near_member_gaps`, within 0)."""
    cl = scene.clusters
    la, lb = scene.pair_a[p], scene.pair_b[p]
    bound, ca, cb = _cluster_bounds(scene, members, la, lb, row)
    entry, i, j = np.nonzero(bound < CLUSTER_SLACK)
    out = np.zeros(len(p), dtype=bool)
    if len(entry):
        gap, at = _near_member_gaps(
            scene,
            members,
            row[entry],
            (cl.table[la[entry], i], cl.table[lb[entry], j]),
            (tuple(c[entry, i] for c in ca), tuple(c[entry, j] for c in cb)),
            np.zeros(len(entry)),
        )
        out[entry[at[gap < 0.0]]] = True
    return out


def _near_member_gaps(scene: SceneArrays, members: PlacedMembers, row, clusters, centres, upper):
    """For cluster pairs (K,) (`clusters`: cluster a's and b's indices (K,), each) at
    configurations `row` (K,), their bounding spheres' centres `centres` (a's and b's, by
    coordinate, (K,) each): the gaps of the member pairs that can be below `upper` (K,),
    and which cluster pair each is of. A member's gap to the other cluster's bounding sphere
    is a lower bound of its gaps to that cluster's members (|c_i − c_j| ≥ |c_i − C_b| −
    (R_b − r_j)), so only the pairs of members within `upper` (+ CLUSTER_SLACK) of the
    other's bound on both sides are computed, each the float of the grid
    (`_cluster_grid_least`: √((x·x + y·y) + z·z) − r_i − r_j)."""
    cl = scene.clusters
    m = cl.members.shape[1]
    cluster_a, cluster_b = clusters
    sides, near = [], []
    for mine, other, centre in (
        (cluster_a, cluster_b, centres[1]),
        (cluster_b, cluster_a, centres[0]),
    ):
        w = members.at(mine, row)
        xyz = [members.coords[c][w] for c in range(3)]  # (K, M) each
        radius = cl.member_radii[mine]
        d = xyz[0] - centre[0][:, None]
        d *= d
        for c in (1, 2):
            e = xyz[c] - centre[c][:, None]
            e *= e
            d += e
        np.sqrt(d, out=d)
        d -= radius
        d -= cl.radius[other][:, None]
        near.append(d <= upper[:, None] + CLUSTER_SLACK)  # (K, M)
        sides.append(([x.reshape(-1) for x in xyz], radius.reshape(-1)))
    # the member pairs near on both sides: (cluster pair, i, j) as one flat index
    flat = np.flatnonzero(near[0][:, :, None] & near[1][:, None, :])
    pair = flat // (m * m)
    ia = pair * m + (flat // m) % m  # into side a's (K·M,) rows
    ib = pair * m + flat % m
    (xa, ra), (xb, rb) = sides
    gap = xa[0][ia] - xb[0][ib]
    gap *= gap
    for c in (1, 2):
        e = xa[c][ia] - xb[c][ib]
        e *= e
        gap += e
    np.sqrt(gap, out=gap)
    gap -= ra[ia]
    gap -= rb[ib]
    return gap, pair


def _cluster_grid_least(scene: SceneArrays, members: PlacedMembers, row, cluster_a, cluster_b):
    """Per (configuration row, cluster a, cluster b): the least gap of the two clusters'
    member grids, each sphere pair's float as `_least_sphere_pair_gaps_by_pair` computes it
    (√((x·x + y·y) + z·z) − r_i − r_j; the members placed by `members`: the floats of the
    spheres placed link by link), coordinate by coordinate."""
    cl = scene.clusters
    wa, wb = members.at(cluster_a, row), members.at(cluster_b, row)
    coords = members.coords
    gap = coords[0][wa][:, :, None] - coords[0][wb][:, None, :]  # (K, M, M)
    gap *= gap
    for c in (1, 2):
        d = coords[c][wa][:, :, None] - coords[c][wb][:, None, :]
        d *= d
        gap += d
    np.sqrt(gap, out=gap)
    gap -= cl.member_radii[cluster_a][:, :, None]
    gap -= cl.member_radii[cluster_b][:, None, :]
    return gap.reshape(len(row), -1).min(axis=1)


def _least_sphere_pair_gaps_by_pair(scene: SceneArrays, placed, p, at) -> np.ndarray:
    """`_least_sphere_pair_gaps`, one checked pair at a time."""
    out = np.empty(len(p))
    for pair in np.unique(p):
        mine = np.nonzero(p == pair)[0]
        a, b = scene.pair_a[pair], scene.pair_b[pair]
        sa = slice(scene.first[a], scene.first[a + 1])
        sb = slice(scene.first[b], scene.first[b + 1])
        ca = placed[sa, at[mine]].swapaxes(0, 1)  # (K, m_a, 3)
        cb = placed[sb, at[mine]].swapaxes(0, 1)  # (K, m_b, 3)
        gap = distance(ca[:, :, None], cb[:, None]) - scene.radii[sa, None] - scene.radii[sb]
        out[mine] = gap.min(axis=(1, 2))
    return out


def clustered(scene: SceneArrays, p: np.ndarray) -> np.ndarray:
    """(K,) bool: which of the checked pairs p (K,) are looked at through their links'
    clusters (either link of more than sphere_clusters.CLUSTERED_SPHERES spheres:
    `SceneArrays.link_clustered`); the others by their grids, from spheres placed link by
    link."""
    return scene.link_clustered[scene.pair_a[p]] | scene.link_clustered[scene.pair_b[p]]


def least_pair_gaps(scene: SceneArrays, placed, rows, members, p, row) -> np.ndarray:
    """Per (pair p, configuration row) entry, the least gap over the pair's sphere pairs
    (|c_i − c_j| − r_i − r_j); `placed` (S, R, 3): the spheres at configurations `rows`
    (R,) (sorted), set for the links of the pairs not `clustered`; `members`
    (sphere_clusters.PlacedMembers): the clusters' members, placed as asked for. A
    `clustered` pair through its clusters, the others by their grids: the same floats
    either way."""
    if not scene.clustered:
        return _least_sphere_pair_gaps(scene, placed, p, np.searchsorted(rows, row))
    big = clustered(scene, p)
    if not big.any():
        return _least_sphere_pair_gaps(scene, placed, p, np.searchsorted(rows, row))
    out = np.empty(len(p))
    small = ~big
    if small.any():
        at = np.searchsorted(rows, row[small])
        out[small] = _least_sphere_pair_gaps(scene, placed, p[small], at)
    if big.any():
        out[big] = _least_cluster_pair_gaps(scene, members, p[big], row[big])
    return out
