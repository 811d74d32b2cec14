"""The exact confirmation of the contacts the sphere model finds (trajc.collision): each is
confirmed or dismissed on the URDF's and the task's own geometry.

Exact confirmation uses coal (hpp-fcl's successor, with pinocchio the reference of the
robotics stack; GJK/EPA on the primitives give signed distances, penetration depth
included; a mesh is a BVH of its triangles) at every set-point where the sphere clearance is
below the margin: the exact distance minus the same swept inflation decides. coal is imported
only on that path.

A mesh is first measured by its convex hull (qhull, once per mesh): the hull contains the
mesh, so a hull as far as the decision needs clears the mesh too, and only the others are
measured on the triangles (a BVH query costs ~0.7 ms, a hull's a few µs; a mesh robot's
loose sphere cover flags thousands of set-points). The candidates' link poses and swept
inflations are computed in one batch.
"""

from __future__ import annotations

import math

import numpy as np

from trajc.cell import Obstacle
from trajc.collision import (
    Contact,
    obstacle_inflation,
    obstacle_poses,
    peak_acceleration,
    swept_steps,
)
from trajc.geometry import MeshQuery, Shape
from trajc.robot_body import Body, link_poses


def confirm(traj, robot, b, obstacles, settings, station, t, owner, candidates, exact):
    """Confirm the candidates (set-point, link, obstacle or link, sphere gap) on the exact
    geometry, per segment, link and other body: in order of the sphere gap, until one is
    confirmed (it becomes the Contact: the deepest set-point by the spheres) or all are
    dismissed. Returns the contacts and how many set-points the exact geometry cleared."""
    if not candidates:
        return (), 0
    groups: dict[tuple[int, int, int, str], list[tuple[float, int]]] = {}
    for k, link, link_b, name, gap in candidates:
        key = (int(owner[k]), link, link_b, name)
        groups.setdefault(key, []).append((gap, k))
    by_name = {o.name: o for o in obstacles}
    peak = peak_acceleration(traj)
    exact_distance = ExactDistance(b) if exact else None
    s = b.spheres
    rows = np.unique([k for k, *_ in candidates])
    row = {int(k): i for i, k in enumerate(rows)}
    all_poses = link_poses(robot, b, traj.sample(t[rows]))
    all_inflations = swept_steps(traj, robot, t[rows], peak) @ b.reach
    contacts: list[Contact] = []
    dismissed: set[int] = set()
    for (segment, link, link_b, name), found in sorted(groups.items()):
        for _, k in sorted(found):
            tk = t[k : k + 1]
            poses, inflation = all_poses[row[k]], all_inflations[row[k]]
            swept = float(inflation[s.link == link].max())
            if link_b < 0:
                o = by_name[name]
                frame = obstacle_poses(o, station, tk)[0]
                swept += float(obstacle_inflation(o, station, tk, 1.0 / traj.rate)[0])
                margin, other, is_self = settings.margin, name, False
                d = (
                    exact_distance.to_obstacle(link, poses[link], o, frame, margin + swept)
                    if exact_distance is not None
                    else -math.inf
                )
            else:
                swept += float(inflation[s.link == link_b].max())
                margin, other, is_self = 0.0, b.links[link_b], True
                d = (
                    exact_distance.between(link, poses[link], link_b, poses[link_b], swept)
                    if exact_distance is not None
                    else -math.inf
                )
            clearance = d - swept
            if clearance >= margin:
                dismissed.add(k)
                continue
            seg = traj.segments[segment]
            contacts.append(
                Contact(
                    seg.index,
                    seg.start,
                    seg.end,
                    float(t[k]),
                    b.links[link],
                    other,
                    is_self,
                    float(clearance),
                    margin,
                    seg.span,
                )
            )
            break
    contacts.sort(key=lambda c: (c.time, c.link, c.other))
    return tuple(contacts), len(dismissed)


#: m: a hull distance clears a mesh only this far above what the decision needs (GJK's
#: tolerance)
HULL_SLACK = 1e-6


class ExactDistance:
    """Exact signed distances with coal between a link's collision shapes and an obstacle
    or another link (m; negative: penetration depth). `enough` (m): a distance of at least
    that much may be returned as found on a mesh's convex hull (a lower bound, itself ≥
    `enough`); below it, every distance is the exact one."""

    def __init__(self, b: Body) -> None:
        import coal

        self._coal = coal
        self._links = [
            [_measured(p.shape) + (p.shape, p.pose) for p in b.geometry[link]] for link in b.links
        ]
        self._obstacles: dict[int, tuple[object, object | None, Shape]] = {}
        self._request = coal.DistanceRequest()
        self._inside: dict[int, MeshQuery] = {}  # closed meshes' winding numbers, by id(Mesh)

    def _distance(self, g1, t1: np.ndarray, g2, t2: np.ndarray) -> float:
        coal = self._coal
        result = coal.DistanceResult()
        a = coal.Transform3s(np.ascontiguousarray(t1[:3, :3]), np.ascontiguousarray(t1[:3, 3]))
        c = coal.Transform3s(np.ascontiguousarray(t2[:3, :3]), np.ascontiguousarray(t2[:3, 3]))
        return float(coal.distance(g1, a, g2, c, self._request, result))

    def _pair(self, a: tuple, t1: np.ndarray, c: tuple, t2: np.ndarray, enough: float) -> float:
        """Between two (coal geometry, its hull or None, Shape) at poses t1, t2: the hulls'
        distance where a hull stands in and clears `enough`, else the shapes'. Where a
        mesh's triangles meet the other shape, the hulls' penetration depth: coal's distance
        to a BVH stops at about 0 once they intersect (two of example-robot-data's PR2
        forearms 82 mm into each other measured 0.0, a mesh and a box -1e-11 m), so a
        contact's depth was the swept inflation alone, and a robot held still in contact
        (no inflation) was cleared. The hulls contain the meshes: their depth bounds the
        meshes' from above. So too where the triangles are clear of the other shape, the
        hulls are not, and the other shape lies inside a closed mesh (a ball inside a
        link's solid): the distance to the triangles had cleared a shape they enclose."""
        hull = math.inf
        if a[1] is not None or c[1] is not None:
            first = a[1] if a[1] is not None else a[0]
            second = c[1] if c[1] is not None else c[0]
            hull = self._distance(first, t1, second, t2)
            if hull >= enough + HULL_SLACK:
                return hull
        found = self._distance(a[0], t1, c[0], t2)
        if found <= 0.0:
            return min(found, hull)
        if hull < 0.0 and (
            self._encloses(a[2], t1, c[2], t2) or self._encloses(c[2], t2, a[2], t1)
        ):
            return hull
        return found

    def _encloses(self, shape: Shape, pose: np.ndarray, other: Shape, other_pose: np.ndarray):
        """Whether `other` (whose surface does not meet `shape`'s) lies inside `shape`, a
        closed mesh: one point of it (a primitive's centre, a mesh's first vertex) does."""
        from trajc.geometry import Mesh

        if not isinstance(shape, Mesh):
            return False
        query = self._inside.get(id(shape))
        if query is None:
            query = self._inside[id(shape)] = MeshQuery(shape)
        if not query.closed:  # an open mesh has no inside
            return False
        point = other.vertices[0] if isinstance(other, Mesh) else np.zeros(3)
        local = np.linalg.solve(pose, other_pose @ np.append(point, 1.0))[:3]
        return bool(abs(query.winding_numbers(local[None])[0]) >= 0.5)

    def to_obstacle(
        self, link: int, pose: np.ndarray, o: Obstacle, frame: np.ndarray, enough=math.inf
    ) -> float:
        key = id(o)
        if key not in self._obstacles:
            self._obstacles[key] = _measured(o.shape) + (o.shape,)
        geom = self._obstacles[key]
        return min(
            self._pair((g, h, shape), pose @ local, geom, frame, enough)
            for g, h, shape, local in self._links[link]
        )

    def between(
        self, a: int, pose_a: np.ndarray, c: int, pose_c: np.ndarray, enough=math.inf
    ) -> float:
        return min(
            self._pair((g, h, sa), pose_a @ la, (gc, hc, sc), pose_c @ lc, enough)
            for g, h, sa, la in self._links[a]
            for gc, hc, sc, lc in self._links[c]
        )


def _measured(shape: Shape) -> tuple[object, object | None]:
    """coal's geometry of a shape and, for a mesh, its convex hull (None where qhull is
    not built into coal, or for a primitive)."""
    from trajc.geometry import Mesh

    geom = coal_shape(shape)
    if not isinstance(shape, Mesh):
        return geom, None
    try:
        geom.buildConvexHull(False, "Qt")
    except RuntimeError:  # coal built without qhull: every mesh distance on the triangles
        return geom, None
    return geom, geom.convex


def coal_shape(shape: Shape):
    import coal

    from trajc.geometry import Box, Cylinder, Sphere

    if isinstance(shape, Box):
        return coal.Box(*shape.size)
    if isinstance(shape, Cylinder):
        return coal.Cylinder(shape.radius, shape.length)
    if isinstance(shape, Sphere):
        return coal.Sphere(shape.radius)
    # addVertices / addTriangles take (n, 3) arrays; addSubModel wants std::vectors, which
    # coal's bindings convert from numpy only once pinocchio has registered its converters
    model_ = coal.BVHModelOBBRSS()
    model_.beginModel(len(shape.faces), len(shape.vertices))
    model_.addVertices(np.ascontiguousarray(shape.vertices, dtype=np.float64))
    model_.addTriangles(np.ascontiguousarray(shape.faces, dtype=np.int64))
    model_.endModel()
    return model_
