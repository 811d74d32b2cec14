"""Collision checking of a compiled trajectory: the robot's sphere model (trajc.spheres)
against the task's obstacles and against itself, at every set-point and between them, with
each contact the spheres find confirmed or dismissed on the exact geometry.

Frames: link poses come from the numpy FK of trajc.robot (base frame); an obstacle is
placed in the base frame from its pose in the station frame (at the station's reference
time), or moves with the station (`attached`): W(t) = S(t)·P.

Between set-points (conservatively): within half a period τ ≤ dt/2 of set-point k, joint j
moves at most δ_jk = |q̇_j(t_k)|·dt/2 + A_j·dt²/8 (A_j: its largest |q̈| over the whole
trajectory), and a point of a sphere at most Σ_j δ_jk·ρ_j (ρ_j: a bound on the point's
distance from joint j's axis, from the chain's link offsets; 1 for a prismatic joint). Each
sphere is inflated by that, so the set-points' inflated spheres contain every sphere's path
over the whole trajectory. A station-attached obstacle is inflated by (|v| + |ω|·ρ)·dt/2
from the station twist (first order: a conveyor or turntable moves at constant twist; a
sampled profile's acceleration over half a period is neglected).

Self-collision checks the link pairs of trajc.self_pairs (MoveIt's Setup Assistant's rule),
without margin; obstacles use `margin`.

The robot's body and its links' poses: trajc.body; the exact confirmation of the contacts the
spheres find: trajc.exact; the sphere-gap passes: trajc.sphere_gaps; which of them are
computed where: trajc.broadphase.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from trajc.blas import one_blas_thread
from trajc.cell import CollisionSettings, Obstacle
from trajc.errors import Span
from trajc.geometry import Placed, bounding_radius
from trajc.link_pairs import Pairs, self_pairs
from trajc.robot import Robot
from trajc.robot_body import Body, body, link_transforms
from trajc.sphere_gaps import (
    LinkGaps,
    fixed_obstacle_gaps,
    least_per_row,
    obstacle_gaps,
    pair_gaps,
    placement,
)
from trajc.station import Station
from trajc.trajectory import Trajectory

CHUNK = 20_000  # set-points per batch


# --- the check ---------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Clearance:
    """The least clearance (m; negative: penetration) of the sphere model within one segment
    from one obstacle (or, `other` = "self", between the checked link pairs), at `time` s,
    of `link` (and `link_b` for a pair), swept inflation included: a lower bound of the true
    clearance."""

    segment: int
    other: str
    value: float
    time: float
    link: str
    link_b: str = ""


@dataclass(frozen=True, slots=True)
class Contact:
    """A confirmed violation: in `segment`, at `time` s, `link` comes within `clearance` m
    (exact geometry, swept inflation subtracted; negative: penetration depth) of obstacle
    `other` (or of link `other` for self-collision), below `margin` m."""

    segment: int
    start: str
    end: str
    time: float
    link: str
    other: str
    self_collision: bool
    clearance: float
    margin: float
    span: Span | None

    def message(self) -> str:
        what = f"link {self.other}" if self.self_collision else f"obstacle '{self.other}'"
        if self.clearance < 0:
            amount = f"penetrates {what} by {-self.clearance * 1e3:.4g} mm"
        else:
            amount = f"comes within {self.clearance * 1e3:.4g} mm of {what}"
        margin = f" (margin {self.margin * 1e3:.4g} mm)" if self.margin > 0 else ""
        return (
            f"segment {self.segment + 1} '{self.start}'→'{self.end}': {self.link} {amount} "
            f"at t={self.time:.6g} s{margin}, exact geometry"
        )


@dataclass(frozen=True, slots=True)
class Report:
    """Collision results: `contacts` (time order), the least `clearances` per segment and
    obstacle (and self), the self-collision pairs checked, and how many set-points the
    spheres flagged that the exact geometry cleared (`dismissed`)."""

    contacts: tuple[Contact, ...]
    clearances: tuple[Clearance, ...]
    pairs: tuple[tuple[str, str], ...]
    margin: float
    spheres: int
    dismissed: int
    notes: tuple[str, ...] = ()

    @property
    def ok(self) -> bool:
        return not self.contacts

    def document(self) -> dict:
        """The JSON form (the curves document's "collision"): m and s; a clearance's
        `segment` is the `index` of its segment in the document's "segments" (from 1)."""
        return {
            "model": "spheres containing the URDF collision geometry, swept over each period",
            "margin": self.margin,
            "spheres": self.spheres,
            "self_pairs": [list(p) for p in self.pairs],
            "clearances": [
                {
                    "segment": c.segment + 1,
                    "other": c.other,
                    "clearance": c.value,
                    "time": c.time,
                    "link": c.link,
                    **({"link_b": c.link_b} if c.link_b else {}),
                }
                for c in self.clearances
            ],
        }


def swept_steps(
    traj: Trajectory, robot: Robot, t: np.ndarray, peak: np.ndarray | None = None
) -> np.ndarray:
    """δ (N, n_chain): how far each chain joint can move within half a period of each time
    (rad or m): |q̇|·dt/2 + A·dt²/8, A the joint's largest |q̈| over the trajectory (`peak`
    (n_joints,), computed when not given)."""
    dt = 1.0 / traj.rate
    qd = traj.sample(t, 1)
    if peak is None:
        peak = peak_acceleration(traj)
    per_joint = np.abs(qd) * dt / 2 + peak * dt * dt / 8  # (N, n_joints)
    index = {name: k for k, name in enumerate(robot.actuated)}
    out = np.zeros((len(t), len(robot.chain)))
    for c, name in enumerate(robot.chain):
        joint = robot.joint(name)
        if joint.mimic is not None:
            out[:, c] = abs(joint.mimic.multiplier) * per_joint[:, index[joint.mimic.leader]]
        elif name in index:
            out[:, c] = per_joint[:, index[name]]
    return out


def peak_acceleration(traj: Trajectory) -> np.ndarray:
    """Each joint's largest |q̈| over the trajectory (n_joints,), from the pieces' extremes."""
    from trajc.validate import kinematic_extremes

    ext = kinematic_extremes(traj, 2)
    return np.maximum(np.abs(ext.lo).max(axis=0), np.abs(ext.hi).max(axis=0))


def obstacle_poses(obstacle: Obstacle, station: Station, t: np.ndarray) -> np.ndarray:
    """The obstacle's frame (N, 4, 4) in the base frame at times t."""
    if obstacle.frame == "base":
        return np.broadcast_to(obstacle.pose, (len(t), 4, 4))
    if obstacle.attached:
        return station.poses(t) @ obstacle.pose
    ref = np.array([float(getattr(station, "time", 0.0))])
    return np.broadcast_to(station.poses(ref)[0] @ obstacle.pose, (len(t), 4, 4))


def obstacle_inflation(obstacle: Obstacle, station: Station, t: np.ndarray, dt: float):
    if obstacle.frame == "base" or not obstacle.attached or not station.moving:
        return np.zeros(len(t))
    twist = station.twists(t)
    rho = float(np.linalg.norm(obstacle.pose[:3, 3])) + bounding_radius(
        Placed(obstacle.shape, np.eye(4))
    )
    speed = np.linalg.norm(twist[:, :3], axis=1) + np.linalg.norm(twist[:, 3:], axis=1) * rho
    return speed * dt / 2


@one_blas_thread()  # its products are small: one thread is faster (trajc.blas)
def check(
    traj: Trajectory,
    robot: Robot,
    b: Body,
    obstacles: tuple[Obstacle, ...],
    settings: CollisionSettings,
    station: Station,
    pairs: Pairs | None = None,
    exact: bool = True,
) -> Report:
    """Check every set-point of `traj` (and the motion between them, see the module
    docstring); contacts the spheres find below the margin are confirmed on the exact
    geometry (`exact`), others are dismissed."""
    from trajc.broadphase import Passes
    from trajc.exact import confirm
    from trajc.sampling import grid

    t = grid(traj.duration, traj.rate)
    dt = 1.0 / traj.rate
    if pairs is None:
        pairs = self_pairs(robot, b, settings) if settings.self_check else Pairs((), {})
    owner = _owner(traj, t)
    s = b.spheres
    peak = peak_acceleration(traj)
    per_obstacle = {o.name: np.full(len(t), np.inf) for o in obstacles}
    per_obstacle_link = {o.name: np.zeros(len(t), dtype=np.int64) for o in obstacles}
    self_gap = np.full(len(t), np.inf)
    self_pair = np.zeros(len(t), dtype=np.int64)
    # (set-point, link, link b or -1, obstacle name, sphere gap)
    candidates: list[tuple[int, int, int, str, float]] = []
    for start in range(0, len(t), CHUNK):
        part = slice(start, start + CHUNK)
        tk = t[part]
        q = traj.sample(tk)
        pl = placement(b, *link_transforms(robot, b, q), swept_steps(traj, robot, tk, peak))
        frames = [obstacle_poses(o, station, tk) for o in obstacles]
        extras = [obstacle_inflation(o, station, tk, dt) for o in obstacles]
        passes = Passes(robot, b, q, pl, obstacles, frames, extras, pairs, owner[part])
        chosen = passes.obstacle_rows(settings.margin)
        for o, frame, extra, rows in zip(obstacles, frames, extras, chosen):
            if rows is None:  # a moving obstacle: every link at every set-point
                g = obstacle_gaps(b, pl, o, frame, extra, settings.margin)
                n_links, n = g.shape[1], g.shape[0]
                found = LinkGaps(
                    np.repeat(np.arange(n_links), n), np.tile(np.arange(n), n_links), g.T.ravel()
                )
            else:
                found = fixed_obstacle_gaps(b, pl, o, frame, extra, settings.margin, rows)
            least, worst = least_per_row(found, len(tk), len(b.links))
            per_obstacle[o.name][part] = least
            per_obstacle_link[o.name][part] = worst
            for i in np.nonzero(found.value < settings.margin)[0]:
                k, link, gap = int(found.row[i]), int(found.link[i]), float(found.value[i])
                candidates.append((k + start, link, -1, o.name, gap))
        if pairs.checked:
            rows = passes.pair_rows()
            gaps = pair_gaps(b, pl, pairs, rows, passes.sphere_pairs(rows))
            worst = gaps.argmin(axis=1)
            self_gap[part] = gaps[np.arange(len(tk)), worst]
            self_pair[part] = worst
            for kk, p in zip(*np.nonzero(gaps < 0)):
                a, c = pairs.checked[p]
                candidates.append((int(kk) + start, a, c, "", float(gaps[kk, p])))
    clearances = _clearances(traj, t, owner, b, per_obstacle, per_obstacle_link, obstacles)
    if pairs.checked:
        for seg in traj.segments:
            mask = np.nonzero(owner == seg.index)[0]
            if not len(mask):
                continue
            k = mask[int(np.argmin(self_gap[mask]))]
            a, c = pairs.checked[int(self_pair[k])]
            clearances.append(
                Clearance(
                    seg.index, "self", float(self_gap[k]), float(t[k]), b.links[a], b.links[c]
                )
            )
    contacts, dismissed = confirm(
        traj, robot, b, obstacles, settings, station, t, owner, candidates, exact
    )
    notes: tuple[str, ...] = ()
    if b.left_out:
        notes = (left_out_note(b),)
    return Report(
        contacts,
        tuple(clearances),
        tuple((b.links[a], b.links[c]) for a, c in pairs.checked),
        settings.margin,
        len(s.radii),
        dismissed,
        notes,
    )


def left_out_note(b: Body) -> str:
    """What a report says of the links the body leaves out, and how to place them."""
    text = "collision geometry of links off the chain is not checked: " + ", ".join(b.left_out)
    if not b.left_out_behind:
        return text
    joints = b.left_out_behind
    values = ", ".join(f"{name}: …" for name in joints)
    what = "its value" if len(joints) == 1 else "their values"
    return f"{text} (behind {', '.join(joints)}); give {what}: 'off_chain: {{{values}}}'"


def _owner(traj: Trajectory, t: np.ndarray) -> np.ndarray:
    starts = np.array([seg.t0 for seg in traj.segments])
    return np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(starts) - 1)


def _clearances(traj, t, owner, b, per_obstacle, per_link, obstacles) -> list[Clearance]:
    out = []
    for seg in traj.segments:
        mask = np.nonzero(owner == seg.index)[0]
        if not len(mask):
            continue
        for o in obstacles:
            k = mask[int(np.argmin(per_obstacle[o.name][mask]))]
            out.append(
                Clearance(
                    seg.index,
                    o.name,
                    float(per_obstacle[o.name][k]),
                    float(t[k]),
                    b.links[int(per_link[o.name][k])],
                )
            )
    return out


def load_body(
    robot: Robot,
    package_paths: tuple[Path, ...] = (),
    payload: Placed | None = None,
    held: dict[str, float] | None = None,
) -> Body:
    """The robot's collision body from its URDF's `<collision>` elements (and a payload),
    with the spheres of a `<stem>.spheres.yaml` beside the URDF where there is one; `held`:
    the values of joints off the chain (`joint_values.off_chain_values`)."""
    from trajc.geometry import link_geometry
    from trajc.spheres import read_sidecar, sidecar_path

    urdf = Path(robot.urdf.path)
    sidecar = sidecar_path(urdf)
    given = read_sidecar(sidecar) if sidecar.is_file() else None
    geometry = link_geometry(urdf, package_paths)
    return body(robot, geometry, payload, given, str(sidecar), held)


def check_task(task, robot: Robot, traj: Trajectory, station: Station, package_paths=()) -> Report:
    """The collision stage of a compile: the robot's body, the task's obstacles (meshes
    loaded), the settings' link names checked against the body."""
    b, obstacles = task_scene(task, robot, package_paths)
    return check(traj, robot, b, obstacles, task.collision, station)


def task_scene(task, robot: Robot, package_paths=()) -> tuple[Body, tuple[Obstacle, ...]]:
    """The robot's body and the task's obstacles (meshes loaded), the settings' link names
    checked against the body: what the collision stage and way-point generation check."""
    from trajc.errors import TaskError
    from trajc.geometry import MeshFile, load_mesh

    settings = task.collision
    from trajc.joint_values import off_chain_values

    payload = task.payload.shape if task.payload is not None else None
    b = load_body(robot, tuple(package_paths), payload, off_chain_values(task.off_chain, robot))
    obstacles = []
    for o in task.obstacles:
        if isinstance(o.shape, MeshFile):
            if not o.shape.path.is_file():
                raise TaskError(o.span, f"obstacle '{o.name}': mesh {o.shape.path} not found")
            mesh = load_mesh(o.shape.path, np.ones(3), str(o.span), o.name)
            o = Obstacle(o.name, mesh, o.pose, o.frame, o.attached, o.span)
        obstacles.append(o)
    for x, y in (*settings.ignore, *settings.check):
        for name in (x, y):
            if name not in b.links:
                raise TaskError(
                    settings.span,
                    f"collision: no link {name!r} with collision geometry",
                    "links: " + ", ".join(b.links),
                )
    if not b.links:
        raise TaskError(
            settings.span,
            f"the robot {robot.name} has no <collision> geometry to check",
            "add <collision> elements to the URDF, or remove 'obstacles' and 'collision'",
        )
    return b, tuple(obstacles)
