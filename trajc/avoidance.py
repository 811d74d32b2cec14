"""Way-points around obstacles: the step that turns `avoid: graph` on a way-point into
joint-space via points of its segment, before the task is planned like one written by hand.

Its place in a compile (`compiler._stages` hands a task with `avoid:` to `compile_avoiding`):

    task ─ plan.resolve without `avoid` (the segment ends' configurations, IK included)
         ─ per `avoid` segment: trajc.roadmap.plan from its start to its end configuration
           (the `graph` segments share one roadmap: its samples and checked edges)
         ─ `with_vias`: the path's inner configurations inserted as joint way-points of the
           segment (its scheme, durations shared out by path length; a pose end keeps its
           configuration as its IK seed) ─ the whole compile of that task
         ─ the collision stage: where a generated segment collides (the smoothed curve cut a
           corner), the path is subdivided (every edge in 2, 4, … straight pieces, all on
           checked free edges) and the task compiled again, up to REFINEMENTS times.

The vias found are reported (`Avoided`: joint values and TCP poses) so that a user can
freeze them into the task as written way-points.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from trajc.errors import Infeasibility, TaskError
from trajc.grammar import Node, Quantity
from trajc.robot import Robot
from trajc.task import Task, Waypoint

if TYPE_CHECKING:
    from trajc import roadmap
    from trajc.free_space import FreeSpace

REFINEMENTS = 4  # subdivisions of the path tried when the smoothed motion collides: 2, 4, 8, 16


@dataclass(frozen=True, slots=True)
class Avoided:
    """One `avoid` segment: its end way-point, the method, the vias inserted (names, joint
    values (k, n_joints) rad or m, TCP poses (k, 4, 4) in the base frame), the planner's
    path before subdivision (shortened) and roadmap size, the subdivision used."""

    goal: str
    method: str
    names: tuple[str, ...]
    joints: np.ndarray
    tcp: np.ndarray
    path: np.ndarray
    search: tuple[tuple[str, int], ...]  # (what, how many): roadmap nodes, edges, … checked
    subdivision: int
    planned_without: tuple[str, ...] = ()  # self-collision pairs the planner did not check

    def document(self) -> dict:
        """The JSON form (the curves document's "vias")."""
        return {
            "goal": self.goal,
            "method": self.method,
            "search": dict(self.search),
            "subdivision": self.subdivision,
            **({"planned_without": list(self.planned_without)} if self.planned_without else {}),
            "vias": [
                {
                    "name": name,
                    "joints": [float(v) for v in q],
                    "tcp": {
                        "xyz": [float(v) for v in pose[:3, 3]],
                        "matrix": [[float(v) for v in row] for row in pose],
                    },
                }
                for name, q, pose in zip(self.names, self.joints, self.tcp)
            ],
        }

    def lines(self) -> list[str]:
        """The report's lines: one per via, joint values and TCP position."""
        head = (
            f"avoid '{self.goal}' ({self.method}): {len(self.names)} via(s) from a path of "
            f"{len(self.path)} configurations; "
            + ", ".join(f"{v} {k}" for k, v in self.search)
            + (f"; path subdivided ×{self.subdivision}" if self.subdivision > 1 else "")
            + "".join(f"; planned without {why}" for why in self.planned_without)
        )
        out = [head]
        for name, q, pose in zip(self.names, self.joints, self.tcp):
            joints = ", ".join(f"{v:.6g}" for v in q)
            xyz = ", ".join(f"{v:.4f}" for v in pose[:3, 3])
            out.append(f"  {name}: joints [{joints}]  TCP [{xyz}] m")
        return out


def strip(task: Task) -> Task:
    """The task with its `avoid:` requests dropped."""
    return replace(task, waypoints=tuple(replace(w, avoid="") for w in task.waypoints))


def _joints_node(q: np.ndarray, robot: Robot, span) -> Node:
    items = [
        Node(Quantity(float(v), "angle" if robot.joint(n).is_angular else "length"), span)
        for v, n in zip(q, robot.actuated)
    ]
    return Node(items, span)


def with_vias(
    task: Task, robot: Robot, times: np.ndarray, paths: dict[int, np.ndarray], lever: np.ndarray
) -> tuple[Task, dict[int, tuple[str, ...]]]:
    """The task with each path's inner configurations inserted before way-point i (0-based,
    by `paths[i]`: (k, n_joints) from its start to its end) as joint way-points of that
    segment: same scheme and options, the segment's time (times[i + 1] − times[i], the
    plan's) shared by each piece's length in the metric (lever-weighted |Δq|); the end keeps
    its `at` or gets its share as `duration`; a pose end gets its configuration as its IK
    seed. Returns the task and the inserted names per way-point."""
    out: list[Waypoint] = []
    names: dict[int, tuple[str, ...]] = {}
    for i, w in enumerate(task.waypoints):
        path = paths.get(i)
        if path is None or len(path) <= 2:
            out.append(w)
            continue
        pieces = np.abs(np.diff(path, axis=0)) @ lever
        share = pieces / pieces.sum() if pieces.sum() > 0 else np.full(len(pieces), 1 / len(pieces))
        total = float(times[i + 1] - times[i])
        span = w.avoid_span or w.span
        timed = w.duration is not None or w.at is not None
        inserted = []
        for k, q in enumerate(path[1:-1]):
            name = f"{w.name}.via{k + 1}"
            duration = Node(Quantity(total * float(share[k]), "time"), span) if timed else None
            out.append(
                replace(
                    w,
                    name=name,
                    joints=_joints_node(q, robot, span),
                    pose=None,
                    seed=None,
                    branch=None,
                    duration=duration,
                    at=None,
                    velocity=None,
                    acceleration=None,
                    avoid="",
                )
            )
            inserted.append(name)
        end = replace(w, avoid="")
        if w.at is None and w.duration is not None:
            end = replace(end, duration=Node(Quantity(total * float(share[-1]), "time"), span))
        if w.pose is not None:
            end = replace(end, seed=_joints_node(path[-1], robot, span))
        out.append(end)
        names[i] = tuple(inserted)
    return replace(task, waypoints=tuple(out)), names


def subdivided(path: np.ndarray, parts: int) -> np.ndarray:
    """Every edge of the path cut into `parts` equal straight pieces (ends kept)."""
    if parts <= 1:
        return path
    s = np.arange(parts)[:, None] / parts
    inner = [a + s * (b - a) for a, b in itertools.pairwise(path)]
    return np.concatenate([*inner, path[-1:]])


def compile_avoiding(t: Task, r: Robot, model, session, stages):
    """Compile a task with `avoid:` way-points (see the module docstring); `stages` is the
    compile of a task without them (compiler._stages)."""
    from trajc import plan, potential, roadmap, validate
    from trajc.collision import task_scene
    from trajc.compiler import Compiled
    from trajc.free_space import free_space
    from trajc.link_pairs import Pairs, self_pairs

    for w in t.waypoints:
        if w.avoid and w.space.value == "cartesian":
            raise TaskError(
                w.avoid_span or w.span,
                f"way-point '{w.name}': 'avoid' generates joint-space vias; its segment is "
                "Cartesian",
                "use 'space: joint' for this segment",
            )
    if t.collision is None:
        w = next(w for w in t.waypoints if w.avoid)
        raise TaskError(w.avoid_span or w.span, "'avoid' needs the obstacles", "add 'obstacles:'")
    moving = [o for o in t.obstacles if o.attached and t.station.moving]
    if moving:
        raise TaskError(
            moving[0].span,
            f"obstacle '{moving[0].name}' moves with the station: 'avoid' plans among fixed "
            "obstacles only",
            "write the way-points by hand, or fix the obstacle in the base frame",
        )
    bare = strip(t)
    p0 = plan.resolve(bare, r, lambda: session.solver_of(bare, r), model)
    if p0.infeasible:
        return stages(bare, session)
    settings = t.collision
    b, obstacles = task_scene(t, r, session.package_paths)
    pairs = self_pairs(r, b, settings) if settings.self_check else Pairs((), {})
    ends = np.array(
        [p0.positions[k] for i, w in enumerate(t.waypoints) if w.avoid for k in (i, i + 1)]
    )
    lower, upper = planning_range(p0.limits.lower, p0.limits.upper, ends)
    tcp = t.tool_offset[:3, 3]  # the shortening weighs the TCP's travel (trajc.shortcut)
    fs = free_space(r, b, obstacles, p0.station, pairs, settings.margin, lower, upper, tcp)
    kept, left = planning_pairs(fs, ends)
    if left:
        fs = free_space(r, b, obstacles, p0.station, kept, settings.margin, lower, upper, tcp)
    found: dict[int, roadmap.Found | potential.Descent] = {}
    shared = roadmap.Roadmap(fs, t.roadmap)  # one roadmap for every graph segment
    infeasible = []
    for i, w in enumerate(t.waypoints):
        if not w.avoid:
            continue
        q0, q1 = p0.positions[i], p0.positions[i + 1]
        f: roadmap.Found | potential.Descent
        if w.avoid == "potential":
            f = potential.descend(fs, q0, q1, t.roadmap)
        else:
            f = roadmap.plan(fs, q0, q1, t.roadmap, shared)
        found[i] = f
        if f.failure:
            start = "start" if i == 0 else t.waypoints[i - 1].name
            message, hint = _failure(f, r, t, fs, (q0, q1))
            infeasible.append(
                Infeasibility(
                    w.avoid_span or w.span, f"avoid '{start}'→'{w.name}': {message}", hint
                )
            )
    if infeasible:
        report = validate.Report((), (), infeasible=tuple(infeasible))
        return Compiled(bare, r, p0, None, report, model)
    compiled = None
    for level in range(REFINEMENTS + 1):
        parts = 2**level
        paths = {i: subdivided(f.path, parts) for i, f in found.items()}
        planned, names = with_vias(bare, r, p0.times, paths, fs.lever)
        compiled = stages(planned, session)
        avoided = tuple(
            replace(
                _avoided(t, r, i, names.get(i, ()), paths[i], found[i], parts),
                planned_without=left,
            )
            for i in sorted(found)
        )
        compiled = replace(compiled, avoided=avoided)
        generated = _generated_segments(planned, names)
        collision = compiled.report.collision
        if collision is None or not any(c.segment in generated for c in collision.contacts):
            break
    return compiled


def planning_range(
    lower: np.ndarray, upper: np.ndarray, ends: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The joint range (n_joints,) × 2 the planners sample and keep to: the limits, and for a
    joint without them (a continuous joint) half a turn either way beyond the values it takes
    at the `avoid` segments' starts and goals (`ends` (k, n_joints)): [least − π, greatest + π].
    A fixed [−π, π] refused a continuous joint's start at 4.2 rad as outside its limits
    (example-robot-data's Kinova Jaco, whose joints 1, 4 and 6 are continuous)."""
    low = np.where(np.isfinite(lower), lower, ends.min(axis=0) - np.pi)
    high = np.where(np.isfinite(upper), upper, ends.max(axis=0) + np.pi)
    return low, high


def planning_pairs(fs: FreeSpace, ends: np.ndarray):
    """The self-collision pairs the planners check, and a phrase for each left out: those
    whose sphere models overlap at an `avoid` segment's start or goal (`ends` (k, n_joints))
    while the exact geometry has them apart. A sphere cover is looser than the shape it
    covers (a cylinder's flat end, a mesh's face), and the search would refuse such an end
    though it is clear; the trajectory check still checks the pair, on the exact geometry
    wherever its spheres come close."""
    from trajc.exact import ExactDistance
    from trajc.link_pairs import Pairs
    from trajc.robot_body import link_poses

    pairs = fs.pairs
    if not pairs.checked or not len(ends):
        return pairs, ()
    _, per_pair = fs.link_gaps(ends)
    overlapping = np.flatnonzero((per_pair < 0.0).any(axis=0))
    if not len(overlapping):
        return pairs, ()
    poses = link_poses(fs.robot, fs.body, ends)
    exact = ExactDistance(fs.body)
    links = fs.body.links
    left: dict[int, str] = {}
    for p in overlapping:
        a, c = pairs.checked[int(p)]
        rows = np.flatnonzero(per_pair[:, p] < 0.0)
        apart = [exact.between(a, poses[k, a], c, poses[k, c]) for k in rows]
        if min(apart) > 0.0:
            k = int(np.argmin(per_pair[rows, p]))
            left[int(p)] = (
                f"the pair {links[a]}–{links[c]} (its spheres overlap by "
                f"{-per_pair[rows[k], p] * 1e3:.3g} mm at a start or goal where the geometry is "
                f"{min(apart) * 1e3:.3g} mm apart; the trajectory check checks it exactly)"
            )
    if not left:
        return pairs, ()
    checked = tuple(pair for p, pair in enumerate(pairs.checked) if p not in left)
    excluded = {**pairs.excluded, **{pairs.checked[p]: "planned without" for p in left}}
    return Pairs(checked, excluded), tuple(left[p] for p in sorted(left))


def _failure(f, r: Robot, t: Task, fs: FreeSpace, ends) -> tuple[str, str]:
    """The message and hint of a search that found no path."""
    from trajc.potential import Descent

    if f.failure in ("start", "goal", "start and goal"):
        blocked = [
            (name, *why_not_free(fs, q))
            for name, q in zip(("start", "goal"), ends, strict=True)
            if name in f.failure
        ]
        remedies = dict.fromkeys(r for _, _, r in blocked if r)
        return (
            f"the {f.failure} configuration{'s are' if len(blocked) > 1 else ' is'} not free ("
            + "; ".join(f"{name}: {why}" for name, why, _ in blocked)
            + ")",
            ", or ".join(["move the way-point", *remedies]),
        )
    if isinstance(f, Descent) and f.stuck is not None:
        xyz = (r.fk(f.stuck[None]) @ t.tool_offset)[0, :3, 3]
        near = ", ".join(f"'{name}' {gap * 1e3:.4g} mm" for name, gap in f.nearest)
        held = ""
        if f.at_limit:  # a continuous joint's is the planner's range (`planning_range`)
            held += "; at a limit: " + ", ".join(
                r.actuated[j]
                + (" (planning range)" if r.joint(r.actuated[j]).kind == "continuous" else "")
                for j in f.at_limit
            )
        if f.own_pair is not None:
            a, b, gap = f.own_pair
            links = fs.body.links
            held += f"; links {links[a]} and {links[b]} {gap * 1e3:.4g} mm apart"
        return (
            f"the potential field's descent stopped in a local minimum after {f.steps} steps, "
            f"{f.remaining:.4g} m (joint metric) from the goal, TCP at "
            f"[{', '.join(f'{v:.4f}' for v in xyz)}] m, nearest obstacles {near}{held}",
            "add a way-point that leads around them, or use 'avoid: graph'",
        )
    return (
        f"{f.failure} in a roadmap of {f.nodes} free configurations and {f.edges} edges",
        "move the way-point, add one by hand, or raise 'roadmap: {nodes: …}'",
    )


def _gap_words(gap: float) -> str:
    return f"is {gap * 1e3:.3g} mm from" if gap >= 0 else f"reaches {-gap * 1e3:.3g} mm into"


def why_not_free(fs: FreeSpace, q: np.ndarray) -> tuple[str, str]:
    """What keeps configuration q (n_joints,) out of the free space, as the planner sees it,
    and what else than moving it would free it ("" if nothing): the joints outside their
    limits, else the sphere model's closest obstacle and link within the margin, else the
    self-collision pair that overlaps (gaps in mm, with the exact geometry's distance beside
    the sphere model's: a sphere cover is looser than the shape it covers)."""
    from trajc.exact import ExactDistance
    from trajc.robot_body import link_poses

    outside = [
        f"'{name}' {value:.4g} rad outside [{lo:.4g}, {hi:.4g}]"
        for name, value, lo, hi in zip(fs.robot.actuated, q, fs.lower, fs.upper, strict=True)
        if not lo <= value <= hi
    ]
    if outside:
        return ", ".join(outside), ""
    per_link, per_pair = fs.link_gaps(q[None])
    links = fs.body.links
    poses = link_poses(fs.robot, fs.body, q[None])[0]
    if per_link.size and per_link.min() < fs.margin:
        o, link = (int(i) for i in np.unravel_index(np.argmin(per_link[0]), per_link.shape[1:]))
        obstacle = fs.obstacles[o]
        exact = ExactDistance(fs.body).to_obstacle(link, poses[link], obstacle, fs.frames[o])
        gap = float(per_link[0, o, link])
        return (
            f"the sphere model of '{links[link]}' {_gap_words(gap)} '{obstacle.name}' (the "
            f"geometry {_gap_words(exact)} it)"
            + (f", inside the {fs.margin * 1e3:.3g} mm margin" if gap >= 0 else ""),
            "lower 'collision: {margin: …}'" if exact >= 0 else "",
        )
    if per_pair.size and per_pair.min() < 0.0:
        p = int(np.argmin(per_pair[0]))
        a, b = fs.pairs.checked[p]
        exact = ExactDistance(fs.body).between(a, poses[a], b, poses[b])
        return (
            f"the sphere models of '{links[a]}' and '{links[b]}' overlap by "
            f"{-per_pair[0, p] * 1e3:.3g} mm (the geometry {exact * 1e3:.3g} mm apart)",
            f"leave the pair out: 'collision: {{ignore: [[{links[a]}, {links[b]}]]}}'"
            if exact > 0
            else "",
        )
    return "free by the sphere model", ""


def _search(f) -> tuple[tuple[str, int], ...]:
    from trajc.potential import Descent

    if isinstance(f, Descent):
        return (("descent steps", f.steps), ("configurations checked", f.checked))
    return (
        ("roadmap nodes", f.nodes),
        ("edges", f.edges),
        ("configurations checked", f.checked),
    )


def _generated_segments(planned: Task, names: dict[int, tuple[str, ...]]) -> set[int]:
    """Indices of the segments that end at a via or at an avoid way-point with vias."""
    inserted = {n for group in names.values() for n in group}
    out = set()
    for k, w in enumerate(planned.waypoints):
        previous = planned.waypoints[k - 1].name if k else ""
        if w.name in inserted or previous in inserted:
            out.add(k)
    return out


def _avoided(t: Task, r: Robot, i: int, names, path: np.ndarray, f, parts: int) -> Avoided:
    inner = path[1:-1] if len(names) else np.empty((0, r.n_joints))
    tcp = r.fk(inner) @ t.tool_offset if len(inner) else np.empty((0, 4, 4))
    return Avoided(
        t.waypoints[i].name,
        t.waypoints[i].avoid,
        tuple(names),
        inner,
        tcp,
        f.path,
        _search(f),
        parts,
    )
