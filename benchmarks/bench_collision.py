"""Benchmark (run by hand): collision checking of a 10,001-set-point Panda program (10 s at
1 kHz, joint space) against 10 obstacles and itself: trajc's batched sphere check (swept
margin and the exact confirmation included) next to Python loops of coal distances over the
same configurations, in the same process:

- the issue's reference: coal distances on the Panda's convex collision hulls, those of
  example-robot-data's panda_description (meshes/collision/link0–7.stl, their convex hulls
  by qhull; its link frames are the bundled panda.urdf's), each link against each obstacle
  and the checked link pairs, looped in C++ by pinocchio's computeDistances (its FK included);
- the same queries looped in Python (coal.distance per query);
- coal on the bundled URDF's own collision primitives, looped in Python (the geometry trajc's
  spheres contain, and the one the "missed" count compares with).

    python benchmarks/bench_collision.py [--repeat 5] [--every 10]

The Python loops are given the link poses (trajc's FK, not timed); the coal loops are timed
on every `every`-th configuration; all are reported per configuration, wall and process CPU time,
medians. trajc's check limits BLAS to one thread itself (trajc.blas); the same check with
numpy's default BLAS threads is timed beside it. "missed" counts the configurations where
coal finds a link within the margin of an obstacle (or two checked links touching) on the
URDF's primitives that trajc's spheres did not flag: it must be 0.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import coal
import numpy as np
from threadpoolctl import threadpool_info

from trajc import cell, collision, compiler, exact, link_pairs, robot_body, sphere_gaps
from trajc.errors import Span
from trajc.geometry import Box, Cylinder, Mesh, Sphere, link_geometry

ROOT = Path(__file__).resolve().parent.parent
ERD = (
    Path(coal.__file__).resolve().parents[4]
    / "share/example-robot-data/robots/panda_description/urdf/panda.urdf"
)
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
    obstacles = tuple(cell.Obstacle(n, s, p, "base", False, Span("bench")) for n, s, p in OBSTACLES)
    settings = cell.CollisionSettings(margin=args.margin)
    body = collision.load_body(robot)
    t0 = time.perf_counter()
    pairs = link_pairs.self_pairs(robot, body, settings)
    pairs_time = time.perf_counter() - t0
    t = np.arange(round(traj.duration * traj.rate) + 1) / traj.rate
    n = len(t)

    def ours(check) -> tuple[list[float], list[float], collision.Report]:
        wall, cpu, report = [], [], None
        for _ in range(args.repeat):
            t0, c0 = time.perf_counter(), time.process_time()
            report = check(traj, robot, body, obstacles, settings, station, pairs)
            wall.append((time.perf_counter() - t0) / n)
            cpu.append((time.process_time() - c0) / n)
        assert report is not None
        return wall, cpu, report

    ours_wall, ours_cpu, report = ours(collision.check)
    # the same check without its BLAS limit (collision.check is wrapped by one_blas_thread)
    default_wall, default_cpu, _ = ours(collision.check.__wrapped__)  # type: ignore[attr-defined]

    sub = t[:: args.every]
    poses = robot_body.link_poses(robot, body, traj.sample(sub))
    obstacle_tf = [(exact.coal_shape(s), _tf(p)) for _, s, p in OBSTACLES]
    primitives = [
        [(exact.coal_shape(p.shape), p.pose) for p in body.geometry[link]] for link in body.links
    ]
    hulls = _hulls(body)

    def timed(shapes):
        wall, cpu = [], []
        for _ in range(max(1, args.repeat // 2)):
            t0, c0 = time.perf_counter(), time.process_time()
            worst = _coal_loop(shapes, obstacle_tf, pairs, poses)
            wall.append((time.perf_counter() - t0) / len(sub))
            cpu.append((time.process_time() - c0) / len(sub))
        return statistics.median(wall), statistics.median(cpu), worst

    pin_wall, pin_cpu, (pin_obstacle, pin_self) = _pinocchio(
        robot, body, pairs, traj.sample(sub), max(1, args.repeat // 2)
    )
    hull_wall, hull_cpu, (hull_obstacle, hull_self) = timed(hulls)
    prim_wall, prim_cpu, (exact_obstacle, exact_self) = timed(primitives)

    # no contact missed: every sub-sampled configuration coal finds within the margin (on
    # the URDF's primitives) must have been flagged by the spheres (their per-set-point
    # least clearance below the margin)
    gaps_o, gaps_s = _sphere_gaps(traj, robot, body, obstacles, station, pairs, t, args.margin)
    k = np.arange(0, n, args.every)
    missed = int(np.sum((exact_obstacle < args.margin) & (gaps_o[k] >= args.margin)))
    missed += int(np.sum((exact_self < 0) & (gaps_s[k] >= 0)))

    m_wall, m_cpu = statistics.median(ours_wall), statistics.median(ours_cpu)
    blas = [lib for lib in threadpool_info() if lib["user_api"] == "blas"]
    queries_hull = sum(len(x) for x in hulls) * len(OBSTACLES) + len(pairs.checked)
    queries_prim = sum(len(x) for x in primitives) * len(OBSTACLES) + sum(
        len(primitives[a]) * len(primitives[c]) for a, c in pairs.checked
    )
    print(
        f"collision check, panda ({len(body.spheres.radii)} spheres, {len(pairs.checked)} "
        f"self pairs), {n} set-points × {len(obstacles)} obstacles + self, margin "
        f"{args.margin * 1e3:g} mm; per configuration, median wall / process CPU time"
    )
    print(f"  self-collision pair sampling (once per robot): {pairs_time * 1e3:.1f} ms")
    print(
        f"  trajc batched spheres + swept + exact confirmation: {m_wall * 1e6:.2f} µs wall, "
        f"{m_cpu * 1e6:.2f} µs CPU (median of {len(ours_wall)}; {len(report.contacts)} "
        f"contacts, {report.dismissed} set-points dismissed by coal)"
    )
    print(
        f"    the same without its BLAS limit ({_describe(blas)}): "
        f"{statistics.median(default_wall) * 1e6:.2f} µs wall, "
        f"{statistics.median(default_cpu) * 1e6:.2f} µs CPU"
    )
    for name, wall, cpu, queries in (
        ("the reference: coal on the convex hulls, pinocchio", pin_wall, pin_cpu, queries_hull),
        ("coal on the convex hulls, Python loop", hull_wall, hull_cpu, queries_hull),
        ("coal on the URDF's primitives, Python loop", prim_wall, prim_cpu, queries_prim),
    ):
        print(
            f"  {name}: {wall * 1e6:.1f} µs wall, {cpu * 1e6:.1f} µs CPU ({queries} distance "
            f"queries per configuration, {len(sub)} configurations); trajc "
            f"{wall / m_wall:.1f}× faster (CPU {cpu / m_cpu:.1f}×)"
        )
    print(f"  missed contacts (against the primitives): {missed}")
    print(
        f"  least clearance: coal {exact_obstacle.min() * 1e3:.1f} mm (obstacles), "
        f"{exact_self.min() * 1e3:.1f} mm (self) on the primitives, "
        f"{hull_obstacle.min() * 1e3:.1f} mm, {hull_self.min() * 1e3:.1f} mm on the hulls "
        f"(pinocchio {pin_obstacle.min() * 1e3:.1f} mm, {pin_self.min() * 1e3:.1f} mm); "
        f"spheres ≥ {gaps_o.min() * 1e3:.1f} mm, {gaps_s.min() * 1e3:.1f} mm"
    )


def _tf(m: np.ndarray):
    return coal.Transform3s(m[:3, :3].copy(), m[:3, 3].copy())


def _hulls(body: robot_body.Body) -> list[list[tuple[object, np.ndarray]]]:
    """Per body link, the convex hulls (coal.Convex, qhull) of example-robot-data's Panda
    collision meshes of that link, with their poses in the link frame."""
    package = ERD.parents[3]  # the folder holding the package example-robot-data
    geometry = link_geometry(ERD, (package,))
    out = []
    for link in body.links:
        placed = []
        for p in geometry.get(link, ()):
            assert isinstance(p.shape, Mesh)
            bvh = exact.coal_shape(p.shape)
            bvh.buildConvexHull(True, "Qt")
            placed.append((bvh.convex, p.pose))
        out.append(placed)
    return out


def _pinocchio(robot, body: robot_body.Body, pairs: link_pairs.Pairs, q: np.ndarray, repeat: int):
    """pinocchio's computeDistances over example-robot-data's Panda with its body links'
    meshes as convex hulls, the obstacles fixed to the world and one collision pair per
    link and obstacle and per checked link pair: (median wall, median CPU) s per
    configuration, and per configuration the least distance to the obstacles and between
    the links."""
    import pinocchio as pin

    model = pin.buildModelFromUrdf(str(ERD))
    geometry = pin.buildGeomFromUrdf(
        model, str(ERD), pin.GeometryType.COLLISION, package_dirs=[str(ERD.parents[4])]
    )
    index = {}
    for k, g in enumerate(geometry.geometryObjects):
        if g.name.rsplit("_", 1)[0] in body.links and isinstance(g.geometry, coal.BVHModelBase):
            g.geometry.buildConvexHull(True, "Qt")
            g.geometry = g.geometry.convex
            index[g.name.rsplit("_", 1)[0]] = k
    assert set(index) == set(body.links), index
    obstacle_pairs = []
    for name, shape, pose in OBSTACLES:
        placed = pin.GeometryObject(
            name, 0, pin.SE3(pose[:3, :3], pose[:3, 3]), exact.coal_shape(shape)
        )
        o = geometry.addGeometryObject(placed)
        for link in body.links:
            obstacle_pairs.append(len(geometry.collisionPairs))
            geometry.addCollisionPair(pin.CollisionPair(index[link], o))
    self_pairs = []
    for a, c in pairs.checked:
        self_pairs.append(len(geometry.collisionPairs))
        geometry.addCollisionPair(pin.CollisionPair(index[body.links[a]], index[body.links[c]]))
    data, gdata = model.createData(), pin.GeometryData(geometry)
    configurations = np.zeros((len(q), model.nq))
    for j, name in enumerate(robot.actuated):
        configurations[:, model.joints[model.getJointId(name)].idx_q] = q[:, j]
    wall, cpu = [], []
    for _ in range(repeat):  # the distances only (reading them back is Python's work)
        t0, c0 = time.perf_counter(), time.process_time()
        for qk in configurations:
            pin.computeDistances(model, data, geometry, gdata, qk)
        wall.append((time.perf_counter() - t0) / len(q))
        cpu.append((time.process_time() - c0) / len(q))
    worst_obstacle = np.full(len(q), np.inf)
    worst_self = np.full(len(q), np.inf)
    for k, qk in enumerate(configurations):
        pin.computeDistances(model, data, geometry, gdata, qk)
        d = np.array([r.min_distance for r in gdata.distanceResults])
        worst_obstacle[k] = d[obstacle_pairs].min()
        worst_self[k] = d[self_pairs].min() if self_pairs else np.inf
    return statistics.median(wall), statistics.median(cpu), (worst_obstacle, worst_self)


def _coal_loop(shapes, obstacle_tf, pairs: link_pairs.Pairs, poses: np.ndarray):
    """Per configuration, the least coal distance of the links' `shapes` (per link, (coal
    geometry, pose in the link frame)) to the obstacles, and between the checked pairs."""
    request = coal.DistanceRequest()
    worst_obstacle = np.full(len(poses), np.inf)
    worst_self = np.full(len(poses), np.inf)
    for k in range(len(poses)):
        placed = [
            [(g, _tf(poses[k, li] @ local)) for g, local in link] for li, link in enumerate(shapes)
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


def _describe(blas: list[dict]) -> str:
    return ", ".join(f"{lib['prefix']} {lib['num_threads']} threads" for lib in blas)


def _sphere_gaps(traj, robot, body, obstacles, station, pairs, t, margin):
    """trajc's per-set-point least gaps (obstacles, self), swept inflation included."""
    poses = robot_body.link_poses(robot, body, traj.sample(t))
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
