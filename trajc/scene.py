"""`trajc scene`: a 3D picture of the collision check at one time: the robot's spheres, the
obstacles, the TCP path over the whole program, and the closest approach marked."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from trajc import collision, robot_body, sphere_gaps
from trajc.geometry import Box, Cylinder, Mesh, Sphere
from trajc.plot import save_figure
from trajc.sampling import grid


def closest(report: collision.Report) -> collision.Clearance | None:
    """The least clearance of the whole program (obstacles and self)."""
    return min(report.clearances, key=lambda c: c.value, default=None)


def plot_scene(compiled, output: Path, time: float | None = None, package_paths=()) -> float:
    """Draw the scene at `time` s (default: the closest approach) into `output`; returns
    the time drawn."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    task, robot, traj = compiled.task, compiled.robot, compiled.trajectory
    report = compiled.report.collision
    worst = closest(report) if report is not None else None
    at = float(time if time is not None else (worst.time if worst is not None else 0.0))
    # the checked body and the obstacles as checked (a mesh obstacle loaded: drawn)
    body, obstacles = collision.task_scene(task, robot, package_paths)
    poses = robot_body.link_poses(robot, body, traj.sample(np.array([at])))
    centres = sphere_gaps.sphere_centres(body, poses)[0]
    frames = {
        o.name: collision.obstacle_poses(o, compiled.plan.station, np.array([at]))[0]
        for o in obstacles
    }
    fig = plt.figure(figsize=(8, 7))
    ax = fig.add_subplot(projection="3d")
    u, v = np.mgrid[0 : 2 * np.pi : 12j, 0 : np.pi : 7j]
    unit = np.stack([np.cos(u) * np.sin(v), np.sin(u) * np.sin(v), np.cos(v)], axis=-1)
    colours = plt.get_cmap("tab10")
    for i, (c, r) in enumerate(zip(centres, body.spheres.radii)):
        p = c + r * unit
        link = int(body.spheres.link[i])
        ax.plot_wireframe(p[..., 0], p[..., 1], p[..., 2], color=colours(link % 10), lw=0.3)
    for o in obstacles:
        _draw_obstacle(ax, o.shape, frames[o.name], o.name)
    t = grid(traj.duration, min(traj.rate, 200.0))
    tcp = robot.fk(traj.sample(t)) @ task.tool_offset
    ax.plot(tcp[:, 0, 3], tcp[:, 1, 3], tcp[:, 2, 3], "k-", lw=1.0, label="TCP path")
    if worst is not None and abs(worst.time - at) < 0.5 / traj.rate:
        shapes = {o.name: o.shape for o in obstacles}
        nearest = closest_spheres(body, centres, worst, shapes, frames)
        for i in nearest:
            p = centres[i] + body.spheres.radii[i] * unit
            ax.plot_wireframe(p[..., 0], p[..., 1], p[..., 2], color="red", lw=0.8)
        point = centres[list(nearest)].mean(axis=0)
        ax.scatter(*point, color="red", s=60, label=_closest_label(worst, report))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.set_title(f"{task.path.name}: t = {at:.6g} s (base frame)")
    (x0, x1), (y0, y1), (z0, z1) = view(
        np.vstack([centres, tcp[:, :3, 3]]),
        np.array([obstacle_centre(o.shape, frames[o.name]) for o in obstacles]).reshape(-1, 3),
    )
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_zlim(z0, z1)
    ax.legend(loc="upper left")
    save_figure(fig, output, None, dpi=120, format_option=False)
    plt.close(fig)
    return at


def view(robot_points: np.ndarray, obstacle_centres: np.ndarray) -> np.ndarray:
    """The drawn cube's (3, 2) limits, m: about the robot's spheres and TCP path
    (`robot_points` (n, 3)) and the obstacles' centres (m, 3), so that an obstacle beside
    the arm is in view (its centre at least: a floor or a wall runs off the edges), with
    0.1 m to spare; no lower than z = −0.2 m unless the arm itself reaches lower (a
    floor's centre below the base is cut off there)."""
    points = np.vstack([robot_points, obstacle_centres])
    lo, hi = points.min(axis=0), points.max(axis=0)
    mid, half = (lo + hi) / 2, (hi - lo).max() / 2 + 0.1
    limits = np.column_stack([mid - half, mid + half])
    # an obstacle's centre far below (a floor's) is cut off, never the arm
    limits[2, 0] = max(limits[2, 0], min(-0.2, robot_points[:, 2].min() - 0.1))
    return limits


def obstacle_centre(shape, frame: np.ndarray) -> np.ndarray:
    """Where an obstacle is, m (base frame): its frame's origin, a mesh's vertices'
    mean (a mesh's own origin can lie anywhere)."""
    if isinstance(shape, Mesh):
        return (shape.vertices @ frame[:3, :3].T + frame[:3, 3]).mean(axis=0)
    return frame[:3, 3]


def closest_spheres(
    body: robot_body.Body,
    centres: np.ndarray,
    worst: collision.Clearance,
    shapes: dict,
    frames: dict[str, np.ndarray],
) -> tuple[int, ...]:
    """The sphere (indices into the model; two for a link pair) nearest the other side of
    the closest approach `worst`, at the drawn configuration (centres (n, 3), base frame;
    obstacle `shapes` and `frames` (4, 4) by name)."""
    s = body.spheres
    mine = np.nonzero(s.link == body.links.index(worst.link))[0]
    if worst.other != "self":
        gaps = sphere_gaps.sphere_obstacle_gaps(
            shapes[worst.other], frames[worst.other][None], centres[None, mine], s.radii[mine]
        )[0]
        return (int(mine[np.argmin(gaps)]),)
    theirs = np.nonzero(s.link == body.links.index(worst.link_b))[0]
    gaps = sphere_gaps.distance(centres[mine, None], centres[None, theirs])
    gaps -= s.radii[mine, None] + s.radii[None, theirs]
    i, j = np.unravel_index(np.argmin(gaps), gaps.shape)
    return int(mine[i]), int(theirs[j])


def _closest_label(worst: collision.Clearance, report: collision.Report) -> str:
    """The marker's legend: who, the spheres' bound and, for a contact there, its exact
    depth."""
    other = worst.link_b if worst.other == "self" else worst.other
    label = f"closest: {worst.link}–{other} ≥ {worst.value * 1e3:.3g} mm (spheres)"
    for c in report.contacts:
        if c.link == worst.link and c.other == other and abs(c.time - worst.time) < 1e-9:
            label += f", exact {c.clearance * 1e3:.3g} mm"
    return label


def _draw_obstacle(ax, shape, frame: np.ndarray, name: str) -> None:
    if isinstance(shape, Box):
        h = np.asarray(shape.size) / 2
        corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * h
        world = corners @ frame[:3, :3].T + frame[:3, 3]
        for a in range(8):
            for b in range(a + 1, 8):
                if np.sum(corners[a] != corners[b]) == 1:  # an edge
                    ax.plot(*world[[a, b]].T, color="grey", lw=1.0)
        ax.text(*world.mean(axis=0), name, fontsize=8)
        return
    if isinstance(shape, Cylinder):
        angle = np.linspace(0, 2 * np.pi, 25)
        for z in (-shape.length / 2, shape.length / 2):
            ring = np.column_stack(
                [shape.radius * np.cos(angle), shape.radius * np.sin(angle), np.full(25, z)]
            )
            ax.plot(*(ring @ frame[:3, :3].T + frame[:3, 3]).T, color="grey", lw=1.0)
    elif isinstance(shape, Sphere):
        u, v = np.mgrid[0 : 2 * np.pi : 16j, 0 : np.pi : 9j]
        p = shape.radius * np.stack(
            [np.cos(u) * np.sin(v), np.sin(u) * np.sin(v), np.cos(v)], axis=-1
        )
        p = p @ frame[:3, :3].T + frame[:3, 3]
        ax.plot_wireframe(p[..., 0], p[..., 1], p[..., 2], color="grey", lw=0.5)
    elif isinstance(shape, Mesh):
        world = shape.vertices @ frame[:3, :3].T + frame[:3, 3]
        ax.plot_trisurf(*world.T, triangles=shape.faces, color="grey", alpha=0.3)
    ax.text(*frame[:3, 3], name, fontsize=8)
