"""Edge checks of the planners (trajc.roadmap, trajc.potential): whether straight joint-space
edges are free in a `FreeSpace`, each at its `edge_points` (⌈d/Δ⌉ + 1 evenly spaced
configurations, d the roadmap's metric), with the answers of checking every one of them.

Speed, with the same answers: the collision model is prepared once per task as arrays
(trajc.scene_arrays, looked at by the compiled loops of trajc.scene_kernel: a call costs
~50 µs, a configuration a few);
the configurations of all edges of a batch form one array (`edge_grid`) looked at in
strides (STRIDES), each stride one pass; one in collision settles its edge; one that is
free certifies its neighbours on the edge within `certified_steps` (each link's gap less
the margin over how far one step moves that link's spheres, each pair's gap over how far
it moves them relative to each other: per-link and per-pair levers, tighter than the
metric's), which then need no look; what is left is looked at in one pass. A stride
pass covers only the edges still to be checked in full; where those all have their first
stride from an earlier look, their second stride shares the collision call of the others'
first. A choice among candidate edges is made lazily (`settle`): every candidate looked at
coarsely, then in full only those the choice would take. A configuration that a batch holds
more than once (the ends its edges share) is computed once.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from trajc.free_space import FreeSpace


def edge_points(fs: FreeSpace, a: np.ndarray, b: np.ndarray, delta: float) -> np.ndarray:
    """The configurations (m, n_joints) an edge is checked at, both ends included."""
    steps = max(1, math.ceil(float(fs.distance(a[None], b[None])[0]) / delta))
    s = np.linspace(0.0, 1.0, steps + 1)[:, None]
    out = a + s * (b - a)
    out[-1] = b  # the end exactly
    return out


#: an edge's checked configurations are looked at in stages, every STRIDES[k]-th of those not
#: yet settled, all edges of a batch together; one in collision settles its edge (most tried
#: edges collide); one that is free certifies its neighbours within its clearance (below);
#: the configurations left after the last stride are looked at all together
STRIDES = (64, 8)
#: a collision call's fixed cost, in configurations (~0.8 ms a call against ~16 µs a row on
#: a Panda scene): a stride pass is skipped where it would leave the last pass no more than
#: this many fewer configurations to look at (the answers are the same either way: every
#: configuration is looked at or certified)
PASS_ROWS = 48
CERTIFY_SLACK = 1e-9  # m: a clearance certifies only this much less than it reads


def certified_steps(
    fs: FreeSpace,
    q: np.ndarray,
    link_step: np.ndarray,
    pair_step: np.ndarray,
    repeats: bool = True,
) -> np.ndarray:
    """(N,) for configurations q (N, n_joints) within the joint limits, each on an edge
    whose step moves each link's spheres at most `link_step` (N, L) m and each checked
    pair's spheres relative to each other at most `pair_step` (N, P) m (FreeSpace's link
    and pair levers times the step's |Δq|): how many steps along its edge the sphere model
    stays free, −1 where it is not free here. A link's gap to a fixed obstacle falls by at
    most its motion, a pair's by at most their relative motion: the least over links of
    (gap − margin − CERTIFY_SLACK) / link_step and over pairs of (gap − CERTIFY_SLACK) /
    pair_step (the gaps are the model's lower bounds: those of free()). `repeats`: whether
    q may hold a configuration more than once (the edges' ends: `_least_gaps` computes it
    once); a stride pass past the first looks only inside its edges (their ends were
    the first's), and a search for repeats there finds none."""
    if repeats:
        link_gap, pair = _least_gaps(fs, q)
    else:
        per_link, pair = fs._gaps(q, fs.margin, 0.0)
        link_gap = per_link.min(axis=1, initial=np.inf)
    ok = (link_gap.min(axis=1, initial=np.inf) >= fs.margin) & (
        pair.min(axis=1, initial=np.inf) >= 0.0
    )
    out = np.full(len(q), -1.0)
    free = np.flatnonzero(ok)  # a coarse look's rows mostly collide: steps only for the free
    if not len(free):
        return out
    if len(free) < len(q):
        link_gap, pair = link_gap[free], pair[free]
        link_step, pair_step = link_step[free], pair_step[free]
    # each link's and pair's steps side by side (inf where the step moves it not at all),
    # divided only where they move: one array, one least
    links = link_gap.shape[1]
    by = np.full((len(free), links + pair.shape[1]), np.inf)
    np.divide(
        link_gap - fs.margin - CERTIFY_SLACK, link_step, out=by[:, :links], where=link_step > 0
    )
    np.divide(pair - CERTIFY_SLACK, pair_step, out=by[:, links:], where=pair_step > 0)
    out[free] = np.floor(np.maximum(by.min(axis=1, initial=np.inf), 0.0))
    return out


def _least_gaps(fs: FreeSpace, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each configuration's least gap per link to the obstacles (N, L) and per checked pair
    (N, P) (`FreeSpace._gaps` at the margin: a configuration's gaps are its own, whatever
    else is in the batch), a configuration repeated in q computed once: a batch's edges
    share their ends (a search's path and corridor share nodes, a partial shortcut's
    edges their inner vertices; up to a quarter of a batch's rows)."""
    order, group = _repeats(q)
    if group is None:  # no row repeated: the rows as they are
        per_link, pair = fs._gaps(q, fs.margin, 0.0)
        return per_link.min(axis=1, initial=np.inf), pair
    first = order[np.concatenate(([True], group[1:] != group[:-1]))]
    per_link, pair = fs._gaps(q[first], fs.margin, 0.0)
    inverse = np.empty(len(q), dtype=np.int64)
    inverse[order] = group
    return per_link.min(axis=1, initial=np.inf)[inverse], pair[inverse]


def _repeats(q: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
    """Rows q (N, n) in an order that puts equal rows side by side (sorted by one linear
    key, stable), and the group of each row in that order (0, 1, …: a row equal, float for
    float, to the one before it is in its group); None where every row is its own group.
    Rows of one key that differ may part equal ones: those are then computed twice, never
    merged wrongly."""
    if len(q) < 2:
        return np.arange(len(q)), None
    key = q @ np.arange(1.0, q.shape[1] + 1.0)
    order = np.argsort(key, kind="stable")
    sorted_key = key[order]
    # rows compared only where their keys are equal (few are)
    tie = np.flatnonzero(sorted_key[1:] == sorted_key[:-1])
    if not len(tie):
        return order, None
    same = np.zeros(len(q) - 1, dtype=bool)
    same[tie] = np.all(q[order[tie + 1]] == q[order[tie]], axis=1)
    if not same.any():
        return order, None
    return order, np.concatenate(([0], np.cumsum(~same)))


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
    stand for (⌈d/Δ⌉ + 1 each); the `certified_steps` of the first stride's
    configurations (those of STRIDES[0] and each edge's end), edge after edge
    (`stride_reach`, edge e's from `stride_first[e]` to `stride_first[e + 1]`): a later
    full check of an edge starts from them (`first`) instead of looking again."""

    free: tuple[bool, ...]
    count: int
    stride_reach: np.ndarray
    stride_first: np.ndarray
    ahead: EdgeLooks | None = None  # the coarse look at `also`'s edges (see edge_looks)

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
    also=None,
) -> EdgeLooks:
    """Which edges are free: an edge is free when all of its configurations `edge_points`
    are (`FreeSpace.free`). The same answers, with fewer configurations computed: in
    stages (STRIDES), a configuration looked at either is not free (its edge is not) or
    certifies those of its edge within its `certified_steps` (the straight edge's points
    i, k lie |i − k| steps apart, each moving a link's or a pair's spheres at most the
    step's |Δq| times their levers), which are then free without a look; the ones still
    unsettled after the strides are looked at together (`FreeSpace.free`). All edges'
    configurations in one array (`edge_grid`), every stage one pass over it. `coarse`
    (for all edges or per edge): the first stride only, False where it finds a collision,
    True where it finds none (not yet a proof that the edge is free). `looked` (per edge,
    or None): the first stride's `certified_steps` from an earlier look at the same edge
    (`EdgeLooks.first`, free there), used in place of looking again. `also()`: more edges,
    asked for when only the last pass is left and no edge has been found in collision, whose
    coarse look (`edge_looks(also(), coarse=True)`'s) is made in that pass's collision call
    and returned as `ahead`."""
    if not len(edges):
        return EdgeLooks((), 0, np.empty(0), np.zeros(1, dtype=np.int64))
    grid = edge_grid(fs, edges, delta)
    step = np.abs(grid.span) / grid.steps[:, None]
    link_step, pair_step = step @ fs.link_lever, step @ fs.pair_lever  # (E, L), (E, P)
    only = np.full(len(edges), coarse) if isinstance(coarse, bool) else np.array(coarse, dtype=bool)
    alive = np.ones(len(edges), dtype=bool)
    known = np.array([x is not None for x in looked or [None] * len(edges)], dtype=bool)
    at, owner, stride_first = _first_stride(grid)
    reach = np.empty(len(at))
    look = ~known[owner]
    if not look.all():
        assert looked is not None
        reach[~look] = np.concatenate([looked[e] for e in np.flatnonzero(known)])
    # where every edge checked in full has its first stride from an earlier look (a lazy
    # search's path, its corridor coarse), their second stride goes with the others' first
    together = bool(look.any() and (~only).any() and not (~only & ~known).any())
    strides: tuple[int, ...] = STRIDES[1:]
    if together:
        full = np.flatnonzero(~only)
        t, t_owner, index, unsettled = _full_configurations(grid, full)
        _certify(t, t_owner, unsettled, at[~look], owner[~look], reach[~look])
        pick = np.flatnonzero(unsettled & (index % STRIDES[1] == 0))
        with_first = np.concatenate([owner[look], t_owner[pick]])
        found = certified_steps(
            fs,
            grid.at(np.concatenate([at[look], t[pick]]), with_first),
            link_step[with_first],
            pair_step[with_first],
        )
        reach[look] = found[: look.sum()]
        alive[with_first[found < 0]] = False
        unsettled &= alive[t_owner]
        _certify(t, t_owner, unsettled, t[pick], t_owner[pick], found[look.sum() :])
        strides = STRIDES[2:]
    elif look.any():
        reach[look] = certified_steps(
            fs, grid.at(at[look], owner[look]), link_step[owner[look]], pair_step[owner[look]]
        )
    looks = reach.copy()
    alive[owner[reach < 0]] = False
    # the rest only for the edges still alive and not coarse, on their configurations
    # alone (a coarse batch's many edges need no pass over all their configurations)
    if not together:
        full = np.flatnonzero(alive & ~only)
        if len(full):
            t, t_owner, index, unsettled = _full_configurations(grid, full)
            _certify(t, t_owner, unsettled, at, owner, reach)
    if len(full):
        for stride in strides:
            pick = np.flatnonzero(unsettled & (index % stride == 0))
            if not len(pick) or np.count_nonzero(unsettled) - len(pick) <= PASS_ROWS:
                break  # the last pass looks at them all for less than one more pass costs
            at, owner = t[pick], t_owner[pick]
            reach = certified_steps(
                fs, grid.at(at, owner), link_step[owner], pair_step[owner], repeats=False
            )
            alive[owner[reach < 0]] = False
            unsettled &= alive[t_owner]  # a dead edge needs no more looks
            _certify(t, t_owner, unsettled, at, owner, reach)
        todo = np.flatnonzero(unsettled & alive[t_owner])
        more = also() if also is not None and len(todo) and alive.all() else []
        if more:
            q = grid.at(t[todo], t_owner[todo])
            free, ahead = _last_pass_with_coarse(fs, q, more, delta)
            alive[t_owner[todo[~free]]] = False
            return EdgeLooks(tuple(alive.tolist()), grid.count, looks, stride_first, ahead)
        if len(todo):
            bad = t_owner[todo[~fs.free(grid.at(t[todo], t_owner[todo]))]]
            alive[bad] = False
    return EdgeLooks(tuple(alive.tolist()), grid.count, looks, stride_first)


def _last_pass_with_coarse(fs: FreeSpace, q: np.ndarray, edges, delta: float):
    """The last pass's answer at configurations q (`FreeSpace.free`'s), and the coarse look
    at other edges (`edge_looks(edges, coarse=True)`'s), in one collision call (free where
    the certified steps are ≥ 0 and within the joint limits)."""
    grid = edge_grid(fs, edges, delta)
    step = np.abs(grid.span) / grid.steps[:, None]
    at, owner, stride_first = _first_stride(grid)
    n = len(q)
    found = certified_steps(
        fs,
        np.concatenate([q, grid.at(at, owner)]),
        np.concatenate([np.zeros((n, fs.link_lever.shape[1])), (step @ fs.link_lever)[owner]]),
        np.concatenate([np.zeros((n, fs.pair_lever.shape[1])), (step @ fs.pair_lever)[owner]]),
    )
    free = (found[:n] >= 0) & fs.within_limits(q)
    reach = found[n:]
    alive = np.ones(len(edges), dtype=bool)
    alive[owner[reach < 0]] = False
    return free, EdgeLooks(tuple(alive.tolist()), grid.count, reach, stride_first)


def _full_configurations(grid: EdgeGrid, full: np.ndarray):
    """The configurations of edges `full`, in order: flat indices t, their edges, their
    index along their edge, and an all-unsettled mask."""
    counts = grid.steps[full] + 1
    t_owner = np.repeat(full, counts)
    t = grid.first[t_owner] + _local_index(counts)
    return t, t_owner, t - grid.first[t_owner], np.ones(len(t), dtype=bool)


def _local_index(counts: np.ndarray) -> np.ndarray:
    """0 … counts[k] − 1 for each k, one after the other."""
    starts = np.concatenate(([0], np.cumsum(counts)[:-1]))
    return np.arange(int(counts.sum())) - np.repeat(starts, counts)


def _first_stride(grid: EdgeGrid) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The flat indices, in order, of every STRIDES[0]-th configuration of each edge and of
    its end (at least its two ends), the edge of each, and where each edge's begin (E + 1,)."""
    stride = STRIDES[0]
    counts = grid.steps // stride + 1 + (grid.steps % stride != 0)
    bounds = np.concatenate(([0], np.cumsum(counts)))
    owner = np.repeat(np.arange(len(counts)), counts)
    local = np.arange(bounds[-1]) - bounds[owner]  # 0 … counts[e] − 1 along each edge
    return grid.first[owner] + np.minimum(local * stride, grid.steps[owner]), owner, bounds


def _certify(t, t_owner, unsettled, at, at_owner, reach) -> None:
    """Of configurations t (flat indices, in order, of edges t_owner), settle (`unsettled`
    False) those looked at (`at`, flat indices in order, of edges at_owner) and those of
    their edge within their reach (in steps) of the nearest looked-at one below or
    above."""
    i = np.flatnonzero(unsettled)
    ti, ei = t[i], t_owner[i]
    lo = np.searchsorted(at, ti, side="right") - 1  # nearest looked-at at or below
    low = np.maximum(lo, 0)
    below = (lo >= 0) & (at_owner[low] == ei) & (ti - at[low] <= reach[low])
    hi = lo + 1
    top = np.minimum(hi, len(at) - 1)
    above = (hi < len(at)) & (at_owner[top] == ei) & (at[top] - ti <= reach[top])
    unsettled[i[below | above]] = False
    where = np.minimum(np.searchsorted(t, at), len(t) - 1)
    unsettled[where[t[where] == at]] = False


def settle(
    fs: FreeSpace,
    candidates: list[list[tuple[np.ndarray, np.ndarray]]],
    delta,
    choose,
    coarse: EdgeLooks | None = None,
    ahead=None,
):
    """Which candidates (each a chain of edges) a choice needs to know free, checked
    lazily: all candidates' edges looked at coarsely in one batch (a collision found
    settles a candidate as not free), then, until the candidates `choose(state)` returns
    (state per candidate: 1 free, 0 not, −1 unknown, treated as free) are all known free,
    its unknown ones checked in full, one batch per round. A choice that depends only on
    which candidates are free (larger ones preferred) then equals the choice made knowing
    every candidate. `coarse`: that coarse look, made earlier (an `ahead` look).
    `ahead(state)`: the next stage (with its `candidates`; or None) as it is if the
    candidates being checked are free (`state`); its edges are looked at coarsely in the
    last pass of that check (`edge_looks`' `also`), and where the check finds them all
    free, the next stage and that look are returned with the answer. Returns the state,
    how many configurations the candidates' edges stand for (⌈d/Δ⌉ + 1 each, all of them:
    edges_free's count), and the next stage and its coarse look (or None, None)."""
    flat = [e for c in candidates for e in c]
    owner = np.repeat(np.arange(len(candidates)), [len(c) for c in candidates])
    state = np.full(len(candidates), -1, dtype=np.int8)
    if coarse is None:
        coarse = edge_looks(fs, flat, delta, coarse=True)
    state[owner[~np.array(coarse.free, dtype=bool)]] = 0
    begin = np.concatenate(([0], np.cumsum([len(c) for c in candidates])))
    while True:
        todo = [int(k) for k in choose(state) if state[k] == -1]
        if not todo:
            return state, coarse.count, None, None
        flat_todo = [i for k in todo for i in range(begin[k], begin[k + 1])]
        following: list = []  # the next stage `also` built

        def also(todo=todo, following=following):
            hoped = state.copy()
            hoped[todo] = 1
            stage = ahead(hoped)
            following.append(stage)
            return [e for c in stage.candidates for e in c] if stage is not None else []

        looks = edge_looks(
            fs,
            [flat[i] for i in flat_todo],
            delta,
            looked=[coarse.first(i) for i in flat_todo],
            also=also if ahead is not None else None,
        )
        ok = looks.free
        at = 0
        for k in todo:
            state[k] = int(all(ok[at : at + len(candidates[k])]))
            at += len(candidates[k])
        if all(state[k] == 1 for k in todo):  # known free: the state `ahead` was given
            if looks.ahead is None:
                return state, coarse.count, None, None
            return state, coarse.count, following[0], looks.ahead
