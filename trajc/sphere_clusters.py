"""Each link's spheres in clusters (`SphereClusters`, built by `clusters`): neighbours in
space, each cluster in a bounding sphere, for the planners' collision loops
(trajc.scene_kernel): a cluster's bounding sphere's gap bounds its members' from below, so of
a link's (or a pair's) least only the clusters whose bound is below the least found so far
can hold it, and only their members are looked at. It pays on links of many spheres (mesh
covers, up to 64 a link); on the bundled robots' (16 at most) a link is one or two clusters."""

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
    first member), `centre` (C, 3) m in the link frame, `radius` (C,) m (every member
    inside: |c_i − centre| + r_i ≤ radius), `first` (L + 1,) where each link's clusters
    begin."""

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
