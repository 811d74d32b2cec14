"""Method I of way-point generation: a probabilistic roadmap (PRM) of the collision-free joint
space, searched by Dijkstra (`scipy.sparse.csgraph`), its path shortened by shortcutting.

Free space is the collision stage's own model (trajc.collision): a configuration is free when
every joint is within its limits, the sphere model keeps the task's margin from every
obstacle and no checked self-collision pair's spheres overlap (trajc.free_space's
`FreeSpace.free`, batched, shared with Method II).

Metric and resolution: d(q, q') = Σ_j ρ_j·|q_j − q'_j|, ρ_j the largest lever arm of any
sphere about joint j (trajc.collision's `reach`; 1 for a prismatic joint), bounds how far any
point of any sphere moves on the straight joint-space segment between q and q'. An edge is
checked at ⌈d / Δ⌉ + 1 evenly spaced configurations, its ends included, so consecutive
checked configurations are at most Δ apart in that metric: every point of the motion is
within Δ/2 of a checked configuration, and the sphere model's clearance from the obstacles
along the edge is at least margin − Δ/2 (Δ = `resolution`, default the margin itself capped
at RESOLUTION_M, or RESOLUTION_M with no margin: a margin > 0 then guarantees no contact
anywhere on an edge), and its self-collision gap at least −Δ. The compiled trajectory is then
checked by the collision stage itself at the full margin on the exact geometry.

Search (lazy PRM): FIRST_NODES configurations (at most `nodes`) drawn uniformly within the
joint limits (a `numpy.random.default_rng(seed)` stream: the same task gives the same
roadmap), the free ones kept with start and goal, each joined to its `neighbours` nearest in
the metric (a k-d tree under the weighted L1 norm); Dijkstra finds the shortest path over
the edges not yet known to collide, that path's unchecked edges are checked, colliding ones
are removed and the search repeats until a path's edges are all free: the shortest free path
of the roadmap. Where it finds none and neither end is enclosed (every edge of it known to
collide: the narrow ends' case, below), the roadmap is grown to twice the draws (the same
stream's next ones: the first k draws of a larger roadmap are those of a roadmap of k), up
to `nodes`, and searched again; a first roadmap of 300 finds the open scenes' paths at half
the uniform samples' checks and k-NN of 600, paths as short after shortcutting.
With each search's check, the first stride (below) of the unchecked edges of the paths
nearly as short (`_corridor`: Dijkstra from both ends gives each edge's shortest path
through it) is looked at in the same batch: a collision found there spares a search; the
path found is the same.

Narrow ends (PRM's expansion step, on demand): where the search finds no path (an end in a
pocket, the hand in a cubby or down a slot, whose free way out is a narrow passage the uniform
samples do not reach), each end cut off from the other (the smaller part of the graph over the
edges not known to collide, both where equal) gets END_NODES samples drawn about the nodes of
its part, at metric distances log-uniform from 5 cm to 1 m, each free one joined to its
nearest nodes and to the BRIDGES nearest of the other end's part, and the search goes on;
END_ROUNDS rounds at most, the radii growing END_GROWTH times a round. Before a round's
search, the added edges longer than one first stride (the bridges, mostly) are looked at
coarsely in one batch (`_Search.look_across`): most collide, and one search over them costs
what a look at dozens does; the path found is the same. A search that finds a
path draws none: those roadmaps, paths and times are the uniform roadmap's.

Shortening: trajc.shortcut (every edge checked like a roadmap edge), seeded by the
roadmap's seed.

Speed, with the same answers: the edge checks of trajc.edge_checks. The segments
of a task that plan in one free space share one `Roadmap` (its free samples and the
edges between them already checked).
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass

import numpy as np

from trajc.cell import RoadmapSettings
from trajc.edge_checks import STRIDES, EdgeLooks, Edges, edge_looks
from trajc.free_space import FreeSpace, resolution
from trajc.shortcut import shortcut

FIRST_NODES = 300  # the first roadmap's samples, doubled while no path is found
SEARCHES = 200  # lazy re-searches before giving up


@dataclass(frozen=True, slots=True)
class Found:
    """A path from start to goal: `path` (k, n_joints) with both ends, shortened; `raw` the
    roadmap's path before shortcutting; the roadmap's size; `failure`: why there is none
    (then path is empty)."""

    path: np.ndarray
    raw: np.ndarray
    nodes: int
    edges: int
    checked: int  # configurations the checks stood for (edge_looks' count, per check)
    failure: str = ""


class Roadmap:
    """A task's roadmap, shared by the segments that plan in one free space with the same
    settings: its samples (drawn and checked once, as many as a search asks for: a segment
    that needs fewer takes the first ones' free ones, as a fresh roadmap) and what is known of
    the edges between two samples (checked once: free or not, keyed by the samples'
    indices). Start and goal, and their edges, belong to each search, and so do the samples
    drawn about narrow ends. Deterministic: the answers are those of a roadmap built
    afresh, only not computed twice, where the uniform samples give a path; where they do
    not, which nodes the end samples are drawn about depends on which edges are known to
    collide, so a segment's vias can depend on the segments planned before it (the same
    task still gives the same vias)."""

    def __init__(self, fs: FreeSpace, settings: RoadmapSettings) -> None:
        self.fs, self.settings = fs, settings
        self._rng = np.random.default_rng(settings.seed)
        self._drawn = np.empty((0, len(fs.lower)))
        self._free = np.zeros(0, dtype=bool)
        self.known: dict[tuple[int, int], bool] = {}

    def samples(self, drawn: int) -> tuple[np.ndarray, int]:
        """The free ones (k, n_joints), in order, of the first `drawn` samples of the seed's
        stream (uniform within the joint limits: the first `drawn` of a larger draw are
        those of a draw of `drawn`), and how many configurations that checked now (those
        not drawn before)."""
        fs, more = self.fs, drawn - len(self._drawn)
        if more > 0:
            new = self._rng.uniform(fs.lower, fs.upper, size=(more, len(fs.lower)))
            self._drawn = np.concatenate([self._drawn, new])
            self._free = np.concatenate([self._free, fs.free(new)])
        return self._drawn[:drawn][self._free[:drawn]], max(more, 0)


def _neighbour_edges(fs: FreeSpace, q: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """The roadmap's edges: each node joined to its k nearest in the metric (a k-d tree under
    the weighted L1 norm), as (first, second) node indices, first < second, sorted."""
    from scipy.spatial import cKDTree

    n = len(q)
    k = min(k + 1, n)
    tree = cKDTree(q * fs.lever)
    _, nearest = tree.query(q * fs.lever, k=k, p=1)
    nearest = np.asarray(nearest).reshape(n, k)
    rows = np.repeat(np.arange(n), k)
    cols = nearest.ravel()
    keep = cols != rows
    a, b = np.minimum(rows, cols)[keep], np.maximum(rows, cols)[keep]
    key = _distinct(a.astype(np.int64) * n + b, n * n)
    return key // n, key % n


def _distinct(keys: np.ndarray, size: int) -> np.ndarray:
    """The distinct values of `keys` (integers in [0, size)), sorted: np.unique's answer, by
    a mask where `size` is small enough (no sort; a roadmap of ~300 nodes has ~3,000 edge
    keys in 90,000)."""
    if size > DISTINCT_MASK:
        return np.unique(keys)
    mask = np.zeros(size, dtype=bool)
    mask[keys] = True
    return np.flatnonzero(mask)


DISTINCT_MASK = 1 << 22  # the largest key range `_distinct` marks in a mask


def plan(
    fs: FreeSpace,
    start: np.ndarray,
    goal: np.ndarray,
    settings: RoadmapSettings,
    roadmap: Roadmap | None = None,
) -> Found:
    """The shortest roadmap path from start to goal, shortened (see the module docstring);
    the straight segment when it is free (no vias). `roadmap`: one shared with the task's
    other segments (Roadmap), else a fresh one. Where the search finds no path, the roadmap
    grows (FIRST_NODES doubled up to `settings.nodes`) while neither end is enclosed; then
    an end cut off from the other gets samples drawn about it (`_end_samples`) and the
    search goes on, up to END_ROUNDS times."""
    delta = resolution(settings, fs.margin)
    ends = np.stack([start, goal])
    ends_free = fs.free(ends)
    if not ends_free.all():
        which = " and ".join(n for n, ok in zip(("start", "goal"), ends_free) if not ok)
        return Found(np.empty((0, len(start))), np.empty((0, len(start))), 0, 0, 2, which)
    direct = edge_looks(fs, [(start, goal)], delta)
    checked = direct.count
    if direct.free[0]:
        return Found(ends, ends, 2, 1, checked)
    if roadmap is None:
        roadmap = Roadmap(fs, settings)
    size = min(settings.nodes, FIRST_NODES)  # uniform samples drawn
    while True:
        samples, count = roadmap.samples(size)
        search = _Search(fs, roadmap, np.concatenate([ends, samples]), delta)
        raw_index, more = search.run()
        checked += count + more
        enclosed = search.enclosed()  # by the uniform roadmap's edges
        if raw_index is not None or enclosed or size >= settings.nodes:
            break
        size = min(2 * size, settings.nodes)
    drawn_about = 0
    for round_ in range(END_ROUNDS):
        if raw_index is not None or not (cut := search.cut_off()):
            break
        parts = [np.isfinite(search.dist[end]) for end in (0, 1)]
        for end in cut:
            centres = search.q[np.nonzero(parts[end])[0]]
            drawn = _end_samples(fs, centres, settings.seed, round_, ends[end])
            free = drawn[fs.free(drawn)]
            search.add(free, np.nonzero(parts[1 - end])[0])
            checked += len(drawn)
            drawn_about += len(free)
        checked += search.look_across()
        raw_index, count = search.run()
        checked += count
    n, n_edges = len(search.q), len(search.first)
    if raw_index is None:
        why = "no path" + (f"; {' and '.join(enclosed)} enclosed" if enclosed else "")
        if drawn_about:
            why += f" ({drawn_about} free samples drawn about the cut-off ends found no way)"
        return Found(np.empty((0, len(start))), np.empty((0, len(start))), n, n_edges, checked, why)
    raw = search.q[raw_index]
    short, count = shortcut(fs, raw, delta, settings.seed)
    return Found(short, raw, n, n_edges, checked + count)


#: where the search finds no path, an end cut off from the other (`_Search.cut_off`) gets
#: END_NODES samples drawn about it, at metric distances log-uniform in END_RADII m, and
#: the search goes on; END_ROUNDS times at most, each round's radii END_GROWTH times the
#: last's. The narrow scenes' ends (the hand in a cubby, down a slot) have free edges out
#: at ~0.3 m in the metric, but their nearest roadmap samples are ~1 m away and blocked:
#: the samples bridge the mouth of the pocket. A roadmap that finds a path draws none.
END_NODES = 150
END_RADII = (0.05, 1.0)
END_GROWTH = 1.5
END_ROUNDS = 8
BRIDGES = 4


def _end_samples(
    fs: FreeSpace, centres: np.ndarray, seed: int, round_: int, end: np.ndarray
) -> np.ndarray:
    """END_NODES configurations within the joint limits, each about a centre drawn from
    `centres` (the cut-off end's part of the graph): a Gaussian direction in the
    lever-scaled joints (ρ_j·Δq_j), scaled to a metric distance log-uniform in the round's
    radii (`numpy.random.default_rng((seed, 1, round_, key))`: deterministic, a stream of
    its own beside the roadmap's). The key is the cut-off end's configuration `end` (its
    bytes' digest), not whether it is the start or the goal: a move and its reverse draw
    the same samples about the same pocket (a UR10 pose beside a post found its way out
    as a start and, from other samples, none as the goal: 'goal enclosed')."""
    key = int.from_bytes(
        hashlib.blake2b(end.astype("<f8").tobytes(), digest_size=8).digest(), "little"
    )
    rng = np.random.default_rng((seed, 1, round_, key))
    low, high = (r * END_GROWTH**round_ for r in END_RADII)
    about = centres[rng.integers(0, len(centres), size=END_NODES)]
    direction = rng.standard_normal((END_NODES, centres.shape[1])) / fs.lever
    direction /= (np.abs(direction) @ fs.lever)[:, None]
    radius = np.exp(rng.uniform(np.log(low), np.log(high), size=END_NODES))
    drawn = about + radius[:, None] * direction
    return drawn[fs.within_limits(drawn)]


class _Search:
    """The lazy search of one plan over nodes q (0: start, 1: goal, 2 … 2 + samples − 1:
    the shared roadmap's samples, then any drawn about the ends): the k-NN edges
    (first < second, sorted), what is known of each (`state`: 1 free, 0 in collision,
    −1 not checked, PASSED), and, nodes added, the same search on more of them."""

    def __init__(self, fs: FreeSpace, roadmap: Roadmap, q: np.ndarray, delta: float) -> None:
        self.fs, self.roadmap, self.delta = fs, roadmap, delta
        self.shared = len(q)  # nodes below: start, goal and the roadmap's samples
        self.q = q
        first, second = _neighbour_edges(fs, q, roadmap.settings.neighbours)
        # what is known of each edge (the shared roadmap's knowledge of edges between two
        # samples, node i ≥ 2 being sample i − 2)
        state = np.full(len(first), -1, dtype=np.int8)
        if roadmap.known:
            known = roadmap.known
            state[:] = [
                known.get((a - 2, b - 2), -1) if a >= 2 else -1
                for a, b in zip(first.tolist(), second.tolist())
            ]
        self._set_edges(first, second, state)
        self.passed: dict[tuple[int, int], np.ndarray] = {}  # PASSED edges' first stride
        self.dist = np.zeros((2, len(q)))

    def _set_edges(self, first: np.ndarray, second: np.ndarray, state: np.ndarray) -> None:
        self.first, self.second, self.state = first, second, state
        self.key = first.astype(np.int64) * len(self.q) + second  # sorted, as the edges are
        self.weight = self.fs.distance(self.q[first], self.q[second])
        # the graph both ways as CSR arrays, rows in order and columns sorted within each
        # (the layout scipy gives the (row, column) form), of which each search keeps the
        # live edges
        rows, cols = np.concatenate([first, second]), np.concatenate([second, first])
        order = np.argsort(rows.astype(np.int64) * len(self.q) + cols)  # by row, then column
        # int32 columns: the index type scipy's csgraph takes (no copy a search)
        self.both_rows, self.both_cols = rows[order], cols[order].astype(np.int32)
        self.both_weight = np.concatenate([self.weight, self.weight])[order]
        self.both_edge = np.tile(np.arange(len(first)), 2)[order]

    def add(self, drawn: np.ndarray, toward: np.ndarray) -> None:
        """Nodes added (after all others), each joined to its k nearest of all nodes and to
        its BRIDGES nearest of the nodes `toward` (the other end's part of the graph: the
        added nodes' nearest are mostly each other); the edges already there kept with what
        is known of them."""
        if not len(drawn):
            return
        from scipy.spatial import cKDTree

        old = len(self.q)
        self.q = np.concatenate([self.q, drawn])
        n, k = len(self.q), min(self.roadmap.settings.neighbours + 1, len(self.q))
        lever = self.fs.lever
        _, nearest = cKDTree(self.q * lever).query(drawn * lever, k=k, p=1)
        row_parts = [np.repeat(np.arange(old, n), k)]
        col_parts = [np.asarray(nearest).reshape(len(drawn), k).ravel()]
        if len(toward):
            m = min(BRIDGES, len(toward))
            _, across = cKDTree(self.q[toward] * lever).query(drawn * lever, k=m, p=1)
            row_parts.append(np.repeat(np.arange(old, n), m))
            col_parts.append(toward[np.asarray(across).reshape(len(drawn), m)].ravel())
        rows, cols = np.concatenate(row_parts), np.concatenate(col_parts)
        keep = cols != rows
        a, b = np.minimum(rows, cols)[keep], np.maximum(rows, cols)[keep]
        key_old = self.first.astype(np.int64) * n + self.second
        key = _distinct(np.concatenate([key_old, a.astype(np.int64) * n + b]), n * n)
        state = np.full(len(key), -1, dtype=np.int8)
        state[np.searchsorted(key, key_old)] = self.state
        self._set_edges(key // n, key % n, state)

    def look_across(self) -> int:
        """The added nodes' unchecked edges longer than one first stride (STRIDES[0] steps:
        mostly the bridges to the other end's part) looked at coarsely in one batch, before
        the search: a collision found there removes the edge, PASSED the others (a shorter
        edge's first stride is its ends, free samples: nothing to find). The search then
        finds the same path with fewer rounds of its own. Returns how many configurations
        the look stood for."""
        long = self.weight > STRIDES[0] * self.delta
        across = np.nonzero((self.state == -1) & (self.second >= self.shared) & long)[0]
        looks = edge_looks(
            self.fs,
            Edges(self.q[self.first[across]], self.q[self.second[across]]),
            self.delta,
            True,
        )
        self._note_coarse(across, looks, 0)
        return looks.count

    def _note_coarse(self, edges, looks: EdgeLooks, offset: int) -> None:
        """What coarse looks (`looks`' entries from `offset` on) found of `edges`: PASSED,
        their first stride kept for a full check later, or 0 (in collision)."""
        edges = np.asarray(edges, dtype=np.int64)
        if not len(edges):
            return
        bounds = looks.stride_first[offset : offset + len(edges) + 1]
        assert (np.diff(bounds) > 0).all()  # an edge's first stride: its ends at least
        reach = looks.stride_reach[bounds[0] : bounds[-1]]
        ok = np.minimum.reduceat(reach, bounds[:-1] - bounds[0]) >= 0  # EdgeLooks.first's
        self.state[edges] = np.where(ok, PASSED, 0)
        k = np.flatnonzero(ok)
        passed = zip(
            self.first[edges[k]].tolist(),
            self.second[edges[k]].tolist(),
            bounds[k].tolist(),
            bounds[k + 1].tolist(),
        )
        for a, b, lo, hi in passed:
            self.passed[(a, b)] = looks.stride_reach[lo:hi]

    def _edge_indices(self, path: list[int]) -> np.ndarray:
        """The indices of a path's edges (consecutive nodes) in the sorted edge arrays."""
        a, b = np.array(path[:-1], dtype=np.int64), np.array(path[1:], dtype=np.int64)
        return np.searchsorted(self.key, np.minimum(a, b) * len(self.q) + np.maximum(a, b))

    def _share(self, edges: np.ndarray) -> None:
        """What the last check found of `edges` between two of the shared roadmap's samples
        (free or in collision, not PASSED), kept in the Roadmap for its other segments."""
        first, second, state = self.first[edges], self.second[edges], self.state[edges]
        mine = (first >= 2) & (second < self.shared) & ((state == 0) | (state == 1))
        for a, b, st in zip(first[mine].tolist(), second[mine].tolist(), state[mine].tolist()):
            self.roadmap.known[(a - 2, b - 2)] = bool(st)

    def enclosed(self) -> list[str]:
        """The ends every edge of which is known to collide."""
        return [
            name
            for name, node in (("start", 0), ("goal", 1))
            if not (self.state[(self.first == node) | (self.second == node)] != 0).any()
        ]

    def cut_off(self) -> list[int]:
        """The ends (0: start, 1: goal) the last search found cut off from the other: the
        one whose part of the graph (over the edges not known to collide) is the smaller,
        both where they are as small."""
        reach = np.isfinite(self.dist).sum(axis=1)
        if np.isfinite(self.dist[0, 1]):
            return []  # connected: the searches ran out, not the graph
        return [end for end in (0, 1) if reach[end] <= reach[1 - end]]

    def run(self) -> tuple[list[int] | None, int]:
        """Lazy searches until a path's edges are all free (its nodes), none is left, or
        SEARCHES ran out (None); and how many configurations the checks stood for."""
        from scipy.sparse import csr_matrix
        from scipy.sparse.csgraph import dijkstra

        fs, q, delta, n = self.fs, self.q, self.delta, len(self.q)
        first, second, state = self.first, self.second, self.state
        checked = 0
        for _ in range(SEARCHES):
            live = state[self.both_edge] != 0
            counts = np.bincount(self.both_rows[live], minlength=n)
            graph = csr_matrix(
                (
                    self.both_weight[live],
                    self.both_cols[live],
                    np.concatenate(([0], np.cumsum(counts))).astype(np.int32),
                ),
                shape=(n, n),
            )
            # both ways given: a directed search on it (an undirected one adds the transpose)
            dist, pred = dijkstra(graph, directed=True, indices=[0, 1], return_predecessors=True)
            self.dist = dist
            if pred[0, 1] < 0:
                return None, checked
            path = [1]
            while path[-1] != 0:
                path.append(int(pred[0, path[-1]]))
            path.reverse()
            on_path = self._edge_indices(path)
            if (state[on_path] == 1).all():
                return path, checked
            todo = on_path[state[on_path] != 1].tolist()
            near = [e for e in _corridor(state, first, second, self.weight, dist) if e not in todo]
            both = np.array(todo + near, dtype=np.int64)
            looks = edge_looks(
                fs,
                Edges(q[first[both]], q[second[both]]),
                delta,
                [False] * len(todo) + [True] * len(near),
                [self.passed.get(ends) for ends in zip(first[todo].tolist(), second[todo].tolist())]
                + [None] * len(near),
            )
            ok, checked = looks.free, checked + looks.count
            state[todo] = ok[: len(todo)]
            self._note_coarse(near, looks, len(todo))
            self._share(both)
            if all(ok[: len(todo)]):
                return path, checked
        return None, checked


PASSED = 2  # an edge's state: the coarse stride found no collision (not yet a proof)

#: a lazy search checks, with the unchecked edges of its shortest path, those of the other
#: paths nearly as short: the unchecked edges whose shortest path through them is within
#: CORRIDOR × the shortest, shortest first, CORRIDOR_EDGES at most (one batch, where one
#: edge per search would take a search per collision found)
CORRIDOR = 1.5
CORRIDOR_EDGES = 24


def _corridor(state, first, second, weight, dist) -> list[int]:
    """The unchecked edges a search looks at coarsely (see CORRIDOR)."""
    through = np.minimum(
        dist[0, first] + weight + dist[1, second], dist[0, second] + weight + dist[1, first]
    )
    best = dist[0, 1]
    near = np.nonzero((state == -1) & (through <= CORRIDOR * best))[0]
    near = near[np.argsort(through[near], kind="stable")]
    return [int(e) for e in near[:CORRIDOR_EDGES]]
