"""Each link's spheres in clusters (`SphereClusters`, built by `clusters`): neighbours in
space, each cluster in a bounding sphere, for the prepared scene's gap passes on links of
many spheres (mesh covers, up to 64 a link): a cluster's bounding sphere's gap bounds its
members' from below, so of a link's (or a pair's) least only the clusters whose bound is
within the best cluster's least can hold it (trajc.pair_gaps for the checked pairs,
trajc.scene_arrays for the obstacles). Placed at a configuration (`place_centres`,
`place_members`): the members with sphere_gaps._apply's arithmetic (t + R₀·x + R₁·y + R₂·z
in that order), so the same floats as the spheres placed link by link."""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from trajc._frozen import readonly


@dataclass(frozen=True, slots=True)
class SphereClusters:
    """Each link's spheres in clusters of at most CLUSTER_SIZE, neighbours in space (split
    along the longest extent of their centres until small enough), each in a bounding
    sphere: `members` (C, CLUSTER_SIZE) global sphere indices (a short cluster repeats its
    first member: the same gaps again), `centre` (C, 3) m in the link frame, `radius` (C,)
    m (every member inside: |c_i − centre| + r_i ≤ radius), `first` (L + 1,) where each
    link's clusters begin, `link` (C,) each cluster's link; the members' centres in their
    link frame by coordinate, `local` (3, C, CLUSTER_SIZE) m, and radii `member_radii` (C,
    CLUSTER_SIZE) m (gathered once: the passes read them contiguous). Per link, its
    clusters in a row of the widest link's length W: `table` (L, W) cluster indices,
    `table_centre` (3, L, W) m, `table_radius` (L, W) m, a row's unused places index 0,
    centre 0 and radius −∞ (a bound gap of +∞: never looked into)."""

    members: np.ndarray
    centre: np.ndarray
    radius: np.ndarray
    first: np.ndarray
    link: np.ndarray
    local: np.ndarray
    member_radii: np.ndarray
    table: np.ndarray
    table_centre: np.ndarray
    table_radius: np.ndarray

    def __post_init__(self) -> None:
        for name in ("centre", "radius", "local", "member_radii", "table_centre", "table_radius"):
            object.__setattr__(self, name, readonly(getattr(self, name)))
        for name in ("members", "first", "link", "table"):
            index = np.array(getattr(self, name), dtype=np.int64, copy=True)
            index.setflags(write=False)
            object.__setattr__(self, name, index)


#: spheres per cluster (`SphereClusters`): a mesh link's cover has up to 64
CLUSTER_SIZE = 8
#: a link of more spheres than this (mesh covers: up to 64) is looked at through its
#: clusters: its gaps to the obstacles (trajc.scene_arrays) and those of every checked pair
#: it is in (trajc.pair_gaps); the bundled primitive robots' (16 at most) sphere by sphere
CLUSTERED_SPHERES = 16
#: a cluster's bound is taken as a lower bound of its members' gaps only to within this (m):
#: rounding of the placed centres and of the gaps (~1e-16 m) is far below it
CLUSTER_SLACK = 1e-9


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
    first_cluster = np.array(starts, dtype=np.int64)
    index = np.array(members, dtype=np.int64).reshape(-1, CLUSTER_SIZE)
    middle = np.array(centre, dtype=np.float64).reshape(-1, 3)
    reach = np.array(radius, dtype=np.float64)
    n_links = len(first) - 1
    width = int(np.diff(first_cluster).max(initial=0))
    table = np.zeros((n_links, width), dtype=np.int64)
    table_centre = np.zeros((3, n_links, width))
    table_radius = np.full((n_links, width), -np.inf)
    for link, (lo, hi) in enumerate(itertools.pairwise(first_cluster)):
        table[link, : hi - lo] = np.arange(lo, hi)
        table_centre[:, link, : hi - lo] = middle[lo:hi].T
        table_radius[link, : hi - lo] = reach[lo:hi]
    return SphereClusters(
        index,
        np.array(centre, dtype=np.float64).reshape(-1, 3),
        np.array(radius, dtype=np.float64),
        first_cluster,
        np.repeat(np.arange(len(first) - 1), np.diff(first_cluster)),
        np.ascontiguousarray(np.moveaxis(centres[index], -1, 0), dtype=np.float64),
        np.ascontiguousarray(radii[index], dtype=np.float64),
        table,
        table_centre,
        table_radius,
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


def place_link_clusters(
    cl: SphereClusters, rot: np.ndarray, pos: np.ndarray, link: np.ndarray, row: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The bounding spheres' centres of the clusters of links `link` (E,) at configurations
    `row` (E,), base frame, by coordinate: x, y, z each (E, W) m (`SphereClusters.table`'s
    places; an unused one's centre is the link frame's origin). `rot`, `pos` (L, N, 3, 3),
    (L, N, 3): the links' frames."""
    r, t = rot[link, row], pos[link, row]  # (E, 3, 3), (E, 3)
    x, y, z = cl.table_centre[0][link], cl.table_centre[1][link], cl.table_centre[2][link]
    placed = []
    for k in range(3):
        out = t[:, k, None] + r[:, k, 0, None] * x
        out += r[:, k, 1, None] * y
        out += r[:, k, 2, None] * z
        placed.append(out)
    return placed[0], placed[1], placed[2]


class PlacedMembers:
    """The clusters' members placed at configurations for one pass over a batch, each
    (cluster, configuration) once, when first asked for (`at`), by sphere_gaps._apply's
    arithmetic (t + R₀·x + R₁·y + R₂·z, in that order), so each coordinate is the float the
    trajectory check places. `coords` (3, ≥ count, CLUSTER_SIZE) m, base frame, by
    coordinate, one row per placed (cluster, configuration), in the order placed. `rot`,
    `pos` (L, N, 3, 3), (L, N, 3): the links' frames. Scratch of one pass (not a value: it
    fills as it is asked)."""

    __slots__ = ("_cl", "_slot", "coords", "count", "pos", "rot")

    def __init__(self, cl: SphereClusters, rot: np.ndarray, pos: np.ndarray) -> None:
        self._cl, self.rot, self.pos = cl, rot, pos
        self._slot = np.zeros(0, dtype=np.int64)  # per cluster·N + row: its row, or −1
        self.coords = np.empty((3, 0, cl.members.shape[1]))
        self.count = 0  # (cluster, configuration) placements made

    def at(self, cluster: np.ndarray, row: np.ndarray) -> np.ndarray:
        """(K,): the rows of `coords` of clusters `cluster` (K,) at configurations `row` (K,),
        placing those not placed yet."""
        n = self.rot.shape[1]
        if not len(self._slot):
            self._slot = np.full(len(self._cl.radius) * n, -1, dtype=np.int64)
        key = cluster * n + row
        slot = self._slot[key]
        todo = key[slot < 0]
        if not len(todo):
            return slot
        mask = np.zeros(len(self._slot), dtype=bool)
        mask[todo] = True
        new = np.flatnonzero(mask)
        lo, hi = self.count, self.count + len(new)
        if hi > self.coords.shape[1]:
            grown = np.empty((3, max(2 * hi, 1024), self.coords.shape[2]))
            grown[:, :lo] = self.coords[:, :lo]
            self.coords = grown
        c, at = new // n, new % n
        link = self._cl.link[c]
        r, t = self.rot[link, at], self.pos[link, at]  # (U, 3, 3), (U, 3)
        local = self._cl.local
        x, y, z = local[0][c], local[1][c], local[2][c]  # (U, M)
        term = np.empty_like(x)
        for k in range(3):  # (r₀·x + t), + r₁·y, + r₂·z: _apply's sums (t + r₀·x is r₀·x + t)
            out = self.coords[k, lo:hi]
            np.multiply(r[:, k, 0, None], x, out=out)
            out += t[:, k, None]
            out += np.multiply(r[:, k, 1, None], y, out=term)
            out += np.multiply(r[:, k, 2, None], z, out=term)
        self._slot[new] = np.arange(lo, hi)
        self.count = hi
        return self._slot[key]
