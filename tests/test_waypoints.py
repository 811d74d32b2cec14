"""Way-points around obstacles (`avoid: graph` / `avoid: potential`): the generated motion is
clear (the collision stage, and coal on a subsample of set-points), the same task gives the
same bytes, a free segment gets no vias, a local minimum and a start in collision are
reported, and roadmap edges are checked at the resolution they promise."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest
from conftest import sized
from hypothesis import given, settings
from hypothesis import strategies as st

from trajc import (
    avoidance,
    collision,
    compiler,
    edge_checks,
    free_space,
    link_pairs,
    roadmap,
    robot_body,
    shortcut,
)
from trajc.exact import ExactDistance
from trajc.sampling import grid

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
WALL = EXAMPLES / "panda_around_wall.yaml"
POST = EXAMPLES / "ur5e_around_post.yaml"
STUCK = EXAMPLES / "failing" / "ur5e_post_local_minimum.yaml"


@pytest.fixture(scope="module")
def session():
    return compiler.Session()


@pytest.fixture(scope="module")
def wall(session):
    return compiler.compile_task(WALL, session=session)


@pytest.fixture(scope="module")
def post(session):
    return compiler.compile_task(POST, session=session)


def _coal_clear(compiled, every: int) -> float:
    """The least exact (coal) distance of any link to any obstacle at every `every`-th
    set-point, m."""
    traj, r, t = compiled.trajectory, compiled.robot, compiled.task
    b, obstacles = collision.task_scene(t, r)
    exact = ExactDistance(b)
    times = grid(traj.duration, traj.rate)[::every]
    poses = robot_body.link_poses(r, b, traj.sample(times))
    least = np.inf
    for o in obstacles:
        frame = collision.obstacle_poses(o, compiled.plan.station, times[:1])[0]
        for k in range(len(times)):
            for link in range(len(b.links)):
                least = min(least, exact.to_obstacle(link, poses[k, link], o, frame))
    return least


@pytest.mark.parametrize("which", ["wall", "post"])
def test_generated_trajectories_are_clear(which, request):
    compiled = request.getfixturevalue(which)
    assert compiled.report.ok, compiled.report
    (avoided,) = compiled.avoided
    assert avoided.names, "the straight move collides: vias were needed"
    assert compiled.report.collision is not None and not compiled.report.collision.contacts
    margin = compiled.task.collision.margin
    assert _coal_clear(compiled, 25) >= margin
    # the vias are way-points of the trajectory, listed with their joint values and TCP
    labels = [s.end for s in compiled.trajectory.segments]
    assert list(avoided.names) == labels[: len(avoided.names)]
    tcp = compiled.robot.fk(avoided.joints) @ compiled.task.tool_offset
    np.testing.assert_allclose(tcp, avoided.tcp)


def test_the_straight_move_would_collide(session, wall):
    """Without `avoid` the same segment collides: the vias are what clears it."""
    text = WALL.read_text().replace("    avoid: graph\n", "")
    plain = compiler.compile_text(text, WALL.parent, session=session)
    assert plain.report.collision.contacts


def test_same_task_same_bytes(session, post):
    again = compiler.compile_task(POST, session=session)
    assert again.to_bytes("json") == post.to_bytes("json")
    assert again.to_bytes("csv") == post.to_bytes("csv")
    doc = __import__("json").loads(post.to_bytes("json"))
    (vias,) = doc["vias"]
    assert vias["method"] == "potential" and len(vias["vias"]) == len(post.avoided[0].names)


@pytest.mark.parametrize("method", ["graph", "potential"])
def test_a_free_segment_gets_no_vias(session, method):
    text = POST.read_text().replace("[-0.234, -0.088, 0.25]", "[-0.80, 0.60, 0.25]")
    text = text.replace("avoid: potential", f"avoid: {method}")
    compiled = compiler.compile_text(text, POST.parent, session=session)
    assert compiled.report.ok
    assert compiled.avoided[0].names == ()
    assert len(compiled.trajectory.segments) == 1


def test_local_minimum_is_reported_and_the_graph_solves_it(session):
    compiled = compiler.compile_task(STUCK, session=session)
    (problem,) = compiled.report.infeasible
    assert "local minimum" in problem.message and "TCP at [" in problem.message
    assert "'post'" in problem.message and "avoid: graph" in problem.hint
    text = STUCK.read_text().replace("avoid: potential", "avoid: graph")
    solved = compiler.compile_text(text, STUCK.parent, session=session)
    assert solved.report.ok and solved.avoided[0].names


def test_start_in_collision_is_reported(session):
    text = POST.read_text().replace("[-0.234, -0.088, 0.25]", "[-0.368, 0.09, 0.25]")
    text = text.replace("avoid: potential", "avoid: graph")
    compiled = compiler.compile_text(text, POST.parent, session=session)
    (problem,) = compiled.report.infeasible
    # which end, which link, which obstacle, how near (the sphere model's gap and the
    # geometry's), and what to change
    assert "configuration is not free" in problem.message
    assert "'post'" in problem.message and "margin" not in problem.message
    assert "reaches" in problem.message and "mm into 'post'" in problem.message
    assert "the geometry reaches" in problem.message and problem.hint == "move the way-point"


def test_why_not_free_names_the_joint_or_the_pair(wall_space):
    _, fs, q0, _ = wall_space
    outside = q0.copy()
    outside[3] = fs.upper[3] + 0.1
    why, hint = avoidance.why_not_free(fs, outside)
    assert f"'{fs.robot.actuated[3]}'" in why and "outside" in why and hint == ""
    # a configuration whose checked pair's spheres overlap, clear of every obstacle
    rng = np.random.default_rng(0)
    q = rng.uniform(fs.lower, fs.upper, (4000, len(q0)))
    per_link, per_pair = fs.link_gaps(q)
    k = np.flatnonzero((per_pair.min(axis=1) < 0) & (per_link.min(axis=(1, 2)) > fs.margin))[0]
    why, hint = avoidance.why_not_free(fs, q[k])
    a, b = fs.pairs.checked[int(np.argmin(per_pair[k]))]
    assert f"'{fs.body.links[a]}' and '{fs.body.links[b]}' overlap by" in why
    assert f"{-per_pair[k].min() * 1e3:.3g} mm" in why


def test_avoid_on_a_cartesian_segment_is_bad_input(session):
    from trajc.errors import TaskError

    text = POST.read_text().replace(
        "    avoid: potential\n", "    avoid: graph\n    space: cartesian\n"
    )
    with pytest.raises(TaskError, match="Cartesian"):
        compiler.compile_text(text, POST.parent, session=session)


@settings(max_examples=sized(30), deadline=None)
@given(
    st.lists(st.floats(-3, 3), min_size=3, max_size=3),
    st.lists(st.floats(-3, 3), min_size=3, max_size=3),
    st.floats(1e-3, 0.05),
)
def test_edges_are_checked_within_the_resolution(a, b, delta):
    """Consecutive checked configurations of an edge are at most Δ apart in the metric (the
    bound on any sphere point's motion), and the ends are checked."""
    lever = np.array([0.9, 0.6, 0.2])
    fs = free_space.FreeSpace(
        None, 0.0, -np.ones(3), np.ones(3), lever, lever[:, None], lever[:, None]
    )  # type: ignore[arg-type]
    points = edge_checks.edge_points(fs, np.array(a), np.array(b), delta)
    np.testing.assert_allclose(points[0], a)
    np.testing.assert_allclose(points[-1], b)
    assert np.all(fs.distance(points[1:], points[:-1]) <= delta * (1 + 1e-12))


def test_vias_share_the_segment_time_and_subdivision_stays_on_the_path(post):
    """The generated way-points of the segment keep its written 5 s in all; a subdivided
    path (the refinement where the smoothed curve collides) lies on the path's edges."""
    written = [w.duration.value.value for w in post.task.waypoints]
    assert len(written) == len(post.avoided[0].names) + 1
    assert sum(written) == pytest.approx(5.0, abs=1e-12)
    path = post.avoided[0].path
    fine = avoidance.subdivided(path, 4)
    assert len(fine) == 4 * (len(path) - 1) + 1
    np.testing.assert_array_equal(fine[::4], path)
    middle = (path[0] + path[1]) / 2
    np.testing.assert_allclose(fine[2], middle)


@pytest.fixture(scope="module")
def wall_space(session):
    """The free space of panda_around_wall.yaml and its segment's ends (as trajc.avoidance
    builds them)."""
    return _space(session, WALL)


def _space(session, path: Path):
    from trajc import plan

    t = compiler.task.parse(path.read_text(), path)
    r = session.robot_of(t)
    bare = avoidance.strip(t)
    p0 = plan.resolve(bare, r, lambda: session.solver_of(bare, r))
    b, obstacles = collision.task_scene(t, r)
    pairs = link_pairs.self_pairs(r, b, t.collision)
    limits, tcp = p0.limits, t.tool_offset[:3, 3]
    fs = free_space.free_space(
        r, b, obstacles, p0.station, pairs, t.collision.margin, limits.lower, limits.upper, tcp
    )
    return t, fs, p0.positions[0], p0.positions[1]


def _every_point_free(fs, edges, delta) -> list[bool]:
    points = [edge_checks.edge_points(fs, a, b, delta) for a, b in edges]
    ok = fs.free(np.concatenate(points))
    out, k = [], 0
    for p in points:
        out.append(bool(ok[k : k + len(p)].all()))
        k += len(p)
    return out


def test_edges_free_answers_as_checking_every_configuration(wall_space):
    """Clearance-certified edge checks (trajc.edge_checks.edges_free) give the answers of
    looking at every configuration of every edge; the coarse look never calls a free edge
    colliding."""
    _, fs, start, goal = wall_space
    rng = np.random.default_rng(7)
    ends = rng.uniform(fs.lower, fs.upper, size=(90, len(start)))
    ends = ends[fs.free(ends)]
    edges = [(a, a + rng.uniform(0.02, 0.6) * (b - a)) for a, b in itertools.pairwise(ends)]
    # and across the wall, between configurations near the segment's ends: mostly colliding
    noise = rng.normal(0.0, 0.15, size=(2, 20, len(start)))
    edges += [(start + u, goal + v) for u, v in zip(*noise)]
    expected = _every_point_free(fs, edges, 0.005)
    assert 5 < sum(expected) < len(edges) - 5  # both answers are exercised
    ok, count = edge_checks.edges_free(fs, edges, 0.005)
    assert ok == expected
    assert count == sum(len(edge_checks.edge_points(fs, a, b, 0.005)) for a, b in edges)
    coarse, _ = edge_checks.edges_free(fs, edges, 0.005, coarse=True)
    assert all(c for c, e in zip(coarse, expected) if e)


def test_shortcut_keeps_the_ends_shortens_and_checks_every_edge(wall_space):
    t, fs, start, goal = wall_space
    delta = free_space.resolution(t.roadmap, fs.margin)
    found = roadmap.plan(fs, start, goal, t.roadmap)
    assert not found.failure and len(found.raw) > 2
    short, _ = shortcut.shortcut(fs, found.raw, delta, seed=3)
    np.testing.assert_array_equal(short[[0, -1]], found.raw[[0, -1]])
    assert shortcut._length(fs, short) < shortcut._length(fs, found.raw)
    assert all(_every_point_free(fs, list(itertools.pairwise(short)), delta))
    again, _ = shortcut.shortcut(fs, found.raw, delta, seed=3)
    np.testing.assert_array_equal(again, short)


def test_the_shortening_checks_no_try_it_would_never_take(wall_space):
    """A round's candidates are only the tries that save length (one saving nothing is never
    spliced in), and the vertex stages never try the ends' own straight edge (the planners
    shorten only where it is not free): a path of three vertices has no vertex stage."""
    t, fs, start, goal = wall_space
    found = roadmap.plan(fs, start, goal, t.roadmap)
    rng = np.random.default_rng(0)
    draws = (rng.random((shortcut.SHORTCUT_TRIES, 2)), rng.integers(-7, 7, shortcut.SHORTCUT_TRIES))
    path = found.path
    for partial in (False, True):
        stage = shortcut._random_shortcuts(fs, path, draws, partial)
        assert stage is not None and len(stage.candidates) > 5
        for i in range(len(stage.candidates)):  # each one the choice takes, alone free
            alone = np.zeros(len(stage.candidates), dtype=np.int8)
            alone[i] = 1
            assert stage.choose(alone) == [i]
            assert shortcut._length(fs, stage.result(alone)) < shortcut._length(fs, path)
    assert shortcut._reduced(fs, np.stack([start, (start + goal) / 2, goal])) is None
    stage = shortcut._reduced(fs, found.raw if len(found.raw) > 3 else path)
    if stage is not None:
        assert not any(
            (a is path[0] or np.array_equal(a, start)) and np.array_equal(b, goal)
            for [(a, b)] in stage.candidates
        )


def test_the_lazy_search_finds_the_shortest_free_roadmap_path_however_it_batches(
    wall_space, monkeypatch
):
    """Looking at the near-shortest paths' edges with each search's (CORRIDOR) changes how
    many searches run, not the roadmap path found."""
    t, fs, start, goal = wall_space
    found = roadmap.plan(fs, start, goal, t.roadmap)
    monkeypatch.setattr(roadmap, "CORRIDOR_EDGES", 0)
    alone = roadmap.plan(fs, start, goal, t.roadmap)
    np.testing.assert_array_equal(alone.raw, found.raw)
    np.testing.assert_array_equal(alone.path, found.path)


def test_the_roadmap_grows_from_the_first_draw_while_no_path_is_found(session, monkeypatch):
    """A roadmap's first `drawn` samples are those of a draw of `drawn` (growing keeps the
    free ones and their order); a first roadmap too small for a path (neither end
    enclosed) is doubled until one is found: under the table, 32 samples do not join the
    ends, 64 do."""
    t, fs, start, goal = _space(session, EXAMPLES / "panda_under_table.yaml")
    grown = roadmap.Roadmap(fs, t.roadmap)
    small, checked = grown.samples(40)
    assert checked == 40
    larger, checked = grown.samples(100)
    assert checked == 60
    np.testing.assert_array_equal(larger[: len(small)], small)
    np.testing.assert_array_equal(larger, roadmap.Roadmap(fs, t.roadmap).samples(100)[0])
    assert grown.samples(100)[1] == 0  # drawn and checked once
    monkeypatch.setattr(roadmap, "FIRST_NODES", 32)
    sizes = []
    search = roadmap._Search

    def recorded(fs, shared, q, delta):
        sizes.append(len(q))
        return search(fs, shared, q, delta)

    monkeypatch.setattr(roadmap, "_Search", recorded)
    found = roadmap.plan(fs, start, goal, t.roadmap)
    assert not found.failure
    assert sizes == [2 + len(grown.samples(32)[0]), 2 + len(grown.samples(64)[0])]
    assert found.nodes == sizes[-1]  # no samples drawn about the ends
    again = roadmap.plan(fs, start, goal, t.roadmap)
    np.testing.assert_array_equal(again.path, found.path)


# benchmarks/bench_waypoints.py's shelf problem: from above the table left of the shelf to
# the hand horizontal 11 cm inside the upper cubby (rad)
SHELF_START = (-1.0435, 0.1529, 0.1375, -2.0856, -0.0266, 2.237, -0.1058)
SHELF_GOAL = (0.0, 0.0748, 0.0, -1.2026, 0.0, 2.8481, 0.7854)


def test_an_enclosed_goal_is_reached_through_samples_drawn_about_it(session, monkeypatch):
    """The uniform roadmap does not reach the hand inside a cubby ("goal enclosed"); the
    samples drawn about the cut-off end do, every edge of the path free, the same path
    twice."""
    t, fs, _, _ = _space(session, EXAMPLES / "panda_shelf.yaml")
    start, goal = np.array(SHELF_START), np.array(SHELF_GOAL)
    delta = free_space.resolution(t.roadmap, fs.margin)
    found = roadmap.plan(fs, start, goal, t.roadmap)
    assert not found.failure
    np.testing.assert_array_equal(found.path[[0, -1]], np.stack([start, goal]))
    assert all(_every_point_free(fs, list(itertools.pairwise(found.path)), delta))
    assert all(_every_point_free(fs, list(itertools.pairwise(found.raw)), delta))
    again = roadmap.plan(fs, start, goal, t.roadmap)
    np.testing.assert_array_equal(again.path, found.path)
    monkeypatch.setattr(roadmap, "END_ROUNDS", 0)
    uniform = roadmap.plan(fs, start, goal, t.roadmap)
    assert uniform.failure == "no path; goal enclosed"
    assert uniform.nodes < found.nodes
    monkeypatch.setattr(roadmap, "END_ROUNDS", 1)  # one round of 50 is too few for seed 0
    monkeypatch.setattr(roadmap, "END_NODES", 50)
    short = roadmap.plan(fs, start, goal, t.roadmap)
    assert short.failure.startswith("no path; goal enclosed (")
    assert "free samples drawn about the cut-off ends found no way" in short.failure


def test_a_move_and_its_reverse_draw_the_same_samples_about_the_same_pocket(session):
    """The samples drawn about a cut-off end are keyed by its configuration, not by whether
    it is the start or the goal: out of the cubby plans as into it does, over the same
    graph (a UR10 pose beside a post found its way out as a start and, from samples of
    another stream, none as the goal: 'goal enclosed')."""
    t, fs, _, _ = _space(session, EXAMPLES / "panda_shelf.yaml")
    start, goal = np.array(SHELF_START), np.array(SHELF_GOAL)
    into = roadmap.plan(fs, start, goal, t.roadmap)
    out = roadmap.plan(fs, goal, start, t.roadmap)
    assert not into.failure and not out.failure
    assert (out.nodes, out.edges) == (into.nodes, into.edges)
    centres = goal[None]
    drawn = roadmap._end_samples(fs, centres, 0, 2, goal.copy())
    np.testing.assert_array_equal(drawn, roadmap._end_samples(fs, centres, 0, 2, goal))
    assert not np.array_equal(drawn, roadmap._end_samples(fs, centres, 0, 2, start))


# two cylinders stacked 3 mm apart, end to end: their sphere covers bulge past the flat ends
# and overlap, whatever the turn about their common axis; the tilt brings them into contact
STACK = """<robot name="stack">
  <link name="a"><collision><origin xyz="0 0 0.1"/><geometry>
    <cylinder radius="0.05" length="0.2"/></geometry></collision></link>
  <link name="b"/>
  <link name="c"><inertial><mass value="1"/><origin xyz="0 0 0.1"/>
    <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 0.1"/><geometry><cylinder radius="0.05" length="0.2"/>
    </geometry></collision></link>
  <joint name="turn" type="revolute"><parent link="a"/><child link="b"/>
    <origin xyz="0 0 {height}"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" velocity="1" effort="50"/></joint>
  <joint name="tilt" type="revolute"><parent link="b"/><child link="c"/><axis xyz="1 0 0"/>
    <limit lower="-0.2" upper="0.2" velocity="1" effort="50"/></joint>
</robot>
"""
STACK_TASK = """robot: stack.urdf
start: {joints: [0, 0]}
obstacles:
  - {name: far, sphere: {radius: 0.05}, pose: {xyz: [1, 1, 1], rpy: [0, 0, 0]}}
collision: {margin: 0, self: on, check: [[a, c]]}
controller: {rate: 100}
waypoints:
  - {name: turned, joints: [1.0, 0], duration: 2, avoid: graph}
"""


def test_a_pair_whose_spheres_overlap_at_an_end_but_not_its_geometry_is_planned_without(
    tmp_path,
):
    """The planner refused such a start and goal ('not free'), though they are clear; it now
    plans without that pair, says so, and the trajectory check checks the pair exactly."""
    from trajc.compiler import compile_text

    (tmp_path / "stack.urdf").write_text(STACK.format(height=0.203))
    compiled = compile_text(STACK_TASK, tmp_path, "t.yaml")
    assert compiled.report.ok and compiled.report.infeasible == ()
    (avoided,) = compiled.avoided
    assert avoided.names == ()  # the turn alone, straight
    (why,) = avoided.planned_without
    assert why.startswith("the pair a–c (its spheres overlap by ") and "3 mm apart" in why
    assert f"planned without {why}" in avoided.lines()[0]
    assert avoided.document()["planned_without"] == [why]
    # the check still looks at the pair: its spheres flag every set-point, the exact
    # geometry clears each
    collision = compiled.report.collision
    assert ("a", "c") in collision.pairs and collision.dismissed == 201
    # geometry that really overlaps (the cylinders 7 mm into each other) is refused as before
    (tmp_path / "stack.urdf").write_text(STACK.format(height=0.193))
    refused = compile_text(STACK_TASK, tmp_path, "t.yaml")
    (infeasible,) = refused.report.infeasible
    assert "the start and goal configurations are not free" in infeasible.message


TURNER = """<robot name="turner">
  <link name="a"/>
  <link name="b"/>
  <link name="arm"><inertial><mass value="1"/><origin xyz="0.25 0 0"/>
    <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.25 0 0"/><geometry><box size="0.4 0.04 0.04"/></geometry>
    </collision></link>
  <joint name="turn" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
    <limit velocity="1" effort="50"/></joint>
  <joint name="tilt" type="revolute"><parent link="b"/><child link="arm"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 1 0"/>
    <limit lower="-1.2" upper="0.3" velocity="1" effort="50"/></joint>
</robot>
"""
# the arm turns from 4.2 to 5.5 rad past a post at 4.85 rad (azimuth −1.433), which it clears
# only lifted (tilt < 0)
TURNER_TASK = """robot: turner.urdf
start: {joints: [4.2, 0]}
obstacles:
  - name: post
    cylinder: {radius: 0.03, length: 0.16}
    pose: {xyz: [0.0412, -0.297, 0.1], rpy: [0, 0, 0]}
collision: {margin: 10mm, self: on}
controller: {rate: 100}
waypoints:
  - {name: past, joints: [5.5, 0], duration: 4, avoid: graph}
"""


def test_a_continuous_joint_plans_from_beyond_half_a_turn(tmp_path):
    """A continuous joint has no limits: the planners keep it within half a turn beyond its
    values at the segment's ends (`avoidance.planning_range`), where a fixed [−π, π] refused
    a start at 4.2 rad as outside its limits. The arm lifts over the post, and the
    trajectory is clear."""
    from trajc.compiler import compile_text

    (tmp_path / "turner.urdf").write_text(TURNER)
    straight = compile_text(TURNER_TASK.replace(", avoid: graph", ""), tmp_path, "t.yaml")
    assert straight.report.collision.contacts  # through the post
    compiled = compile_text(TURNER_TASK, tmp_path, "t.yaml")
    assert compiled.report.ok and compiled.report.infeasible == ()
    (avoided,) = compiled.avoided
    vias = avoided.path[1:-1]
    assert len(vias) and np.all(vias[:, 1] < 0)  # lifted
    assert np.all((vias[:, 0] > 4.2 - np.pi) & (vias[:, 0] < 5.5 + np.pi))
    low, high = avoidance.planning_range(
        np.array([-np.inf, -1.2]), np.array([np.inf, 0.3]), np.array([[4.2, 0.0], [5.5, 0.0]])
    )
    assert np.allclose(low, [4.2 - np.pi, -1.2]) and np.allclose(high, [5.5 + np.pi, 0.3])


def test_an_scurve_piece_of_an_avoid_segment_too_short_names_the_written_duration(tmp_path):
    """The vias of `avoid:` share the way-point's duration by path length; a piece whose
    share no double-S fits was told "give 'duration' ≥ 0.886 s" of a duration no one wrote
    (example-robot-data's Kinova, 4 s shared among three pieces). The hint names the
    way-point whose duration it is; without one each piece takes its least."""
    from trajc.compiler import compile_text

    (tmp_path / "turner.urdf").write_text(TURNER)
    task = TURNER_TASK.replace("controller:", "limits: {acceleration: 2, jerk: 20}\ncontroller:")
    short = compile_text(
        task.replace("4, avoid: graph", "2.4, avoid: graph, scheme: scurve"), tmp_path
    )
    assert short.avoided and short.report.infeasible, short.report
    hint = short.report.infeasible[0].hint
    assert "the 'duration' of 'past' is shared among the pieces its 'avoid' vias" in hint
    assert "give 'duration' ≥" not in hint
    free = task.replace("duration: 4, avoid: graph", "avoid: graph, scheme: scurve")
    assert compile_text(free, tmp_path).report.ok


def test_a_local_minimum_names_the_joint_limit_and_the_self_pair_that_hold_it():
    """The potential's repulsion has three sources: where the descent stops, the report
    names besides the nearest obstacles the joints at a limit and the self pair within the
    repulsion's reach (PR2's message named only 'post' 154 mm away); a configuration clear
    of both names neither."""
    from conftest import wall_free_space

    from trajc import avoidance, potential
    from trajc.sphere_gaps import DETAIL_BAND

    fs = wall_free_space()
    path = EXAMPLES / "panda_around_wall.yaml"
    t = compiler.task.parse(path.read_text(), path)
    r = compiler.Session().robot_of(t)
    rng = np.random.default_rng(3)
    q = rng.uniform(fs.lower, fs.upper, size=(4000, len(fs.lower)))
    q[:, 3] = fs.upper[3]
    _, pairs = fs.link_gaps(q)
    held = q[fs.free(q) & (pairs.min(axis=1) < DETAIL_BAND)][0]
    stuck = potential._stuck(fs, held[None], held, 0.5, 70, 100)
    assert stuck.at_limit == (3,)
    a, b, gap = stuck.own_pair
    assert 0 < gap < DETAIL_BAND and (a, b) in fs.pairs.checked
    message, _ = avoidance._failure(stuck, r, t, fs, (held, held))
    links = fs.body.links
    assert f"at a limit: {r.actuated[3]}" in message
    assert f"links {links[a]} and {links[b]} {gap * 1e3:.4g} mm apart" in message
    middle = (fs.lower + fs.upper) / 2
    clear = potential._stuck(fs, middle[None], middle, 0.5, 70, 100)
    assert clear.at_limit == () and clear.own_pair is None
    message, _ = avoidance._failure(clear, r, t, fs, (middle, middle))
    assert "at a limit" not in message and "apart" not in message


def _with_floor(top_mm: float) -> str:
    """examples/ur5e_around_post.yaml with a floor whose top is `top_mm` below the base's
    underside (the base_link cylinder's bottom face, z = 0)."""
    text = (EXAMPLES / "ur5e_around_post.yaml").read_text()
    z = -(top_mm * 1e-3 + 0.025)
    floor = (
        "  - {name: floor, box: {size: [2, 2, 0.05]}, frame: base, "
        f"pose: {{xyz: [0, 0, {z!r}], rpy: [0, 0, 0]}}}}\n"
    )
    return text.replace("obstacles:\n", "obstacles:\n" + floor)


def test_a_still_link_the_exact_geometry_keeps_clear_does_not_block_the_planner():
    """A link that no joint moves keeps one gap to a still obstacle: the planners decide it
    once on the exact geometry (free_space.cleared_still_links). The UR5e's base, 11 mm above a
    floor by its geometry, is 45.8 mm into it by its spheres: every configuration was 'not
    free' at a 10 mm margin, though the trajectory check (exact) passes the motion. Now the
    pair is left out, the around-post task plans, and its trajectory is clear; 6 mm above
    the floor the pair stays (closer than the margin: no configuration is free, as the
    check would find a contact at every set-point)."""
    from dataclasses import replace

    from conftest import free_space_of

    path = EXAMPLES / "ur5e_around_post.yaml"
    start = np.array([[-0.6, -1.9, 1.9, -1.57, -1.57, 0]])
    fs = free_space_of(_with_floor(11), path)
    base = fs.body.links.index("base_link")
    assert fs.scene.cleared[0, base] and fs.scene.cleared.sum(axis=0)[base] == 2  # floor, post
    assert not fs.scene.cleared[:, base + 1 :].any()  # every other link moves
    plain = replace(fs, scene=replace(fs.scene, cleared=np.zeros_like(fs.scene.cleared)))
    assert plain.link_gaps(start, 1.0)[0][0, 0, base] < -0.04
    assert not plain.free(start)[0]
    gaps, _ = fs.link_gaps(start)
    assert gaps[0, 0, base] == np.inf and np.isfinite(gaps[0, 0, base + 1 :]).all()
    assert fs.free(start)[0]
    compiled = compiler.compile_text(_with_floor(11), path.parent)
    assert compiled.report.ok and compiled.avoided[0].names
    near = free_space_of(_with_floor(6), path)
    assert not near.scene.cleared[0, base] and not near.free(start)[0]
