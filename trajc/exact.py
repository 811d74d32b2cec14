"""The exact confirmation of the contacts the sphere model finds (trajc.collision): each is
confirmed or dismissed on the URDF's and the task's own geometry.

Exact confirmation uses coal (hpp-fcl's successor, with pinocchio the reference of the
robotics stack; GJK/EPA on the primitives give signed distances, penetration depth
included; a mesh is a BVH of its triangles) at every set-point where the sphere clearance is
below the margin: the exact distance minus the same swept inflation decides. coal is imported
only on that path.
"""

from __future__ import annotations

import math

import numpy as np

from trajc.collision import (
    Body,
    Contact,
    Obstacle,
    link_poses,
    obstacle_inflation,
    obstacle_poses,
    peak_acceleration,
    swept_steps,
)
from trajc.geometry import Shape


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
    contacts: list[Contact] = []
    dismissed: set[int] = set()
    for (segment, link, link_b, name), found in sorted(groups.items()):
        for _, k in sorted(found):
            tk = t[k : k + 1]
            poses = link_poses(robot, b, traj.sample(tk))[0]
            inflation = (swept_steps(traj, robot, tk, peak) @ b.reach)[0]
            swept = float(inflation[s.link == link].max())
            if link_b < 0:
                o = by_name[name]
                frame = obstacle_poses(o, station, tk)[0]
                swept += float(obstacle_inflation(o, station, tk, 1.0 / traj.rate)[0])
                d = (
                    exact_distance.to_obstacle(link, poses[link], o, frame)
                    if exact_distance is not None
                    else -math.inf
                )
                margin, other, is_self = settings.margin, name, False
            else:
                swept += float(inflation[s.link == link_b].max())
                d = (
                    exact_distance.between(link, poses[link], link_b, poses[link_b])
                    if exact_distance is not None
                    else -math.inf
                )
                margin, other, is_self = 0.0, b.links[link_b], True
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


class ExactDistance:
    """Exact signed distances with coal between a link's collision shapes and an obstacle
    or another link (m; negative: penetration depth)."""

    def __init__(self, b: Body) -> None:
        import coal

        self._coal = coal
        self._links = [
            [(coal_shape(p.shape), p.pose) for p in b.geometry[link]] for link in b.links
        ]
        self._obstacles: dict[int, object] = {}
        self._request = coal.DistanceRequest()

    def _distance(self, g1, t1: np.ndarray, g2, t2: np.ndarray) -> float:
        coal = self._coal
        result = coal.DistanceResult()
        a = coal.Transform3s(np.ascontiguousarray(t1[:3, :3]), np.ascontiguousarray(t1[:3, 3]))
        c = coal.Transform3s(np.ascontiguousarray(t2[:3, :3]), np.ascontiguousarray(t2[:3, 3]))
        return float(coal.distance(g1, a, g2, c, self._request, result))

    def to_obstacle(self, link: int, pose: np.ndarray, o: Obstacle, frame: np.ndarray) -> float:
        key = id(o)
        if key not in self._obstacles:
            self._obstacles[key] = coal_shape(o.shape)
        geom = self._obstacles[key]
        return min(self._distance(g, pose @ local, geom, frame) for g, local in self._links[link])

    def between(self, a: int, pose_a: np.ndarray, c: int, pose_c: np.ndarray) -> float:
        return min(
            self._distance(g, pose_a @ la, h, pose_c @ lc)
            for g, la in self._links[a]
            for h, lc in self._links[c]
        )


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
