"""trajc.mesh_cover: the spheres of a mesh contain it (surface and solid), whatever its shape,
and hug it: few spheres, little bulge, concave parts left out."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from trajc import mesh_cover, spheres
from trajc.geometry import Mesh, Placed, mesh_query, surface_samples


def _mesh(m: trimesh.Trimesh, name: str) -> Mesh:
    return Mesh(np.asarray(m.vertices, dtype=np.float64), np.asarray(m.faces), name)


def _outside(points: np.ndarray, centres: np.ndarray, radii: np.ndarray) -> float:
    """How far the farthest point lies outside every sphere (≤ 0: all covered), m."""
    gap = np.linalg.norm(points[:, None] - centres[None], axis=-1) - radii[None]
    return float(gap.min(axis=1).max())


def _error(mesh: Mesh, centres: np.ndarray, radii: np.ndarray) -> float:
    return spheres.covering_error((Placed(mesh, np.eye(4)),), centres, radii)


def test_a_ring_is_covered_solid_and_all_and_its_hole_left_open():
    ring = trimesh.creation.annulus(r_min=0.04, r_max=0.07, height=0.05)
    mesh = _mesh(ring, "ring")
    centres, radii = mesh_cover.cover(mesh)
    assert len(radii) <= mesh_cover.MESH_SPHERES
    assert _outside(surface_samples(mesh, 4000, seed=1), centres, radii) <= 1e-12
    rng = np.random.default_rng(2)
    r, angle = rng.uniform(0.04, 0.07, 3000), rng.uniform(0, 2 * np.pi, 3000)
    solid = np.column_stack(
        [r * np.cos(angle), r * np.sin(angle), rng.uniform(-0.025, 0.025, 3000)]
    )
    assert _outside(solid, centres, radii) <= 1e-12
    # the hole (radius 40 mm): its axis stays clear of the spheres by 20 mm and more (the
    # grid of cells this replaced left 12.5 mm)
    axis = np.column_stack([np.zeros(11), np.zeros(11), np.linspace(-0.025, 0.025, 11)])
    clear = np.linalg.norm(axis[:, None] - centres[None], axis=-1) - radii[None]
    assert clear.min() > 0.02
    # and the spheres lie within 11 % of the ring's extent outside it (the cells: 19.5 %)
    assert _error(mesh, centres, radii) <= 0.11 * 0.14


def test_an_ellipsoid_is_hugged_by_few_spheres():
    blob = trimesh.creation.icosphere(subdivisions=2, radius=0.07)
    blob.apply_scale((1.0, 0.6, 1.8))
    mesh = _mesh(blob, "ellipsoid")
    centres, radii = mesh_cover.cover(mesh)
    assert len(radii) <= mesh_cover.MESH_SPHERES
    samples = surface_samples(mesh, 4000, seed=3)
    assert _outside(samples, centres, radii) <= 1e-12
    inner = samples * np.random.default_rng(4).uniform(0, 1, (len(samples), 1))
    assert _outside(inner, centres, radii) <= 1e-12
    # 4.7 % of its 252 mm (the cells this replaced: 112 spheres, 51 mm)
    assert _error(mesh, centres, radii) <= 0.06 * 0.252


@pytest.mark.parametrize("seed", range(4))
def test_random_convex_solids_are_contained(seed):
    rng = np.random.default_rng(seed)
    points = rng.normal(size=(40, 3)) * rng.uniform(0.02, 0.2, 3)
    hull = trimesh.convex.convex_hull(points)
    mesh = _mesh(hull, f"hull {seed}")
    centres, radii = mesh_cover.cover(mesh)
    samples = surface_samples(mesh, 3000, seed=seed)
    assert _outside(samples, centres, radii) <= 1e-12
    weights = rng.dirichlet(np.ones(len(hull.vertices)), 2000)
    assert _outside(weights @ hull.vertices, centres, radii) <= 1e-12


def test_faces_on_the_bounding_box_and_an_open_surface():
    """A box mesh has every face on its bounding box (the boxes are grown for them); an
    open mesh (two faces taken off) is covered over its surface."""
    box = trimesh.creation.box((0.2, 0.1, 0.05))
    for m, name in ((box, "box"), (trimesh.Trimesh(box.vertices, box.faces[:-2]), "open")):
        mesh = _mesh(m, name)
        centres, radii = mesh_cover.cover(mesh)
        assert _outside(surface_samples(mesh, 3000, seed=5), centres, radii) <= 1e-12, name
    corners = np.asarray(box.vertices)
    inner = corners * np.random.default_rng(6).uniform(0, 1, (2000, 1, 1))
    closed = mesh_cover.cover(_mesh(box, "box"))
    assert _outside(inner.reshape(-1, 3), *closed) <= 1e-12


def test_the_cover_is_the_same_twice():
    blob = trimesh.creation.icosphere(subdivisions=1, radius=0.05)
    blob.apply_scale((1.0, 0.5, 1.5))
    first = mesh_cover.cover(_mesh(blob, "a"))
    second = mesh_cover.cover(_mesh(blob, "a"))
    assert all(a.tobytes() == b.tobytes() for a, b in zip(first, second, strict=True))


def test_overlapping_shells_are_one_solid_and_a_zero_area_face_leaves_it_closed():
    """Inside is by winding number (|w| ≥ ½): the region inside two overlapping shells is
    inside (a ray-parity test calls it outside); a zero-area triangle bounds nothing, so the
    solid stays closed and its inside covered."""
    from trimesh import transformations

    second = trimesh.creation.box(
        [0.2] * 3, transform=transformations.translation_matrix([0.1] * 3)
    )
    union = trimesh.util.concatenate([trimesh.creation.box([0.2] * 3), second])
    mesh = _mesh(union, "two shells")
    overlap = np.random.default_rng(7).uniform(0.0, 0.1, (3000, 3))
    assert mesh_query(mesh).inside(overlap).all()
    assert _outside(overlap, *mesh_cover.cover(mesh)) <= 1e-12
    ball = trimesh.creation.icosphere(subdivisions=2, radius=0.1)
    flawed = Mesh(np.asarray(ball.vertices), np.concatenate([ball.faces, [[0, 0, 1]]]), "flawed")
    assert mesh_query(flawed).closed
    rng = np.random.default_rng(8)
    direction = rng.normal(size=(3000, 3))
    inner = direction / np.linalg.norm(direction, axis=1, keepdims=True)
    inner *= 0.095 * rng.uniform(0, 1, (3000, 1))  # inside the icosphere's inscribed ball
    assert _outside(inner, *mesh_cover.cover(flawed)) <= 1e-12


def test_inside_by_winding_number_matches_the_box_it_is():
    box = _mesh(trimesh.creation.box((0.3, 0.2, 0.1)), "box")
    points = np.random.default_rng(9).uniform(-0.2, 0.2, (4000, 3))
    truth = np.all(np.abs(points) <= np.array([0.15, 0.1, 0.05]), axis=1)
    assert np.array_equal(mesh_query(box).inside(points), truth)
    assert (
        not mesh_query(_mesh(trimesh.creation.box((0.3, 0.2, 0.1)), "b"))
        .inside(np.array([[0.0, 0.0, 0.2]]))
        .any()
    )


def test_a_point_inside_one_shell_next_to_anothers_buried_face_is_inside():
    """Its closest surface point is on the second box's face inside the first box, whose
    normal points at it: a closest-point (pseudo-normal) sign would call it outside, and did
    on example-robot-data's UR5 upper arm (86 of 4000 points, up to 47 mm deep)."""
    from trimesh import transformations

    second = trimesh.creation.box(
        [0.2] * 3, transform=transformations.translation_matrix([0.15, 0, 0])
    )
    union = _mesh(trimesh.util.concatenate([trimesh.creation.box([0.2] * 3), second]), "u")
    query = mesh_query(union)
    point = np.array([[0.03, 0.0, 0.0]])
    assert query.inside(point).all()
    assert query.signed_distance(point)[0] == pytest.approx(-0.02)
