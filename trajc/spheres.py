"""Conservative sphere covers: every link's collision geometry replaced by spheres whose union
provably contains it (the fast model of `trajc.collision`).

- A sphere is its own cover.
- A cylinder (radius r, length L) is cut into k slabs of half-height h = L/(2k) ≤ 0.35·r; the
  sphere about each slab's centre with radius √(r² + h²) contains the slab (its farthest
  points are the slab's rim corners).
- A box is cut into cells along each edge (no cell edge longer than twice the shortest edge
  of the box, at most 6 per edge); each cell's circumscribed sphere contains it.
- A mesh: split into pieces, each in one ball, where the cover lies farthest outside it
  (`trajc.mesh_cover`: at most MESH_SPHERES balls, each containing the vertices of the
  mesh's part in an axis-aligned box, centred where it bulges least). Covers of meshes are
  cached by the mesh's bytes, in memory and on disk (`trajc.disk_cache`).

The covering error of a link is the one-sided Hausdorff distance from the cover to the
geometry: how far outside the geometry a point of the spheres can lie (measured on samples
of the sphere surfaces, where the farthest points are), so a clearance the sphere model
reports is at most this much smaller than the true one.

A sidecar `<urdf stem>.spheres.yaml` beside the URDF ({link: [[x, y, z, r], ...]}, m, link
frame) gives a link's spheres by hand (as cuRobo's and VAMP's configurations do); they are
used only if they contain the link's geometry (its surface samples and vertices).
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from trajc import disk_cache
from trajc._frozen import readonly
from trajc.geometry import (
    Box,
    Cylinder,
    Mesh,
    Placed,
    Shape,
    Sphere,
    signed_distance,
    surface_samples,
)

SLAB_RATIO = 0.35  # a cylinder slab's half-height, relative to its radius
BOX_CELLS_MAX = 6
ERROR_SAMPLES = 64  # points per sphere surface when measuring the covering error

_MESH_CACHE: dict[str, tuple[np.ndarray, np.ndarray]] = {}


@dataclass(frozen=True, slots=True)
class SphereModel:
    """links: the links that have geometry; per sphere: `link` (index into links), `centres`
    (n, 3) m in that link's frame, `radii` (n,) m. Per link: `counts` its number of spheres
    (its covering error: `covering_errors`, measured where it is reported)."""

    links: tuple[str, ...]
    link: np.ndarray
    centres: np.ndarray
    radii: np.ndarray

    def __post_init__(self) -> None:
        index = np.array(self.link, dtype=np.int64, copy=True)
        index.setflags(write=False)
        object.__setattr__(self, "link", index)
        object.__setattr__(self, "centres", readonly(self.centres))
        object.__setattr__(self, "radii", readonly(self.radii))

    @property
    def counts(self) -> tuple[int, ...]:
        return tuple(int(c) for c in np.bincount(self.link, minlength=len(self.links)))


def covers(shape: Shape) -> list[tuple[np.ndarray, np.ndarray]]:
    """The candidate covers of a shape (each: centres (k, 3) m in the shape's frame, radii
    (k,) m, containing it). A cylinder has two: thin slabs throughout (tight radially, but
    bulging past the flat ends by up to ~0.7·r: right where caps cover the ends, as on a
    capsule), and the same with end slabs of half-height r (0.41·r everywhere)."""
    if not isinstance(shape, Cylinder):
        return [cover(shape)]
    r, length = shape.radius, shape.length
    out = [_slabs(r, length, 0.0)]
    if length > 2 * r:
        out.append(_slabs(r, length, r))
    return out


def _slabs(r: float, length: float, end: float) -> tuple[np.ndarray, np.ndarray]:
    """Slabs of a cylinder: two end slabs of half-height `end` (none if 0), the rest thin."""
    inner = length - 4 * end
    k = max(1, math.ceil(inner / (2 * SLAB_RATIO * r)))
    h = inner / (2 * k)
    z = list(-inner / 2 + (2 * np.arange(k) + 1) * h)
    radii = [math.hypot(r, h)] * k
    if end > 0:
        z += [-length / 2 + end, length / 2 - end]
        radii += [math.hypot(r, end)] * 2
    centres = np.column_stack([np.zeros(len(z)), np.zeros(len(z)), z])
    return centres, np.array(radii)


def cover(shape: Shape) -> tuple[np.ndarray, np.ndarray]:
    """Centres (k, 3) m in the shape's frame and radii (k,) m of spheres containing it."""
    if isinstance(shape, Sphere):
        return np.zeros((1, 3)), np.array([shape.radius])
    if isinstance(shape, Cylinder):
        return _slabs(shape.radius, shape.length, 0.0)
    if isinstance(shape, Box):
        size = np.asarray(shape.size, dtype=np.float64)
        counts = np.clip(np.ceil(size / (2 * size.min())), 1, BOX_CELLS_MAX).astype(int)
        return _cells(-size / 2, size / counts, counts, np.ones(tuple(counts), dtype=bool))
    return _mesh_cover(shape)


def _cells(
    low: np.ndarray, cell: np.ndarray, counts: np.ndarray, keep: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    axes = [low[i] + (np.arange(counts[i]) + 0.5) * cell[i] for i in range(3)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
    centres = grid[keep]
    return centres, np.full(len(centres), float(np.linalg.norm(cell)) / 2)


def _mesh_cover(mesh: Mesh) -> tuple[np.ndarray, np.ndarray]:
    """trajc.mesh_cover's cover, cached by the mesh's bytes and the rule's version."""
    from trajc import mesh_cover

    key = hashlib.sha256(
        mesh.vertices.tobytes() + mesh.faces.tobytes() + mesh_cover.VERSION.encode()
    ).hexdigest()
    if key not in _MESH_CACHE and (kept := disk_cache.load("mesh-cover", key)) is not None:
        _MESH_CACHE[key] = (kept["centres"], kept["radii"])
    if key not in _MESH_CACHE:
        centres, radii = mesh_cover.cover(mesh)
        _MESH_CACHE[key] = (centres, radii)
        disk_cache.store("mesh-cover", key, centres=centres, radii=radii)
    centres, radii = _MESH_CACHE[key]
    return centres.copy(), radii.copy()


def placed_cover(placed: Placed, link: tuple[Placed, ...] = ()) -> tuple[np.ndarray, np.ndarray]:
    """The cover of a placed shape, centres in the owner's frame: of its candidates, the one
    that lies least outside the union of `link` (the owner's shapes; default: this one)."""
    candidates = covers(placed.shape)
    best: tuple[float, np.ndarray, np.ndarray] | None = None
    for centres, radii in candidates:
        c = centres @ placed.pose[:3, :3].T + placed.pose[:3, 3]
        if len(candidates) == 1:  # nothing to choose: no error to measure
            return c, radii
        error = covering_error(link or (placed,), c, radii)
        if best is None or error < best[0]:
            best = (error, c, radii)
    assert best is not None
    return best[1], best[2]


def union_distance(shapes: tuple[Placed, ...], points: np.ndarray) -> np.ndarray:
    """Signed distance (n,) from points (n, 3) in the owner's frame to the union of shapes."""
    out = np.full(len(points), np.inf)
    for placed in shapes:
        local = (points - placed.pose[:3, 3]) @ placed.pose[:3, :3]
        out = np.minimum(out, signed_distance(placed.shape, local))
    return out


#: spheres whose surface samples are measured together in `covering_error`
ERROR_BATCH = 16


def covering_errors(
    spheres: SphereModel, geometry: dict[str, tuple[Placed, ...]]
) -> tuple[float, ...]:
    """Each link's covering error (`covering_error`, m), in `spheres.links`' order, measured
    on demand: a mesh link's closest-point and winding-number queries take seconds (~8 s of
    CPU for example-robot-data's xArm7), and only `trajc info --collision` reports them, so
    a compile does not measure them."""
    return tuple(
        covering_error(geometry[link], spheres.centres[mine], spheres.radii[mine])
        for link, mine in ((link, spheres.link == k) for k, link in enumerate(spheres.links))
    )


def covering_error(shapes: tuple[Placed, ...], centres: np.ndarray, radii: np.ndarray) -> float:
    """How far outside the shapes a point of the spheres lies, at most (sampled on the sphere
    surfaces, Fibonacci points), m; 0 when the spheres hug the geometry exactly.

    Signed distance is 1-Lipschitz, so no point of a sphere lies farther out than its
    centre's distance plus its radius: the spheres are measured in that bound's falling
    order, and those whose bound does not exceed the largest distance found are skipped (the
    same maximum as measuring all; a mesh's hundreds of cells, most deep inside, cost a few
    batches instead of seconds of closest-point queries)."""
    if not len(centres):
        return 0.0
    n = ERROR_SAMPLES
    i = np.arange(n) + 0.5
    polar = np.arccos(1 - 2 * i / n)
    azimuth = math.pi * (1 + 5**0.5) * i
    unit = np.column_stack(
        [np.cos(azimuth) * np.sin(polar), np.sin(azimuth) * np.sin(polar), np.cos(polar)]
    )
    bound = union_distance(shapes, centres) + radii
    order = np.argsort(-bound, kind="stable")
    worst = 0.0
    for start in range(0, len(order), ERROR_BATCH):
        batch = order[start : start + ERROR_BATCH]
        if bound[batch[0]] <= worst:
            break
        points = (centres[batch, None, :] + radii[batch, None, None] * unit[None]).reshape(-1, 3)
        worst = max(worst, float(union_distance(shapes, points).max()))
    return worst


#: surface samples per shape when a sidecar's spheres are checked to contain the geometry
SIDECAR_SAMPLES = 2000


def sidecar_path(urdf_path: Path) -> Path:
    """`<urdf stem>.spheres.yaml` beside the URDF: spheres a user tuned, per link."""
    return urdf_path.with_name(urdf_path.stem + ".spheres.yaml")


def read_sidecar(path: Path) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """{link: [[x, y, z, r], ...]} (m, link frame) → centres (k, 3) and radii (k,) per link;
    RobotError naming the file and link on bad content."""
    import yaml

    from trajc.errors import RobotError

    try:
        doc = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
    except (OSError, yaml.YAMLError) as exc:
        raise RobotError(str(path), "", f"cannot read the sphere file ({exc})") from None
    if not isinstance(doc, dict):
        raise RobotError(str(path), "", "expected a mapping {link: [[x, y, z, r], ...]}")
    out = {}
    for link, rows in doc.items():
        try:
            values = np.array(rows, dtype=np.float64).reshape(-1, 4)
        except (TypeError, ValueError):
            values = np.zeros((0, 4))
        if not len(values) or not np.all(np.isfinite(values)) or np.any(values[:, 3] <= 0):
            raise RobotError(
                str(path), f"link '{link}'", "expected a list of [x, y, z, radius > 0] in m"
            )
        out[str(link)] = (values[:, :3], values[:, 3])
    return out


def uncovered(shapes: tuple[Placed, ...], centres: np.ndarray, radii: np.ndarray) -> float:
    """How far the geometry (surface samples, vertices) reaches outside the spheres, m."""
    worst = 0.0
    for placed in shapes:
        local = surface_samples(placed.shape, SIDECAR_SAMPLES, seed=0)
        points = local @ placed.pose[:3, :3].T + placed.pose[:3, 3]
        gap = np.linalg.norm(points[:, None] - centres[None], axis=-1) - radii[None]
        worst = max(worst, float(gap.min(axis=1).max()))
    return worst


def model(
    geometry: dict[str, tuple[Placed, ...]],
    links: tuple[str, ...],
    given: dict[str, tuple[np.ndarray, np.ndarray]] | None = None,
    given_path: str = "",
) -> SphereModel:
    """The sphere model of `links` (in that order; those without geometry are left out);
    `given`: a sidecar's spheres for some links, used if they contain the geometry (else
    RobotError naming the link and by how much)."""
    from trajc.errors import RobotError

    kept = tuple(link for link in links if link in geometry)
    index, centres, radii = [], [], []
    for k, link in enumerate(kept):
        if given and link in given:
            c, r = given[link]
            gap = uncovered(geometry[link], c, r)
            if gap > 1e-9:
                raise RobotError(
                    given_path,
                    f"link '{link}'",
                    f"the spheres leave its collision geometry uncovered by {gap * 1e3:.3g} mm",
                    "enlarge or add spheres, or remove the link to use the automatic cover",
                )
        else:
            parts = [placed_cover(p, geometry[link]) for p in geometry[link]]
            c = np.vstack([p[0] for p in parts])
            r = np.concatenate([p[1] for p in parts])
        index.append(np.full(len(r), k))
        centres.append(c)
        radii.append(r)
    if not kept:
        return SphereModel((), np.zeros(0, int), np.zeros((0, 3)), np.zeros(0))
    return SphereModel(kept, np.concatenate(index), np.vstack(centres), np.concatenate(radii))
