"""Shortening a found path (the roadmap's and the potential field's): the fewest-vertex
shortest subsequence of its configurations joined by free edges, then rounds of random
shortcuts between points anywhere along it (the last round's half partial: one joint moved
straight while the others keep to the path), the free ones spliced in largest saving first,
then the vertices again. Length here is the TCP's travel plus the joints' (`_travel`,
JOINT_WEIGHT m a radian): the roadmap's metric bounds how far any sphere moves, which keeps
the checks sound but counts a wrist's turn as nearly free, so a path short in it could take
the tool the long way round. Every edge is checked (trajc.edge_checks), lazily (`settle`):
every candidate looked at coarsely in one batch, then in full only the candidates the choice
would take, until those are all known free. A try that saves less than LEAST_SAVING of the
path's length is never taken, so never looked at; nor is the ends' own straight edge (the
planners shorten only where it is not free).

The stages (the vertices, each round, the vertices again: `_Stage`) run one after the other,
each on the path the last gave.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from trajc.edge_checks import settle

if TYPE_CHECKING:
    from trajc.free_space import FreeSpace

#: the shortening's length of a path: how far the TCP travels along it (m) plus
#: JOINT_WEIGHT times how far the joints do (|Δq|₂, rad): the metric alone (a bound on any
#: sphere's motion) let the wrist wander and the tool take the long way; the tool's travel
#: alone, the joints. On the bench's seven scenes (20 seeds), against the metric: the TCP's
#: travel 1-4 % shorter on six (the shelf's the same), the joints' 0.5-4 % shorter on four
#: and 1-5 % longer on three
JOINT_WEIGHT = 1.0  # m/rad


def _travel(fs: FreeSpace, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The shortening's length (see JOINT_WEIGHT) of each straight edge from a row of a to
    the same row of b (K,)."""
    return fs.tool_travel(a, b) + JOINT_WEIGHT * np.sqrt(((a - b) ** 2).sum(axis=1))


SHORTCUT_ROUNDS = 5  # rounds of random shortcuts
SHORTCUT_TRIES = 32  # random shortcuts checked per round, in one batch
PARTIAL_ROUNDS = 1  # the last rounds' tries are half partial shortcuts
#: a try is checked only where it saves more than this share of the path's length: the
#: tool's travel counts many tries as saving a little, whose checks cost more than they give
#: (on the bench's scenes, 0.3 % checks ~20 % fewer edges for the same lengths)
LEAST_SAVING = 0.003


def shortcut(fs: FreeSpace, path: np.ndarray, delta: float, seed: int) -> tuple[np.ndarray, int]:
    """A path from the first configuration of `path` to its last, no longer (`_travel`),
    every edge checked free: the fewest-vertex shortest subsequence of the path's
    configurations joined by free edges (`_reduced`); then SHORTCUT_ROUNDS rounds of random
    shortcuts between points anywhere along the path (`numpy.random.default_rng(seed)`: the
    same path gives the same result), each round's SHORTCUT_TRIES checked in one batch and
    the free ones spliced in, the largest saving first, without overlap; then `_reduced`
    again. Returns the path and how many configurations its checks stood for.

    The planners shorten only a path whose ends the straight edge does not join (they check
    it first): that edge is not tried again."""
    rng = np.random.default_rng(seed)
    draws: list[tuple[np.ndarray, np.ndarray]] = []  # each round's, drawn in round order
    last = SHORTCUT_ROUNDS + 1  # stages: 0 and last the vertices, 1 … SHORTCUT_ROUNDS rounds

    def stage(k: int, path: np.ndarray) -> _Stage | None:
        if k in (0, last):
            return _reduced(fs, path)
        if len(path) <= 2:  # no try joins two edges: the rounds are over
            return None
        while len(draws) < k:  # the stream's order: a round's uniforms, then its joints
            uniforms = rng.random((SHORTCUT_TRIES, 2))
            joints = rng.integers(-len(path[0]), len(path[0]), size=SHORTCUT_TRIES)
            draws.append((uniforms, joints))
        return _random_shortcuts(fs, path, draws[k - 1], k > SHORTCUT_ROUNDS - PARTIAL_ROUNDS)

    checked = 0
    for k in range(last + 1):
        current = stage(k, path)
        if current is None:  # nothing to check: the path as it is
            continue
        state, count = settle(fs, current.candidates, delta, current.choose)
        checked += count
        path = current.result(state)
    return path, checked


@dataclass(frozen=True, slots=True)
class _Stage:
    """One step of the shortening: its candidates (each a chain of edges), the choice among
    them (`choose(state)`: the candidates taken, state per candidate 1 free, 0 not, −1
    unknown (treated as free)) and the path it gives once the choice is known free
    (`result(state)`)."""

    candidates: list[list[tuple[np.ndarray, np.ndarray]]]
    choose: Callable[[np.ndarray], list[int]]
    result: Callable[[np.ndarray], np.ndarray]


def _length(fs: FreeSpace, path: np.ndarray) -> float:
    return float(_travel(fs, path[1:], path[:-1]).sum())


def _reduced(fs: FreeSpace, path: np.ndarray) -> _Stage | None:
    """The shortest path (`_travel`; the fewest vertices among equals) over the path's
    own configurations in order, joined by the path's edges (free) or by a later one that a
    checked edge reaches (`_later`), as a stage (None: a path of two vertices). Lazily
    (`settle`): the shortest path treating the edges not yet checked as free, its unchecked
    edges checked, until it is all free: the path found is that of checking every such
    edge."""
    n = len(path)
    # the ends' own edge is not free (see `shortcut`): a path of three has nothing to try
    pairs = [(i, j) for i in range(n) for j in _later(i, n) if (i, j) != (0, n - 1)]
    if not pairs:
        return None
    steps = [(i, i + 1) for i in range(n - 1)]
    ends = np.array(pairs + steps)
    length = dict(zip(pairs + steps, _travel(fs, path[ends[:, 0]], path[ends[:, 1]]).tolist()))

    def shortest(state: np.ndarray) -> list[int]:
        kept = _shortest_subsequence(n, pairs, state, length)
        on = {(a, b) for a, b in itertools.pairwise(kept)}
        return [k for k, e in enumerate(pairs) if e in on]

    def result(state: np.ndarray) -> np.ndarray:
        return path[_shortest_subsequence(n, pairs, state, length)]

    return _Stage([[(path[i], path[j])] for i, j in pairs], shortest, result)


def _shortest_subsequence(n: int, pairs, state: np.ndarray, length) -> list[int]:
    """The vertices kept by the shortest path from vertex 0 to n − 1 over the path's edges
    (i, i + 1) and the pairs whose state is not 0 (in collision) (the fewest vertices
    among equal lengths, within 1e-12 m)."""
    reach: dict[int, list[int]] = {i: [i + 1] for i in range(n - 1)}
    for (i, j), st in zip(pairs, state):
        if st != 0:
            reach[i].append(j)
    best = np.full(n, np.inf)  # from vertex i to the end: (length, vertices)
    hops = np.zeros(n, dtype=np.int64)
    step = np.full(n, -1, dtype=np.int64)
    best[-1] = 0.0
    for i in range(n - 2, -1, -1):
        for j in reach[i]:
            d = length[(i, j)] + best[j]
            if d < best[i] - 1e-12 or (abs(d - best[i]) <= 1e-12 and hops[j] + 1 < hops[i]):
                best[i], hops[i], step[i] = d, hops[j] + 1, j
    kept = [0]
    while kept[-1] != n - 1:
        kept.append(int(step[kept[-1]]))
    return kept


REDUCE_ALL = 12  # paths of up to this many vertices try every later vertex from each


def _later(i: int, n: int) -> list[int]:
    """The later vertices `_reduced` tries from vertex i of n (beyond the next): every one
    on a path of up to REDUCE_ALL vertices; on a longer one (a descent's many small steps)
    those REDUCE_ALL − 2 ahead and then at doubling distances, and the last."""
    if n <= REDUCE_ALL:
        return list(range(i + 2, n))
    ahead = set(range(i + 2, min(n, i + REDUCE_ALL)))
    step = REDUCE_ALL
    while i + step < n:
        ahead.add(i + step)
        step *= 2
    if i + 2 < n:
        ahead.add(n - 1)
    return sorted(ahead)


def _random_shortcuts(
    fs: FreeSpace, path: np.ndarray, draws: tuple[np.ndarray, np.ndarray], partial: bool
) -> _Stage | None:
    """One round of random shortcuts (see `shortcut`), as a stage (None: no try): SHORTCUT_TRIES
    pairs of points drawn uniformly along the path's length (`_travel`) on different
    edges (`draws`: the round's uniforms in [0, 1) (TRIES, 2), scaled by the length, and its
    joints); for half of them (drawn) the straight edge between the two, for the others a
    partial shortcut: one joint (drawn) moved linearly in the path's length between the two
    points while the others keep to the path (its vertices between them kept, that joint
    replaced). Every edge of every try that saves length checked in one batch; the free
    tries spliced in, the largest saving first, each only where it overlaps
    none already taken."""
    along = np.concatenate(([0.0], np.cumsum(_travel(fs, path[1:], path[:-1]))))
    total = along[-1]
    u = np.sort(total * draws[0], axis=1)  # numpy's uniform(0, total): the same floats
    joint = draws[1].copy()  # < 0: all joints
    if not partial:
        joint[:] = -1
    edge = np.clip(np.searchsorted(along, u, side="right") - 1, 0, len(path) - 2)

    # the points, all at once (each the float of path[e] + f·(path[e + 1] − path[e]))
    f = (u - along[edge]) / np.maximum(along[edge + 1] - along[edge], 1e-300)
    points = path[edge] + f[..., None] * (path[edge + 1] - path[edge])  # (tries, 2, n)
    # a try's saving, exactly: the length of its points' edges whole, less that of what
    # splices in for them (the first edge's start to the first point, the try, the second
    # point to its edge's end: a part of an edge is not its share of the edge's length)
    replaced = along[edge[:, 1] + 1] - along[edge[:, 0]]
    firsts, seconds = path[edge[:, 0]], path[edge[:, 1] + 1]
    lead, across, tail = _travel(
        fs,
        np.concatenate([firsts, points[:, 0], points[:, 1]]),
        np.concatenate([points[:, 0], points[:, 1], seconds]),
    ).reshape(3, -1)
    straight = replaced - ((lead + across) + tail)
    tries, pieces, saving = [], [], []
    least = max(1e-12, LEAST_SAVING * total)  # a try saving less is not taken: not checked
    # the loop on Python numbers (a numpy scalar's every index and comparison costs more)
    ends, joints, straights = edge.tolist(), joint.tolist(), straight.tolist()
    for k, ((e0, e1), j, saves) in enumerate(zip(ends, joints, straights)):
        if e0 == e1:
            continue
        if j < 0:
            piece = points[k]
        else:
            a, b = points[k, 0], points[k, 1]
            inner = path[e0 + 1 : e1 + 1].copy()
            f = (along[e0 + 1 : e1 + 1] - u[k, 0]) / (u[k, 1] - u[k, 0])
            inner[:, j] = a[j] + f * (b[j] - a[j])
            piece = np.concatenate([a[None], inner, b[None]])
            saves = float(replaced[k] - ((lead[k] + _length(fs, piece)) + tail[k]))
        if saves > least:
            tries.append(k)
            pieces.append(piece)
            saving.append(saves)
    if not tries:
        return None
    order = sorted(range(len(tries)), key=lambda i: -saving[i])
    begin, finish = u[tries, 0].tolist(), u[tries, 1].tolist()  # each try's span along the path

    def largest_first(state: np.ndarray) -> list[int]:
        """The tries spliced in: the largest saving first, each only where it overlaps none
        already taken (a try of state 0, in collision, left out)."""
        taken: list[int] = []
        known = state.tolist()
        for i in order:
            if known[i] == 0:
                continue
            if all(begin[i] >= finish[j] or finish[i] <= begin[j] for j in taken):
                taken.append(i)
        return taken

    def result(state: np.ndarray) -> np.ndarray:
        taken = largest_first(state)
        if not taken:
            return path
        taken.sort(key=lambda i: u[tries[i], 0])
        out = [path[0]]
        at = 0  # the path's vertices up to `at` are in `out`
        for i in taken:
            k = tries[i]
            out.extend(path[at + 1 : edge[k, 0] + 1])
            out.extend(pieces[i])
            at = edge[k, 1]
        out.extend(path[at + 1 :])
        return _without_repeats(np.array(out))

    candidates = [list(itertools.pairwise(p)) for p in pieces]
    return _Stage(candidates, largest_first, result)


def _without_repeats(path: np.ndarray) -> np.ndarray:
    keep = np.concatenate(([True], np.any(path[1:] != path[:-1], axis=1)))
    return path[keep]
