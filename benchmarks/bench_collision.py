"""Benchmark (run by hand): collision checking of a 10,001-set-point Panda program (10 s at
1 kHz, joint space) against 10 obstacles and itself: trajc's batched sphere check (swept
margin and the exact confirmation included) next to a Python loop of coal distances over the
same configurations and the URDF's exact collision shapes, in the same process.

    python benchmarks/bench_collision.py [--repeat 5] [--every 10]

The coal loop is given the link poses (its FK costs nothing here) and is timed on every
`every`-th configuration; both are reported per configuration. "missed" counts the
configurations where coal finds a link within the margin of an obstacle (or two checked links
touching) that trajc's spheres did not flag: it must be 0.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import coal
import numpy as np

from trajc import collision, compiler, exact, sphere_gaps
from trajc.errors import Span
from trajc.geometry import Box, Cylinder, Sphere

ROOT = Path(__file__).resolve().parent.parent
TASK = """
robot: {robot}
controller: {{rate: 1000}}
start: {{joints: [0, -0.5, 0, -2.2, 0, 1.8, 0.8]}}
defaults: {{scheme: quintic}}
waypoints:
  - {{joints: [0.9, 0.2, 0.1, -1.8, 0.2, 2.2, 0.8], duration: 2.0}}
  - {{joints: [0.9, 0.5, 0.1, -1.6, 0.2, 2.4, 0.8], duration: 2.0}}
  - {{joints: [-0.8, 0.1, -0.2, -2.0, -0.3, 2.0, 0.2], duration: 2.0}}
  - {{joints: [-0.8, 0.5, -0.2, -1.7, -0.3, 2.3, 0.2], duration: 2.0}}
  - {{joints: [0, -0.5, 0, -2.2, 0, 1.8, 0.8], duration: 2.0}}
"""


def pose(x: float, y: float, z: float) -> np.ndarray:
    out = np.eye(4)
    out[:3, 3] = [x, y, z]
    return out


OBSTACLES = (
    ("table", Box((0.8, 1.4, 0.04)), pose(0.75, 0.0, 0.10)),
    ("fixture_left", Box((0.12, 0.12, 0.25)), pose(0.55, 0.45, 0.245)),
    ("fixture_right", Box((0.12, 0.12, 0.25)), pose(0.55, -0.45, 0.245)),
    ("post", Cylinder(0.04, 1.2), pose(-0.45, 0.35, 0.6)),
    ("column", Cylinder(0.08, 1.5), pose(-0.5, -0.5, 0.75)),
    ("lamp", Sphere(0.08), pose(0.3, 0.0, 1.25)),
    ("ball", Sphere(0.05), pose(0.6, 0.0, 0.35)),
    ("wall", Box((0.02, 2.0, 1.5)), pose(-0.7, 0.0, 0.75)),
    ("shelf", Box((0.3, 0.3, 0.02)), pose(0.2, 0.7, 0.8)),
    ("camera", Box((0.08, 0.12, 0.06)), pose(0.45, 0.0, 0.95)),
)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--every", type=int, default=10)
    parser.add_argument("--margin", type=float, default=0.01)
    args = parser.parse_args()
    task = Path("/tmp/trajc_bench_collision.yaml")
    task.write_text(TASK.format(robot=ROOT / "robots" / "panda.urdf"))
    compiled = compiler.compile_task(task)
    traj, robot, station = compiled.trajectory, compiled.robot, compiled.plan.station
    obstacles = tuple(
        collision.Obstacle(n, s, p, "base", False, Span("bench")) for n, s, p in OBSTACLES
    )
    settings = collision.Settings(margin=args.margin)
    body = collision.load_body(robot)
    t0 = time.perf_counter()
    pairs = collision.self_pairs(robot, body, settings)
    pairs_time = time.perf_counter() - t0
    t = np.arange(round(traj.duration * traj.rate) + 1) / traj.rate
    n = len(t)

    ours, ours_cpu, report = [], [], None
    for _ in range(args.repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        report = collision.check(traj, robot, body, obstacles, settings, station, pairs)
        ours.append((time.perf_counter() - t0) / n)
        ours_cpu.append((time.process_time() - c0) / n)
    assert report is not None

    # the reference: coal on the URDF's shapes, every `every`-th configuration
    sub = t[:: args.every]
    poses = collision.link_poses(robot, body, traj.sample(sub))
    shapes = [
        [(exact.coal_shape(p.shape), p.pose) for p in body.geometry[link]] for link in body.links
    ]
    geoms = [(exact.coal_shape(s), p) for _, s, p in OBSTACLES]
    request = coal.DistanceRequest()

    def tf(m: np.ndarray):
        return coal.Transform3s(m[:3, :3].copy(), m[:3, 3].copy())

    obstacle_tf = [(g, tf(p)) for g, p in geoms]

    def loop() -> tuple[np.ndarray, np.ndarray]:
        worst_obstacle = np.full(len(sub), np.inf)
        worst_self = np.full(len(sub), np.inf)
        for k in range(len(sub)):
            placed = [
                [(g, tf(poses[k, li] @ local)) for g, local in link]
                for li, link in enumerate(shapes)
            ]
            for link in placed:
                for g, a in link:
                    for h, b in obstacle_tf:
                        d = coal.distance(g, a, h, b, request, coal.DistanceResult())
                        worst_obstacle[k] = min(worst_obstacle[k], d)
            for la, lc in pairs.checked:
                for g, a in placed[la]:
                    for h, b in placed[lc]:
                        d = coal.distance(g, a, h, b, request, coal.DistanceResult())
                        worst_self[k] = min(worst_self[k], d)
        return worst_obstacle, worst_self

    theirs, theirs_cpu = [], []
    for _ in range(max(1, args.repeat // 2)):
        t0, c0 = time.perf_counter(), time.process_time()
        exact_obstacle, exact_self = loop()
        theirs.append((time.perf_counter() - t0) / len(sub))
        theirs_cpu.append((time.process_time() - c0) / len(sub))

    # no contact missed: every sub-sampled configuration coal finds within the margin must
    # have been flagged by the spheres (their per-set-point least clearance below the margin)
    gaps_o, gaps_s = _sphere_gaps(traj, robot, body, obstacles, station, pairs, t, args.margin)
    k = np.arange(0, n, args.every)
    missed = int(np.sum((exact_obstacle < args.margin) & (gaps_o[k] >= args.margin)))
    missed += int(np.sum((exact_self < 0) & (gaps_s[k] >= 0)))

    m_ours, m_theirs = statistics.median(ours), statistics.median(theirs)
    print(
        f"collision check, panda ({len(body.spheres.radii)} spheres, {len(pairs.checked)} "
        f"self pairs), {n} set-points × {len(obstacles)} obstacles + self, margin "
        f"{args.margin * 1e3:g} mm"
    )
    print(f"  self-collision pair sampling (once per robot): {pairs_time * 1e3:.1f} ms")
    print(
        f"  trajc batched spheres + swept + exact confirmation: {m_ours * 1e6:.2f} µs/config "
        f"(median of {len(ours)}; {len(report.contacts)} contacts, {report.dismissed} "
        "set-points dismissed by coal)"
    )
    print(
        f"  coal loop on the URDF shapes: {m_theirs * 1e6:.1f} µs/config "
        f"(median of {len(theirs)}, {len(sub)} configurations)"
    )
    c_ours, c_theirs = statistics.median(ours_cpu), statistics.median(theirs_cpu)
    print(
        f"  process CPU time (less sensitive to a shared machine's load): trajc "
        f"{c_ours * 1e6:.2f} µs/config, coal {c_theirs * 1e6:.1f} µs/config"
    )
    print(
        f"  ratio: {m_theirs / m_ours:.1f}× faster (CPU time {c_theirs / c_ours:.1f}×); "
        f"missed contacts: {missed}"
    )
    print(
        f"  least clearance: coal {exact_obstacle.min() * 1e3:.1f} mm (obstacles), "
        f"{exact_self.min() * 1e3:.1f} mm (self); spheres ≥ {gaps_o.min() * 1e3:.1f} mm, "
        f"{gaps_s.min() * 1e3:.1f} mm"
    )


def _sphere_gaps(traj, robot, body, obstacles, station, pairs, t, margin):
    """trajc's per-set-point least gaps (obstacles, self), swept inflation included."""
    poses = collision.link_poses(robot, body, traj.sample(t))
    frames = [collision.obstacle_poses(o, station, t) for o in obstacles]
    moving = [np.zeros(len(t)) for _ in obstacles]
    steps = collision.swept_steps(traj, robot, t)
    link_gaps, pair_gaps = sphere_gaps.sphere_gaps(
        body, poses, steps, obstacles, frames, moving, pairs, margin
    )
    obstacle = np.min([g.min(axis=1) for g in link_gaps], axis=0)
    return obstacle, pair_gaps.min(axis=1) if pair_gaps.shape[1] else np.full(len(t), np.inf)


if __name__ == "__main__":
    main()
