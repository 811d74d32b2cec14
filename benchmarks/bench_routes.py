"""Benchmark (run by hand): how far the choice of the roadmap's route (which way around the
obstacles) could shorten Method I's TCP path, on bench_waypoints' scenes, and what it costs.

    python benchmarks/bench_routes.py [--seeds 5] [--routes 4] [--weight 0.2]
        [--vertex-weight 0.5] [--scenes ...]

Per scene and roadmap seed: trajc.roadmap.plan's search replayed on a roadmap of its own (the
same samples, end samples and lazy checks; its route is checked to be plan()'s raw path), then
`--routes` − 1 further routes of that roadmap, each found by the same lazy search with the
edges at the inner nodes of the routes found so far weighted PENALTY times more per route
they lie on (a penalty method: each new route keeps off the nodes of the last, so it goes
another way where there is one; its edges are checked like any route's; a route found
again is not counted). Every route is shortened by trajc.shortcut (the roadmap's seed) and
measured as bench_waypoints measures: joint length Σ|Δq|₂ rad, TCP length m along the
straight joint-space edges (the task's tool offset).

Prints per scene the medians over the seeds of TCP m / joint rad for
  shortest   the shortest route, shortened: plan()'s path (today's Method I);
  chosen     the route whose shortened path has the least TCP length + `--weight` × its
             metric length (m, the roadmap's d), ties by joint length;
  by vertex  the route chosen the same way (`--vertex-weight`) from only the shortening's
             first stage (the fewest-vertex shortest subsequence: a fraction of a
             shortening's checks), then shortened in full;
  least TCP  the least TCP length of any route's shortened path (the most a choice among
             these routes could give);
and the median CPU ms of plan() alone and of what `chosen` adds (the further searches and
shortenings), and `by vertex` (the further searches and every route's first stage), each
with its ratio to plan()'s. References to compare with: bench_waypoints' OMPL rows.

What it showed (issue 18's goal, TCP ≤ OMPL RRT-Connect's with the joint length kept, 5
seeds, 4 routes): `chosen` reaches OMPL's TCP on wall, tall wall and shelf and shortens the
joint length on most scenes, but at about 3× plan()'s CPU (every route shortened); `by
vertex` costs 1.2–1.9× and misses wall; and no choice reaches table pick's (OMPL Δ 0.741
m, `least TCP` 0.782 m): its goal has one free roadmap edge on 4 of 5 seeds, every route
ends through that node and most shorten to the same path.
"""

from __future__ import annotations

import argparse
import itertools
import statistics
import time
from dataclasses import dataclass, replace

import bench_waypoints as bw
import numpy as np

from trajc import compiler, edge_checks, free_space, roadmap
from trajc.shortcut import _reduced, shortcut

PENALTY = 3.0  # an inner node's edges weigh this much more per route found through it


def tcp_length(t, r, fs, path: np.ndarray) -> float:
    """The TCP's travel (m) along the path's straight joint-space edges, at their checked
    configurations (bench_waypoints.measure's)."""
    delta = free_space.resolution(t.roadmap, fs.margin)
    dense = np.concatenate(
        [edge_checks.edge_points(fs, a, b, delta) for a, b in itertools.pairwise(path)]
    )
    tcp = (r.fk(dense) @ t.tool_offset)[:, :3, 3]
    return float(np.linalg.norm(np.diff(tcp, axis=0), axis=1).sum())


def joint_length(path: np.ndarray) -> float:
    return float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())


def searched(fs, start, goal, settings):
    """trajc.roadmap.plan's search (its uniform roadmap grown while no path is found, then
    samples about the cut-off ends), replayed: the search and its route (node indices)."""
    delta = free_space.resolution(settings, fs.margin)
    ends = np.stack([start, goal])
    shared = roadmap.Roadmap(fs, settings)
    size = min(settings.nodes, roadmap.FIRST_NODES)
    while True:
        samples, _ = shared.samples(size)
        search = roadmap._Search(fs, shared, np.concatenate([ends, samples]), delta)
        route, _ = search.run()
        if route is not None or search.enclosed() or size >= settings.nodes:
            break
        size = min(2 * size, settings.nodes)
    for round_ in range(roadmap.END_ROUNDS):
        if route is not None or not (cut := search.cut_off()):
            break
        parts = [np.isfinite(search.dist[end]) for end in (0, 1)]
        for end in cut:
            centres = search.q[np.nonzero(parts[end])[0]]
            drawn = roadmap._end_samples(fs, centres, settings.seed, round_, end)
            search.add(drawn[fs.free(drawn)], np.nonzero(parts[1 - end])[0])
        search.look_across()
        route, _ = search.run()
    return search, route


def further_routes(search, first: list[int], routes: int) -> list[list[int]]:
    """The first route and up to routes − 1 other ones (see the module docstring): a search
    that finds a route already found (its nodes unavoidable: a goal with one free edge)
    penalises it again and counts as a try, 2 × routes tries at most."""
    weight = search.both_weight.copy()
    penalty = np.ones(len(search.first))
    found, last = [first], first
    for _ in range(2 * routes):
        if len(found) >= routes or len(last) <= 2:
            break
        inner = np.array(last[1:-1])
        at = np.isin(search.first, inner) | np.isin(search.second, inner)
        penalty = np.where(at, penalty * PENALTY, penalty)
        search.both_weight = weight * penalty[search.both_edge]
        last, _ = search.run()
        search.both_weight = weight
        if last is None:
            break
        if last not in found:
            found.append(last)
    return found


@dataclass(frozen=True, slots=True)
class Shortened:
    """One route's shortened path measured: TCP m, joint rad, metric m; and the same of its
    shortening's first stage alone (the vertex subsequence)."""

    path: np.ndarray
    tcp: float
    joint: float
    metric: float
    vertex_tcp: float
    vertex_metric: float


def vertex_stage(fs, path: np.ndarray, delta: float) -> np.ndarray:
    """The shortening's first stage alone (trajc.shortcut._reduced, checked lazily)."""
    stage = _reduced(fs, path)
    if stage is None:
        return path
    state, *_ = edge_checks.settle(fs, stage.candidates, delta, stage.choose)
    return stage.result(state)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--routes", type=int, default=4)
    parser.add_argument("--weight", type=float, default=0.2, help="m of TCP per m of metric")
    parser.add_argument(
        "--vertex-weight", type=float, default=0.5, help="`by vertex`'s: its paths are longer"
    )
    parser.add_argument("--scenes", nargs="*", default=list(bw.SCENES), choices=list(bw.SCENES))
    args = parser.parse_args()
    session = compiler.Session(())
    import scipy.sparse.csgraph
    import scipy.spatial  # noqa: F401  imported before the clock runs

    print(
        f"{'scene':18} {'shortest':>13} {'chosen':>13} {'by vertex':>13} {'least TCP':>13}"
        f"   {'plan ms':>8} {'+chosen ms':>10} {'ratio':>6} {'+vertex ms':>10} {'ratio':>6}"
    )
    print(f"{'':18} (median TCP m / joint rad over the seeds; CPU ms median)")
    for name in args.scenes:
        t, r, fs, start, goal = bw.scene(name, session)
        rows: dict[str, list[tuple[float, float]]] = {
            k: [] for k in ("shortest", "chosen", "by vertex", "least TCP")
        }
        plan_cpu, extra_cpu, vertex_cpu = [], [], []
        for seed in range(args.seeds):
            settings = replace(t.roadmap, seed=seed)
            delta = free_space.resolution(settings, fs.margin)
            began = time.process_time()
            found = roadmap.plan(fs, start, goal, settings)
            plan_cpu.append(time.process_time() - began)
            if len(found.raw) <= 2:  # no path, or the straight segment: nothing to choose
                continue
            search, first = searched(fs, start, goal, settings)
            assert first is not None and np.array_equal(search.q[first], found.raw)
            began = time.process_time()
            routes = further_routes(search, first, args.routes)
            searches = time.process_time() - began
            paths = [found.path] + [
                shortcut(fs, search.q[route], delta, seed)[0] for route in routes[1:]
            ]
            extra_cpu.append(time.process_time() - began)
            began = time.process_time()
            vertices = [vertex_stage(fs, search.q[route], delta) for route in routes]
            vertex_cpu.append(searches + time.process_time() - began)
            measured = []
            for path, vertex in zip(paths, vertices):
                measured.append(
                    Shortened(
                        path,
                        tcp_length(t, r, fs, path),
                        joint_length(path),
                        float(fs.distance(path[1:], path[:-1]).sum()),
                        tcp_length(t, r, fs, vertex),
                        float(fs.distance(vertex[1:], vertex[:-1]).sum()),
                    )
                )
            w = args.weight
            chosen = min(measured, key=lambda m: (m.tcp + w * m.metric, m.joint))
            v = args.vertex_weight
            by_vertex = min(measured, key=lambda m: m.vertex_tcp + v * m.vertex_metric)
            least = min(measured, key=lambda m: (m.tcp, m.joint))
            for key, m in (
                ("shortest", measured[0]),
                ("chosen", chosen),
                ("by vertex", by_vertex),
                ("least TCP", least),
            ):
                rows[key].append((m.tcp, m.joint))

        def cell(values: list[tuple[float, float]]) -> str:
            if not values:
                return f"{'-':>13}"
            tcp = statistics.median(v[0] for v in values)
            joint = statistics.median(v[1] for v in values)
            return f"{tcp:6.3f}/{joint:6.3f}"

        plan_ms = statistics.median(plan_cpu) * 1e3
        extra_ms, vertex_ms = (
            statistics.median(x) * 1e3 if x else 0.0 for x in (extra_cpu, vertex_cpu)
        )
        print(
            f"{name:18} "
            + " ".join(f"{cell(v):>13}" for v in rows.values())
            + f"   {plan_ms:8.1f} {extra_ms:10.1f} {(plan_ms + extra_ms) / plan_ms:6.2f}"
            f" {vertex_ms:10.1f} {(plan_ms + vertex_ms) / plan_ms:6.2f}",
            flush=True,
        )


if __name__ == "__main__":
    main()
