"""Collision checking as a new user meets it: the check runs on one BLAS thread whatever
the process's default, and what a first pass over the README's collision section found."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh
import yaml
from threadpoolctl import threadpool_info, threadpool_limits
from typer.testing import CliRunner

from trajc import (
    cell,
    collision,
    compiler,
    exact,
    geometry,
    link_pairs,
    robot_body,
    sphere_gaps,
    spheres,
    writers,
)
from trajc.cli import app
from trajc.errors import RobotError, Span
from trajc.geometry import Mesh, Placed
from trajc.robot import load_robot

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


def _blas_threads() -> set[int]:
    return {lib["num_threads"] for lib in threadpool_info() if lib["user_api"] == "blas"}


def test_the_check_runs_on_one_blas_thread_and_restores_the_default(monkeypatch):
    seen: list[set[int]] = []
    confirm = exact.confirm

    def spy(*args, **kwargs):
        seen.append(_blas_threads())
        return confirm(*args, **kwargs)

    monkeypatch.setattr(exact, "confirm", spy)
    with threadpool_limits(2, user_api="blas"):
        compiled = compiler.compile_task(EXAMPLES / "table_pick_panda.yaml")
        after = _blas_threads()
    assert compiled.report.collision is not None
    assert seen == [{1}]
    assert after == {2}


def test_self_pair_sampling_runs_on_one_blas_thread(monkeypatch):
    seen: list[set[int]] = []
    link_poses = robot_body.link_poses

    def spy(*args, **kwargs):
        seen.append(_blas_threads())
        return link_poses(*args, **kwargs)

    robot = compiler.compile_task(EXAMPLES / "pick_place_panda.yaml").robot
    body = collision.load_body(robot)
    monkeypatch.setattr(link_pairs, "link_poses", spy)
    with threadpool_limits(2, user_api="blas"):
        link_pairs.self_pairs(robot, body, cell.CollisionSettings(samples=50))
    assert seen == [{1}]


def test_mesh_shapes_reach_coal_without_pinocchio():
    """coal's addSubModel takes numpy arrays only once pinocchio has registered eigenpy's
    std::vector converters: a mesh obstacle the spheres flagged crashed the CLI (exit 3).
    A box as a mesh is now as far from a ball as the box itself, in a process that never
    imports pinocchio."""
    code = (
        "import sys, numpy as np, trimesh, coal\n"
        "from trajc.exact import coal_shape\n"
        "from trajc.geometry import Box, Mesh\n"
        "m = trimesh.creation.box(extents=(0.12, 0.06, 0.12))\n"
        "mesh = coal_shape(Mesh(np.asarray(m.vertices), np.asarray(m.faces), 'box'))\n"
        "box, ball = coal_shape(Box((0.12, 0.06, 0.12))), coal.Sphere(0.02)\n"
        "at, ask = coal.Transform3s(), coal.DistanceRequest()\n"
        "for x in (0.3, 0.1, 0.081):\n"
        "    there = coal.Transform3s(np.eye(3), np.array([x, 0.01, -0.02]))\n"
        "    d = [coal.distance(g, at, ball, there, ask, coal.DistanceResult())\n"
        "         for g in (mesh, box)]\n"
        "    print(repr(d[0]), repr(d[1]))\n"
        "print('pinocchio' in sys.modules)\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT
    )
    *rows, imported = done.stdout.split("\n")[:-1]
    assert imported == "False"
    for row, x in zip(rows, (0.3, 0.1, 0.081)):
        mesh, box = map(float, row.split())
        assert mesh == pytest.approx(box, abs=1e-9)
        assert box == pytest.approx(x - 0.06 - 0.02, abs=1e-9)


def _exhaustive_covering_error(shapes, centres, radii) -> float:
    n = spheres.ERROR_SAMPLES
    i = np.arange(n) + 0.5
    polar, azimuth = np.arccos(1 - 2 * i / n), math.pi * (1 + 5**0.5) * i
    unit = np.column_stack(
        [np.cos(azimuth) * np.sin(polar), np.sin(azimuth) * np.sin(polar), np.cos(polar)]
    )
    points = (centres[:, None, :] + radii[:, None, None] * unit[None]).reshape(-1, 3)
    return max(0.0, float(spheres.union_distance(shapes, points).max()))


def test_covering_error_skips_only_spheres_that_cannot_be_the_farthest():
    """The error is measured in the order of each sphere's Lipschitz bound and stops where
    no bound exceeds what was found (example-robot-data's Panda took 34 s in `trajc info
    --collision`, most of it here): the same number as sampling every sphere."""
    mesh = trimesh.creation.icosphere(subdivisions=2, radius=0.07)
    mesh.apply_scale((1.0, 0.6, 1.8))
    placed = (Placed(Mesh(np.asarray(mesh.vertices), np.asarray(mesh.faces), "e"), np.eye(4)),)
    centres, radii = spheres.cover(placed[0].shape)
    assert len(radii) > 3 * spheres.ERROR_BATCH
    found = spheres.covering_error(placed, centres, radii)
    assert found == _exhaustive_covering_error(placed, centres, radii) > 0
    body = collision.load_body(load_robot(ROOT / "robots" / "ur5e.urdf"))
    s = body.spheres
    errors = spheres.covering_errors(s, body.geometry)
    for k, link in enumerate(s.links):
        mine = s.link == k
        shapes = body.geometry[link]
        assert errors[k] == _exhaustive_covering_error(shapes, s.centres[mine], s.radii[mine])


@pytest.mark.parametrize("name", ["panda", "ur5e"])
def test_self_pair_sampling_pairs_only_near_spheres_and_decides_as_all_pairs(name):
    robot = load_robot(ROOT / "robots" / f"{name}.urdf")
    body = collision.load_body(robot)
    q = np.random.default_rng(4).uniform(-3, 3, (400, robot.n_joints))
    poses = robot_body.link_poses(robot, body, q)
    centres = sphere_gaps.sphere_centres(body, poses)
    bounds = np.einsum("nlij,lj->nli", poses[..., :3, :3], body.bound_centres) + poses[..., :3, 3]
    s, decided = body.spheres, 0
    for a in range(len(body.links)):
        for c in range(a + 1, len(body.links)):
            ia, ic = np.nonzero(s.link == a)[0], np.nonzero(s.link == c)[0]
            gap = sphere_gaps.distance(centres[:, ia, None], centres[:, None, ic])
            gap -= s.radii[ia, None] + s.radii[None, ic]
            every = gap.min(axis=(1, 2)) < 0
            assert np.array_equal(link_pairs._in_contact(body, centres, bounds, a, c), every)
            decided += int(every.any() and not every.all())
    assert decided > 3  # pairs in contact at some configurations and not at others


def test_json_clearances_name_their_segment_as_the_document_does():
    """A clearance's `segment` is the document's segment `index` (from 1), the one whose
    time span holds its time (it was the 0-based position: one lower than its segment)."""
    compiled = compiler.compile_task(EXAMPLES / "table_pick_panda.yaml")
    document = json.loads(compiled.to_bytes("json", writers.OutputOptions()))
    spans = {s["index"]: (s["t0"], s["t0"] + s["duration"]) for s in document["segments"]}
    clearances = document["collision"]["clearances"]
    assert {c["segment"] for c in clearances} == set(spans)
    for c in clearances:
        t0, t1 = spans[c["segment"]]
        assert t0 <= c["time"] <= t1, c


def test_a_spheres_bound_below_the_margin_says_the_exact_geometry_kept_it():
    """`trajc check`'s clearance lines are the spheres' lower bounds; one below the margin
    where no contact was confirmed ("from 'table': ≥ -2.321 mm", which read as a contact)
    says the exact geometry keeps the margin there; the obstacle a contact was confirmed
    against in that segment, and a bound above the margin, say nothing of the kind."""
    from trajc.report import collision_lines

    compiled = compiler.compile_task(EXAMPLES / "failing" / "table_pick_ur5e_forearm.yaml")
    c = compiled.report.collision
    lines = collision_lines(compiled)[1:]
    assert len(lines) == len(c.clearances)
    said = "; the spheres' bound: the exact geometry keeps the margin"
    hit = {(x.segment, "self" if x.self_collision else x.other) for x in c.contacts}
    assert hit == {(3, "fixture"), (4, "fixture")}
    kinds = set()
    for k, line in zip(c.clearances, lines):
        kept = k.value < c.margin and (k.segment, k.other) not in hit
        assert line.endswith(said) == kept, line
        kinds.add((kept, k.value < c.margin))
    assert kinds == {(True, True), (False, True), (False, False)}


SHEET_TASK = """
robot: {robot}
controller: {{rate: 1}}
start: {{joints: [0, 0, 0, -90deg, 0, 90deg, 0]}}
obstacles:
  - {{name: sheet, box: {{size: [0.3, 0.002, 0.5]}}, frame: base,
     pose: {{xyz: [0.51665, -0.18859, 0.7], rpy: [0, 0, -0.35]}}}}
  - {{name: post, mesh: post.stl, pose: {{xyz: [-0.5, 0.5, 0.3], rpy: [0, 0, 0]}}, frame: base}}
collision: {{margin: 0, self: off}}
waypoints:
  - {{name: swing, joints: [-1.6, 0, 0, -90deg, 0, 90deg, 0], duration: 2.0, scheme: cubic}}
"""


def test_scene_draws_mesh_obstacles_and_marks_the_nearest_sphere(tmp_path, monkeypatch):
    """`trajc scene` drew a mesh obstacle as its name only (the task's unloaded MeshFile);
    the closest approach was a dot at the mean of the link's spheres, labelled with the
    spheres' bound only. Now: the mesh, the link's sphere nearest the obstacle, and the
    label names the link, the obstacle and the exact depth of the contact there."""
    from trajc import scene

    trimesh.creation.cylinder(radius=0.05, height=0.6).export(tmp_path / "post.stl")
    task = tmp_path / "sheet.yaml"
    task.write_text(SHEET_TASK.format(robot=ROOT / "robots" / "panda.urdf"))
    compiled = compiler.compile_task(task)
    report = compiled.report.collision
    assert report is not None and report.contacts  # the arm swings through the sheet
    drawn, labels, nearest = [], [], []
    draw, label, spheres_ = scene._draw_obstacle, scene._closest_label, scene.closest_spheres

    def draw_spy(ax, shape, frame, name):
        drawn.append(type(shape).__name__)
        draw(ax, shape, frame, name)

    def label_spy(worst, report):
        labels.append(label(worst, report))
        return labels[-1]

    def spheres_spy(body, centres, worst, shapes, frames):
        nearest.append((body, centres, worst, spheres_(body, centres, worst, shapes, frames)))
        return nearest[-1][-1]

    monkeypatch.setattr(scene, "_draw_obstacle", draw_spy)
    monkeypatch.setattr(scene, "_closest_label", label_spy)
    monkeypatch.setattr(scene, "closest_spheres", spheres_spy)
    shown = scene.plot_scene(compiled, tmp_path / "scene.png")
    assert drawn == ["Box", "Mesh"]
    worst = scene.closest(report)
    assert shown == worst.time
    contact = next(
        c
        for c in report.contacts
        if (c.time, c.link, c.other) == (worst.time, worst.link, worst.other)
    )
    assert labels == [
        f"closest: {worst.link}–sheet ≥ {worst.value * 1e3:.3g} mm (spheres), "
        f"exact {contact.clearance * 1e3:.3g} mm"
    ]
    body, centres, _, (i,) = nearest[0]
    s = body.spheres
    mine = np.nonzero(s.link == body.links.index(worst.link))[0]
    sheet = trimesh.creation.box(extents=(0.3, 0.002, 0.5))
    frame = collision.obstacle_poses(compiled.task.obstacles[0], compiled.plan.station, [0.0])[0]
    local = (centres[mine] - frame[:3, 3]) @ frame[:3, :3]
    gaps = -trimesh.proximity.signed_distance(sheet, local) - s.radii[mine]  # trimesh: inside > 0
    assert gaps[list(mine).index(i)] == pytest.approx(gaps.min(), abs=1e-9)


def test_info_collision_json_gives_the_spheres_in_the_sidecar_form(tmp_path):
    """`trajc info --collision --format json` printed no collision model at all (the flag
    was honoured in text only); it now carries the spheres as a `<stem>.spheres.yaml` would
    give them: written beside a copy of the URDF, they are the model trajc then uses."""
    result = CliRunner().invoke(
        app, ["info", str(ROOT / "robots" / "ur5e.urdf"), "--collision", "--format", "json"]
    )
    assert result.exit_code == 0, result.output
    document = json.loads(result.output)["collision"]
    body = collision.load_body(load_robot(ROOT / "robots" / "ur5e.urdf"))
    assert document["covering_error"] == dict(
        zip(body.links, spheres.covering_errors(body.spheres, body.geometry))
    )
    assert ["elbow_link", "wrist_3_link"] in document["self_pairs"]
    assert {"links": ["base_link", "shoulder_pan_link"], "why": "adjacent"} in document["left_out"]
    urdf = tmp_path / "ur5e.urdf"
    urdf.write_bytes((ROOT / "robots" / "ur5e.urdf").read_bytes())
    (tmp_path / "ur5e.spheres.yaml").write_text(yaml.safe_dump(document["spheres"]))
    given = collision.load_body(load_robot(urdf))
    assert given.spheres.links == body.spheres.links
    assert np.array_equal(given.spheres.centres, body.spheres.centres)
    assert np.array_equal(given.spheres.radii, body.spheres.radii)


@pytest.mark.parametrize(
    ("filename", "hint"),
    [
        ("package://arm_description/meshes/forearm.stl", "--package-path"),
        ("meshes/forearm.stl", "relative to the URDF's folder"),
    ],
)
def test_a_missing_mesh_hints_at_what_finds_it(tmp_path, filename, hint):
    """A package search path finds package:// meshes only: a missing plain path was told to
    pass --package-path as well."""
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(
        '<robot name="arm"><link name="base"/><link name="forearm"><collision><geometry>'
        f'<mesh filename="{filename}"/></geometry></collision></link>'
        '<joint name="j" type="revolute"><parent link="base"/><child link="forearm"/>'
        '<axis xyz="0 0 1"/><limit lower="-1" upper="1"/></joint></robot>'
    )
    with pytest.raises(RobotError, match=r"link 'forearm'.*forearm\.stl") as raised:
        geometry.link_geometry(urdf)
    assert hint in raised.value.hint
    assert ("--package-path" in raised.value.hint) == filename.startswith("package://")


def test_a_mesh_hull_stands_in_only_where_it_clears_what_the_decision_needs(tmp_path):
    """ExactDistance measures a mesh by its convex hull first: a hull that clears `enough`
    clears the mesh (it contains it), and below that every distance is the triangles'. An
    L-shaped link: a ball in its notch is inside the hull yet clear of the mesh."""
    boxes = [trimesh.creation.box((0.2, 0.05, 0.05)), trimesh.creation.box((0.05, 0.2, 0.05))]
    boxes[0].apply_translation((0.1, 0, 0))
    boxes[1].apply_translation((0, 0.1, 0))
    trimesh.util.concatenate(boxes).export(tmp_path / "ell.stl")
    (tmp_path / "ell.urdf").write_text(
        '<robot name="ell"><link name="base"/><link name="ell"><collision><geometry>'
        '<mesh filename="ell.stl"/></geometry></collision></link>'
        '<joint name="j" type="revolute"><parent link="base"/><child link="ell"/>'
        '<axis xyz="0 0 1"/><limit lower="-1" upper="1"/></joint></robot>'
    )
    robot = load_robot(tmp_path / "ell.urdf")
    body = collision.load_body(robot)
    link = body.links.index("ell")
    measure = exact.ExactDistance(body)
    assert exact._measured(body.geometry["ell"][0].shape)[1] is not None  # qhull: a hull
    for xyz, inside_hull in (((0.08, 0.08, 0.0), True), ((0.5, 0.4, 0.0), False)):
        ball = cell.Obstacle("ball", geometry.Sphere(0.01), np.eye(4), "base", False, Span("t"))
        frame = np.eye(4)
        frame[:3, 3] = xyz
        full = measure.to_obstacle(link, np.eye(4), ball, frame)
        for enough in (0.0, 0.02, 0.3, 1.0):
            found = measure.to_obstacle(link, np.eye(4), ball, frame, enough)
            if full < enough + exact.HULL_SLACK or inside_hull:
                assert found == full
            else:
                assert enough <= found <= full
        assert full > 0.02  # clear of the triangles, in the notch too


def test_a_package_uri_naming_no_package_is_found_below_the_search_folders(tmp_path):
    """`package:///example-robot-data/robots/...` (example-robot-data's Talos v2 URDFs)
    names no package: split as `package://PKG/rest`, the empty name matched the filesystem
    root and the mesh was looked for at `/example-robot-data/...` whatever --package-path
    said. As pinocchio reads it, the path is below a search folder, or a folder above the
    URDF."""
    share = tmp_path / "share"
    meshes = share / "robot-data" / "arm" / "meshes"
    meshes.mkdir(parents=True)
    trimesh.creation.box((0.1, 0.1, 0.3)).export(meshes / "forearm.stl")
    text = (
        '<robot name="arm"><link name="base"/><link name="forearm"><collision><geometry>'
        '<mesh filename="package:///robot-data/arm/meshes/forearm.stl"/></geometry>'
        '</collision></link><joint name="j" type="revolute"><parent link="base"/>'
        '<child link="forearm"/><axis xyz="0 0 1"/><limit lower="-1" upper="1"/></joint></robot>'
    )
    beside = share / "robot-data" / "arm" / "urdf" / "arm.urdf"  # below share: found above it
    beside.parent.mkdir()
    beside.write_text(text)
    elsewhere = tmp_path / "elsewhere" / "arm.urdf"  # found only through a search folder
    elsewhere.parent.mkdir()
    elsewhere.write_text(text)
    for urdf, paths in ((beside, ()), (elsewhere, (share,))):
        shapes = geometry.link_geometry(urdf, paths)
        assert isinstance(shapes["forearm"][0].shape, Mesh)
        assert len(shapes["forearm"][0].shape.faces) == 12
    with pytest.raises(RobotError, match=r"link 'forearm'.*forearm\.stl") as raised:
        geometry.link_geometry(elsewhere, (tmp_path,))
    assert "looked for /" not in raised.value.message


# a one-joint arm whose link is a mesh box 0.2 m on a side, centred 0.3 m out along x
BLOCK_ARM = """<robot name="block_arm"><link name="base"/>
<link name="block"><collision><origin xyz="0.3 0 0"/><geometry><mesh filename="block.stl"/>
</geometry></collision></link>
<joint name="j" type="revolute"><parent link="base"/><child link="block"/>
<axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="10"/></joint></robot>
"""


@pytest.mark.parametrize("obstacle", ["mesh: crate.stl", "box: {size: [0.2, 0.2, 0.2]}"])
def test_a_mesh_in_contact_is_measured_by_its_depth_even_held_still(tmp_path, obstacle):
    """coal's distance to a mesh (a BVH of triangles) stops at about 0 once the triangles
    meet another shape: two of the PR2's forearms held 82 mm into each other were cleared
    ('result: ok', exit 0), swept inflation being 0 where nothing moves; moving, each
    contact's depth was that inflation (0.2 mm). A mesh in contact is measured by its
    convex hull's depth: here the block is 50 mm into the crate, held still."""
    trimesh.creation.box((0.2, 0.2, 0.2)).export(tmp_path / "block.stl")
    trimesh.creation.box((0.2, 0.2, 0.2)).export(tmp_path / "crate.stl")
    (tmp_path / "block_arm.urdf").write_text(BLOCK_ARM)
    task = f"""robot: block_arm.urdf
controller: {{rate: 100}}
obstacles:
  - {{name: crate, {obstacle}, pose: {{xyz: [0.45, 0, 0], rpy: [0, 0, 0]}}, frame: base}}
collision: {{margin: 0, self: off}}
start: {{joints: [0]}}
waypoints:
  - {{name: hold, joints: [0], duration: 1, scheme: quintic}}
"""
    (tmp_path / "t.yaml").write_text(task)
    report = compiler.compile_task(tmp_path / "t.yaml").report
    contacts = report.collision.contacts
    assert not report.ok and len(contacts) == 1, report.collision
    assert contacts[0].link == "block" and contacts[0].other == "crate"
    assert contacts[0].clearance == pytest.approx(-0.05, abs=1e-6)


@pytest.mark.parametrize(
    ("obstacle", "xyz", "depth"),
    [
        ("sphere: {radius: 0.02}", "[0.3, 0, 0]", 0.12),  # inside the block's solid
        ("mesh: pin.stl", "[0.32, 0, 0]", 0.09),  # a mesh, 90 mm from the nearest face
        ("sphere: {radius: 0.02}", "[0.45, 0, 0]", None),  # outside it, clear
    ],
)
def test_a_shape_enclosed_by_a_mesh_link_is_a_contact(tmp_path, obstacle, xyz, depth):
    """A shape inside a link's closed mesh meets none of its triangles, and coal's distance
    to them cleared it ('result: ok' with a ball inside the link, the sphere model's gap
    -0.12 m 'cleared on the exact geometry'). It is a contact, as deep as the hulls are."""
    trimesh.creation.box((0.2, 0.2, 0.2)).export(tmp_path / "block.stl")
    trimesh.creation.box((0.02, 0.02, 0.02)).export(tmp_path / "pin.stl")
    (tmp_path / "block_arm.urdf").write_text(BLOCK_ARM)
    (tmp_path / "t.yaml").write_text(
        f"""robot: block_arm.urdf
controller: {{rate: 100}}
obstacles:
  - {{name: bead, {obstacle}, pose: {{xyz: {xyz}, rpy: [0, 0, 0]}}, frame: base}}
collision: {{margin: 0, self: off}}
start: {{joints: [0]}}
waypoints:
  - {{name: hold, joints: [0], duration: 1, scheme: quintic}}
"""
    )
    report = compiler.compile_task(tmp_path / "t.yaml").report
    contacts = report.collision.contacts
    if depth is None:
        assert report.ok and not contacts
        return
    assert not report.ok and len(contacts) == 1, report.collision
    assert contacts[0].clearance == pytest.approx(-depth, abs=1e-6)
