"""Collision geometry: the shapes of a URDF's `<collision>` elements and of task obstacles,
with their closed-form signed distances.

Shapes are expressed in their own frame: a `Box` of edge lengths `size` centred at the
origin, a `Cylinder` along z centred at the origin, a `Sphere` at the origin, a `Mesh` of
triangles. `Placed` puts a shape at a pose (4, 4) in a link (or obstacle) frame. Meshes are
loaded with trimesh, imported only here and only when a mesh is met; their paths resolve as
ROS resolves them: `package://PKG/rest` through `--package-path` directories, then
`ROS_PACKAGE_PATH`, then a folder named PKG above the URDF (`package:///rest`, naming no
package, as pinocchio reads it: `rest` below those folders, then below a folder above the
URDF); `file://` and plain paths relative to the URDF.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from trajc._frozen import readonly
from trajc.errors import RobotError
from trajc.rotations import rpy_matrix


@dataclass(frozen=True, slots=True)
class Box:
    """Edge lengths (3,) m, centred at the origin."""

    size: tuple[float, float, float]


@dataclass(frozen=True, slots=True)
class Cylinder:
    """radius, length m; axis z, centred at the origin."""

    radius: float
    length: float


@dataclass(frozen=True, slots=True)
class Sphere:
    radius: float


@dataclass(frozen=True, slots=True)
class Mesh:
    """Triangles: vertices (n, 3) m (scale applied), faces (m, 3) indices; source: the file."""

    vertices: np.ndarray
    faces: np.ndarray
    source: str

    def __post_init__(self) -> None:
        object.__setattr__(self, "vertices", readonly(self.vertices))
        faces = np.array(self.faces, dtype=np.int64, copy=True)
        faces.setflags(write=False)
        object.__setattr__(self, "faces", faces)


Shape = Box | Cylinder | Sphere | Mesh


@dataclass(frozen=True, slots=True)
class MeshFile:
    """A task obstacle's mesh as written: loaded (trimesh) only when collisions are checked."""

    path: Path


@dataclass(frozen=True, slots=True)
class Placed:
    """A shape at `pose` (4, 4): the shape's frame in the owner's (link or obstacle) frame."""

    shape: Shape
    pose: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "pose", readonly(self.pose))


def describe(shape: Shape) -> str:
    """A shape in a few words, for reports: 'box 0.1×0.2×0.3 m', 'mesh link4.stl'."""
    if isinstance(shape, Box):
        return "box " + "×".join(f"{x:g}" for x in shape.size) + " m"
    if isinstance(shape, Cylinder):
        return f"cylinder r {shape.radius:g} m, length {shape.length:g} m"
    if isinstance(shape, Sphere):
        return f"sphere r {shape.radius:g} m"
    return f"mesh {Path(shape.source).name} ({len(shape.faces)} triangles)"


def bounding_radius(placed: Placed) -> float:
    """The radius about the owner frame's origin of a ball that contains the placed shape."""
    centre = float(np.linalg.norm(placed.pose[:3, 3]))
    s = placed.shape
    if isinstance(s, Mesh):
        points = s.vertices @ placed.pose[:3, :3].T + placed.pose[:3, 3]
        return float(np.linalg.norm(points, axis=1).max(initial=0.0))
    if isinstance(s, Box):
        return centre + float(np.linalg.norm(s.size)) / 2
    if isinstance(s, Cylinder):
        return centre + float(np.hypot(s.radius, s.length / 2))
    return centre + s.radius


def signed_distance(shape: Shape, points: np.ndarray) -> np.ndarray:
    """Signed distance (...) m from points (..., 3), in the shape's frame, to the shape's
    surface: positive outside, negative inside (exact for the primitives; for a mesh the
    distance to its triangles (trimesh), negative inside a closed mesh (MeshQuery))."""
    p = np.asarray(points, dtype=np.float64)
    if isinstance(shape, Sphere):
        x, y, z = p[..., 0], p[..., 1], p[..., 2]
        return np.sqrt(x * x + y * y + z * z) - shape.radius
    if isinstance(shape, Box):  # per coordinate: numpy reduces a length-3 axis slowly
        q = [np.abs(p[..., i]) - shape.size[i] / 2 for i in range(3)]
        o = [np.maximum(x, 0.0) for x in q]
        outside = np.sqrt(o[0] * o[0] + o[1] * o[1] + o[2] * o[2])
        return outside + np.minimum(np.maximum(np.maximum(q[0], q[1]), q[2]), 0.0)
    if isinstance(shape, Cylinder):
        radial = np.hypot(p[..., 0], p[..., 1]) - shape.radius
        axial = np.abs(p[..., 2]) - shape.length / 2
        outside = np.hypot(np.maximum(radial, 0.0), np.maximum(axial, 0.0))
        return outside + np.minimum(np.maximum(radial, axial), 0.0)
    return _mesh_signed_distance(shape, p)


#: Recent meshes' queries (a Trimesh's search tree is what a signed distance costs to
#: build): {id(mesh): (mesh, query)}, the mesh held so that its id is not reused while cached
#: (a Mesh's arrays are read-only, so the query stays right).
_QUERIES: dict[int, tuple[Mesh, MeshQuery]] = {}
QUERIES_KEPT = 16


def _mesh_signed_distance(mesh: Mesh, p: np.ndarray) -> np.ndarray:
    return mesh_query(mesh).signed_distance(p)


def mesh_query(mesh: Mesh) -> MeshQuery:
    kept = _QUERIES.get(id(mesh))
    if kept is None or kept[0] is not mesh:
        if len(_QUERIES) >= QUERIES_KEPT:
            del _QUERIES[next(iter(_QUERIES))]
        kept = (mesh, MeshQuery(mesh))
        _QUERIES[id(mesh)] = kept
    return kept[1]


#: points × triangles per block of the winding number's sum
WINDING_BLOCK = 1 << 16


class MeshQuery:
    """Distances to a mesh's triangles (trimesh's closest points) and, for a closed mesh, what
    is inside: by the generalised winding number in float64 (the sum of the triangles' solid
    angles over 4π; inside where |w| ≥ ½, so a region inside two overlapping shells is
    inside). trimesh's own `contains` is not used: with embree it casts float32 rays, and on
    example-robot-data's UR5 upper arm it called points 12 mm inside outside, differently
    from call to call. `closed`: watertight once zero-area and repeated triangles are left
    out (they bound nothing); an open mesh has no inside."""

    def __init__(self, mesh: Mesh) -> None:
        import trimesh

        v, f = mesh.vertices, mesh.faces
        self.trimesh = trimesh.Trimesh(v, f, process=False)
        tri = v[f]
        area2 = np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
        keep = area2 > 0
        _, first = np.unique(np.sort(f, axis=1), axis=0, return_index=True)
        unique = np.zeros(len(f), dtype=bool)
        unique[first] = True
        solid = f[keep & unique]
        self.closed = bool(len(solid) and trimesh.Trimesh(v, solid, process=False).is_watertight)
        # per corner and coordinate one contiguous (F,) row: the winding number's products
        # then run on (points, F) arrays, not on axes of length 3
        tri = v[solid] if self.closed else np.zeros((0, 3, 3))
        self._corners = [[np.ascontiguousarray(tri[:, j, i]) for i in range(3)] for j in range(3)]

    def winding_numbers(self, points: np.ndarray) -> np.ndarray:
        """(k,) the winding number of each point (k, 3) about the closed mesh."""
        corner = self._corners
        out = np.zeros(len(points))
        triangles = len(corner[0][0])
        if not triangles:
            return out
        rows = max(1, WINDING_BLOCK // triangles)
        for k in range(0, len(points), rows):
            p = points[k : k + rows]
            a, b, c = ([x[None] - p[:, i, None] for i, x in enumerate(xyz)] for xyz in corner)
            la, lb, lc = (np.sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]) for x in (a, b, c))
            det = (
                a[0] * (b[1] * c[2] - b[2] * c[1])
                + a[1] * (b[2] * c[0] - b[0] * c[2])
                + a[2] * (b[0] * c[1] - b[1] * c[0])
            )
            ab = a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
            ac = a[0] * c[0] + a[1] * c[1] + a[2] * c[2]
            bc = b[0] * c[0] + b[1] * c[1] + b[2] * c[2]
            dot = la * lb * lc + ab * lc + ac * lb + bc * la
            out[k : k + rows] = 2.0 * np.arctan2(det, dot).sum(axis=1) / (4.0 * np.pi)
        return out

    def inside(self, points: np.ndarray) -> np.ndarray:
        """(k,) bool: within the closed mesh (on its surface counts); all False if open."""
        if not self.closed:
            return np.zeros(len(points), dtype=bool)
        return np.abs(self.winding_numbers(points)) >= 0.5 - 1e-6

    def signed_distance(self, p: np.ndarray) -> np.ndarray:
        """signed_distance's answer for this mesh."""
        import trimesh

        flat = np.asarray(p, dtype=np.float64).reshape(-1, 3)
        _, distance, _ = trimesh.proximity.closest_point(self.trimesh, flat)
        if self.closed:
            distance = np.where(self.inside(flat), -distance, distance)
        return distance.reshape(p.shape[:-1])


def surface_samples(shape: Shape, n: int, seed: int = 0) -> np.ndarray:
    """About n points (k, 3) on the shape's surface, in its frame (for tests and for the
    covering error): the mesh's vertices and random points of its triangles."""
    rng = np.random.default_rng(seed)
    if isinstance(shape, Sphere):
        v = rng.normal(size=(n, 3))
        return shape.radius * v / np.linalg.norm(v, axis=1, keepdims=True)
    if isinstance(shape, Box):
        half = np.asarray(shape.size) / 2
        p = rng.uniform(-1, 1, size=(n, 3))
        face = rng.integers(0, 3, size=n)
        p[np.arange(n), face] = np.where(p[np.arange(n), face] >= 0, 1.0, -1.0)
        corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
        return np.vstack([p, corners]) * half
    if isinstance(shape, Cylinder):
        angle = rng.uniform(0, 2 * np.pi, n)
        z = rng.uniform(-shape.length / 2, shape.length / 2, n)
        rim = np.stack([np.cos(angle), np.sin(angle)], axis=1) * shape.radius
        side = np.column_stack([rim, z])
        radius = shape.radius * np.sqrt(rng.uniform(0, 1, n))
        caps = np.column_stack(
            [radius * np.cos(angle), radius * np.sin(angle), np.sign(z) * shape.length / 2]
        )
        edges = np.column_stack([rim, np.where(z >= 0, 1, -1) * shape.length / 2])
        return np.vstack([side, caps, edges])
    tri = shape.vertices[shape.faces]
    k = rng.integers(0, len(tri), size=n)
    a, b = rng.uniform(size=(2, n))
    flip = a + b > 1
    a, b = np.where(flip, 1 - a, a), np.where(flip, 1 - b, b)
    inner = tri[k, 0] + a[:, None] * (tri[k, 1] - tri[k, 0]) + b[:, None] * (tri[k, 2] - tri[k, 0])
    return np.vstack([shape.vertices, inner])


def link_geometry(
    urdf_path: Path, package_paths: tuple[Path, ...] = ()
) -> dict[str, tuple[Placed, ...]]:
    """Every link's `<collision>` shapes (in the link frame), URDF order; links without any
    are left out. Raises RobotError naming the link and file of a mesh that cannot be read."""
    where = str(urdf_path)
    try:
        root = ET.fromstring(urdf_path.read_bytes())
    except (OSError, ET.ParseError) as exc:
        raise RobotError(where, "", f"cannot read the URDF's collision geometry ({exc})") from None
    out: dict[str, tuple[Placed, ...]] = {}
    for link in root.findall("link"):
        name = link.get("name", "")
        shapes = tuple(
            _collision(where, name, el, urdf_path, package_paths)
            for el in link.findall("collision")
        )
        if shapes:
            out[name] = shapes
    return out


def _collision(
    where: str, link: str, el: ET.Element, urdf_path: Path, package_paths: tuple[Path, ...]
) -> Placed:
    element = f"link '{link}' <collision>"
    pose = np.eye(4)
    origin = el.find("origin")
    if origin is not None:
        pose[:3, 3] = _numbers(where, element, origin.get("xyz", "0 0 0"), 3)
        pose[:3, :3] = rpy_matrix(_numbers(where, element, origin.get("rpy", "0 0 0"), 3))
    geometry = el.find("geometry")
    shape_el = None if geometry is None else next(iter(geometry), None)
    if shape_el is None:
        raise RobotError(where, element, "has no <geometry>")
    tag = shape_el.tag
    if tag == "box":
        size = _numbers(where, element, shape_el.get("size"), 3)
        return Placed(Box((float(size[0]), float(size[1]), float(size[2]))), pose)
    if tag == "cylinder":
        r = _numbers(where, element, shape_el.get("radius"), 1)[0]
        length = _numbers(where, element, shape_el.get("length"), 1)[0]
        return Placed(Cylinder(float(r), float(length)), pose)
    if tag == "sphere":
        return Placed(Sphere(float(_numbers(where, element, shape_el.get("radius"), 1)[0])), pose)
    if tag == "mesh":
        filename = shape_el.get("filename", "")
        scale = _numbers(where, element, shape_el.get("scale", "1 1 1"), 3)
        path = resolve_mesh(filename, urdf_path, package_paths)
        if path is None or not path.is_file():
            looked = f" (looked for {path})" if path is not None else ""
            hint = (  # a search path finds packages only; a plain path is the URDF's
                "pass --package-path DIR (the folder holding the package) or set ROS_PACKAGE_PATH"
                if filename.startswith("package://")
                else "mesh paths without package:// are relative to the URDF's folder"
            )
            raise RobotError(
                where, f"link '{link}'", f"collision mesh {filename!r} not found{looked}", hint
            )
        return Placed(load_mesh(path, scale, where, link), pose)
    raise RobotError(
        where, element, f"unknown geometry <{tag}>; expected box, cylinder, sphere, mesh"
    )


def _numbers(where: str, element: str, text: str | None, n: int) -> np.ndarray:
    try:
        values = np.array([float(v) for v in (text or "").split()], dtype=np.float64)
    except ValueError:
        values = np.zeros(0)
    if len(values) != n or not np.all(np.isfinite(values)):
        raise RobotError(where, element, f"expected {n} finite numbers, got {text!r}")
    return values


def resolve_mesh(filename: str, urdf_path: Path, package_paths: tuple[Path, ...]) -> Path | None:
    """The file a URDF mesh name refers to (see the module docstring); None when a package
    cannot be found."""
    if filename.startswith("file://"):
        return Path(filename[len("file://") :])
    if not filename.startswith("package://"):
        path = Path(filename)
        return path if path.is_absolute() else urdf_path.parent / path
    package, _, rest = filename[len("package://") :].partition("/")
    roots = [*package_paths]
    roots += [Path(p) for p in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if p]
    if not package:  # `package:///dir/mesh.stl`: no package named; the path is under a root
        return _unnamed_package(rest.lstrip("/"), roots, urdf_path)
    for root in roots:
        for candidate in (root / package, root):
            if candidate.name == package and (candidate / rest).is_file():
                return candidate / rest
        found = next(
            (p for p in sorted(root.glob(f"*/{package}")) + sorted(root.glob(f"*/*/{package}"))),
            None,
        )
        if found is not None and (found / rest).is_file():
            return found / rest
    for parent in urdf_path.resolve().parents:
        if parent.name == package:
            return parent / rest
    return None


def _unnamed_package(rest: str, roots: list[Path], urdf_path: Path) -> Path | None:
    """`package:///rest` names no package (example-robot-data's Talos v2 URDFs write
    `package:///example-robot-data/robots/...`): `rest` is looked for below each search
    folder, as pinocchio reads it, then below each folder above the URDF. Split as
    `package://PKG/rest`, the empty name matched the filesystem root, and the mesh was looked
    for at `/example-robot-data/...` whatever --package-path said."""
    for root in [*roots, *urdf_path.resolve().parents]:
        if (root / rest).is_file():
            return root / rest
    return None


#: meshes read in this process, by (resolved path, scale), each with the file's (mtime, size)
#: when read: a compile with `avoid:` builds the scene twice (planning, then the check), and
#: a large DAE or STL takes seconds to read (example-robot-data's Unitree Z1: 1.75 s a read,
#: 4 reads a compile); a changed file replaces its entry; at most MESHES_KEPT kept
_READ: dict[tuple[str, bytes], tuple[tuple[int, int], Mesh]] = {}
MESHES_KEPT = 256


def load_mesh(path: Path, scale: np.ndarray, where: str, link: str) -> Mesh:
    """A mesh file (STL, DAE, OBJ, ... as trimesh reads them) as one triangle mesh, read
    once per process while the file stays as it was; a file the compile reads
    (`trajc.inputs`: the depfile names it, every time)."""
    from trajc import inputs

    inputs.record(path)
    try:
        st = path.stat()
    except OSError:  # trimesh says what is wrong with it
        return _read_mesh(path, scale, where, link)
    key, stamp = (str(path.resolve()), np.asarray(scale).tobytes()), (st.st_mtime_ns, st.st_size)
    kept = _READ.get(key)
    if kept is not None and kept[0] == stamp:
        return kept[1]
    mesh = _read_mesh(path, scale, where, link)
    _READ.pop(key, None)
    if len(_READ) >= MESHES_KEPT:
        del _READ[next(iter(_READ))]
    _READ[key] = (stamp, mesh)
    return mesh


def _read_mesh(path: Path, scale: np.ndarray, where: str, link: str) -> Mesh:
    import trimesh

    try:
        loaded = trimesh.load(str(path), force="mesh")
    except Exception as exc:  # trimesh raises many kinds for unreadable files
        raise RobotError(
            where, f"link '{link}'", f"cannot read collision mesh {path}: {exc}"
        ) from None
    if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0:
        raise RobotError(where, f"link '{link}'", f"collision mesh {path} has no triangles")
    return Mesh(np.asarray(loaded.vertices, dtype=np.float64) * scale, loaded.faces, str(path))
