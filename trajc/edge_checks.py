"""Edge checks of the planners (trajc.roadmap, trajc.potential): whether straight joint-space
edges are free in a `FreeSpace`, each at its `edge_points` (⌈d/Δ⌉ + 1 evenly spaced
configurations, d the roadmap's metric), with the answers of checking every one of them.

Speed, with the same answers: the edges of a batch are walked in one call of the compiled
loops (trajc.scene_kernel.walk_edges), edge by edge, in stages (STRIDES): every STRIDES[0]-th
configuration and the end first (an edge's first stride: a coarse look stops there; its
middle first, then by halves, the ends last: an edge between free ends collides mostly away
from them), then every STRIDES[1]-th of those not yet settled, then each one left. One in
collision settles its edge (most tried edges collide); one that is free certifies its
neighbours on the edge within its clearance (each link's gap less the margin over how far
one step moves that link's spheres, each pair's gap over how far it moves them relative to
each other: per-link and per-pair levers, tighter than the metric's), which then need no
look. A choice among candidate edges is made lazily (`settle`): every candidate looked at
coarsely, then in full only those the choice would take.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from trajc import scene_kernel

if TYPE_CHECKING:
    from trajc.free_space import FreeSpace


def edge_points(fs: FreeSpace, a: np.ndarray, b: np.ndarray, delta: float) -> np.ndarray:
    """The configurations (m, n_joints) an edge is checked at, both ends included."""
    steps = max(1, math.ceil(float(fs.distance(a[None], b[None])[0]) / delta))
    s = np.linspace(0.0, 1.0, steps + 1)[:, None]
    out = a + s * (b - a)
    out[-1] = b  # the end exactly
    return out


#: an edge's checked configurations are looked at in stages: every STRIDES[0]-th and its end
#: (its first stride: a coarse look's), then every STRIDES[1]-th of those not yet settled,
#: then each one left; one in collision settles its edge, one that is free certifies its
#: neighbours within its clearance (`edge_looks`)
STRIDES = (64, 8)
CERTIFY_SLACK = 1e-9  # m: a clearance certifies only this much less than it reads


@dataclass(frozen=True, slots=True)
class EdgeGrid:
    """The checked configurations of several edges, numbered edge after edge: edge e's
    `steps[e] + 1` are t = first[e] … first[e + 1] − 1 (`first` (E + 1,)); edge e runs from
    `start[e]` by `span[e]` to `end[e]` (n_joints,). `at` places some of them (each edge's
    `edge_points`, float for float)."""

    start: np.ndarray
    span: np.ndarray
    end: np.ndarray
    steps: np.ndarray
    first: np.ndarray

    @property
    def count(self) -> int:
        return int(self.first[-1])

    def owner(self, t: np.ndarray) -> np.ndarray:
        """The edge of each configuration t (K,)."""
        return np.searchsorted(self.first, t, side="right") - 1

    def at(self, t: np.ndarray, e: np.ndarray | None = None) -> np.ndarray:
        """Configurations t (K,), of edges e (K,) (default: found) (numpy's linspace:
        k·(1/steps); a + s·(b − a); the end exactly b)."""
        e = self.owner(t) if e is None else e
        k = t - self.first[e]
        steps = self.steps[e]
        s = k * (1.0 / steps) + 0.0
        out = self.start[e] + s[:, None] * self.span[e]
        last = k == steps
        out[last] = self.end[e[last]]
        return out


def each_distance(fs: FreeSpace, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The metric between rows a[k] and b[k] (K,), each the float of `fs.distance` of that one
    pair (a stacked product: a (K, n) @ (n,) product is not, in the last bit), so the float
    of `edge_points`' steps."""
    return (np.abs(a - b)[:, None, :] @ fs.lever)[:, 0]


@dataclass(frozen=True, slots=True)
class Edges:
    """Edges as two arrays, their starts and ends (E, n_joints) (what a caller holding node
    indices gathers in one take each, where a list of (start, end) pairs costs a Python
    step and a row copy an edge: a narrow end's look across has ~1,000)."""

    start: np.ndarray
    end: np.ndarray

    def __len__(self) -> int:
        return len(self.start)


def edge_grid(
    fs: FreeSpace, edges: list[tuple[np.ndarray, np.ndarray]] | Edges, delta: float
) -> EdgeGrid:
    """Every edge's `edge_points` (the same steps: ⌈d/Δ⌉, at least 1), numbered in one
    sequence, placed only where looked at (`EdgeGrid.at`)."""
    if isinstance(edges, Edges):
        start, end = edges.start, edges.end
    else:
        start = np.array([a for a, _ in edges])
        end = np.array([b for _, b in edges])
    span = end - start
    d = each_distance(fs, start, end)
    steps = np.maximum(1, np.ceil(d / delta)).astype(np.int64)
    first = np.concatenate(([0], np.cumsum(steps + 1)))
    return EdgeGrid(start, span, end, steps, first)


@dataclass(frozen=True, slots=True)
class EdgeLooks:
    """What a check of edges found (`edge_looks`): `free` per edge (bool; under `coarse`,
    no collision found by the first stride); `count`, how many configurations the edges
    stand for (⌈d/Δ⌉ + 1 each); the certified steps (−1: not free, or not looked at on
    an edge whose stride found a collision) of the first stride's configurations (those
    of STRIDES[0] and each edge's end), edge after edge (`stride_reach`, edge e's from
    `stride_first[e]` to `stride_first[e + 1]`): a later full check of an edge starts from
    them (`first`) instead of looking again."""

    free: tuple[bool, ...]
    count: int
    stride_reach: np.ndarray
    stride_first: np.ndarray

    def first(self, e: int) -> np.ndarray | None:
        """Edge e's first stride's certified steps, in order; None where that stride found
        a collision (or did not look: an empty check)."""
        mine = self.stride_reach[self.stride_first[e] : self.stride_first[e + 1]]
        return mine if len(mine) and mine.min() >= 0 else None


def edges_free(
    fs: FreeSpace,
    edges: list[tuple[np.ndarray, np.ndarray]],
    delta: float,
    coarse: bool | list[bool] = False,
):
    """Which edges are free (list of bool), and how many configurations they stand for:
    `edge_looks`' answers."""
    looks = edge_looks(fs, edges, delta, coarse)
    return list(looks.free), looks.count


def edge_looks(
    fs: FreeSpace,
    edges: list[tuple[np.ndarray, np.ndarray]] | Edges,
    delta: float,
    coarse: bool | list[bool] = False,
    looked: list[np.ndarray | None] | None = None,
) -> EdgeLooks:
    """Which edges are free: an edge is free when all of its configurations `edge_points`
    are (`FreeSpace.free`). The same answers, with fewer configurations computed: in
    stages (STRIDES), a configuration looked at either is not free (its edge is not) or
    certifies those of its edge within its certified steps (the straight edge's points
    i, k lie |i − k| steps apart, each moving a link's or a pair's spheres at most the
    step's |Δq| times their levers: the least over links of (gap − margin −
    CERTIFY_SLACK) / link step and over pairs of (gap − CERTIFY_SLACK) / pair step), which
    are then free without a look; the ones left after the strides are looked at one by one
    (within the joint limits and free). Every edge of the batch in one call of the compiled
    loops (trajc.scene_kernel.walk_edges). `coarse` (for all edges or per edge): the first
    stride only, False where it finds a collision, True where it finds none (not yet a
    proof that the edge is free). `looked` (per edge, or None): the first stride's
    certified steps from an earlier look at the same edge (`EdgeLooks.first`, free there),
    used in place of looking again."""
    if not len(edges):
        return EdgeLooks((), 0, np.empty(0), np.zeros(1, dtype=np.int64))
    grid = edge_grid(fs, edges, delta)
    step = np.abs(grid.span) / grid.steps[:, None]
    link_step, pair_step = step @ fs.link_lever, step @ fs.pair_lever  # (E, L), (E, P)
    only = np.full(len(edges), coarse) if isinstance(coarse, bool) else np.array(coarse, dtype=bool)
    given = looked or [None] * len(edges)
    known = np.array([x is not None for x in given], dtype=bool)
    reach_given = [x for x in given if x is not None]
    free, reach, stride_first = scene_kernel.walk_edges(
        fs.kernel,
        (grid.start, grid.span, grid.end, grid.steps, link_step, pair_step),
        only,
        known,
        np.concatenate(reach_given) if reach_given else np.empty(0),
        STRIDES,
        (fs.lower, fs.upper),
        fs.margin,
        CERTIFY_SLACK,
    )
    return EdgeLooks(tuple(free.tolist()), grid.count, reach, stride_first)


def settle(
    fs: FreeSpace,
    candidates: list[list[tuple[np.ndarray, np.ndarray]]],
    delta,
    choose,
):
    """Which candidates (each a chain of edges) a choice needs to know free, checked
    lazily: all candidates' edges looked at coarsely in one batch (a collision found
    settles a candidate as not free), then, until the candidates `choose(state)` returns
    (state per candidate: 1 free, 0 not, −1 unknown, treated as free) are all known free,
    its unknown ones checked in full (from their coarse look's first stride), one batch per
    round. A choice that depends only on which candidates are free (larger ones preferred)
    then equals the choice made knowing every candidate. Returns the state and how many
    configurations the candidates' edges stand for (⌈d/Δ⌉ + 1 each, all of them:
    edges_free's count)."""
    flat = [e for c in candidates for e in c]
    owner = np.repeat(np.arange(len(candidates)), [len(c) for c in candidates])
    state = np.full(len(candidates), -1, dtype=np.int8)
    coarse = edge_looks(fs, flat, delta, coarse=True)
    state[owner[~np.array(coarse.free, dtype=bool)]] = 0
    begin = np.concatenate(([0], np.cumsum([len(c) for c in candidates])))
    while True:
        todo = [int(k) for k in choose(state) if state[k] == -1]
        if not todo:
            return state, coarse.count
        flat_todo = [i for k in todo for i in range(begin[k], begin[k + 1])]
        looks = edge_looks(
            fs,
            [flat[i] for i in flat_todo],
            delta,
            looked=[coarse.first(i) for i in flat_todo],
        )
        ok = looks.free
        at = 0
        for k in todo:
            state[k] = int(all(ok[at : at + len(candidates[k])]))
            at += len(candidates[k])
