"""The planners' collision scene (trajc.scene_arrays, packed for the compiled loops of
trajc.scene_kernel) gives the trajectory check's sphere-model gaps (trajc.sphere_gaps) at
static configurations, to rounding (numpy leaves its matrix products' sums to BLAS; the
loops sum in their own order), whatever the batch, through clusters of any size, and its
decision-only pass (`free`) tells free from not free as the full gaps do."""

from __future__ import annotations

import tempfile
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from conftest import wall_free_space

from trajc import (
    _scene_loops,
    free_space,
    link_pairs,
    robot_body,
    scene_arrays,
    scene_kernel,
    sphere_clusters,
    sphere_gaps,
)

ROUNDING = 1e-12  # m: ~1e-16 measured; a wrong frame, sphere or formula is off by mm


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


#: the wall cell's obstacles replaced by one of every kind, several of some, turned and
#: interleaved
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


def _clustered(space: free_space.FreeSpace, monkeypatch, size: int) -> free_space.FreeSpace:
    """The free space with its spheres in clusters of `size` (every bundled link then of
    several clusters, as a mesh cover's links of up to 64 spheres are)."""
    scene = space.scene
    monkeypatch.setattr(sphere_clusters, "CLUSTER_SIZE", size)
    clusters = sphere_clusters.clusters(scene.first, scene.centres, scene.radii)
    for k in range(len(clusters.radius)):  # every member inside its cluster's bound
        members = scene.centres[clusters.members[k]]
        reach = (
            np.linalg.norm(members - clusters.centre[k], axis=1) + scene.radii[clusters.members[k]]
        )
        assert reach.max() <= clusters.radius[k]
    assert np.diff(clusters.first).max() > 2  # links of several clusters
    return replace(space, scene=replace(scene, clusters=clusters))


def _kernel_gaps(space, q, below=None):
    limit = space.margin + sphere_gaps.DETAIL_BAND if below is None else below
    return scene_kernel.gaps(space.kernel, q, limit, sphere_gaps.DETAIL_BAND)


def _same(got: np.ndarray, want: np.ndarray) -> None:
    """Equal to rounding, +inf exactly where the other is."""
    np.testing.assert_array_equal(np.isinf(got), np.isinf(want))
    finite = np.isfinite(want)
    np.testing.assert_allclose(got[finite], want[finite], rtol=0, atol=ROUNDING)


def _decided(space, q, per, pair) -> np.ndarray:
    """Free by the check's gaps: within the limits, the margin kept, no pair below 0."""
    near = _planned(space, per).min(axis=2)
    free = (near >= space.margin).all(axis=1) & (pair >= 0.0).all(axis=1)
    return free & space.within_limits(q)


def test_the_still_links_cleared_are_the_base_and_no_moving_link():
    """The wall scene's planners leave out the Panda's base link (panda_link0) against every
    obstacle (the exact geometry keeps it clear of them), and no link a joint moves."""
    space = wall_free_space()
    cleared = space.scene.cleared
    assert cleared.shape == (len(space.obstacles), len(space.body.links))
    assert [space.body.links[k] for k in np.flatnonzero(cleared.any(axis=0))] == ["panda_link0"]
    assert cleared[:, space.body.links.index("panda_link0")].all()


@pytest.mark.parametrize("seed", range(2))
def test_the_loops_give_the_trajectory_checks_gaps_on_the_wall(seed):
    """The Panda by the wall (examples/panda_around_wall.yaml's free space): per obstacle and
    link, the bound's gap or below margin + DETAIL_BAND the least of the link's spheres'
    (+inf for the still links the exact geometry clears); per pair, the same below
    DETAIL_BAND. A row alone and a few rows give the batch's numbers bit for bit."""
    space = wall_free_space()
    q = _configurations(space, 300, seed)
    per, pair = _check_gaps(space, q)
    obstacle, pairs = _kernel_gaps(space, q)
    limit = space.margin + sphere_gaps.DETAIL_BAND
    expected = _planned(space, per)
    assert (expected < limit).sum() > 200 and (pair < sphere_gaps.DETAIL_BAND).sum() > 50
    _same(obstacle, expected)
    _same(pairs, pair)
    for k in (0, 7, len(q) - 1):
        alone = _kernel_gaps(space, q[k : k + 1])
        np.testing.assert_array_equal(alone[0][0], obstacle[k])
        np.testing.assert_array_equal(alone[1][0], pairs[k])


@pytest.mark.parametrize("size", [None, 4])
def test_every_obstacle_kind_turned_and_a_mesh_give_the_checks_gaps(tmp_path, monkeypatch, size):
    """Boxes (one turned), cylinders (turned), a sphere and a mesh (through its sphere cover):
    each obstacle's gaps are the trajectory check's, and `free` is the gaps' decision
    (margin kept from every obstacle, no pair below 0), in a batch and in a few rows; and so
    through clusters of 4 (a point's signed distance to each kind, or to a mesh's cover,
    moves by at most how far the point does: the bound the clusters rest on)."""
    space = _mixed_space(tmp_path)
    assert scene_kernel.MESH in space.kernel.kind.tolist()
    assert not space.kernel.aligned.all()
    looked = space if size is None else _clustered(space, monkeypatch, size)
    q = _configurations(space, 300, 4)
    per, pair = _check_gaps(space, q)
    limit = space.margin + sphere_gaps.DETAIL_BAND
    expected = _planned(space, per)
    assert all((expected[:, k] < limit).sum() > 10 for k in range(len(space.obstacles)))
    obstacle, pairs = _kernel_gaps(looked, q)
    _same(obstacle, expected)
    _same(pairs, pair)
    decided = _decided(space, q, per, pair)
    assert 30 < decided.sum() < len(q) - 30
    np.testing.assert_array_equal(looked.free(q), decided)
    np.testing.assert_array_equal(looked.free(q[100:120]), decided[100:120])
    # every link sphere by sphere: where the bound stood in, it was below the spheres' least
    everything, _ = _kernel_gaps(looked, q[:40], below=np.inf)
    detailed = obstacle[:40] < limit
    np.testing.assert_array_equal(everything[detailed], obstacle[:40][detailed])
    bounded = ~detailed & np.isfinite(everything)
    assert bounded.sum() > 100 and np.all(everything[bounded] >= obstacle[:40][bounded])


@pytest.mark.parametrize(
    "urdf, tool",
    [
        ("robots/ur5e.urdf", None),  # its links on 7 of the chain's 8 frames
        ("tests/data/gripper.urdf", "tcp"),  # mimic, continuous and prismatic joints
    ],
)
def test_the_loops_place_links_of_other_chains_as_the_check(urdf, tool):
    """Mimic, prismatic and continuous joints and a link offset from its frame: each link's
    ball, off its link's origin, is where the trajectory check places it — its gaps to
    three balls around the robot, sphere by sphere everywhere, are the check's."""
    from trajc.cell import Obstacle
    from trajc.errors import Span
    from trajc.geometry import Placed, Sphere
    from trajc.robot import load_robot
    from trajc.rotations import rpy_matrices
    from trajc.station import Fixed

    robot = load_robot(Path(__file__).resolve().parents[1] / urdf, tool=tool)
    links = [robot.joint(name).child for name in robot.chain]
    local = np.eye(4)
    local[:3, 3] = [0.03, -0.02, 0.05]
    ball = (Placed(Sphere(0.02), local),)
    b = robot_body.body(robot, {link: ball for link in links})
    offset = np.array(b.offset, copy=True)
    offset[1, :3, :3] = rpy_matrices(np.array([[0.3, -0.2, 1.1]]))[0]
    offset[1, :3, 3] = [0.01, -0.02, 0.05]
    b = replace(b, offset=offset)
    balls = []
    for k, at in enumerate(([0.4, 0.1, 0.3], [-0.2, 0.5, 0.1], [0.1, -0.3, 0.8])):
        pose = np.eye(4)
        pose[:3, 3] = at
        balls.append(Obstacle(f"ball{k}", Sphere(0.05), pose, "base", False, Span("t")))
    obstacles = tuple(balls)
    scene = scene_arrays.prepare(robot, b, obstacles, link_pairs.Pairs((), {}), Fixed(np.eye(4)))
    lower = np.array([max(robot.joint(j).limits.lower, -4.0) for j in robot.actuated])
    upper = np.array([min(robot.joint(j).limits.upper, 4.0) for j in robot.actuated])
    q = np.random.default_rng(3).uniform(lower, upper, size=(37, len(lower)))
    n = len(q)
    per, _ = sphere_gaps.sphere_gaps(
        b,
        robot_body.link_poses(robot, b, q),
        np.zeros((n, len(robot.chain))),
        obstacles,
        [np.broadcast_to(scene.frames[k], (n, 4, 4)) for k in range(len(obstacles))],
        [np.zeros(n) for _ in obstacles],
        link_pairs.Pairs((), {}),
        np.inf,
    )
    obstacle, pairs = scene_kernel.gaps(scene_kernel.pack(scene), q, np.inf, 0.0)
    assert obstacle.shape == (n, 3, len(b.links)) and pairs.shape == (n, 0)
    _same(obstacle, np.stack(per, axis=1))
    moved = (np.ptp(obstacle, axis=0) > 0.01).all(axis=0)  # per link, against every ball
    assert moved.sum() >= len(b.links) - 1  # all but the base


def test_aligned_obstacles_give_the_rotation_products_floats(tmp_path):
    """An obstacle whose rotation is exactly the identity (the wall's boxes, the mixed
    scene's table and ball) is placed by the subtraction alone: the same gaps, bound and
    sphere by sphere, as the product by its rotation, and the same free answers."""
    for space in (wall_free_space(), _mixed_space(tmp_path)):
        packed = space.kernel
        assert packed.aligned.any()
        general = replace(packed, aligned=scene_kernel._flags(np.zeros_like(packed.aligned)))
        q = _configurations(space, 150, 6)
        for below in (space.margin, space.margin + sphere_gaps.DETAIL_BAND, 10.0):
            for got, want in zip(
                scene_kernel.gaps(packed, q, below, sphere_gaps.DETAIL_BAND),
                scene_kernel.gaps(general, q, below, sphere_gaps.DETAIL_BAND),
            ):
                np.testing.assert_array_equal(got, want)
        np.testing.assert_array_equal(
            scene_kernel.free(packed, q, space.margin), scene_kernel.free(general, q, space.margin)
        )


def test_the_decision_pass_tells_free_as_the_full_pass():
    """`free` stops at a configuration's first contact (obstacles, then the pairs only for
    the configurations not known to collide): the full gaps' answers, and the bounds that
    stand in where `gaps(decide=True)` does not look are lower."""
    space = wall_free_space()
    q = _configurations(space, 600, 11)
    obstacle, _, own = space.gaps(q)
    full = space.within_limits(q) & (obstacle >= space.margin) & (own >= 0.0)
    assert 50 < full.sum() < len(q) - 50
    assert 50 < (own >= 0.0).sum() < len(q) - 50  # the pairs' pass decides some
    np.testing.assert_array_equal(space.free(q), full)
    for k in (0, 299, 599):
        np.testing.assert_array_equal(space.free(q[k : k + 20]), full[k : k + 20])
    quick, _, quick_own = space.gaps(q, decide=True)
    assert np.all(quick <= obstacle) and np.all(quick_own <= own)


@pytest.mark.parametrize("size", [2, 4])
def test_gaps_through_clusters_of_any_size_are_the_checks(monkeypatch, size):
    """Links of many clusters (here the bundled Panda's spheres in clusters of 2 or 4, as a
    mesh cover's 64 spheres a link are in 8): a cluster whose bound cannot hold a smaller
    gap than the least so far is passed over, to each obstacle and in each pair — the
    check's numbers and decisions all the same."""
    space = wall_free_space()
    clustered = _clustered(space, monkeypatch, size)
    q = _configurations(space, 300, 11)
    per, pair = _check_gaps(space, q)
    limit = space.margin + sphere_gaps.DETAIL_BAND
    assert (_planned(space, per) < limit).sum() > 100 and (
        pair < sphere_gaps.DETAIL_BAND
    ).sum() > 50
    obstacle, pairs = _kernel_gaps(clustered, q)
    _same(obstacle, _planned(space, per))
    _same(pairs, pair)
    decided = _decided(space, q, per, pair)
    assert 30 < decided.sum() < len(q) - 30
    np.testing.assert_array_equal(clustered.free(q), decided)
    # every pair sphere by sphere (no bound stands in): the least over all its sphere pairs
    _, every = scene_kernel.gaps(clustered.kernel, q, limit, np.inf)
    _same(every, _every_sphere_pair(space, q))


def _every_sphere_pair(space, q) -> np.ndarray:
    """(N, P): per checked pair, the least gap over all sphere pairs of its two links."""
    b = space.body
    centres = sphere_gaps.sphere_centres(b, robot_body.link_poses(space.robot, b, q))
    out = np.empty((len(q), len(space.pairs.checked)))
    for p, (la, lb) in enumerate(space.pairs.checked):
        ia, ib = np.flatnonzero(b.spheres.link == la), np.flatnonzero(b.spheres.link == lb)
        d = np.linalg.norm(centres[:, ia, None] - centres[:, None, ib], axis=-1)
        gap = d - b.spheres.radii[ia][:, None] - b.spheres.radii[ib][None, :]
        out[:, p] = gap.reshape(len(q), -1).min(axis=1)
    return out


def test_the_scenes_compile_the_loops_once():
    """Every packed scene's arrays have the same types (read-only, contiguous): one compiled
    version of the loops serves every task (a second would cost a compile, seconds)."""
    space = wall_free_space()
    q = _configurations(space, 10, 0)
    space.free(q)
    space.gaps(q)
    loops = scene_kernel._loops()
    assert len(loops._rows.signatures) == 1


def test_the_loops_cache_in_the_temp_dir_where_numba_has_no_writable_place(tmp_path):
    """numba caches beside the package or in the user's cache folder, and refuses to compile
    the loops (RuntimeError as their module is imported) where neither is writable: then
    NUMBA_CACHE_DIR names a folder of the temp dir; otherwise numba's own choice stands."""
    package, user = tmp_path / "trajc", tmp_path / "home" / ".cache" / "numba"
    package.mkdir()
    nowhere = tmp_path / "missing" / "trajc"  # an install this process cannot write to
    no_home = tmp_path / "no-home" / ".cache" / "numba"
    assert scene_kernel.cache_folder({}, package, no_home) is None  # beside the package
    user.parent.mkdir(parents=True)
    assert scene_kernel.cache_folder({}, nowhere, user) is None  # the user's cache folder
    assert scene_kernel.cache_folder({"NUMBA_CACHE_DIR": "/x"}, nowhere, no_home) is None
    folder = scene_kernel.cache_folder({}, nowhere, no_home)
    assert folder is not None and Path(folder).parent == Path(tempfile.gettempdir())


@pytest.mark.parametrize("m", [2, 3, 4, 5, 9, 17, 64])
def test_a_first_stride_is_looked_at_from_the_middle_by_halves_ends_last(m):
    """The walk's order of a first stride's m configurations: each once, the middle first,
    then the quarters' before any eighth, and both ends last."""
    order = _scene_loops._bisection(m, np.empty(m, dtype=np.int64)).tolist()
    assert sorted(order) == list(range(m))
    assert order[-2:] == [0, m - 1]
    if m > 2:
        assert order[0] == (m - 1) // 2
    if m >= 5:
        assert set(order[1:3]) == {(m - 1) // 4, ((m - 1) // 2 + m - 1) // 2}


@pytest.mark.parametrize(
    "urdf, tool", [("robots/ur5e.urdf", None), ("tests/data/gripper.urdf", "tcp")]
)
def test_the_tools_travel_is_its_steps_between_the_robots_own_poses(urdf, tool):
    """scene_kernel.tool_travel: the sum of the tool point's straight steps between the
    edge's evenly spaced configurations, placed by Robot.fk (mimic, prismatic and
    continuous joints included), to rounding."""
    from trajc.robot import load_robot
    from trajc.station import Fixed

    robot = load_robot(Path(__file__).resolve().parents[1] / urdf, tool=tool)
    b = robot_body.body(robot, {})
    scene = scene_arrays.prepare(robot, b, (), link_pairs.Pairs((), {}), Fixed(np.eye(4)))
    lower = np.array([max(robot.joint(j).limits.lower, -4.0) for j in robot.actuated])
    upper = np.array([min(robot.joint(j).limits.upper, 4.0) for j in robot.actuated])
    rng = np.random.default_rng(5)
    a, c = (rng.uniform(lower, upper, size=(9, len(lower))) for _ in range(2))
    point = np.array([0.02, -0.03, 0.11])
    travel = scene_kernel.tool_travel(scene_kernel.pack(scene), a, c, point, 6)
    s = np.linspace(0.0, 1.0, 7)[None, :, None]
    q = a[:, None] + s * (c - a)[:, None]
    at = robot.fk(q) @ np.append(point, 1.0)  # (9, 7, 4)
    steps = np.linalg.norm(np.diff(at[..., :3], axis=1), axis=2).sum(axis=1)
    np.testing.assert_allclose(travel, steps, rtol=0, atol=1e-12)
    assert (travel > 0.01).all()


def test_a_turn_about_the_tool_axis_moves_the_tcp_nothing():
    """The Panda's TCP lies on its last joint's axis: turning that joint alone moves it
    (to rounding) nowhere, turning the shoulder does."""
    space = wall_free_space()
    a = np.array([0.0, -0.4, 0.0, -2.0, 0.0, 1.6, 0.0])
    wrist, shoulder = a.copy(), a.copy()
    wrist[6] += 1.5
    shoulder[0] += 0.5
    travel = space.tool_travel(np.stack([a, a]), np.stack([wrist, shoulder]))
    assert travel[0] < 1e-12
    assert travel[1] > 0.1


def test_arrays_go_to_the_loops_as_they_are_only_where_they_are_what_the_loops_take():
    """scene_kernel._loop_array passes a contiguous, writable array of the type on as it is
    and makes one of any other (a view's transpose, a read-only array, another type)."""
    q = np.zeros((4, 7))
    assert scene_kernel._loop_array(q) is q
    read_only = q.copy()
    read_only.setflags(write=False)
    for other in (q.T, read_only, q.astype(np.float32), q[:, ::2]):
        made = scene_kernel._loop_array(other)
        assert made is not other and made.dtype == np.float64
        assert made.flags.c_contiguous and made.flags.writeable
        np.testing.assert_array_equal(made, other)
    steps = np.arange(3)
    assert scene_kernel._loop_array(steps, np.dtype(np.int64)) is steps
    assert scene_kernel._loop_array(steps, np.dtype(bool)).dtype == bool
