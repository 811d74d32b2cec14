"""Benchmark (run by hand): way-point generation around obstacles on the Panda, in scenes
built from primitives (examples/panda_around_wall.yaml's robot, payload and margin, its
table and wall replaced by each scene's obstacles): wall, tall wall, wall and ceiling, box
(the wall task's start and goal), and in the style of MotionBenchMaker table pick (the hand
down between a box and a bottle on the table), shelf (horizontal into a cubby) and cage
(down through a slot in its top), each with fixed start and goal joint values (printed).
Method I (`avoid: graph`, trajc.roadmap) over several roadmap seeds and Method II
(`avoid: potential`, trajc.potential, deterministic), the same start and goal.

    python benchmarks/bench_waypoints.py [--seeds 10] [--urdf PANDA.urdf --package-path DIR]

Prints per scene and method: success rate, median planning time (the search alone: the
endpoints' IK and the compile are not timed; wall-clock, and the process's CPU time, which
a machine shared with other work inflates less), median path length after shortcutting in joint
space (Σ |Δq|₂, rad) and of the TCP (m, along the straight joint-space edges), and the least
exact (coal) distance to the obstacles over every configuration the edges were checked at
(should be ≥ the margin's half, see trajc.roadmap).

References in the same run, same scenes, start and goal (`--no-ompl` leaves them out): OMPL
2.0 (its nanobind Python bindings) RRT-Connect and PRM with an exact state validity checker,
pinocchio + coal (`pin.computeCollisions` on the URDF's collision shapes and the obstacles,
the task's margin as each robot–obstacle pair's security margin, the self-collision pairs
trajc checks), each followed by its `simplifySolution`; the motion validator's resolution
set so that no sphere point moves more than trajc's Δ between checked states (Δ/‖ρ‖₂ in
joint space), and, as OMPL users run it, at its default (1 % of the space's extent). OMPL's
generator is seeded once per run (ompl.util.RNG.setSeed(1); it cannot be reseeded once
sampling has begun), so each of its `--seeds` runs is a further draw of that stream; time
limit `--limit` s. `--scenes` picks scenes by name, `--methods` rows by name.

And pyroboplan 1.3.1's RRT-Connect and PRM (`Pyroboplan`: the same pinocchio models and
collision pairs, the obstacles grown by the margin; seeded per run; `--limit` s), each path
through its `shortcut_path`. Its 1.3.1 shortcut splices in one edge it never checked (it
checks q_low → q_high, then joins the vertex before q_low to q_high), so every edge of
every path it returns, as planned and shortcut, is checked again with the exact checker
above every Δ/‖ρ‖₂ rad, and the number refused is printed under its rows. pyroboplan is
not a dependency (its pins, pin==4.0.0, drake and matplotlib==3.10.9, conflict with
trajc's): install it by hand with `pip install --no-deps pyroboplan==1.3.1 && pip install
meshcat` (its planners import meshcat's visualisation); without them the script says so in
one line and leaves its rows out.
"""

from __future__ import annotations

import argparse
import itertools
import statistics
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from trajc import compiler, edge_checks, free_space, plan, potential, roadmap
from trajc.avoidance import strip
from trajc.collision import obstacle_poses, task_scene
from trajc.exact import ExactDistance
from trajc.link_pairs import Pairs, self_pairs

ROOT = Path(__file__).resolve().parents[1]
WALL = ROOT / "examples" / "panda_around_wall.yaml"
TABLE_LINE = (
    "  - {name: table, box: {size: [0.6, 1.2, 0.04]}, pose: {xyz: [0.50, 0, -0.02], "
    "rpy: [0, 0, 0]}}\n"
)
WALL_LINE = (
    "  - {name: wall, box: {size: [0.40, 0.04, 0.45]}, pose: {xyz: [0.50, 0, 0.225], "
    "rpy: [0, 0, 0]}}\n"
)


def _boxes(*rows: tuple[str, tuple[float, ...], tuple[float, ...]]) -> str:
    """Obstacle lines of boxes: (name, size (x, y, z) m, centre (x, y, z) m), axis-aligned."""
    return "".join(
        f"  - {{name: {name}, box: {{size: {list(size)}}}, pose: {{xyz: {list(xyz)}, "
        "rpy: [0, 0, 0]}}\n"
        for name, size, xyz in rows
    )


def _bars(*rows: tuple[str, float, float, float, float]) -> str:
    """Obstacle lines of upright cylinders: (name, radius, length, x, y) m, standing on the
    table (z from 0 to length)."""
    return "".join(
        f"  - {{name: {name}, cylinder: {{radius: {r}, length: {h}}}, pose: {{xyz: [{x}, {y}, "
        f"{h / 2}], rpy: [0, 0, 0]}}}}\n"
        for name, r, h, x, y in rows
    )


@dataclass(frozen=True, slots=True)
class Scene:
    """A benchmark problem: the obstacle lines that replace the wall cell's (table and wall,
    examples/panda_around_wall.yaml; same robot, payload, margin), and the start and goal
    joint values (rad, panda_joint1..7), or None for the wall task's own way-points (IK)."""

    obstacles: str
    start: tuple[float, ...] | None = None
    goal: tuple[float, ...] | None = None


# above the table, left of the scene's object, the hand down (TCP [0.40, -0.35, 0.35] m)
ABOVE_TABLE = (-0.766, -0.0645, 0.0462, -2.0866, 0.0033, 2.0221, 0.0641)
SCENES = {
    "wall": Scene(TABLE_LINE + WALL_LINE),
    "tall wall": Scene(
        TABLE_LINE + WALL_LINE.replace("0.45]}", "0.70]}").replace("0.225]", "0.35]")
    ),
    "wall and ceiling": Scene(
        TABLE_LINE + WALL_LINE + _boxes(("ceiling", (0.5, 0.8, 0.04), (0.50, 0, 0.75)))
    ),
    "box": Scene(TABLE_LINE + _boxes(("box", (0.25, 0.25, 0.30), (0.50, 0, 0.15)))),
    # MotionBenchMaker-style problems: table pick, shelf, cage (fixed start and goal)
    # the hand down between a box and a bottle on the table (TCP [0.50, 0.155, 0.07] m,
    # fingers across the gap), from above the table on the box's other side
    "table pick": Scene(
        TABLE_LINE
        + _boxes(("box", (0.12, 0.12, 0.18), (0.50, 0, 0.09)))
        + _bars(("bottle", 0.04, 0.22, 0.50, 0.30)),
        ABOVE_TABLE,
        (-0.0831, 0.4241, 0.3501, -2.2986, -0.3218, 2.679, -0.2573),
    ),
    # a two-cubby shelf unit on a deeper table (examples/panda_shelf.yaml's): the hand
    # horizontal in the upper cubby (TCP [0.66, 0, 0.92] m, 11 cm in), from above the table
    # left of the shelf (TCP [0.35, -0.45, 0.25] m)
    "shelf": Scene(
        _boxes(
            ("table", (0.8, 1.2, 0.04), (0.60, 0, -0.02)),
            ("shelf_base", (0.32, 0.44, 0.50), (0.66, 0, 0.25)),
            ("shelf_left", (0.32, 0.02, 0.56), (0.66, -0.21, 0.78)),
            ("shelf_right", (0.32, 0.02, 0.56), (0.66, 0.21, 0.78)),
            ("shelf_back", (0.02, 0.44, 0.56), (0.81, 0, 0.78)),
            ("shelf_board", (0.32, 0.44, 0.02), (0.66, 0, 0.78)),
            ("shelf_top", (0.32, 0.44, 0.02), (0.66, 0, 1.07)),
        ),
        (-1.0435, 0.1529, 0.1375, -2.0856, -0.0266, 2.237, -0.1058),
        (0.0, 0.0748, 0.0, -1.2026, 0.0, 2.8481, 0.7854),
    ),
    # a cage on the table: a top with a 26 cm slot, corner and middle bars, rails; the hand
    # down inside it through the slot (TCP [0.58, 0.15, 0.20] m), from beside it, low (TCP
    # [0.56, -0.22, 0.12] m: up over the rail and the top, and down through the slot)
    "cage": Scene(
        TABLE_LINE
        + _boxes(
            ("top_front", (0.08, 0.36, 0.02), (0.40, 0.15, 0.33)),
            ("top_back", (0.08, 0.36, 0.02), (0.74, 0.15, 0.33)),
            ("rail_left", (0.40, 0.02, 0.02), (0.57, -0.02, 0.16)),
            ("rail_right", (0.40, 0.02, 0.02), (0.57, 0.32, 0.16)),
        )
        + _bars(
            *[
                (f"bar_{k + 1}", 0.01, 0.32, x, y)
                for k, (x, y) in enumerate(itertools.product((0.37, 0.77), (-0.02, 0.15, 0.32)))
            ]
        ),
        (-0.3817, 0.4501, 0.0075, -2.0264, -0.0053, 2.4765, 0.4146),
        (-0.0748, 0.3204, 0.3436, -2.0114, -0.144, 2.3091, 1.1353),
    ),
}


def scene(name: str, session: compiler.Session, urdf: Path | None = None):
    """A scene's task, robot, free space, start and goal; `urdf`: another description of
    the Panda (same joints and links, e.g. example-robot-data's, its collision meshes) in
    place of the bundled one."""
    text = WALL.read_text()
    if urdf is not None:
        assert "robot: ../robots/panda.urdf\n" in text
        text = text.replace("robot: ../robots/panda.urdf\n", f"robot: {urdf.resolve()}\n")
    cell = TABLE_LINE + WALL_LINE
    assert cell in text
    problem = SCENES[name]
    t = compiler.task.parse(text.replace(cell, problem.obstacles), WALL)
    r = session.robot_of(t)
    bare = strip(t)
    p0 = plan.resolve(bare, r, lambda: session.solver_of(bare, r))
    b, obstacles = task_scene(t, r)
    pairs = self_pairs(r, b, t.collision) if t.collision.self_check else Pairs((), {})
    fs = free_space.free_space(
        r,
        b,
        obstacles,
        p0.station,
        pairs,
        t.collision.margin,
        p0.limits.lower,
        p0.limits.upper,
        t.tool_offset[:3, 3],
    )
    start = p0.positions[0] if problem.start is None else np.array(problem.start)
    goal = p0.positions[1] if problem.goal is None else np.array(problem.goal)
    return t, r, fs, start, goal


def measure(t, r, fs, path: np.ndarray, exact: ExactDistance) -> tuple[float, float, float]:
    delta = free_space.resolution(t.roadmap, fs.margin)
    dense = np.concatenate(
        [edge_checks.edge_points(fs, a, b, delta) for a, b in itertools.pairwise(path)]
    )
    joint = float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())
    tcp = (r.fk(dense) @ t.tool_offset)[:, :3, 3]
    tcp_length = float(np.linalg.norm(np.diff(tcp, axis=0), axis=1).sum())
    from trajc.robot_body import link_poses

    poses = link_poses(r, fs.body, dense[::4])
    least = np.inf
    for o in fs.obstacles:
        frame = obstacle_poses(o, t.station, np.zeros(1))[0]
        for k in range(len(poses)):
            for link in range(len(fs.body.links)):
                least = min(least, exact.to_obstacle(link, poses[k, link], o, frame))
    return joint, tcp_length, least


def pinocchio_models(r, fs, grown: float, package_dirs: tuple[Path, ...] = ()):
    """pinocchio's model and collision model of the URDF (coal on its primitives and
    meshes) plus the payload and the scene's obstacles (each grown by `grown` m on every
    side, see `grown_shape`), the collision pairs trajc checks: every robot link with every
    obstacle, then the checked self-collision pairs. Returns (model, geoms, the number of
    robot–obstacle pairs (listed first), trajc's joint order in pinocchio's q)."""
    import pinocchio as pin

    from trajc.exact import coal_shape
    from trajc.robot_body import PAYLOAD

    model, geoms, _ = pin.buildModelsFromUrdf(
        str(r.urdf.path), package_dirs=[str(d) for d in package_dirs]
    )
    by_link: dict[str, list[int]] = {}
    for i, g in enumerate(geoms.geometryObjects):
        by_link.setdefault(model.frames[g.parentFrame].name, []).append(i)
    body = fs.body
    if PAYLOAD in body.geometry:
        frame = model.getFrameId(r.tool)
        placed = body.geometry[PAYLOAD][0]
        pose = model.frames[frame].placement * pin.SE3(placed.pose)
        obj = pin.GeometryObject(
            PAYLOAD, model.frames[frame].parentJoint, frame, pose, coal_shape(placed.shape)
        )
        by_link[PAYLOAD] = [geoms.addGeometryObject(obj)]
    obstacle_ids = []
    for o, frame in zip(fs.obstacles, fs.frames):
        shape = grown_shape(o.shape, grown) if grown > 0 else coal_shape(o.shape)
        obj = pin.GeometryObject(o.name, 0, 0, pin.SE3(frame), shape)
        obstacle_ids.append(geoms.addGeometryObject(obj))
    to_obstacles = 0
    for link in body.links:
        for g in by_link.get(link, []):
            for k in obstacle_ids:
                geoms.addCollisionPair(pin.CollisionPair(g, k))
                to_obstacles += 1
    for a, c in fs.pairs.checked:
        for g in by_link.get(body.links[a], []):
            for h in by_link.get(body.links[c], []):
                geoms.addCollisionPair(pin.CollisionPair(g, h))
    names = list(model.names)[1:]
    return model, geoms, to_obstacles, [names.index(n) for n in r.actuated]


def grown_shape(shape, by: float):
    """The coal shape of a primitive grown by `by` m on every side: a box's size + 2·by, a
    cylinder's radius + by and length + 2·by, a sphere's radius + by. Each contains the
    points within `by` of the shape (a box's and a cylinder's corners are rounded there, so
    it is slightly more: conservative)."""
    import coal

    from trajc.geometry import Box, Cylinder, Sphere

    if isinstance(shape, Box):
        return coal.Box(*(np.asarray(shape.size) + 2 * by))
    if isinstance(shape, Cylinder):
        return coal.Cylinder(shape.radius + by, shape.length + 2 * by)
    if isinstance(shape, Sphere):
        return coal.Sphere(shape.radius + by)
    raise ValueError("a mesh obstacle cannot be grown here: the benchmark's are primitives")


class PinocchioChecker:
    """Exact validity of a configuration for OMPL (and of any path's edges):
    `pinocchio_models` without growth, in collision where a robot shape comes within the
    margin of an obstacle (each such pair's security margin) or a self pair touches."""

    def __init__(self, t, r, fs, package_dirs: tuple[Path, ...] = ()) -> None:
        import pinocchio as pin

        self.pin = pin
        model, geoms, to_obstacles, self.order = pinocchio_models(r, fs, 0.0, package_dirs)
        self.model, self.geoms = model, geoms
        self.data, self.gdata = model.createData(), pin.GeometryData(geoms)
        for k, request in enumerate(self.gdata.collisionRequests):
            request.security_margin = fs.margin if k < to_obstacles else 0.0

    def valid(self, q: np.ndarray) -> bool:
        v = np.empty(self.model.nq)
        v[self.order] = q
        return not self.pin.computeCollisions(
            self.model, self.data, self.geoms, self.gdata, v, True
        )

    def path_valid(self, path: np.ndarray, step: float) -> bool:
        """Every configuration at most `step` rad apart (joint-space L2) on every straight
        edge of the path, its ends included, valid."""
        for a, b in itertools.pairwise(path):
            n = int(np.ceil(np.linalg.norm(b - a) / step)) + 1
            if not all(self.valid(a + s * (b - a)) for s in np.linspace(0.0, 1.0, n)):
                return False
        return True


def ompl_plan(fs, checker, start, goal, planner: str, resolution: float, limit: float):
    """One OMPL solve: (path (k, n_joints) simplified, or None; seconds)."""
    from ompl import base as ob
    from ompl import geometric as og

    n = len(start)
    space = ob.RealVectorStateSpace(n)
    bounds = ob.RealVectorBounds(n)
    for j in range(n):
        bounds.setLow(j, float(fs.lower[j]))
        bounds.setHigh(j, float(fs.upper[j]))
    space.setBounds(bounds)
    ss = og.SimpleSetup(space)
    ss.setStateValidityChecker(lambda s: checker.valid(np.array([s[j] for j in range(n)])))
    if resolution > 0:
        ss.getSpaceInformation().setStateValidityCheckingResolution(resolution)
    a, b = space.allocState(), space.allocState()
    for j in range(n):
        a[j], b[j] = float(start[j]), float(goal[j])
    ss.setStartAndGoalStates(a, b)
    make = og.RRTConnect if planner == "rrt-connect" else og.PRM
    ss.setPlanner(make(ss.getSpaceInformation()))
    began = time.perf_counter()
    solved = ss.solve(limit)
    if not solved or not ss.haveExactSolutionPath():
        return None, time.perf_counter() - began
    ss.simplifySolution()
    elapsed = time.perf_counter() - began
    path = ss.getSolutionPath()
    states = [path.getState(i) for i in range(path.getStateCount())]
    return np.array([[s[j] for j in range(n)] for s in states]), elapsed


@dataclass(frozen=True, slots=True)
class PyroboplanSolve:
    """One pyroboplan solve: its path (k, n_joints, trajc's joint order) as its planner
    returned it and after its `shortcut_path`, or None; seconds (planning and shortcutting,
    wall-clock and CPU)."""

    raw: np.ndarray | None
    shortened: np.ndarray | None
    seconds: float
    cpu: float


class Pyroboplan:
    """pyroboplan 1.3.1's PRM and RRT-Connect on `pinocchio_models` with every obstacle grown
    by the task's margin (its planners take one `distance_padding` for every pair, self pairs
    included, and its PRM none at all: growing the obstacles keeps the margin to them and
    lets links touch nothing, as OMPL's checker does), its defaults otherwise (0.05 rad
    between checked configurations); RRT-Connect bidirectional, `max_planning_time` the
    limit; PRM's roadmap grown afresh per seed for at most the limit (`construction_timeout`,
    its default 5000 nodes), each node joined to its 15 nearest (its default) at any distance
    as OMPL's PRM does (its default radius, 0.5 rad, joined none of ~790 nodes grown in 10 s
    on the box scene: the Panda's nearest samples are ~2 rad apart), then A* (its time is
    the roadmap's plus the query's); each path then through its `shortcut_path`."""

    def __init__(self, r, fs, package_dirs: tuple[Path, ...] = ()) -> None:
        self.model, self.geoms, _, self.order = pinocchio_models(r, fs, fs.margin, package_dirs)

    def solve(self, planner: str, start, goal, seed: int, limit: float) -> PyroboplanSolve:
        import contextlib
        import io

        from pyroboplan.planning.path_shortcutting import shortcut_path
        from pyroboplan.planning.prm import PRMPlanner, PRMPlannerOptions
        from pyroboplan.planning.rrt import RRTPlanner, RRTPlannerOptions

        a, b = np.empty(self.model.nq), np.empty(self.model.nq)
        a[self.order], b[self.order] = start, goal
        began, began_cpu = time.perf_counter(), time.process_time()
        with contextlib.redirect_stdout(io.StringIO()):  # it prints its progress
            if planner == "prm":
                options = PRMPlannerOptions(
                    rng_seed=seed, construction_timeout=limit, max_neighbor_radius=np.inf
                )
                prm = PRMPlanner(self.model, self.geoms, options)
                prm.construct_roadmap()
                found = prm.plan(a, b)
            else:
                options = RRTPlannerOptions(
                    rrt_connect=True,
                    bidirectional_rrt=True,
                    max_planning_time=limit,
                    rng_seed=seed,
                )
                found = RRTPlanner(self.model, self.geoms, options).plan(a, b)
            raw = [np.array(q) for q in found] if found else None
            # shortcut_path splices its path in place: it gets a copy
            short = shortcut_path(self.model, self.geoms, list(raw)) if raw else None
        seconds, cpu = time.perf_counter() - began, time.process_time() - began_cpu
        if raw is None or short is None:
            return PyroboplanSolve(None, None, seconds, cpu)
        return PyroboplanSolve(
            np.array(raw)[:, self.order], np.array(short)[:, self.order], seconds, cpu
        )


@dataclass
class Row:
    """One method's results on one scene over its seeds."""

    times: list[float] = field(default_factory=list)
    cpu: list[float] = field(default_factory=list)
    lengths: list[float] = field(default_factory=list)
    tcps: list[float] = field(default_factory=list)
    least: list[float] = field(default_factory=list)
    runs: int = 0
    invalid_raw: int = 0  # pyroboplan: paths with an edge the exact checker refuses
    invalid_short: int = 0

    def line(self, name: str, method: str) -> str:
        def med(x: list[float], scale: float = 1.0) -> str:
            return f"{statistics.median(x) * scale:.4g}" if x else "-"

        return (
            f"{name:18} {method:22} {len(self.lengths):>3}/{self.runs:<3} "
            f"{med(self.times, 1e3):>10} {med(self.cpu, 1e3):>8} {med(self.lengths):>10} "
            f"{med(self.tcps):>7} {(min(self.least) * 1e3 if self.least else float('nan')):>15.4g}"
        )


def pyroboplan_installed() -> bool:
    """pyroboplan and what its planners import (meshcat, which --no-deps leaves out)."""
    try:
        import pyroboplan.planning.prm
        import pyroboplan.planning.rrt  # noqa: F401
    except ImportError:
        return False
    return True


#: the rows, in the order they are run and printed (`--methods` picks some)
METHODS = (
    "graph",
    "potential",
    "ompl rrt-connect Δ",
    "ompl rrt-connect",
    "ompl prm Δ",
    "pyroboplan rrt-connect",
    "pyroboplan prm",
)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--limit", type=float, default=10.0, help="OMPL's, pyroboplan's limit, s")
    parser.add_argument("--no-ompl", action="store_true", help="without OMPL and pyroboplan")
    parser.add_argument(
        "--urdf",
        type=Path,
        help="another description of the Panda in place of robots/panda.urdf (same joints and "
        "links: example-robot-data's panda_description/urdf/panda.urdf, collision meshes)",
    )
    parser.add_argument(
        "--package-path", action="append", type=Path, default=[], help="where package:// is"
    )
    parser.add_argument("--scenes", nargs="*", default=list(SCENES), choices=list(SCENES))
    parser.add_argument(
        "--methods",
        nargs="*",
        default=list(METHODS),
        choices=list(METHODS),
        help="the rows to run (default all)",
    )
    args = parser.parse_args()
    references = not args.no_ompl
    with_pyroboplan = references and pyroboplan_installed()
    if references:
        from ompl import util as ou

        ou.setLogLevel(ou.LogLevel.LOG_WARN)
        ou.RNG.setSeed(1)  # once, before any sampling: OMPL's one stream for the whole run
        if not with_pyroboplan:
            print(
                "pyroboplan is not installed: its rows are left out "
                "(pip install --no-deps pyroboplan==1.3.1 && pip install meshcat)"
            )
    package_dirs = tuple(args.package_path)
    session = compiler.Session(package_dirs)
    import scipy.sparse.csgraph
    import scipy.spatial  # noqa: F401  imported before the clock runs

    print(
        f"{'scene':18} {'method':22} {'solved':>7} {'median ms':>10} {'cpu ms':>8} "
        f"{'joint rad':>10} {'TCP m':>7} {'least exact mm':>15}"
    )
    for name in args.scenes:
        t, r, fs, start, goal = scene(name, session, args.urdf)
        ends = "  ".join(
            f"{what} [{', '.join(f'{v:.4f}' for v in q)}]"
            for what, q in (("start", start), ("goal", goal))
        )
        print(f"{name}: {ends} rad", flush=True)
        exact = ExactDistance(fs.body)
        methods = [m for m in METHODS[:2] if m in args.methods]
        checker = pyro = None
        fine = extent = 0.0
        if references:
            checker = PinocchioChecker(t, r, fs, package_dirs)
            assert checker.valid(start) and checker.valid(goal)
            methods += [m for m in METHODS[2:5] if m in args.methods]
            extent = float(np.linalg.norm(fs.upper - fs.lower))
            fine = free_space.resolution(t.roadmap, fs.margin) / float(np.linalg.norm(fs.lever))
        if with_pyroboplan:
            pyro = Pyroboplan(r, fs, package_dirs)
            methods += [m for m in METHODS[5:] if m in args.methods]
        for method in methods:
            row = Row()
            for seed in range(1) if method == "potential" else range(args.seeds):
                row.runs += 1
                settings = replace(t.roadmap, seed=seed)
                began, began_cpu = time.perf_counter(), time.process_time()
                if method == "graph":
                    found = roadmap.plan(fs, start, goal, settings)
                    path = None if found.failure else found.path
                elif method == "potential":
                    descent = potential.descend(fs, start, goal, settings)
                    path = None if descent.failure else descent.path
                elif method.startswith("ompl"):
                    planner = "prm" if "prm" in method else "rrt-connect"
                    resolution = fine / extent if method.endswith("Δ") else 0.0
                    path, _ = ompl_plan(fs, checker, start, goal, planner, resolution, args.limit)
                else:
                    assert pyro is not None and checker is not None
                    planner = "prm" if "prm" in method else "rrt-connect"
                    solve = pyro.solve(planner, start, goal, seed, args.limit)
                    path = solve.shortened
                    if solve.raw is not None and path is not None:
                        row.invalid_raw += not checker.path_valid(solve.raw, fine)
                        row.invalid_short += not checker.path_valid(path, fine)
                row.times.append(time.perf_counter() - began)
                row.cpu.append(time.process_time() - began_cpu)
                if method.startswith("pyroboplan"):  # its own clock: not the exact checks'
                    row.times[-1], row.cpu[-1] = solve.seconds, solve.cpu
                if path is None:
                    continue
                joint, tcp, clear = measure(t, r, fs, path, exact)
                row.lengths.append(joint)
                row.tcps.append(tcp)
                row.least.append(clear)
            print(row.line(name, method), flush=True)
            if method.startswith("pyroboplan") and row.lengths:
                print(
                    f"{'':18} {'':22} paths with an edge the exact checker refuses (every "
                    f"{fine:.2g} rad): as planned {row.invalid_raw}/{len(row.lengths)}, "
                    f"shortcut {row.invalid_short}/{len(row.lengths)}",
                    flush=True,
                )


if __name__ == "__main__":
    main()
