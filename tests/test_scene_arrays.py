"""The prepared scene (trajc.scene_arrays) gives the trajectory check's sphere-model gaps float
for float at static configurations, whatever the batch, and its decision-only pass (spheres
looked at only below the thresholds) tells free from not free as the full pass does."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from conftest import wall_free_space

from trajc import (
    free_space,
    link_pairs,
    pair_gaps,
    robot_body,
    scene_arrays,
    scene_placement,
    sphere_clusters,
    sphere_gaps,
)


@pytest.fixture(scope="module")
def space() -> free_space.FreeSpace:
    return wall_free_space()


def _configurations(space: free_space.FreeSpace, n: int, seed: int) -> np.ndarray:
    """Uniform within the limits, half of them folded near the table (mostly colliding)."""
    rng = np.random.default_rng(seed)
    q = rng.uniform(space.lower, space.upper, size=(n, len(space.lower)))
    near = np.array([0.0, 0.9, 0.0, -1.2, 0.0, 2.0, 0.8]) + rng.normal(0, 0.4, (n // 2, 7))
    return np.concatenate([q, np.clip(near, space.lower, space.upper)])


def _planned(space: free_space.FreeSpace, per: list[np.ndarray]) -> np.ndarray:
    """The trajectory check's per-obstacle gaps (O arrays of (N, L)) as the planners hold
    them (N, O, L): +inf for the pairs of a still link and a still obstacle that the exact
    geometry keeps the margin apart (`free_space.cleared_still_links`)."""
    expected = np.stack(per, axis=1)
    expected[:, space.scene.cleared] = np.inf
    return expected


def test_the_still_links_cleared_are_the_base_and_no_moving_link(space):
    """The wall scene's planners leave out the Panda's base link (panda_link0) against every
    obstacle (the exact geometry keeps it clear of them), and no link a joint moves."""
    cleared = space.scene.cleared
    assert cleared.shape == (len(space.obstacles), len(space.body.links))
    assert [space.body.links[k] for k in np.flatnonzero(cleared.any(axis=0))] == ["panda_link0"]
    assert cleared[:, space.body.links.index("panda_link0")].all()


@pytest.mark.parametrize("seed", range(3))
def test_gaps_are_the_sphere_gap_passes_float_for_float(space, seed):
    q = _configurations(space, 200, seed)
    b, n = space.body, len(q)
    frames = [np.broadcast_to(f, (n, 4, 4)) for f in space.frames]
    per, pair = sphere_gaps.sphere_gaps(
        b,
        robot_body.link_poses(space.robot, b, q),
        np.zeros((n, len(space.robot.chain))),
        space.obstacles,
        frames,
        [np.zeros(n) for _ in space.obstacles],
        space.pairs,
        space.margin,
    )
    assert (pair < sphere_gaps.DETAIL_BAND).sum() > 50  # the sphere-pair pass is exercised
    limit = space.margin + sphere_gaps.DETAIL_BAND
    got = scene_arrays.configuration_gaps(space.scene, q, limit)
    np.testing.assert_array_equal(got.obstacle, _planned(space, per))
    np.testing.assert_array_equal(got.pair, pair)
    # a row alone, and small batches (placed all at once) give the same numbers
    for k in (0, 7, n - 1):
        alone = scene_arrays.configuration_gaps(space.scene, q[k : k + 1], limit)
        np.testing.assert_array_equal(alone.obstacle[0], got.obstacle[k])
        np.testing.assert_array_equal(alone.pair[0], got.pair[k])
    few = scene_arrays.configuration_gaps(space.scene, q[:5], limit)
    np.testing.assert_array_equal(few.pair, got.pair[:5])


#: the wall cell's obstacles replaced by one of every kind, several of some, turned and
#: interleaved: the gaps of a kind are computed for all its obstacles at once
MIXED = (
    "  - {name: table, box: {size: [0.6, 1.2, 0.04]}, pose: {xyz: [0.50, 0, -0.02], "
    "rpy: [0, 0, 0]}}\n"
    "  - {name: post, cylinder: {radius: 0.03, length: 0.5}, pose: {xyz: [0.45, 0.1, 0.25], "
    "rpy: [0.2, -0.1, 0]}}\n"
    "  - {name: crate, box: {size: [0.2, 0.1, 0.3]}, pose: {xyz: [0.55, -0.15, 0.15], "
    "rpy: [0, 0, 0.7]}}\n"
    "  - {name: ball, sphere: {radius: 0.08}, pose: {xyz: [0.4, 0.0, 0.45], rpy: [0, 0, 0]}}\n"
    "  - {name: rod, mesh: rod.stl, pose: {xyz: [0.3, -0.3, 0.3], rpy: [0, 0.4, 0]}}\n"
    "  - {name: bar, cylinder: {radius: 0.02, length: 0.4}, pose: {xyz: [0.6, 0.25, 0.2], "
    "rpy: [1.2, 0, 0.3]}}\n"
)


def _mixed_space(folder) -> free_space.FreeSpace:
    import trimesh
    from conftest import EXAMPLES, free_space_of

    trimesh.creation.cylinder(radius=0.04, height=0.5).export(folder / "rod.stl")
    text = (EXAMPLES / "panda_around_wall.yaml").read_text()
    start, end = text.index("obstacles:\n") + len("obstacles:\n"), text.index("collision:")
    text = text[:start] + MIXED + text[end:]
    text = text.replace("robot: ../robots/", f"robot: {EXAMPLES.parent / 'robots'}/")
    path = folder / "mixed.yaml"
    path.write_text(text)
    return free_space_of(text, path)


def test_every_obstacle_kind_at_once_gives_the_sphere_gap_passes_float_for_float(tmp_path):
    """Boxes, cylinders, a sphere and a mesh, interleaved: each kind's obstacles computed
    together (scene_arrays' groups) give the trajectory check's per-obstacle numbers, and
    the decision pass the full pass's answer."""
    space = _mixed_space(tmp_path)
    assert [g.kind for g in space.scene.groups] == ["box", "cylinder", "sphere", "mesh"]
    q = _configurations(space, 300, 4)
    n = len(q)
    per, pair = sphere_gaps.sphere_gaps(
        space.body,
        robot_body.link_poses(space.robot, space.body, q),
        np.zeros((n, len(space.robot.chain))),
        space.obstacles,
        [np.broadcast_to(f, (n, 4, 4)) for f in space.frames],
        [np.zeros(n) for _ in space.obstacles],
        space.pairs,
        space.margin,
    )
    limit = space.margin + sphere_gaps.DETAIL_BAND
    got = scene_arrays.configuration_gaps(space.scene, q, limit)
    expected = _planned(space, per)
    detailed = expected < limit  # the sphere-by-sphere pass is exercised for every obstacle
    assert all(detailed[:, k].sum() > 10 for k in range(len(space.obstacles)))
    np.testing.assert_array_equal(got.obstacle, expected)
    np.testing.assert_array_equal(got.pair, pair)
    for k in (0, 150, n - 1):
        alone = scene_arrays.configuration_gaps(space.scene, q[k : k + 1], limit)
        np.testing.assert_array_equal(alone.obstacle[0], got.obstacle[k])
    obstacle, _, own = space.gaps(q)
    full = space.within_limits(q) & (obstacle >= space.margin) & (own >= 0.0)
    assert 30 < full.sum() < n - 30
    np.testing.assert_array_equal(space.free(q), full)
    np.testing.assert_array_equal(space.free(q[:20]), full[:20])


def test_aligned_obstacles_give_the_rotation_products_floats(tmp_path, monkeypatch):
    """An obstacle whose rotation is exactly the identity (`ObstacleGroup.aligned`: the
    wall cell's boxes, the mixed scene's table and ball) is placed by the subtraction
    alone: the same gaps, bound and sphere by sphere, as the product by its rotation; and
    so an obstacle at a time (BOUND_CHUNK)."""
    for space, chunk in (
        (wall_free_space(), None),
        (wall_free_space(), 1),
        (_mixed_space(tmp_path), None),
    ):
        if chunk is not None:
            monkeypatch.setattr(scene_arrays, "BOUND_CHUNK", chunk)
        scene = space.scene
        assert any(g.aligned for g in scene.groups)
        general = replace(
            scene, groups=tuple(replace(g, aligned=False) for g in scene.groups), plain=False
        )
        q = _configurations(space, 150, 6)
        for below in (space.margin, space.margin + sphere_gaps.DETAIL_BAND, 10.0):
            got = scene_arrays.configuration_gaps(scene, q, below)
            want = scene_arrays.configuration_gaps(general, q, below)
            np.testing.assert_array_equal(got.obstacle, want.obstacle)
            np.testing.assert_array_equal(got.pair, want.pair)
        np.testing.assert_array_equal(
            scene_arrays.configurations_free(scene, q, space.margin),
            scene_arrays.configurations_free(general, q, space.margin),
        )


def test_pair_by_pair_and_all_at_once_give_the_same_gaps(space, monkeypatch):
    q = _configurations(space, 200, 5)
    limit = space.margin + sphere_gaps.DETAIL_BAND
    monkeypatch.setattr(pair_gaps, "PAIR_BY_PAIR", 0)
    by_pair = scene_arrays.configuration_gaps(space.scene, q, limit)
    monkeypatch.setattr(pair_gaps, "PAIR_BY_PAIR", 10**9)
    at_once = scene_arrays.configuration_gaps(space.scene, q, limit)
    np.testing.assert_array_equal(by_pair.pair, at_once.pair)


@pytest.mark.parametrize("chunk", [7, pair_gaps.PAIR_CHUNK])
def test_the_decision_pass_tells_free_as_the_full_pass(space, monkeypatch, chunk):
    """Its self-collision pass looks only at the spheres near the other link's bounding
    sphere (`_pairs_touch`), PAIR_CHUNK entries at a time: the full pass's answers."""
    monkeypatch.setattr(pair_gaps, "PAIR_CHUNK", chunk)
    q = _configurations(space, 600, 11)
    obstacle, _, own = space.gaps(q)
    full = space.within_limits(q) & (obstacle >= space.margin) & (own >= 0.0)
    assert 50 < full.sum() < len(q) - 50
    np.testing.assert_array_equal(space.free(q), full)
    for k in (0, 299, 599):  # a few configurations at a time: the spheres placed all at once
        np.testing.assert_array_equal(space.free(q[k : k + 20]), full[k : k + 20])
    self_free = own >= 0.0
    assert 50 < self_free.sum() < len(q) - 50  # the pairs' pass decides some
    quick, _, quick_own = space.gaps(q, decide=True)
    assert np.all(quick <= obstacle) and np.all(quick_own <= own)  # bounds stand in: lower


@pytest.mark.parametrize(
    "urdf, tool",
    [
        ("robots/ur5e.urdf", None),  # its links on 7 of the chain's 8 frames
        ("tests/data/gripper.urdf", "tcp"),  # mimic, continuous and prismatic joints
    ],
)
def test_link_frames_are_the_checks_float_for_float(urdf, tool, monkeypatch):
    """The planners' link frames (one array, each joint's products written in place) are
    the numbers of the trajectory check's robot_body.link_transforms on other chains than
    the Panda's: mimic, prismatic and continuous joints, a link offset from its frame; and
    so in passes of FRAME_ROWS configurations."""
    from dataclasses import replace
    from pathlib import Path

    from trajc.geometry import Placed, Sphere
    from trajc.robot import load_robot
    from trajc.rotations import rpy_matrices
    from trajc.station import Fixed

    robot = load_robot(Path(__file__).resolve().parents[1] / urdf, tool=tool)
    links = [robot.joint(name).child for name in robot.chain]
    ball = (Placed(Sphere(0.02), np.eye(4)),)
    b = robot_body.body(robot, {link: ball for link in links})
    offset = np.array(b.offset, copy=True)
    offset[1, :3, :3] = rpy_matrices(np.array([[0.3, -0.2, 1.1]]))[0]
    offset[1, :3, 3] = [0.01, -0.02, 0.05]
    b = replace(b, offset=offset)
    scene = scene_arrays.prepare(robot, b, (), link_pairs.Pairs((), {}), Fixed(np.eye(4)))
    lower = np.array([max(robot.joint(j).limits.lower, -4.0) for j in robot.actuated])
    upper = np.array([min(robot.joint(j).limits.upper, 4.0) for j in robot.actuated])
    q = np.random.default_rng(3).uniform(lower, upper, size=(37, len(lower)))
    rot, pos = scene_arrays.link_frames(scene, q)
    rots, poss = robot_body.link_transforms(robot, b, q)
    assert len(rot) == len(rots) == len(b.links) >= 2
    for link in range(len(b.links)):
        np.testing.assert_array_equal(rot[link], rots[link])
        np.testing.assert_array_equal(pos[link], poss[link])
    for k in (0, 36):
        alone = scene_arrays.link_frames(scene, q[k : k + 1])
        np.testing.assert_array_equal(alone[0][:, 0], rot[:, k])
        np.testing.assert_array_equal(alone[1][:, 0], pos[:, k])
    monkeypatch.setattr(scene_placement, "FRAME_ROWS", 10)
    passes = scene_arrays.link_frames(scene, q)
    np.testing.assert_array_equal(passes[0], rot)
    np.testing.assert_array_equal(passes[1], pos)


def _clustered(scene: scene_arrays.SceneArrays, monkeypatch, size: int):
    """The scene with its spheres in clusters of `size` and every link looked at through
    them (as a mesh cover's links of up to 64 spheres are)."""
    from dataclasses import replace

    monkeypatch.setattr(sphere_clusters, "CLUSTER_SIZE", size)
    clusters = sphere_clusters.clusters(scene.first, scene.centres, scene.radii)
    for k in range(len(clusters.radius)):  # every member inside its cluster's bound
        members = scene.centres[clusters.members[k]]
        reach = (
            np.linalg.norm(members - clusters.centre[k], axis=1) + scene.radii[clusters.members[k]]
        )
        assert reach.max() <= clusters.radius[k]
    assert np.diff(clusters.first).max() > 2  # links of several clusters
    return replace(scene, clusters=clusters, link_clustered=np.ones(len(scene.first) - 1, bool))


class _Placed:
    """Counts the cluster members the passes place (sphere_clusters.PlacedMembers)."""

    def __init__(self, monkeypatch):
        self.passes: list[sphere_clusters.PlacedMembers] = []
        real = sphere_clusters.PlacedMembers.at

        def counted(members, cluster, row):
            if not any(members is seen for seen in self.passes):
                self.passes.append(members)
            return real(members, cluster, row)

        monkeypatch.setattr(sphere_clusters.PlacedMembers, "at", counted)

    @property
    def spheres(self) -> int:
        return sum(m.count for m in self.passes) * sphere_clusters.CLUSTER_SIZE


def _check_gaps(space, q):
    """The trajectory check's sphere gaps (sphere_gaps.sphere_gaps) at configurations q."""
    n = len(q)
    return sphere_gaps.sphere_gaps(
        space.body,
        robot_body.link_poses(space.robot, space.body, q),
        np.zeros((n, len(space.robot.chain))),
        space.obstacles,
        [np.broadcast_to(f, (n, 4, 4)) for f in space.frames],
        [np.zeros(n) for _ in space.obstacles],
        space.pairs,
        space.margin,
    )


@pytest.mark.parametrize("size", [2, 4])
def test_gaps_through_clusters_are_the_sphere_gap_passes_float_for_float(space, monkeypatch, size):
    """Links of many spheres (a mesh cover's, up to 64 a link) find their least gaps, to each
    obstacle and in each checked pair, through clusters of their spheres
    (trajc.sphere_clusters): a cluster's bound gap bounds its members', the best cluster's
    least bounds the link's, and only the clusters (pairs: the cluster pairs, then the
    members near the other cluster's bound) that could hold it are placed and computed: the
    trajectory check's floats (here the bundled Panda's spheres in clusters of `size`, every
    link through them), with fewer spheres placed than the links looked at have."""
    from dataclasses import replace

    scene = _clustered(space.scene, monkeypatch, size)
    clustered = replace(space, scene=scene)
    q = _configurations(space, 200, 11)
    per, pair = _check_gaps(space, q)
    limit = space.margin + sphere_gaps.DETAIL_BAND
    placed = _Placed(monkeypatch)
    monkeypatch.setattr(pair_gaps, "PAIR_CHUNK", 64)  # several passes
    got = scene_arrays.configuration_gaps(scene, q, limit)
    expected = _planned(space, per)
    assert (expected < limit).sum() > 100 and (pair < sphere_gaps.DETAIL_BAND).sum() > 50
    np.testing.assert_array_equal(got.obstacle, expected)
    np.testing.assert_array_equal(got.pair, pair)
    # the spheres the links looked at have, at each configuration they are looked at in
    _, _, centre, radius = scene_arrays._placed_bounds(scene, q)
    near = scene_arrays._bound_gaps(scene, centre, radius).min(axis=0) < limit  # (L, N)
    p, row = np.nonzero(pair_gaps.bound_gaps(scene, centre, radius) < sphere_gaps.DETAIL_BAND)
    near[scene.pair_a[p], row] = True
    near[scene.pair_b[p], row] = True
    looked_at = int((np.diff(scene.first)[:, None] * near).sum())
    assert 0 < placed.spheres < looked_at
    for k in (0, 7, len(q) - 1):  # a row alone
        alone = scene_arrays.configuration_gaps(scene, q[k : k + 1], limit)
        np.testing.assert_array_equal(alone.obstacle[0], got.obstacle[k])
        np.testing.assert_array_equal(alone.pair[0], got.pair[k])
    # and the decision pass (clusters below 0 only) tells free as the full pass
    obstacle, _, own = space.gaps(q)
    full = space.within_limits(q) & (obstacle >= space.margin) & (own >= 0.0)
    assert 30 < full.sum() < len(q) - 30 and 30 < (own >= 0.0).sum() < len(q) - 30
    np.testing.assert_array_equal(clustered.free(q), full)


def test_clustered_obstacle_gaps_of_every_kind_are_the_sphere_gap_passes(tmp_path, monkeypatch):
    """Through clusters, against boxes, cylinders, a sphere and a mesh (a point's signed
    distance to each, or to a mesh's cover, moves by at most how far the point does: the
    bound the clusters rest on): the trajectory check's numbers, and the decisions."""
    from dataclasses import replace

    space = _mixed_space(tmp_path)
    scene = _clustered(space.scene, monkeypatch, 4)
    q = _configurations(space, 300, 4)
    per, pair = _check_gaps(space, q)
    limit = space.margin + sphere_gaps.DETAIL_BAND
    got = scene_arrays.configuration_gaps(scene, q, limit)
    expected = _planned(space, per)
    assert all((expected[:, k] < limit).sum() > 10 for k in range(len(space.obstacles)))
    np.testing.assert_array_equal(got.obstacle, expected)
    np.testing.assert_array_equal(got.pair, pair)
    obstacle, _, own = space.gaps(q)
    full = space.within_limits(q) & (obstacle >= space.margin) & (own >= 0.0)
    assert 30 < full.sum() < len(q) - 30
    np.testing.assert_array_equal(replace(space, scene=scene).free(q), full)
