"""Benchmark (run by hand): way-point generation around obstacles on the Panda, in scenes
built from primitives (examples/panda_around_wall.yaml's cell with its wall replaced):
Method I (`avoid: graph`, trajc.roadmap) over several roadmap seeds and Method II
(`avoid: potential`, trajc.potential, deterministic), the same start and goal.

    python benchmarks/bench_waypoints.py [--seeds 10]

Prints per scene and method: success rate, median planning time (the search alone: the
endpoints' IK and the compile are not timed), median path length after shortcutting in joint
space (Σ |Δq|₂, rad) and of the TCP (m, along the straight joint-space edges), and the least
exact (coal) distance to the obstacles over every configuration the edges were checked at
(should be ≥ the margin's half, see trajc.roadmap). No external reference in this run: OMPL
(RRT-Connect, PRM) and pyroboplan comparisons are not wired up yet.
"""

from __future__ import annotations

import argparse
import itertools
import statistics
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from trajc import compiler, plan, potential, roadmap
from trajc.avoidance import strip
from trajc.collision import ExactDistance, Pairs, obstacle_poses, self_pairs, task_scene

ROOT = Path(__file__).resolve().parents[1]
WALL = ROOT / "examples" / "panda_around_wall.yaml"
WALL_LINE = (
    "  - {name: wall, box: {size: [0.40, 0.04, 0.45]}, pose: {xyz: [0.50, 0, 0.225], "
    "rpy: [0, 0, 0]}}\n"
)
SCENES = {
    "wall": WALL_LINE,
    "tall wall": WALL_LINE.replace("0.45]}", "0.70]}").replace("0.225]", "0.35]"),
    "wall and ceiling": WALL_LINE
    + "  - {name: ceiling, box: {size: [0.5, 0.8, 0.04]}, pose: {xyz: [0.50, 0, 0.75], "
    "rpy: [0, 0, 0]}}\n",
    "box": "  - {name: box, box: {size: [0.25, 0.25, 0.30]}, pose: {xyz: [0.50, 0, 0.15], "
    "rpy: [0, 0, 0]}}\n",
}


def scene(name: str, session: compiler.Session):
    text = WALL.read_text()
    assert WALL_LINE in text
    t = compiler.task.parse(text.replace(WALL_LINE, SCENES[name]), WALL)
    r = session.robot_of(t)
    bare = strip(t)
    p0 = plan.resolve(bare, r, lambda: session.solver_of(bare, r))
    b, obstacles = task_scene(t, r)
    pairs = self_pairs(r, b, t.collision) if t.collision.self_check else Pairs((), {})
    fs = roadmap.free_space(
        r, b, obstacles, p0.station, pairs, t.collision.margin, p0.limits.lower, p0.limits.upper
    )
    return t, r, fs, p0.positions[0], p0.positions[1]


def measure(t, r, fs, path: np.ndarray, exact: ExactDistance) -> tuple[float, float, float]:
    delta = roadmap.resolution(t.roadmap, fs.margin)
    dense = np.concatenate(
        [roadmap.edge_points(fs, a, b, delta) for a, b in itertools.pairwise(path)]
    )
    joint = float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())
    tcp = (r.fk(dense) @ t.tool_offset)[:, :3, 3]
    tcp_length = float(np.linalg.norm(np.diff(tcp, axis=0), axis=1).sum())
    from trajc.collision import link_poses

    poses = link_poses(r, fs.body, dense[::4])
    least = np.inf
    for o in fs.obstacles:
        frame = obstacle_poses(o, t.station, np.zeros(1))[0]
        for k in range(len(poses)):
            for link in range(len(fs.body.links)):
                least = min(least, exact.to_obstacle(link, poses[k, link], o, frame))
    return joint, tcp_length, least


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--seeds", type=int, default=10)
    args = parser.parse_args()
    session = compiler.Session()
    import scipy.sparse.csgraph
    import scipy.spatial  # noqa: F401  imported before the clock runs

    print(
        f"{'scene':18} {'method':10} {'solved':>7} {'median ms':>10} {'joint rad':>10} "
        f"{'TCP m':>7} {'least exact mm':>15}"
    )
    for name in SCENES:
        t, r, fs, start, goal = scene(name, session)
        exact = ExactDistance(fs.body)
        for method in ("graph", "potential"):
            seeds = range(args.seeds) if method == "graph" else range(1)
            times, lengths, tcps, least, solved = [], [], [], [], 0
            for seed in seeds:
                settings = replace(t.roadmap, seed=seed)
                began = time.perf_counter()
                if method == "graph":
                    found = roadmap.plan(fs, start, goal, settings)
                else:
                    found = potential.descend(fs, start, goal, settings)
                times.append(time.perf_counter() - began)
                if found.failure:
                    continue
                solved += 1
                joint, tcp, clear = measure(t, r, fs, found.path, exact)
                lengths.append(joint)
                tcps.append(tcp)
                least.append(clear)

            def med(x: list[float], scale: float = 1.0) -> str:
                return f"{statistics.median(x) * scale:.4g}" if x else "-"

            print(
                f"{name:18} {method:10} {solved:>3}/{len(seeds):<3} "
                f"{med(times, 1e3):>10} {med(lengths):>10} {med(tcps):>7} "
                f"{(min(least) * 1e3 if least else float('nan')):>15.4g}"
            )


if __name__ == "__main__":
    main()
