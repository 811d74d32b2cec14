"""The robot model: bundled URDFs against published poses and yourdfpy; chain selection."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yourdfpy
from conftest import DATA, ROBOTS

from trajc.errors import RobotError
from trajc.robot import load, load_robot, select_chain

BUNDLED = ["planar2r", "ur5e", "panda"]


def test_ur5e_flange_at_zero_matches_published_dh():
    # UR5e DH: flange at (a2 + a3, −(d4 + d6), d1 − d5) in the DH base frame, q = 0
    pose = load_robot(ROBOTS / "ur5e.urdf").fk(np.zeros(6))
    assert pose[:3, 3] == pytest.approx(
        [-0.425 - 0.3922, -(0.1333 + 0.0996), 0.1625 - 0.0997], abs=1e-12
    )


def test_panda_flange_at_zero_matches_franka_table():
    # Franka's table at q = 0: flange at (a7, 0, d1 + d3 + d5 − d_F), z axis pointing down
    pose = load_robot(ROBOTS / "panda.urdf").fk(np.zeros(7))
    assert pose[:3, 3] == pytest.approx([0.088, 0, 0.333 + 0.316 + 0.384 - 0.107], abs=1e-12)
    assert pose[:3, 2] == pytest.approx([0, 0, -1], abs=1e-12)


def test_planar_arm_closed_form():
    arm = load_robot(ROBOTS / "planar2r.urdf")
    q1, q2 = math.radians(30), math.radians(45)
    tip = arm.fk(np.array([q1, q2]))[:3, 3]
    expected = [
        0.5 * math.cos(q1) + 0.4 * math.cos(q1 + q2),
        0.5 * math.sin(q1) + 0.4 * math.sin(q1 + q2),
        0,
    ]
    assert tip == pytest.approx(expected, abs=1e-15)


@pytest.mark.parametrize("name", BUNDLED)
def test_fk_agrees_with_yourdfpy(name):
    robot = load_robot(ROBOTS / f"{name}.urdf")
    oracle = yourdfpy.URDF.load(str(ROBOTS / f"{name}.urdf"), load_meshes=False)
    rng = np.random.default_rng(7)
    q = rng.uniform(robot.limit_array("lower"), robot.limit_array("upper"), (20, robot.n_joints))
    ours = robot.fk(q)
    for k in range(len(q)):
        oracle.update_cfg(dict(zip(robot.actuated, q[k])))
        assert np.abs(oracle.get_transform(robot.tool, robot.base) - ours[k]).max() < 1e-12


@pytest.mark.parametrize("name", BUNDLED)
def test_limits_agree_with_yourdfpy(name):
    robot = load_robot(ROBOTS / f"{name}.urdf")
    oracle = yourdfpy.URDF.load(str(ROBOTS / f"{name}.urdf"), load_meshes=False)
    for joint in robot.actuated:
        lim = oracle.joint_map[joint].limit
        ours = robot.joint(joint).limits
        assert (ours.lower, ours.upper, ours.velocity, ours.effort) == (
            lim.lower,
            lim.upper,
            lim.velocity,
            lim.effort,
        )


@pytest.mark.parametrize("name", BUNDLED)
def test_inertials_are_physically_valid(name):
    urdf = load(ROBOTS / f"{name}.urdf")
    moving = {j.child for j in urdf.joints.values() if j.kind != "fixed"}
    assert moving
    for link in moving:
        inertial = urdf.inertials[link]
        assert inertial is not None and inertial.mass > 0, link
        eig = np.linalg.eigvalsh(inertial.inertia)
        assert eig.min() > 0, link
        a, b, c = eig
        assert a + b >= c and b + c >= a and a + c >= b, link  # triangle inequality


@pytest.mark.parametrize("name", BUNDLED)
def test_committed_urdfs_match_the_generator(name):
    import importlib.util
    import sys

    spec = importlib.util.spec_from_file_location("trajc_robots_generate", ROBOTS / "generate.py")
    gen = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = gen  # dataclasses look their module up
    spec.loader.exec_module(gen)
    assert (ROBOTS / f"{name}.urdf").read_text() == gen.GENERATORS[f"{name}.urdf"]()


def test_mimic_continuous_prismatic_and_missing_meshes():
    robot = load_robot(DATA / "gripper.urdf")
    assert robot.base == "world" and robot.tool == "tcp"
    assert robot.actuated == ("lift", "spin", "finger_a_joint")  # the mimic is not independent
    assert robot.joint("spin").limits.lower == -math.inf
    pose = robot.fk(np.array([0.3, math.pi / 2, 0.01]))
    # finger_b follows 2·0.01 + 0.001 along the wrist's y, which spin turned onto −x
    expected = [0.2 - (0.01 + 0.01 + 0.021), 0, 0.1 + 0.3 + 0.05]
    assert pose[:3, 3] == pytest.approx(expected, abs=1e-15)
    oracle = yourdfpy.URDF.load(str(DATA / "gripper.urdf"), load_meshes=False)
    oracle.update_cfg({"lift": 0.3, "spin": math.pi / 2, "finger_a_joint": 0.01})
    assert np.abs(oracle.get_transform("tcp", "world") - pose).max() < 1e-12


def test_ambiguous_tool_lists_candidates():
    with pytest.raises(RobotError, match="ambiguous: left, right"):
        load_robot(DATA / "two_tips.urdf")
    assert load_robot(DATA / "two_tips.urdf", tool="left").actuated == ("j1", "jl")


def test_tool_not_below_base():
    urdf = load(DATA / "two_tips.urdf")
    with pytest.raises(RobotError, match="not below base"):
        select_chain(urdf, base="left", tool="right")


@pytest.mark.parametrize(
    "body, match",
    [
        (
            '<joint name="j" type="hinge"><parent link="a"/><child link="b"/></joint>',
            "unknown type 'hinge'",
        ),
        (
            '<joint name="j" type="revolute"><parent link="a"/><child link="b"/></joint>',
            "needs a <limit>",
        ),
        (
            (
                '<joint name="j" type="revolute"><parent link="a"/><child link="c"/>'
                '<limit lower="0" upper="1" velocity="1" effort="1"/></joint>'
            ),
            "unknown link 'c'",
        ),
        (
            '<joint name="j" type="fixed"><parent link="a"/><child link="b"/>'
            '<origin xyz="1 2"/></joint>',
            "<origin xyz>: expected 3 finite numbers",
        ),
    ],
)
def test_bad_urdf_names_the_element(tmp_path: Path, body, match):
    path = tmp_path / "bad.urdf"
    path.write_text(f'<robot name="r"><link name="a"/><link name="b"/>{body}</robot>')
    with pytest.raises(RobotError, match=match) as exc:
        load(path)
    assert str(exc.value).startswith(f"{path}: error: ")


def test_invalid_xml_has_line_and_column(tmp_path: Path):
    path = tmp_path / "bad.urdf"
    path.write_text('<robot name="r">\n  <link name="a">\n</robot>\n')
    with pytest.raises(RobotError, match=r"bad\.urdf:3:\d+: error: invalid XML"):
        load(path)
