"""A triangle mesh's sphere cover, by splitting: few spheres that provably contain the solid
(the part of `trajc.spheres` for meshes).

A piece is an axis-aligned box B and the mesh's part within it: the solid ∩ B of a closed
(watertight) mesh, the surface ∩ B of an open one. That part is a polyhedron whose vertices
are among
- the mesh vertices in B,
- the points where mesh edges cross B's faces,
- the points where B's edges cross mesh triangles,
- B's corners in the solid (closed meshes, by `geometry.MeshQuery`'s float64 winding number;
  a corner on the surface counts),
and a polyhedron lies in the convex hull of its vertices, so the ball about those points
(radius: the farthest one from its centre) contains the piece: the cover is provable, however
the centre is chosen.

The centre is chosen where the ball bulges least. A ball about a point at depth d inside a
closed mesh (its distance to the surface) of radius R lies at most R − d outside the solid,
since the ball of radius d about it lies inside. The centres tried are the grid nodes inside
the mesh (CENTRE_GRID along each axis of its box, their depths measured once) and the points'
own enclosing ball's (box midpoint, and CENTRE_STEPS Bădoiu–Clarkson steps toward the
smallest enclosing ball; depth taken as 0): the one with the least R − d is kept, and that
bound is the piece's error.

The whole mesh's box is the first piece. The piece with the largest error is cut in two
across the longest extent of its points, at the middle, and each half becomes a piece (an
empty half is dropped), until every error is within MESH_ERROR of the mesh's longest extent
or there are MESH_SPHERES pieces. Cutting where the error is keeps the spheres tight along
the surface and follows concave parts: a ring's hole is cut out once its ball is the worst.
On the example-robot-data Panda's links, 64 spheres each lie 8–18 mm outside the geometry
at most (the cells this replaced: 100–300 spheres, 26–66 mm).

Boxes are grown by a relative 1e-9 of the extent before their points are found, so a flat
face of the mesh on the bounding box (a CAD part's base) lies inside it rather than on it:
a mesh edge lying in a box face would cross it nowhere.
"""

from __future__ import annotations

import numpy as np

from trajc.geometry import Mesh, mesh_query

MESH_SPHERES = 64  # most spheres per mesh
MESH_ERROR = 0.02  # stop when every ball lies within this fraction of the extent outside
CENTRE_STEPS = 32  # Bădoiu–Clarkson steps toward the smallest enclosing ball
CENTRE_GRID = 16  # grid nodes along each axis of the mesh's box: centres tried inside it
GROW = 1e-9  # relative growth of a box before its points are found
CANDIDATE_GROW = 1e-6  # and before the candidates of the pieces cut from it are kept

#: A version of the rule above, for caches of covers.
VERSION = (
    f"split-3/{MESH_SPHERES}/{MESH_ERROR}/{CENTRE_STEPS}/{CENTRE_GRID}/{GROW}/{CANDIDATE_GROW}"
)

_CORNER_BITS = np.array([[(k >> a) & 1 for a in range(3)] for k in range(8)], dtype=bool)
#: 26 directions (axes, face and body diagonals) whose extreme points bound a radius below.
_DIRECTIONS = np.array([d for d in np.ndindex(3, 3, 3) if d != (1, 1, 1)], dtype=np.float64) - 1.0
#: B's 12 edges as pairs of corner indices (corners differing in one bit).
_BOX_EDGES = np.array([(i, i | (1 << a)) for i in range(8) for a in range(3) if not i >> a & 1])


class _Pieces:
    """The mesh, its edges, and the point set of any box (see the module docstring)."""

    def __init__(self, mesh: Mesh) -> None:
        v, f = mesh.vertices, mesh.faces
        self.vertices = v
        edges = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
        edges = np.unique(edges, axis=0)
        self.edge_a, self.edge_b = v[edges[:, 0]], v[edges[:, 1]]
        self.edge_low = np.minimum(self.edge_a, self.edge_b)
        self.edge_high = np.maximum(self.edge_a, self.edge_b)
        tri = v[f]
        self.t0, self.e1, self.e2 = tri[:, 0], tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
        self.tri_low, self.tri_high = tri.min(axis=1), tri.max(axis=1)
        self.query = mesh_query(mesh)
        self.closed = self.query.closed
        self.low, self.high = v.min(axis=0), v.max(axis=0)
        self.extent = max(float((self.high - self.low).max()), 1e-9)
        # centres to try: grid nodes inside a closed mesh, with their depth (distance to the
        # surface); a ball about one of them lies at most (radius − depth) outside the solid
        axes = [np.linspace(self.low[k], self.high[k], CENTRE_GRID) for k in range(3)]
        nodes = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
        depth = -self.query.signed_distance(nodes) if self.closed else np.zeros(len(nodes))
        inside = depth > 0
        self.centres, self.depths = nodes[inside], depth[inside]

    def everything(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Indices of all vertices, edges and triangles: the first piece's candidates."""
        return (
            np.arange(len(self.vertices)),
            np.arange(len(self.edge_a)),
            np.arange(len(self.t0)),
        )

    def points(self, low: np.ndarray, high: np.ndarray, candidates) -> tuple[np.ndarray, tuple]:
        """(k, 3): the candidate vertices of the mesh's part within the box [low, high], and
        the vertices, edges and triangles (indices among `candidates`, the enclosing piece's)
        that meet the box grown by CANDIDATE_GROW: the candidates of the pieces cut from it."""
        vertex, edge, tri = candidates
        wide = CANDIDATE_GROW * self.extent
        v = self.vertices[vertex]
        vertex = vertex[np.all((v >= low - wide) & (v <= high + wide), axis=1)]
        meets = np.all(
            (self.edge_high[edge] >= low - wide) & (self.edge_low[edge] <= high + wide), 1
        )
        edge = edge[meets]
        meets = np.all((self.tri_high[tri] >= low - wide) & (self.tri_low[tri] <= high + wide), 1)
        tri = tri[meets]
        grow = GROW * self.extent
        low, high = low - grow, high + grow
        v = self.vertices[vertex]
        out = [v[np.all((v >= low) & (v <= high), axis=1)]]
        a, b = self.edge_a[edge], self.edge_b[edge]
        for axis in range(3):
            others = [k for k in range(3) if k != axis]
            for plane in (low[axis], high[axis]):
                da, db = a[:, axis] - plane, b[:, axis] - plane
                crossing = da * db < 0
                if not crossing.any():
                    continue
                s = (da[crossing] / (da[crossing] - db[crossing]))[:, None]
                p = a[crossing] + s * (b[crossing] - a[crossing])
                p[:, axis] = plane
                within = np.all((p[:, others] >= low[others]) & (p[:, others] <= high[others]), 1)
                out.append(p[within])
        corners = np.where(_CORNER_BITS, high, low)
        out.append(self._box_edges_through_triangles(corners, tri))
        if self.closed:  # (a corner on the surface: an edge through it crosses it there)
            out.append(corners[self.query.inside(corners)])
        return np.concatenate(out), (vertex, edge, tri)

    def _box_edges_through_triangles(self, corners: np.ndarray, near: np.ndarray) -> np.ndarray:
        """Where the box's 12 edges cross the triangles `near` (indices; Möller–Trumbore,
        closed)."""
        origin = corners[_BOX_EDGES[:, 0]][:, None]  # (12, 1, 3)
        direction = (corners[_BOX_EDGES[:, 1]] - corners[_BOX_EDGES[:, 0]])[:, None]
        e1, e2, t0 = self.e1[near][None], self.e2[near][None], self.t0[near][None]
        h = np.cross(direction, e2)
        det = np.einsum("...i,...i", e1, h)
        ok = np.abs(det) > 1e-300
        inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
        s = origin - t0
        u = inv * np.einsum("...i,...i", s, h)
        qv = np.cross(s, e1)
        w = inv * np.einsum("...i,...i", direction, qv)
        t = inv * np.einsum("...i,...i", e2, qv)
        tol = 1e-12
        hit = ok & (u >= -tol) & (w >= -tol) & (u + w <= 1 + tol) & (t >= -tol) & (t <= 1 + tol)
        return (origin + t[..., None] * direction)[hit]

    def ball(self, points: np.ndarray) -> tuple[np.ndarray, float, float]:
        """A ball containing the points: centre (3,), radius (the farthest point's distance
        from the centre), and a bound on how far outside the solid it lies (radius minus
        the centre's depth; the radius itself for a centre whose depth is not known): of the
        points' own enclosing ball and the balls about the inside grid nodes, the one with
        the least bound."""
        points = _hull_vertices(points)  # the farthest point from any centre is one of them
        middle = (points.min(axis=0) + points.max(axis=0)) / 2
        centre = middle.copy()
        for step in range(CENTRE_STEPS):
            far = points[np.argmax(np.einsum("ij,ij->i", points - centre, points - centre))]
            centre = centre + (far - centre) / (step + 2)
        centres = np.concatenate([np.stack([middle, centre]), self.centres])
        depths = np.concatenate([np.zeros(2), self.depths])  # (their depth not measured)
        # the farthest of a few extreme points bounds each centre's radius from below: the
        # centres are measured against every point in the order of that bound, until it
        # passes the best found
        extreme = points[np.unique(np.argmax(points @ _DIRECTIONS.T, axis=0))]
        low_bound = _farthest(centres, extreme) - depths
        order = np.argsort(low_bound, kind="stable")
        best, best_bound = -1, np.inf
        slack = 1e-9 * self.extent
        for start in range(0, len(order), 128):
            chunk = order[start : start + 128]
            if low_bound[chunk[0]] > best_bound + slack:
                break
            bound = _farthest(centres[chunk], points) - depths[chunk]
            k = int(np.argmin(bound))
            if bound[k] < best_bound:
                best, best_bound = int(chunk[k]), float(bound[k])
        d = points - centres[best]
        radius = float(np.sqrt(np.einsum("pi,pi->p", d, d).max()))
        return centres[best], radius, max(0.0, radius - float(depths[best]))


def _farthest(centres: np.ndarray, points: np.ndarray) -> np.ndarray:
    """(c,) each centre's distance to the farthest point, by |p − c|² = |c|² − 2 c·p + |p|²
    (a product: rounding moves it by ~1e-16 of the squares; the chosen ball's radius is
    measured again directly)."""
    square = (
        np.einsum("ci,ci->c", centres, centres)[:, None]
        - 2.0 * centres @ points.T
        + np.einsum("pi,pi->p", points, points)[None]
    )
    return np.sqrt(np.maximum(square.max(axis=1), 0.0))


def _hull_vertices(points: np.ndarray) -> np.ndarray:
    """The points' convex hull vertices (all the points where qhull finds the set flat)."""
    from scipy.spatial import ConvexHull, QhullError

    if len(points) < 5:
        return points
    try:
        return points[ConvexHull(points).vertices]
    except QhullError:
        return points


def cover(mesh: Mesh) -> tuple[np.ndarray, np.ndarray]:
    """Centres (k, 3) m in the mesh's frame and radii (k,) m of spheres containing it (see
    the module docstring); deterministic."""
    pieces = _Pieces(mesh)

    def piece(low: np.ndarray, high: np.ndarray, candidates) -> tuple | None:
        """(bound, low, high, centre, radius, candidates) of the mesh's part in the box;
        None if empty."""
        p, near = pieces.points(low, high, candidates)
        if not len(p):
            return None
        centre, radius, bound = pieces.ball(p)
        return bound, p.min(axis=0), p.max(axis=0), centre, radius, near

    def halves(split: tuple) -> list[tuple]:
        _, low, high, _, _, candidates = split
        axis = int(np.argmax(high - low))
        middle = (low[axis] + high[axis]) / 2
        upper_low, lower_high = low.copy(), high.copy()
        upper_low[axis] = lower_high[axis] = middle
        return [
            h
            for h in (piece(low, lower_high, candidates), piece(upper_low, high, candidates))
            if h is not None
        ]

    first = piece(pieces.low, pieces.high, pieces.everything())
    found = [first] if first is not None else []
    tolerance = MESH_ERROR * pieces.extent
    while found and len(found) < MESH_SPHERES:
        worst = max(range(len(found)), key=lambda k: found[k][0])
        if found[worst][0] <= tolerance:
            break
        found[worst : worst + 1] = halves(found[worst])
    centres = np.array([c for _, _, _, c, _, _ in found]).reshape(-1, 3)
    radii = np.array([r for _, _, _, _, r, _ in found], dtype=np.float64)
    return centres, radii
