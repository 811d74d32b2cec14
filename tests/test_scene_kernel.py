"""The planners' compiled collision loops (trajc.scene_kernel) give the trajectory check's
sphere-model gaps (trajc.sphere_gaps) at static configurations, to rounding (numpy leaves
its matrix products' sums to BLAS; the loops sum in their own order), whatever the batch,
and their decision-only pass (`free`) tells free from not free as the full gaps do."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import wall_free_space
from test_scene_arrays import _check_gaps, _configurations, _mixed_space, _planned

from trajc import link_pairs, robot_body, scene_arrays, scene_kernel, sphere_gaps

ROUNDING = 1e-12  # m: ~1e-16 measured; a wrong frame, sphere or formula is off by mm


def _kernel_gaps(space, q, below=None):
    limit = space.margin + sphere_gaps.DETAIL_BAND if below is None else below
    return scene_kernel.gaps(space.kernel, q, limit, sphere_gaps.DETAIL_BAND)


def _same(got: np.ndarray, want: np.ndarray) -> None:
    """Equal to rounding, +inf exactly where the other is."""
    np.testing.assert_array_equal(np.isinf(got), np.isinf(want))
    finite = np.isfinite(want)
    np.testing.assert_allclose(got[finite], want[finite], rtol=0, atol=ROUNDING)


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


def test_every_obstacle_kind_turned_and_a_mesh_give_the_checks_gaps(tmp_path):
    """Boxes (one turned), cylinders (turned), a sphere and a mesh (through its sphere cover):
    each obstacle's gaps are the trajectory check's, and `free` is the gaps' decision
    (margin kept from every obstacle, no pair below 0), in a batch and in a few rows."""
    space = _mixed_space(tmp_path)
    assert scene_kernel.MESH in space.kernel.kind.tolist()
    assert not space.kernel.aligned.all()
    q = _configurations(space, 300, 4)
    per, pair = _check_gaps(space, q)
    limit = space.margin + sphere_gaps.DETAIL_BAND
    expected = _planned(space, per)
    assert all((expected[:, k] < limit).sum() > 10 for k in range(len(space.obstacles)))
    obstacle, pairs = _kernel_gaps(space, q)
    _same(obstacle, expected)
    _same(pairs, pair)
    near = expected.min(axis=2)
    decided = (near >= space.margin).all(axis=1) & (pair >= 0.0).all(axis=1)
    decided &= space.within_limits(q)
    assert 30 < decided.sum() < len(q) - 30
    np.testing.assert_array_equal(space.free(q), decided)
    np.testing.assert_array_equal(space.free(q[100:120]), decided[100:120])
    # every link sphere by sphere: where the bound stood in, it was below the spheres' least
    everything, _ = _kernel_gaps(space, q[:40], below=np.inf)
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
    from dataclasses import replace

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


def test_the_scenes_compile_the_loops_once():
    """Every packed scene's arrays have the same types (read-only, contiguous): one compiled
    version of the loops serves every task (a second would cost a compile, seconds)."""
    space = wall_free_space()
    q = _configurations(space, 10, 0)
    space.free(q)
    space.gaps(q)
    loops = scene_kernel._loops()
    assert len(loops._rows.signatures) == 1
