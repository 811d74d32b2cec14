"""The way-point generation examples of issue 18 item 5 (examples/panda_shelf.yaml,
examples/panda_under_table.yaml: Method I on the Panda; examples/failing/
ur5e_two_posts_local_minimum.yaml: Method II stuck between two posts, which Method I
solves): each compiles clean with the vias it needs, and every generated trajectory is clear
by an exact-geometry oracle independent of trajc's sphere model and of trajc.exact
(pinocchio's collision model of the URDF, coal distances in C++) at every set-point, and
between set-points by a bound on how far any point of the robot moves. Same bytes twice:
the examples' outputs are pinned in tests/golden/outputs.json."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import compiled_example

from trajc import collision, compiler, link_pairs, robot_body
from trajc.sampling import grid

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
TWO_POSTS = EXAMPLES / "failing" / "ur5e_two_posts_local_minimum.yaml"


class Oracle:
    """Exact distances of the robot's collision geometry (pinocchio's model of the URDF, the
    payload) to the task's obstacles and between the self-collision pairs trajc checks, by
    `pin.computeDistances` (coal, looped in C++: it returns the closest pair), and each
    joint's lever arm ρ_j (m/rad): a bound on how far any point of the geometry moves per
    radian of joint j, from the joint placements and the shapes' bounding radii (triangle
    inequality)."""

    def __init__(self, compiled) -> None:
        import pinocchio as pin

        t, r = compiled.task, compiled.robot
        body, obstacles = collision.task_scene(t, r)
        self.pin = pin
        self.model, geoms, by_link = self._robot(compiled, body)
        robot_geoms = [g for link in body.links for g in by_link.get(link, [])]
        self.lever = self._levers(geoms, robot_geoms)
        # one geometry model per question: computeDistances answers each one's closest pair
        ids = self._obstacles(compiled, geoms, obstacles)
        pairs = [(g, k) for g in robot_geoms for k in ids]
        self.to_obstacles = self._prepared(geoms, pairs)
        _, own_geoms, _ = self._robot(compiled, body)
        checked = link_pairs.self_pairs(r, body, t.collision).checked
        own = [
            (g, h)
            for a, c in checked
            for g in by_link.get(body.links[a], [])
            for h in by_link.get(body.links[c], [])
        ]
        self.own = self._prepared(own_geoms, own) if own else None
        self.data = self.model.createData()
        names = list(self.model.names)[1:]
        self.order = [names.index(n) for n in r.actuated]  # trajc → pinocchio
        self.lever = self.lever[self.order]

    def _robot(self, compiled, body):
        """pinocchio's model and collision model of the URDF plus the payload, and the
        geometry indices by link name."""
        from trajc.exact import coal_shape

        pin, r = self.pin, compiled.robot
        model, geoms, _ = pin.buildModelsFromUrdf(str(r.urdf.path))
        by_link: dict[str, list[int]] = {}
        for i, g in enumerate(geoms.geometryObjects):
            by_link.setdefault(model.frames[g.parentFrame].name, []).append(i)
        if robot_body.PAYLOAD in body.geometry:
            frame = model.getFrameId(r.tool)
            placed = body.geometry[robot_body.PAYLOAD][0]
            pose = model.frames[frame].placement * pin.SE3(placed.pose)
            joint = model.frames[frame].parentJoint
            shape = coal_shape(placed.shape)
            obj = pin.GeometryObject(robot_body.PAYLOAD, joint, frame, pose, shape)
            by_link[robot_body.PAYLOAD] = [geoms.addGeometryObject(obj)]
        return model, geoms, by_link

    def _obstacles(self, compiled, geoms, obstacles) -> list[int]:
        from trajc.exact import coal_shape

        pin, ids = self.pin, []
        for o in obstacles:
            frame = collision.obstacle_poses(o, compiled.plan.station, np.zeros(1))[0]
            obj = pin.GeometryObject(o.name, 0, 0, pin.SE3(frame), coal_shape(o.shape))
            ids.append(geoms.addGeometryObject(obj))
        return ids

    def _prepared(self, geoms, pairs):
        for g, h in pairs:
            geoms.addCollisionPair(self.pin.CollisionPair(g, h))
        return geoms, self.pin.GeometryData(geoms)

    def _levers(self, geoms, robot_geoms: list[int]) -> np.ndarray:
        """ρ per pinocchio joint (nq,): the largest distance from joint j's origin to any
        point of a geometry moved by it, bounded by the chain of placements after j."""
        model = self.model
        reach = np.zeros(model.njoints)  # reach[i]: farthest geometry point from joint i
        for g in robot_geoms:
            obj = geoms.geometryObjects[g]
            obj.geometry.computeLocalAABB()
            extent = np.linalg.norm(obj.placement.translation) + obj.geometry.aabb_radius
            i = obj.parentJoint
            while i > 0:
                reach[i] = max(reach[i], extent)
                extent += np.linalg.norm(model.jointPlacements[i].translation)
                i = model.parents[i]
        return reach[1:]

    def distances(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Least robot-obstacle and least self-pair distance (N,) at configurations q (N, n)
        in trajc's joint order, m."""
        pin, v = self.pin, np.empty(self.model.nq)
        obstacle, own = np.empty(len(q)), np.full(len(q), np.inf)
        for k, row in enumerate(q):
            v[self.order] = row
            geoms, gdata = self.to_obstacles
            i = pin.computeDistances(self.model, self.data, geoms, gdata, v)
            obstacle[k] = gdata.distanceResults[i].min_distance
            if self.own is not None:
                geoms, gdata = self.own
                i = pin.computeDistances(self.model, self.data, geoms, gdata, v)
                own[k] = gdata.distanceResults[i].min_distance
        return obstacle, own


def clearance(compiled) -> tuple[float, float, float]:
    """The least exact distance to the obstacles at the set-points, a lower bound on it over
    the whole motion (between set-points: at most half an interval's motion less than the
    nearer end's, the motion bounded by ρ·(the larger end speed + half an interval's
    largest acceleration)·h), and the least self-pair distance at the set-points; m."""
    oracle = Oracle(compiled)
    traj = compiled.trajectory
    times = grid(traj.duration, traj.rate)
    q, speed, accel = (np.asarray(traj.sample(times, order)) for order in (0, 1, 2))
    obstacle, own = oracle.distances(q)
    h = 1.0 / traj.rate
    top = np.abs(accel).max(axis=0) * 1.5  # sampled peaks, with room for between samples
    faster = np.maximum(np.abs(speed[1:]), np.abs(speed[:-1])) + top * h / 2
    motion = h * (faster @ oracle.lever)  # (intervals,) bound on any point's motion, m
    swept = np.minimum(obstacle[1:], obstacle[:-1]) - motion / 2
    return float(obstacle.min()), float(swept.min()), float(own.min())


@pytest.mark.parametrize(
    "name, generated",
    [
        ("panda_shelf.yaml", {"before_upper", "above_table"}),
        ("panda_under_table.yaml", {"under_table"}),
    ],
)
def test_method_one_examples_are_clear_by_exact_geometry(name, generated):
    compiled = compiled_example(name)
    assert compiled.report.ok, compiled.report
    assert {a.goal for a in compiled.avoided if a.names} == generated
    assert all(a.method == "graph" for a in compiled.avoided)
    assert not compiled.report.collision.contacts
    at_points, swept, own = clearance(compiled)
    margin = compiled.task.collision.margin
    assert at_points >= margin - 1e-9, at_points
    assert swept > 0, swept
    assert own > 0, own
    # the vias are the trajectory's way-points, listed with joint values and TCP poses
    labels = {s.end for s in compiled.trajectory.segments}
    for a in compiled.avoided:
        assert set(a.names) <= labels
        tcp = compiled.robot.fk(a.joints) @ compiled.task.tool_offset
        np.testing.assert_allclose(tcp, a.tcp)


def test_under_the_table_the_straight_move_would_collide():
    path = EXAMPLES / "panda_under_table.yaml"
    text = path.read_text().replace("    avoid: graph\n", "")
    plain = compiler.compile_text(text, path.parent)
    assert "table_top" in {c.other for c in plain.report.collision.contacts}


@pytest.fixture(scope="module")
def session():
    return compiler.Session()


def test_two_posts_stop_the_potential_between_them_and_the_graph_solves_it(session):
    stuck = compiler.compile_task(TWO_POSTS, session=session)
    (problem,) = stuck.report.infeasible
    assert "local minimum" in problem.message and "TCP at [" in problem.message
    nearest = problem.message.split("nearest obstacles ")[1].split("; ")[0]
    assert nearest.count("mm") == 2
    # the elbow and the payload push each other too (self repulsion within DETAIL_BAND)
    assert "; links elbow_link and payload " in problem.message
    assert {"'inner_post'", "'outer_post'"} <= set(nearest.replace(",", " ").split())
    assert "avoid: graph" in problem.hint
    text = TWO_POSTS.read_text().replace("avoid: potential", "avoid: graph")
    solved = compiler.compile_text(text, TWO_POSTS.parent, session=session)
    assert solved.report.ok and solved.avoided[0].names
    at_points, swept, own = clearance(solved)
    assert at_points >= solved.task.collision.margin - 1e-9 and swept > 0 and own > 0
