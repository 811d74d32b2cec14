"""Method I of way-point generation: a probabilistic roadmap (PRM) of the collision-free joint
space, searched by Dijkstra (`scipy.sparse.csgraph`), its path shortened by shortcutting.

Free space is the collision stage's own model (trajc.collision): a configuration is free when
every joint is within its limits, the sphere model keeps the task's margin from every
obstacle and no checked self-collision pair's spheres overlap (`FreeSpace.free`, batched).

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

Search (lazy PRM): `nodes` configurations drawn uniformly within the joint limits (a
`numpy.random.default_rng(seed)` stream: the same task gives the same roadmap), the free ones
kept with start and goal, each joined to its `neighbours` nearest in the metric (a k-d tree
under the weighted L1 norm); Dijkstra finds the shortest path over the edges not yet known
to collide, only that path's edges are checked, colliding ones are removed and the search
repeats. The path found is shortened greedily (`shortcut`): from each kept configuration,
the farthest later one reachable by a checked free edge; then once more with every edge cut
in pieces, so that a corner can be cut inside an edge.

Speed, with the same answers: an edge is checked coarse to fine (every COARSE-th
configuration first; a collision there settles it), the rest in blocks that
trajc.broadphase bounds (`FreeSpace.free_along`: only the links and pairs whose bound does
not clear are computed); the segments of a task that plan in one free space share one
`Roadmap` (its free samples and the edges between them already checked).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from trajc import broadphase
from trajc.collision import Body, Obstacle, Pairs, link_poses, link_transforms, obstacle_poses
from trajc.robot import Robot
from trajc.sphere_gaps import obstacle_gaps, pair_gaps, placement, sphere_gaps
from trajc.station import Station

RESOLUTION_M = 0.005  # largest motion of any sphere point between checked configurations
NODES = 600  # roadmap samples (before the collision check)
NEIGHBOURS = 12
SEED = 0
BATCH = 4096  # configurations per collision batch
SEARCHES = 200  # lazy re-searches before giving up
SHORTCUT_BATCH = 4  # shortcut candidates checked per batch
SHORTCUT_SPLIT = 4  # pieces per edge in the second shortcutting pass


@dataclass(frozen=True, slots=True)
class FreeSpace:
    """The collision model of one task, for configurations: robot, body, obstacles placed in
    the base frame (a moving station's at its reference time), the self-collision pairs, the
    obstacle margin (m), joint limits (n_joints,), lever arms ρ (n_joints,) m/rad."""

    robot: Robot
    body: Body
    obstacles: tuple[Obstacle, ...]
    frames: tuple[np.ndarray, ...]  # (4, 4) per obstacle
    pairs: Pairs
    margin: float
    lower: np.ndarray
    upper: np.ndarray
    lever: np.ndarray

    def link_gaps(self, q: np.ndarray, reach: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """The sphere model's gaps at configurations q (N, n_joints): (N, n_obstacles, L)
        per obstacle and link, (N, P) per checked self-collision pair, m (a link farther
        than margin + reach + collision.DETAIL_BAND from an obstacle, a pair farther than
        DETAIL_BAND apart: its bounding spheres' gap, a lower bound)."""
        n = len(q)
        per_link = np.full((n, len(self.obstacles), len(self.body.links)), np.inf)
        pair_gaps = np.full((n, len(self.pairs.checked)), np.inf)
        for start in range(0, n, BATCH):
            part = q[start : start + BATCH]
            m = len(part)
            poses = link_poses(self.robot, self.body, part)
            steps = np.zeros((m, len(self.robot.chain)))
            frames = [np.broadcast_to(f, (m, 4, 4)) for f in self.frames]
            moving = [np.zeros(m) for _ in self.obstacles]
            per, pair = sphere_gaps(
                self.body,
                poses,
                steps,
                self.obstacles,
                frames,
                moving,
                self.pairs,
                self.margin + reach,
            )
            for o, g in enumerate(per):
                per_link[start : start + m, o] = g
            pair_gaps[start : start + m] = pair
        return per_link, pair_gaps

    def gaps(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per configuration (N,): least obstacle gap (m), index of that obstacle, least
        self-collision gap (m) of the sphere model; inf where there is none."""
        per_link, pair_gaps = self.link_gaps(q)
        n = len(q)
        if per_link.shape[1] and per_link.shape[2]:
            least = per_link.min(axis=2)
            obstacle, which = least.min(axis=1), least.argmin(axis=1)
        else:
            obstacle, which = np.full(n, np.inf), np.zeros(n, dtype=np.int64)
        own = pair_gaps.min(axis=1) if pair_gaps.shape[1] else np.full(n, np.inf)
        return obstacle, which, own

    def within_limits(self, q: np.ndarray) -> np.ndarray:
        return np.all((q >= self.lower) & (q <= self.upper), axis=1)

    def free(self, q: np.ndarray) -> np.ndarray:
        """(N,) bool: within the joint limits, margin kept from every obstacle, no self
        contact (sphere model)."""
        obstacle, _, own = self.gaps(q)
        return self.within_limits(q) & (obstacle >= self.margin) & (own >= 0.0)

    def free_along(self, q: np.ndarray) -> np.ndarray:
        """`free` for configurations in sequence (edges' checked points), with the same
        answer: per block of them, the links (per obstacle) and pairs whose trajc.broadphase
        bound keeps the margin (apart, for a pair) need no closer look; the others are
        computed at the block's configurations, placed once."""
        n, n_links = len(q), len(self.body.links)
        frames = [np.broadcast_to(f, (n, 4, 4)) for f in self.frames]
        zeros = [np.zeros(n) for _ in self.obstacles]
        bb = broadphase.bounds(
            self.robot,
            self.body,
            q,
            np.zeros((n, n_links)),
            self.obstacles,
            frames,
            zeros,
            self.pairs,
        )
        size = bb.stops - bb.starts
        near_obstacle = np.repeat(bb.obstacle < self.margin, size, axis=1)  # (O, N, L)
        near_pair = np.repeat(bb.pair < 0.0, size, axis=0)  # (N, P)
        out = self.within_limits(q)
        rows = np.nonzero(out & (near_obstacle.any(axis=(0, 2)) | near_pair.any(axis=1)))[0]
        if not len(rows):
            return out
        pl = placement(
            self.body,
            *link_transforms(self.robot, self.body, q[rows]),
            np.zeros((len(rows), len(self.robot.chain))),
        )
        ok = np.ones(len(rows), dtype=bool)
        for k, o in enumerate(self.obstacles):
            at = [np.nonzero(near_obstacle[k, rows, link])[0] for link in range(n_links)]
            if any(len(a) for a in at):
                frame = np.broadcast_to(self.frames[k], (len(rows), 4, 4))
                g = obstacle_gaps(self.body, pl, o, frame, zeros[k][rows], self.margin, at)
                ok &= g.min(axis=1) >= self.margin
        if self.pairs.checked:
            at = [np.nonzero(near_pair[rows, p])[0] for p in range(len(self.pairs.checked))]
            ok &= pair_gaps(self.body, pl, self.pairs, at).min(axis=1) >= 0.0
        out[rows] = ok
        return out

    def distance(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """The metric d (bound on any sphere point's motion, m) between rows of a and b."""
        return np.abs(a - b) @ self.lever


def free_space(
    robot: Robot,
    body: Body,
    obstacles: tuple[Obstacle, ...],
    station: Station,
    pairs: Pairs,
    margin: float,
    lower: np.ndarray,
    upper: np.ndarray,
) -> FreeSpace:
    """The free space of a task; ρ_j per actuated joint from the body's reach (a mimic
    joint's lever counts on its leader, times its multiplier)."""
    index = {name: k for k, name in enumerate(robot.actuated)}
    lever = np.zeros(robot.n_joints)
    for c, name in enumerate(robot.chain):
        joint = robot.joint(name)
        rho = float(body.reach[c].max()) if body.reach.shape[1] else 0.0
        if joint.mimic is not None:
            lever[index[joint.mimic.leader]] += abs(joint.mimic.multiplier) * rho
        elif name in index:
            lever[index[name]] += rho
    lever = np.where(lever > 0, lever, 1e-3)  # a joint moving no sphere still moves
    frames = tuple(obstacle_poses(o, station, np.zeros(1))[0] for o in obstacles)
    return FreeSpace(robot, body, obstacles, frames, pairs, margin, lower, upper, lever)


@dataclass(frozen=True, slots=True)
class Settings:
    """`roadmap:` — samples, neighbours per node, the seed of the samples, Δ (m; 0: from the
    margin, see the module docstring)."""

    nodes: int = NODES
    neighbours: int = NEIGHBOURS
    seed: int = SEED
    resolution: float = 0.0


def resolution(settings: Settings, margin: float) -> float:
    if settings.resolution > 0:
        return settings.resolution
    return min(margin, RESOLUTION_M) if margin > 0 else RESOLUTION_M


@dataclass(frozen=True, slots=True)
class Found:
    """A path from start to goal: `path` (k, n_joints) with both ends, shortened; `raw` the
    roadmap's path before shortcutting; the roadmap's size; `failure`: why there is none
    (then path is empty)."""

    path: np.ndarray
    raw: np.ndarray
    nodes: int
    edges: int
    checked: int  # configurations collision-checked
    failure: str = ""


def edge_points(fs: FreeSpace, a: np.ndarray, b: np.ndarray, delta: float) -> np.ndarray:
    """The configurations (m, n_joints) an edge is checked at, both ends included."""
    steps = max(1, math.ceil(float(fs.distance(a[None], b[None])[0]) / delta))
    s = np.linspace(0.0, 1.0, steps + 1)[:, None]
    out = a + s * (b - a)
    out[-1] = b  # the end exactly
    return out


#: an edge's every COARSE-th checked configuration is looked at first, all edges of a batch
#: together: one in collision settles the edge (most tried edges collide), and only the
#: edges still free get the configurations between
COARSE = 8


def edges_free(fs: FreeSpace, edges: list[tuple[np.ndarray, np.ndarray]], delta: float):
    """Which edges are free (list of bool), checked in one batch, coarse to fine (see
    COARSE: the same answers as checking every configuration); and how many configurations
    the edges stand for (⌈d/Δ⌉ + 1 each, whether or not a collision found first spared
    the rest)."""
    if not edges:
        return [], 0
    points = [edge_points(fs, a, b, delta) for a, b in edges]
    coarse = [np.unique(np.r_[np.arange(0, len(p), COARSE), len(p) - 1]) for p in points]
    ok = fs.free(np.concatenate([p[c] for p, c in zip(points, coarse)]))
    alive, k = [], 0
    for c in coarse:
        alive.append(bool(ok[k : k + len(c)].all()))
        k += len(c)
    rest = [np.setdiff1d(np.arange(len(p)), c) for p, c in zip(points, coarse)]
    todo = [i for i, good in enumerate(alive) if good and len(rest[i])]
    if todo:
        ok = fs.free_along(np.concatenate([points[i][rest[i]] for i in todo]))
        k = 0
        for i in todo:
            alive[i] = bool(ok[k : k + len(rest[i])].all())
            k += len(rest[i])
    return alive, sum(len(p) for p in points)


class Roadmap:
    """A task's roadmap, shared by the segments that plan in one free space with the same
    settings: its free samples (drawn and checked once, on first use) and what is known of
    the edges between two samples (checked once: free or not, keyed by the samples'
    indices). Start and goal, and their edges, belong to each search. Deterministic: the
    answers are those of a roadmap built afresh, only not computed twice."""

    def __init__(self, fs: FreeSpace, settings: Settings) -> None:
        self.fs, self.settings = fs, settings
        self._samples: np.ndarray | None = None
        self.known: dict[tuple[int, int], bool] = {}

    def knows(self, edge: tuple[int, int]) -> bool:
        """Whether an edge of a search's graph (nodes 0, 1: start and goal; i ≥ 2: sample
        i − 2) joins two samples already checked."""
        return edge[0] >= 2 and (edge[0] - 2, edge[1] - 2) in self.known

    def samples(self) -> tuple[np.ndarray, int]:
        """The free samples (k, n_joints), and how many configurations that checked now
        (the first time: `nodes`; then 0)."""
        if self._samples is not None:
            return self._samples, 0
        fs, settings = self.fs, self.settings
        rng = np.random.default_rng(settings.seed)
        drawn = rng.uniform(fs.lower, fs.upper, size=(settings.nodes, len(fs.lower)))
        self._samples = drawn[fs.free(drawn)]
        return self._samples, settings.nodes


def plan(
    fs: FreeSpace,
    start: np.ndarray,
    goal: np.ndarray,
    settings: Settings,
    roadmap: Roadmap | None = None,
) -> Found:
    """The shortest roadmap path from start to goal, shortened (see the module docstring);
    the straight segment when it is free (no vias). `roadmap`: one shared with the task's
    other segments (Roadmap), else a fresh one."""
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import dijkstra
    from scipy.spatial import cKDTree

    delta = resolution(settings, fs.margin)
    ends = np.stack([start, goal])
    ends_free = fs.free(ends)
    if not ends_free.all():
        which = " and ".join(n for n, ok in zip(("start", "goal"), ends_free) if not ok)
        return Found(np.empty((0, len(start))), np.empty((0, len(start))), 0, 0, 2, which)
    direct, checked = edges_free(fs, [(start, goal)], delta)
    if direct[0]:
        return Found(ends, ends, 2, 1, checked)
    if roadmap is None:
        roadmap = Roadmap(fs, settings)
    samples, count = roadmap.samples()
    checked += count
    q = np.concatenate([ends, samples])  # 0: start, 1: goal, i ≥ 2: sample i − 2
    n = len(q)
    k = min(settings.neighbours + 1, n)
    tree = cKDTree(q * fs.lever)
    dist, nearest = tree.query(q * fs.lever, k=k, p=1)
    pairs: dict[tuple[int, int], float] = {}
    for i in range(n):
        for d, j in zip(np.atleast_1d(dist[i]), np.atleast_1d(nearest[i])):
            if j != i:
                pairs[(min(i, int(j)), max(i, int(j)))] = float(d)
    edges = list(pairs)  # insertion order: the graph's, search after search
    first = np.array([e[0] for e in edges], dtype=np.int64)
    second = np.array([e[1] for e in edges], dtype=np.int64)
    weight = np.array([pairs[e] for e in edges])
    # what the shared roadmap knows of edges between two samples (node i ≥ 2: sample i − 2)
    known = {e: roadmap.known[(e[0] - 2, e[1] - 2)] for e in edges if roadmap.knows(e)}
    alive = np.array([known.get(e, True) for e in edges], dtype=bool)
    index = {e: i for i, e in enumerate(edges)}
    raw_index: list[int] | None = None
    for _ in range(SEARCHES):
        live = np.nonzero(alive)[0]
        if not len(live):
            break
        rows = np.concatenate([first[live], second[live]])
        cols = np.concatenate([second[live], first[live]])
        weights = np.concatenate([weight[live], weight[live]])
        graph = csr_matrix((weights, (rows, cols)), shape=(n, n))
        _, pred = dijkstra(graph, directed=False, indices=0, return_predecessors=True)
        if pred[1] < 0:
            break
        path = [1]
        while path[-1] != 0:
            path.append(int(pred[path[-1]]))
        path.reverse()
        todo = [(a, b) for a, b in itertools.pairwise(path) if (min(a, b), max(a, b)) not in known]
        ok, count = edges_free(fs, [(q[a], q[b]) for a, b in todo], delta)
        checked += count
        for (a, b), good in zip(todo, ok):
            e = (min(a, b), max(a, b))
            known[e] = good
            alive[index[e]] = good
            if e[0] >= 2:
                roadmap.known[(e[0] - 2, e[1] - 2)] = good
        if all(ok):
            raw_index = path
            break
    if raw_index is None:
        enclosed = [
            name
            for name, node in (("start", 0), ("goal", 1))
            if not alive[(first == node) | (second == node)].any()
        ]
        why = "no path" + (f"; {' and '.join(enclosed)} enclosed" if enclosed else "")
        return Found(
            np.empty((0, len(start))), np.empty((0, len(start))), n, len(pairs), checked, why
        )
    raw = q[raw_index]
    short, count = shortcut(fs, raw, delta)
    return Found(short, raw, n, len(pairs), checked + count)


def shortcut(fs: FreeSpace, path: np.ndarray, delta: float) -> tuple[np.ndarray, int]:
    """Greedy shortcutting, twice: from each kept configuration the farthest later one joined
    to it by a free (checked) edge (tried SHORTCUT_BATCH at a time, farthest first); then the
    same over the result with every edge cut in SHORTCUT_SPLIT, so corners can be cut inside
    an edge; the shorter in the metric is kept. Every edge of the result is checked."""
    first, checked = _greedy(fs, path, delta)
    if len(first) <= 2:
        return first, checked
    s = np.arange(SHORTCUT_SPLIT)[:, None] / SHORTCUT_SPLIT
    dense = np.concatenate([*(a + s * (b - a) for a, b in itertools.pairwise(first)), first[-1:]])
    second, count = _greedy(fs, dense, delta)
    return (second if _length(fs, second) < _length(fs, first) else first), checked + count


def _length(fs: FreeSpace, path: np.ndarray) -> float:
    return float(fs.distance(path[1:], path[:-1]).sum())


def _greedy(fs: FreeSpace, path: np.ndarray, delta: float) -> tuple[np.ndarray, int]:
    kept = [0]
    checked = 0
    while kept[-1] < len(path) - 1:
        i = kept[-1]
        later = list(range(len(path) - 1, i + 1, -1))
        chosen = i + 1  # the path's own edge: free
        for k in range(0, len(later), SHORTCUT_BATCH):
            tried = later[k : k + SHORTCUT_BATCH]
            ok, count = edges_free(fs, [(path[i], path[j]) for j in tried], delta)
            checked += count
            good = next((j for j, free in zip(tried, ok) if free), None)
            if good is not None:
                chosen = good
                break
        kept.append(chosen)
    return path[kept], checked
