"""Collision checking: sphere covers contain the geometry, signed distances match closed forms
and coal, the examples clear (coal at every set-point) or collide where trajc says, the swept
check sees what lies between set-points, and the self-collision pairs are deterministic."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import coal
import numpy as np
import pytest
import trimesh
from conftest import compiled_example
from typer.testing import CliRunner

from trajc import (
    cell,
    collision,
    compiler,
    geometry,
    link_pairs,
    robot_body,
    sphere_gaps,
    spheres,
)
from trajc.cli import app
from trajc.errors import RobotError, Span, TrajcError
from trajc.exact import ExactDistance, coal_shape
from trajc.geometry import Box, Cylinder, Mesh, Sphere, signed_distance
from trajc.robot import load_robot
from trajc.rotations import rpy_matrix

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
ROBOTS = ROOT / "robots"


def _inside(points: np.ndarray, centres: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """How far each point lies outside the union of spheres (≤ 0: inside)."""
    d = np.linalg.norm(points[:, None] - centres[None], axis=-1) - radii[None]
    return d.min(axis=1)


SHAPES = [
    Sphere(0.05),
    Box((0.3, 0.1, 0.02)),
    Box((0.05, 0.05, 0.05)),
    Cylinder(0.06, 0.283),
    Cylinder(0.076, 0.09),
    Cylinder(0.01, 0.5),
]


@pytest.mark.parametrize("shape", SHAPES, ids=lambda s: geometry.describe(s))
def test_every_cover_contains_its_primitive(shape):
    samples = geometry.surface_samples(shape, 4000, seed=1)
    for centres, radii in spheres.covers(shape):
        assert _inside(samples, centres, radii).max() <= 1e-12


def test_mesh_cover_contains_every_vertex_and_surface_sample():
    mesh = trimesh.creation.icosphere(subdivisions=2, radius=0.07)
    mesh.apply_scale((1.0, 0.6, 1.8))  # an ellipsoid: no primitive fits it
    shape = Mesh(np.asarray(mesh.vertices), np.asarray(mesh.faces), "ellipsoid")
    centres, radii = spheres.cover(shape)
    samples = geometry.surface_samples(shape, 3000, seed=2)
    assert _inside(shape.vertices, centres, radii).max() <= 1e-12
    assert _inside(samples, centres, radii).max() <= 1e-12
    # and the solid inside, not only the surface
    inner = samples * np.random.default_rng(3).uniform(0, 1, (len(samples), 1))
    assert _inside(inner, centres, radii).max() <= 1e-12


@pytest.mark.parametrize("name", ["panda", "ur5e"])
def test_bundled_link_models_contain_their_geometry(name):
    robot = load_robot(ROBOTS / f"{name}.urdf")
    body = collision.load_body(robot)
    assert set(body.links) == set(geometry.link_geometry(ROBOTS / f"{name}.urdf"))
    s = body.spheres
    errors = spheres.covering_errors(s, body.geometry)
    for k, link in enumerate(body.links):
        mine = s.link == k
        for placed in body.geometry[link]:
            local = geometry.surface_samples(placed.shape, 1500, seed=k)
            points = local @ placed.pose[:3, :3].T + placed.pose[:3, 3]
            assert _inside(points, s.centres[mine], s.radii[mine]).max() <= 1e-12, link
        assert 0 <= errors[k] < 0.06, link


def test_signed_distance_closed_forms():
    box = Box((2.0, 4.0, 6.0))
    p = np.array([[3.0, 0, 0], [0, 0, 0], [0.5, 1.5, 2.0], [2.0, 3.0, 3.0]])
    assert signed_distance(box, p) == pytest.approx([2.0, -1.0, -0.5, math.sqrt(1 + 1)])
    cyl = Cylinder(1.0, 2.0)
    p = np.array([[2.0, 0, 0], [0, 0, 3.0], [0, 0, 0], [0.0, 0.9, 0.0], [2.0, 0, 2.0]])
    assert signed_distance(cyl, p) == pytest.approx([1.0, 2.0, -1.0, -0.1, math.sqrt(2)])
    assert signed_distance(Sphere(0.5), np.array([[0, 3.0, 4.0]])) == pytest.approx([4.5])


def _coal(shape):
    return coal_shape(shape)


def _tf(t: np.ndarray):
    return coal.Transform3s(t[:3, :3].copy(), t[:3, 3].copy())


@pytest.mark.parametrize("shape", SHAPES[:5], ids=lambda s: geometry.describe(s))
def test_sphere_gaps_match_coal_on_random_poses(shape):
    rng = np.random.default_rng(7)
    n = 200
    frames = np.tile(np.eye(4), (n, 1, 1))
    frames[:, :3, :3] = [rpy_matrix(a) for a in rng.uniform(-math.pi, math.pi, (n, 3))]
    frames[:, :3, 3] = rng.uniform(-0.1, 0.1, (n, 3))
    centres = rng.uniform(-0.25, 0.25, (n, 1, 3))
    radii = np.array([0.03])
    gaps = sphere_gaps.sphere_obstacle_gaps(shape, frames, centres, radii)[:, 0]
    request, ball, geom = coal.DistanceRequest(), coal.Sphere(0.03), _coal(shape)
    exact = []
    for k in range(n):
        at = np.eye(4)
        at[:3, 3] = centres[k, 0]
        exact.append(
            coal.distance(ball, _tf(at), geom, _tf(frames[k]), request, coal.DistanceResult())
        )
    exact = np.array(exact)
    assert np.any(exact < 0) and np.any(exact > 0)  # both sides tried
    assert np.abs(gaps - exact).max() < 1e-6


@pytest.fixture(scope="module")
def panda_pick():
    return compiled_example("table_pick_panda.yaml")


@pytest.fixture(scope="module")
def ur5e_pick():
    return compiled_example("table_pick_ur5e.yaml")


def _exact_clearance(
    compiled, times: np.ndarray, only: str = "", link_only: str = ""
) -> np.ndarray:
    """coal's least distance (m) from every collision link and the payload (or `link_only`)
    to every obstacle (or `only`) at each time: the independent oracle (URDF geometry,
    yourdfpy-free FK of trajc.robot composed per link)."""
    robot, task = compiled.robot, compiled.task
    body = collision.load_body(robot, payload=task.payload.shape if task.payload else None)
    poses = robot_body.link_poses(robot, body, compiled.trajectory.sample(times))
    request = coal.DistanceRequest()
    out = np.full(len(times), np.inf)
    for o in task.obstacles:
        if only and o.name != only:
            continue
        frame = collision.obstacle_poses(o, compiled.plan.station, times[:1])[0]
        geom = _coal(o.shape)
        for link_index, link in enumerate(body.links):
            if link_only and link != link_only:
                continue
            for placed in body.geometry[link]:
                shape = _coal(placed.shape)
                for k in range(len(times)):
                    t = poses[k, link_index] @ placed.pose
                    d = coal.distance(
                        shape, _tf(t), geom, _tf(frame), request, coal.DistanceResult()
                    )
                    out[k] = min(out[k], d)
    return out


@pytest.mark.parametrize("example", ["panda_pick", "ur5e_pick"])
def test_passing_examples_clear_by_coal_at_every_set_point(example, request):
    compiled = request.getfixturevalue(example)
    assert compiled.report.ok and compiled.report.collision.ok
    traj = compiled.trajectory
    times = np.arange(round(traj.duration * traj.rate) + 1) / traj.rate
    exact = _exact_clearance(compiled, times[::8])  # every 8th set-point: 8 ms apart
    margin = compiled.task.collision.margin
    assert exact.min() >= margin
    # the reported clearances are lower bounds of the exact ones
    for c in compiled.report.collision.clearances:
        if c.other != "self":
            assert c.value <= _exact_clearance(compiled, np.array([c.time]), c.other)[0] + 1e-9


@pytest.mark.parametrize(
    ("name", "link", "start", "end", "segment"),
    [
        ("table_pick_panda_fixture", "payload", "pick", "lift", 3),  # the hand, on a line
        ("table_pick_ur5e_forearm", "elbow_link", "above_place", "place", 5),  # the forearm
    ],
)
def test_failing_example_collides_where_trajc_says(name, link, start, end, segment):
    task = EXAMPLES / "failing" / f"{name}.yaml"
    compiled = compiler.compile_task(task)
    contacts = compiled.report.collision.contacts
    assert not compiled.report.ok and contacts
    assert not compiled.report.violations  # only the geometry fails
    worst = min(contacts, key=lambda c: c.clearance)
    assert (worst.link, worst.other, worst.start, worst.end) == (link, "fixture", start, end)
    exact = _exact_clearance(compiled, np.array([worst.time]), "fixture", link)[0]
    assert exact < 0  # coal sees that link's penetration too
    assert worst.clearance <= exact  # the reported depth includes the swept motion
    result = CliRunner().invoke(app, ["check", str(task)])
    assert result.exit_code == 1
    assert f"{link} penetrates obstacle 'fixture' by" in result.output
    assert f"segment {segment} '{start}'→'{end}'" in result.output


THIN_TASK = """
robot: {robot}
controller: {{rate: 1}}
start: {{joints: [0, 0, 0, -90deg, 0, 90deg, 0]}}
obstacles:
  - name: sheet
    box: {{size: [0.3, 0.002, 0.5]}}
    pose: {{xyz: [0.51665, -0.18859, 0.7], rpy: [0, 0, -0.35]}}
    frame: base
collision: {{margin: 0, self: off}}
waypoints:
  - {{name: swing, joints: [{swing}, 0, 0, -90deg, 0, 90deg, 0], duration: 2.0, scheme: cubic}}
"""


def test_swept_check_catches_a_thin_obstacle_between_set_points(tmp_path):
    """At 1 Hz joint 1 swings the arm from 0 to −1.6 rad (set-points at 0, −0.8, −1.6) through
    a 2 mm vertical sheet at −0.35 rad, 0.4–0.7 m from the axis: no set-point's spheres touch
    it, the motion between them goes through it."""
    path = tmp_path / "thin.yaml"
    path.write_text(THIN_TASK.format(robot=ROBOTS / "panda.urdf", swing="-1.6"))
    compiled = compiler.compile_task(path)
    traj = compiled.trajectory
    times = np.arange(3.0)
    body = collision.load_body(compiled.robot)
    poses = robot_body.link_poses(compiled.robot, body, traj.sample(times))
    centres = sphere_gaps.sphere_centres(body, poses)
    sheet = compiled.task.obstacles[0]
    frames = collision.obstacle_poses(sheet, compiled.plan.station, times)
    static = sphere_gaps.sphere_obstacle_gaps(sheet.shape, frames, centres, body.spheres.radii)
    assert static.min() > 0  # at the set-points alone: clear
    contacts = compiled.report.collision.contacts
    assert contacts and contacts[0].other == "sheet"
    # the arm does cross it: densely sampled, the exact geometry meets the sheet
    dense = np.linspace(0.0, 2.0, 201)
    moved = robot_body.link_poses(compiled.robot, body, traj.sample(dense))
    exact = ExactDistance(body)
    wrist = body.links.index("panda_link6")
    d = [exact.to_obstacle(wrist, moved[k, wrist], sheet, frames[0]) for k in range(len(dense))]
    assert min(d) < 0


def test_self_collision_pairs_are_deterministic_and_skip_adjacent_links():
    robot = load_robot(ROBOTS / "panda.urdf")
    body = collision.load_body(robot)
    first = link_pairs.self_pairs(robot, body, cell.CollisionSettings(seed=3))
    again = link_pairs.self_pairs(robot, body, cell.CollisionSettings(seed=3))
    assert first == again and first.checked
    index = {link: k for k, link in enumerate(body.links)}
    for k in range(1, 8):
        pair = (index[f"panda_link{k - 1}"], index[f"panda_link{k}"])
        assert pair not in first.checked and first.excluded[pair] == "adjacent"
    forced = link_pairs.self_pairs(
        robot,
        body,
        cell.CollisionSettings(
            ignore=(("panda_link1", "panda_link3"),), check=(("panda_link2", "panda_link4"),)
        ),
    )
    assert (index["panda_link1"], index["panda_link3"]) not in forced.checked
    assert (index["panda_link2"], index["panda_link4"]) in forced.checked


def test_missing_mesh_names_the_link_and_file(tmp_path):
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(
        '<robot name="arm"><link name="base"/><link name="forearm"><collision><geometry>'
        '<mesh filename="package://arm_description/meshes/forearm.stl"/></geometry>'
        '</collision></link><joint name="j" type="revolute"><parent link="base"/>'
        '<child link="forearm"/><axis xyz="0 0 1"/><limit lower="-1" upper="1"/></joint></robot>'
    )
    with pytest.raises(RobotError, match=r"link 'forearm'.*forearm\.stl"):
        geometry.link_geometry(urdf)
    # found through --package-path
    meshes = tmp_path / "ws" / "arm_description" / "meshes"
    meshes.mkdir(parents=True)
    trimesh.creation.box((0.1, 0.1, 0.3)).export(meshes / "forearm.stl")
    shapes = geometry.link_geometry(urdf, (tmp_path / "ws",))
    assert isinstance(shapes["forearm"][0].shape, Mesh)
    assert len(shapes["forearm"][0].shape.faces) == 12


def test_a_mesh_is_read_once_per_process_while_it_stays_as_it_was(tmp_path, monkeypatch):
    """A compile with `avoid:` builds its scene twice: a large mesh was read twice (the
    Unitree Z1's: 1.75 s a read). Each use still counts as an input of the compile."""
    from trajc import inputs

    path = tmp_path / "part.stl"
    trimesh.creation.box((0.1, 0.2, 0.3)).export(path)
    reads = []
    real = trimesh.load
    monkeypatch.setattr(trimesh, "load", lambda *a, **k: reads.append(1) or real(*a, **k))
    with inputs.recording() as read:
        first = geometry.load_mesh(path, np.ones(3), "t", "part")
        again = geometry.load_mesh(path, np.ones(3), "t", "part")
    assert again is first and len(reads) == 1 and read == [path]  # recorded (once listed)
    assert geometry.load_mesh(path, np.full(3, 2.0), "t", "part").vertices.max() == (
        pytest.approx(0.3)  # another scale: read again, scaled
    )
    trimesh.creation.box((0.1, 0.2, 0.5)).export(path)  # changed: read again
    assert geometry.load_mesh(path, np.ones(3), "t", "part").vertices[:, 2].max() == (
        pytest.approx(0.25)
    )
    assert len(reads) == 3


def test_a_mesh_links_covering_error_is_measured_only_where_reported(tmp_path, monkeypatch):
    """A mesh link's covering error takes seconds of closest-point and winding-number
    queries (example-robot-data's xArm7: ~8 s of CPU, twice per compile with `avoid:`), and
    only `trajc info --collision` reports it: loading the body measures none."""
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(
        '<robot name="arm"><link name="base"/><link name="forearm"><collision><geometry>'
        '<mesh filename="forearm.stl"/></geometry></collision></link>'
        '<joint name="j" type="revolute"><parent link="base"/><child link="forearm"/>'
        '<axis xyz="0 0 1"/><limit lower="-1" upper="1"/></joint></robot>'
    )
    trimesh.creation.box((0.1, 0.1, 0.3)).export(tmp_path / "forearm.stl")
    measured = []
    real = spheres.covering_error
    monkeypatch.setattr(spheres, "covering_error", lambda *a: measured.append(1) or real(*a))
    body = collision.load_body(load_robot(urdf))
    assert body.links == ("forearm",) and measured == []
    (error,) = spheres.covering_errors(body.spheres, body.geometry)
    assert measured == [1] and 0 < error < 0.05


def test_obstacle_grammar_errors_point_at_the_task(tmp_path):
    path = tmp_path / "t.yaml"
    path.write_text(
        f"robot: {ROBOTS / 'panda.urdf'}\nstart: {{joints: [0, 0, 0, -1, 0, 1, 0]}}\n"
        "obstacles:\n  - {name: a, box: {size: [1, 1, 1]}, sphere: {radius: 1},\n"
        "     pose: {xyz: [0, 0, 0], rpy: [0, 0, 0]}}\n"
        "waypoints:\n  - {joints: [0, 0, 0, -1, 0, 1, 0], duration: 1}\n"
    )
    with pytest.raises(TrajcError, match="give either"):
        compiler.read_task(path)


def test_info_collision_prints_the_model():
    result = subprocess.run(
        [sys.executable, "-m", "trajc", "info", str(ROBOTS / "panda.urdf"), "--collision"],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0, result.stderr
    assert "60 spheres" in result.stdout and "covering error [mm]" in result.stdout
    assert "self-collision pairs checked (10)" in result.stdout


def test_no_collision_check_without_obstacles():
    t = compiler.read_task(EXAMPLES / "pick_place_panda.yaml")
    assert t.collision is None and t.obstacles == ()


def test_exact_confirmation_dismisses_what_only_spheres_see():
    """A sphere cover bulges past a cylinder's flat end: an obstacle in that bulge is a
    sphere-model candidate that coal clears."""
    robot = load_robot(ROBOTS / "ur5e.urdf")
    body = collision.load_body(robot)
    q = np.zeros((1, robot.n_joints))
    poses = robot_body.link_poses(robot, body, q)
    base = body.links.index("base_link")
    centres = sphere_gaps.sphere_centres(body, poses)[0][body.spheres.link == base]
    top = float((centres[:, 2] + body.spheres.radii[body.spheres.link == base]).max())
    # a thin plate just above the base's cylinder top (z 0.09), below its cover's top
    pose = np.eye(4)
    pose[:3, 3] = [0.0, 0.0, (0.09 + top) / 2]
    plate = cell.Obstacle("plate", Box((0.05, 0.05, 0.002)), pose, "base", False, Span("t"))
    exact = ExactDistance(body).to_obstacle(base, poses[0, base], plate, pose)
    assert exact > 0.01
    radii = body.spheres.radii[body.spheres.link == base]
    gaps = sphere_gaps.sphere_obstacle_gaps(plate.shape, pose[None], centres[None], radii)
    assert gaps.min() < 0  # the spheres alone would call it a contact


def test_scene_draws_the_closest_approach(tmp_path):
    path = tmp_path / "thin.yaml"
    path.write_text(THIN_TASK.format(robot=ROBOTS / "panda.urdf", swing="-1.6"))
    out = tmp_path / "scene.png"
    result = CliRunner().invoke(app, ["scene", str(path), "-o", str(out)])
    assert result.exit_code == 0, result.output
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "wrote" in result.output
    # a task on stdin as every other command reads it; its robot path from the cwd
    again = tmp_path / "stdin.png"
    piped = CliRunner().invoke(app, ["scene", "-", "-o", str(again)], input=path.read_bytes())
    assert piped.exit_code == 0, piped.output
    assert again.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "wrote" in piped.output and "(t = 1 s)" in result.output and "(t = 1 s)" in piped.output
    free = (EXAMPLES / "craig_7_1.yaml").read_text()
    free = free.replace("../robots/", f"{ROBOTS}/")  # relative paths on stdin: from the cwd
    none = CliRunner().invoke(app, ["scene", "-", "-o", str(again)], input=free)
    assert none.exit_code == 2 and "<stdin>: the task checks no collisions" in none.output
    # a name for a format it does not write: bad input (scene has no --format to offer)
    jpg = CliRunner().invoke(app, ["scene", str(path), "-o", str(tmp_path / "scene.jpg")])
    assert jpg.exit_code == 2 and "png, svg, pdf" in jpg.output
    assert "--format" not in jpg.output and not (tmp_path / "scene.jpg").exists()


def test_the_scene_view_holds_an_obstacle_beside_the_arm():
    """The drawn cube reached only the arm's spheres and TCP path: a post 0.3 m beside the
    arm (examples' UR5e post, moved) was drawn half out of the picture."""
    from trajc.scene import obstacle_centre, view

    arm = np.array([[0.0, 0.0, 0.0], [0.4, 0.3, 0.6]])
    post = obstacle_centre(Cylinder(0.04, 0.5), _pose([-0.3, -0.12, 0.25]))
    limits = view(arm, post[None])
    assert np.all(limits[:, 0] <= post - 0.1 + 1e-12) and np.all(post + 0.1 - 1e-12 <= limits[:, 1])
    assert np.all(limits[:, 0] <= arm.min(axis=0)) and np.all(arm.max(axis=0) <= limits[:, 1])
    assert np.ptp(limits, axis=1) == pytest.approx(np.full(3, 0.7 + 0.2))  # a cube: x spans most
    floor = view(arm, np.array([[0.0, 0.0, -5.0]]))
    assert floor[2, 0] == -0.2  # a floor's centre far below is cut off at z = -0.2 m
    low = np.array([[0.0, 0.0, -0.8], [0.3, 0.2, -0.5]])  # an arm reaching below its base
    below = view(low, np.array([[0.0, 0.0, -5.0]]))
    assert below[2, 0] <= -0.8 < -0.5 <= below[2, 1]  # the arm is never cut off
    mesh = Mesh(np.array([[1.0, 0, 0], [3.0, 0, 0], [2.0, 1.0, 0]]), np.array([[0, 1, 2]]), "tri")
    assert obstacle_centre(mesh, _pose([0, 0, 1.0])) == pytest.approx([2.0, 1 / 3, 1.0])


def _pose(xyz) -> np.ndarray:
    pose = np.eye(4)
    pose[:3, 3] = xyz
    return pose


def test_no_collision_libraries_without_meshes_or_contacts():
    """A task without obstacles imports neither trimesh nor coal; primitive obstacles that
    stay clear need neither either."""
    code = (
        "import sys\nfrom pathlib import Path\nfrom trajc.compiler import compile_task\n"
        f"compile_task(Path({str(EXAMPLES / 'craig_7_1.yaml')!r}))\n"
        "print(sorted(m for m in ('trimesh', 'coal') if m in sys.modules))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip().splitlines()[-1] == "[]"


def test_sidecar_spheres_are_used_only_if_they_contain_the_geometry(tmp_path):
    import shutil

    urdf = tmp_path / "panda.urdf"
    shutil.copy(ROBOTS / "panda.urdf", urdf)
    sidecar = tmp_path / "panda.spheres.yaml"
    sidecar.write_text("panda_link2: [[0, 0, 0, 0.2]]\n")
    body = collision.load_body(load_robot(urdf))
    k = body.links.index("panda_link2")
    assert body.spheres.counts[k] == 1 and body.spheres.radii[body.spheres.link == k][0] == 0.2
    assert spheres.covering_errors(body.spheres, body.geometry)[k] > 0.05  # loose, and reported
    sidecar.write_text("panda_link2: [[0, 0, 0, 0.1]]\n")  # misses the capsule's ends
    with pytest.raises(RobotError, match=r"panda_link2.*uncovered by"):
        collision.load_body(load_robot(urdf))


def test_info_collision_counts_shapes_in_english(tmp_path):
    """`trajc info --collision` wrote '2 meshs' for example-robot-data's Go2 calf (and would
    '2 boxs'): the plural of box and mesh is -es."""
    from typer.testing import CliRunner

    from trajc.cli import app

    two_boxes = (
        '<collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision>'
        '<collision><origin xyz="0 0 0.2"/><geometry><box size="0.1 0.1 0.1"/></geometry>'
        "</collision>"
    )
    path = tmp_path / "arm.urdf"
    path.write_text(
        f'<robot name="arm"><link name="base"/><link name="l1">{two_boxes}</link>'
        '<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>'
        '<axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>'
        "</robot>"
    )
    result = CliRunner().invoke(app, ["info", str(path), "--collision"])
    assert result.exit_code == 0, result.output
    assert "2 boxes" in result.output and "boxs" not in result.output
