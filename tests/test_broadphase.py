"""The broad phase (trajc.broadphase) and the fast paths built on it answer exactly as the full
computation: block bounds never exceed a gap in their block, the collision check's clearances
are those of computing every link and pair at every set-point, edges checked coarse to fine
and in blocks get the answers of checking every configuration, and a roadmap shared by
segments gives the paths a fresh one gives."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import wall_free_space

from trajc import (
    broadphase,
    cell,
    collision,
    compiler,
    edge_checks,
    free_space,
    link_pairs,
    roadmap,
    robot_body,
    sphere_gaps,
)
from trajc.sampling import grid

ROOT = Path(__file__).resolve().parents[1]
JOINT_TASK = """
robot: ../robots/panda.urdf
controller: {rate: 500}
start: {joints: [0, -0.5, 0, -2.2, 0, 1.8, 0.8]}
defaults: {scheme: quintic}
obstacles:
  - {name: table, box: {size: [0.8, 1.4, 0.04]}, pose: {xyz: [0.75, 0, 0.10], rpy: [0, 0, 0]}}
  - name: post
    cylinder: {radius: 0.04, length: 1.2}
    pose: {xyz: [-0.45, 0.35, 0.6], rpy: [0, 0, 0]}
  - {name: ball, sphere: {radius: 0.05}, pose: {xyz: [0.6, 0, 0.35], rpy: [0, 0, 0]}}
collision: {margin: 10mm, self: on}
waypoints:
  - {joints: [0.9, 0.2, 0.1, -1.8, 0.2, 2.2, 0.8], duration: 1.0}
  - {joints: [0.9, 0.5, 0.1, -1.6, 0.2, 2.4, 0.8], duration: 1.0}
  - {joints: [-0.8, 0.1, -0.2, -2.0, -0.3, 2.0, 0.2], duration: 1.0}
"""
DEG = np.pi / 180


@pytest.fixture(scope="module")
def space() -> free_space.FreeSpace:
    return wall_free_space()


def _walk(space: free_space.FreeSpace, n: int, seed: int) -> np.ndarray:
    """A random smooth sequence of n configurations within the limits."""
    rng = np.random.default_rng(seed)
    start = rng.uniform(space.lower, space.upper)
    steps = np.cumsum(rng.normal(scale=0.01, size=(n, len(start))), axis=0)
    return np.clip(start + steps, space.lower, space.upper)


@pytest.mark.parametrize("seed", range(4))
def test_block_bounds_never_exceed_a_gap_in_their_block(space, seed):
    q = _walk(space, 300, seed)
    b, n = space.body, len(q)
    rng = np.random.default_rng(seed)
    steps = rng.uniform(0, 2e-3, size=(n, len(space.robot.chain)))
    frames = [np.broadcast_to(f, (n, 4, 4)) for f in space.frames]
    zeros = [np.zeros(n) for _ in space.obstacles]
    per, pair = sphere_gaps.sphere_gaps(
        b,
        robot_body.link_poses(space.robot, b, q),
        steps,
        space.obstacles,
        frames,
        zeros,
        space.pairs,
        space.margin,
    )
    inflation = broadphase.link_inflation(b, steps)
    bb = broadphase.bounds(
        space.robot, b, q, inflation, space.obstacles, frames, zeros, space.pairs
    )
    for k, (a, c) in enumerate(zip(bb.starts, bb.stops)):
        for o, g in enumerate(per):
            assert np.all(bb.obstacle[o, k] <= g[a:c].min(axis=0))
        assert np.all(bb.pair[k] <= pair[a:c].min(axis=0))


def test_check_reports_what_computing_every_part_everywhere_gives():
    compiled = compiler.compile_text(JOINT_TASK, ROOT / "examples")
    traj, r, station = compiled.trajectory, compiled.robot, compiled.plan.station
    b, obstacles = collision.task_scene(compiled.task, r)
    report = compiled.report.collision
    t = grid(traj.duration, traj.rate)
    frames = [collision.obstacle_poses(o, station, t) for o in obstacles]
    zeros = [np.zeros(len(t)) for _ in obstacles]
    pairs = link_pairs.self_pairs(r, b, compiled.task.collision)
    per, pair = sphere_gaps.sphere_gaps(
        b,
        robot_body.link_poses(r, b, traj.sample(t)),
        collision.swept_steps(traj, r, t),
        obstacles,
        frames,
        zeros,
        pairs,
        compiled.task.collision.margin,
    )
    owner = np.clip(np.searchsorted([s.t0 for s in traj.segments], t, side="right") - 1, 0, None)
    named = {o.name: g for o, g in zip(obstacles, per)}
    named["self"] = pair
    assert {c.other for c in report.clearances} == set(named)
    for c in report.clearances:
        g = named[c.other][owner == c.segment]
        row = int(np.argmin(g.min(axis=1)))
        assert c.value == g[row].min()
        assert c.time == t[owner == c.segment][row]


def _edges(space: free_space.FreeSpace, count: int, seed: int):
    rng = np.random.default_rng(seed)
    ends = rng.uniform(space.lower, space.upper, size=(count, 2, len(space.lower)))
    return [(a, b) for a, b in ends]


def test_edges_checked_coarse_to_fine_and_in_blocks_answer_as_every_configuration(space):
    edges = _edges(space, 12, 1)
    delta = free_space.resolution(cell.RoadmapSettings(), space.margin)
    points = [edge_checks.edge_points(space, a, b, delta) for a, b in edges]
    every = [bool(space.free(p).all()) for p in points]
    ok, count = edge_checks.edges_free(space, edges, delta)
    assert ok == every
    assert count == sum(len(p) for p in points)
    grid = edge_checks.edge_grid(space, edges, delta)
    np.testing.assert_array_equal(grid.at(np.arange(count)), np.concatenate(points))  # exactly


def test_the_strides_change_what_is_computed_never_the_answers(space, monkeypatch):
    """The walk's stages (STRIDES: the first stride, then every k-th unsettled, then each
    one left) change which configurations are computed, never the answers (every
    configuration is looked at or certified): long edges, and short ones of a few steps."""
    edges = _edges(space, 12, 1) + [(a, a + 0.02) for a, _ in _edges(space, 6, 2)]
    delta = free_space.resolution(cell.RoadmapSettings(), space.margin)
    every = [bool(space.free(edge_checks.edge_points(space, a, b, delta)).all()) for a, b in edges]
    assert 0 < sum(every) < len(every)
    for strides in ((64, 8), (16, 4), (2, 1), (1, 1)):
        monkeypatch.setattr(edge_checks, "STRIDES", strides)
        assert edge_checks.edges_free(space, edges, delta)[0] == every


def test_edge_keys_told_apart_by_a_mask_are_numpys_unique(monkeypatch):
    """roadmap._distinct marks keys in a mask where their range is small: np.unique's
    answer, values and type, either way."""
    keys = np.random.default_rng(3).integers(0, 5000, size=800)
    for largest in (1 << 22, 0):
        monkeypatch.setattr(roadmap, "DISTINCT_MASK", largest)
        found = roadmap._distinct(keys, 5000)
        np.testing.assert_array_equal(found, np.unique(keys))
        assert found.dtype == np.unique(keys).dtype


def test_coarse_looks_noted_at_once_are_each_edges_first_stride(space):
    """_Search._note_coarse notes a batch's coarse looks at once: each edge PASSED with its
    first stride (EdgeLooks.first) where that found no collision, 0 where it did."""
    rng = np.random.default_rng(4)
    q = rng.uniform(space.lower, space.upper, size=(40, len(space.lower)))
    settings = cell.RoadmapSettings(nodes=300)
    delta = free_space.resolution(settings, space.margin)
    search = roadmap._Search(space, roadmap.Roadmap(space, settings), q, delta)
    edges = np.arange(0, len(search.first), 3)
    looks = edge_checks.edge_looks(
        space, [(q[search.first[e]], q[search.second[e]]) for e in edges], delta, True
    )
    search._note_coarse(edges, looks, 0)
    for k, e in enumerate(edges):
        first = looks.first(k)
        assert search.state[e] == (roadmap.PASSED if first is not None else 0)
        noted = search.passed.get((int(search.first[e]), int(search.second[e])))
        assert (noted is None) == (first is None)
        if first is not None:
            np.testing.assert_array_equal(noted, first)
    assert 0 < len(search.passed) < len(edges)  # both kinds of look


def test_a_shared_roadmap_gives_the_paths_a_fresh_one_gives(space):
    left = np.array([-30, 30, 0, -120, 0, 150, 45]) * DEG
    right = np.array([30, 30, 0, -120, 0, 150, 45]) * DEG
    assert space.free(np.stack([left, right])).all()
    settings = cell.RoadmapSettings(nodes=300)
    shared = roadmap.Roadmap(space, settings)
    there = roadmap.plan(space, left, right, settings, shared)
    back = roadmap.plan(space, right, left, settings, shared)
    assert shared.known  # the second search reused what the first checked
    fresh = roadmap.plan(space, right, left, settings)
    assert not there.failure and not back.failure
    np.testing.assert_array_equal(back.path, fresh.path)
    np.testing.assert_array_equal(back.raw, fresh.raw)


def test_a_first_strides_certified_steps_are_free_configurations(space):
    """A coarse look's certified steps (EdgeLooks.stride_reach): where a first-stride
    configuration reads r ≥ 0, every configuration of its edge within r steps of it is free
    (the clearance it certifies); −1 where it is not free itself, and on an edge whose
    stride found a collision at those not looked at after it (the walk stops there): an
    edge reads −1 somewhere exactly where a first-stride configuration is not free."""
    delta = free_space.resolution(cell.RoadmapSettings(), space.margin)
    edges = [(a, a + 0.3 * (b - a)) for a, b in _edges(space, 30, 7)]
    looks = edge_checks.edge_looks(space, edges, delta, coarse=True)
    certified = stopped = 0
    for e, (a, b) in enumerate(edges):
        points = edge_checks.edge_points(space, a, b, delta)
        assert space.within_limits(points).all()
        free = space.free(points)
        reach = looks.stride_reach[looks.stride_first[e] : looks.stride_first[e + 1]]
        where = np.minimum(np.arange(len(reach)) * edge_checks.STRIDES[0], len(points) - 1)
        assert (reach < 0).any() == (~free[where]).any()
        assert (reach < 0)[~free[where]].all()
        stopped += (reach < 0).sum() > (~free[where]).sum()
        for k, r in zip(where, reach):
            if r >= 0:
                lo, hi = (
                    max(0, k - int(min(r, len(points)))),
                    min(len(points), k + int(min(r, len(points))) + 1),
                )
                assert free[lo:hi].all()
                certified += hi - lo - 1
    assert certified > 100  # the steps certify more than the configurations looked at
    assert stopped  # some edge's walk stopped at its collision


@pytest.mark.parametrize("seed", range(3))
def test_sphere_pairs_keep_every_pairs_least(space, seed):
    """The sphere pairs that broadphase.sphere_pairs keeps give each checked pair the least
    gap all its sphere pairs give, at every configuration (the same float), and leave some
    out where links move little relative to each other."""
    q = _walk(space, 400, seed)
    b, n = space.body, len(q)
    steps = np.random.default_rng(seed).uniform(0, 2e-3, size=(n, len(space.robot.chain)))
    pl = sphere_gaps.placement(b, *robot_body.link_transforms(space.robot, b, q), steps)
    pairs = link_pairs.Pairs(
        tuple((a, c) for a in range(len(b.links)) for c in range(a + 1, len(b.links))), {}
    )
    inflation = (pl.radius - b.bound_radii[:, None]).T
    bb = broadphase.bounds(space.robot, b, q, inflation, (), [], [], pairs, centres=pl.centre)
    values = space.robot.chain_values(q)
    kept = [broadphase.sphere_pairs(b, pl, values, bb, pair) for pair in pairs.checked]
    rows = [np.arange(n)] * len(pairs.checked)
    full = sphere_gaps.pair_gaps(b, pl, pairs, rows)
    np.testing.assert_array_equal(sphere_gaps.pair_gaps(b, pl, pairs, rows, kept), full)
    counts = np.bincount(b.spheres.link, minlength=len(b.links))
    every = sum(int(counts[a] * counts[c]) for a, c in pairs.checked)
    assert sum(len(i) for i, _ in kept) < every
