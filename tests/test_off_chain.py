"""Joints off the chain held at the task's values (`off_chain:`): a gripper's fingers are
placed there for the collision check and their masses carried there; without a value their
links are left out, and the report says which joint to give."""

from __future__ import annotations

import numpy as np
import pytest

from trajc import cell, collision, dynamics, link_pairs, rotations
from trajc.compiler import compile_text
from trajc.errors import TaskError
from trajc.joint_values import off_chain_values
from trajc.robot import load_robot

# a one-joint arm whose hand carries two fingers on prismatic joints off the chain, the second
# a mimic of the first (as Franka's and most parallel grippers' URDFs have them)
ARM = """<robot name="gripper_arm">
  <link name="base"/>
  <link name="hand">
    <inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision><geometry><sphere radius="0.03"/></geometry></collision>
  </link>
  <link name="left">
    <inertial><mass value="2"/><inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision><geometry><box size="0.02 0.02 0.02"/></geometry></collision>
  </link>
  <link name="right">
    <inertial><mass value="2"/><inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision><geometry><box size="0.02 0.02 0.02"/></geometry></collision>
  </link>
  <joint name="swing" type="revolute">
    <parent link="base"/><child link="hand"/><origin xyz="0 0 0.5"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1" effort="100"/>
  </joint>
  <joint name="finger" type="prismatic">
    <parent link="hand"/><child link="left"/><origin xyz="0.3 0 0"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0.05" velocity="0.1" effort="20"/>
  </joint>
  <joint name="finger_mimic" type="prismatic">
    <parent link="hand"/><child link="right"/><origin xyz="0.3 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.05" velocity="0.1" effort="20"/><mimic joint="finger"/>
  </joint>
</robot>
"""

# the left finger open (y 0.04 … 0.06 m) reaches 5 mm into the block (y 0.055 … 0.075); closed
# (−0.01 … 0.01) it is 45 mm clear, and the hand's own sphere farther
TASK = """robot: arm.urdf
tool: {{link: hand}}
start: {{joints: [0]}}
obstacles:
  - name: block
    box: {{size: [0.04, 0.02, 0.04]}}
    pose: {{xyz: [0.3, 0.065, 0.5], rpy: [0, 0, 0]}}
collision: {{margin: 0, self: off}}
controller: {{rate: 100}}
waypoints:
  - {{name: a, joints: [0.001], duration: 1}}
{extra}"""


@pytest.fixture
def arm(tmp_path):
    (tmp_path / "arm.urdf").write_text(ARM)
    return tmp_path


def _compile(folder, extra: str = ""):
    return compile_text(TASK.format(extra=extra), folder, "t.yaml")


def test_a_held_finger_is_checked_where_it_is_held(arm):
    open_ = _compile(arm, "off_chain: {finger: 50mm}\n").report.collision
    assert {c.link for c in open_.contacts} == {"left"}  # the mimic finger moves away
    assert all(c.other == "block" for c in open_.contacts)
    # 5 mm deep, less the swept inflation of the swing between set-points (a fraction of a mm)
    assert min(c.clearance for c in open_.contacts) == pytest.approx(-0.005, abs=5e-4)
    assert open_.notes == ()
    closed = _compile(arm, "off_chain: {finger: 0}\n").report.collision
    assert closed.contacts == ()
    least = min(c.value for c in closed.clearances if c.other == "block")
    assert 0.03 < least <= 0.045  # the closed finger: 45 mm from the block (its spheres: less)


def test_an_unheld_finger_is_left_out_and_the_report_says_what_to_give(arm):
    report = _compile(arm).report.collision
    assert report.contacts == ()
    (note,) = report.notes
    assert "not checked: left, right" in note
    # the mimic joint is named by the joint it follows
    assert "(behind finger)" in note and "'off_chain: {finger: …}'" in note


def test_the_held_values_place_the_links_of_the_body(arm):
    robot = load_robot(arm / "arm.urdf", tool="hand")
    held = {"finger": 0.04, "finger_mimic": 0.04}
    body = collision.load_body(robot, held=held)
    assert body.links == ("hand", "left", "right") and body.left_out == ()
    left, right = body.offset[1], body.offset[2]
    assert left[:3, 3] == pytest.approx([0.3, 0.04, 0.0])
    assert right[:3, 3] == pytest.approx([0.3, -0.04, 0.0])
    assert set(body.frame) == {1}  # all three in the hand's frame: one rigid body
    bare = collision.load_body(robot)
    assert bare.links == ("hand",) and bare.left_out == ("left", "right")
    assert bare.left_out_behind == ("finger",)


def test_the_fingers_masses_are_carried_where_they_are_held(arm):
    """Two 2 kg fingers 0.3 m out: gravity loads no revolute joint about z, so the check is
    the swing joint's torque of accelerating them: (Σ m r²) q̈, r² = 0.3² + y²."""
    robot = load_robot(arm / "arm.urdf", tool="hand")
    q, qd, qdd = np.zeros((1, 1)), np.zeros((1, 1)), np.ones((1, 1))
    at_zero = dynamics.rnea(dynamics.model(robot), q, qd, qdd)[0, 0]
    held = dynamics.model(robot, held={"finger": 0.05, "finger_mimic": 0.05})
    opened = dynamics.rnea(held, q, qd, qdd)[0, 0]
    assert opened - at_zero == pytest.approx(2 * 2 * 0.05**2, rel=1e-9)


@pytest.mark.parametrize(
    "value, message",
    [
        ("{fingr: 0.01}", r"t.yaml:\d+:\d+: .*unknown joint 'fingr'.*joints off the chain: finger"),
        ("{swing: 0.1}", r"joint 'swing' is on the chain"),
        ("{finger_mimic: 0.01}", r"joint 'finger_mimic' follows 'finger'.*give 'finger'"),
        ("{finger: 0.2}", r"finger = 0.2 is outside its limits \[0, 0.05\]"),
        ("{finger: 10deg}", r"is prismatic; an angle does not fit it; give a length"),
        ("[0.01]", r"off_chain: expected a map by name, got a list"),
    ],
)
def test_bad_off_chain_values_point_at_the_task(arm, value, message):
    with pytest.raises(TaskError) as raised:
        _compile(arm, f"off_chain: {value}\n")
    assert raised.value.span.line == 12
    assert __import__("re").search(message, str(raised.value)), str(raised.value)


def test_no_map_holds_nothing(arm):
    robot = load_robot(arm / "arm.urdf", tool="hand")
    assert off_chain_values(None, robot) == {}


def test_info_names_the_joint_that_places_the_left_out_links(arm):
    import json

    from typer.testing import CliRunner

    from trajc.cli import app

    urdf = str(arm / "arm.urdf")
    text = CliRunner().invoke(app, ["info", urdf, "--tool", "hand", "--collision"])
    assert text.exit_code == 0, text.output
    assert "not on the chain (not checked): left, right (behind finger: a task's 'off_chain:'" in (
        text.output
    )
    doc = CliRunner().invoke(
        app, ["info", urdf, "--tool", "hand", "--collision", "--format", "json"]
    )
    collision_part = json.loads(doc.output)["collision"]
    assert collision_part["not_on_chain"] == ["left", "right"]
    assert collision_part["not_on_chain_behind"] == ["finger"]


# a robot whose arm is mounted on a torso: the pedestal lifts the torso (prismatic), the
# torso carries the arm's mount (fixed) and a head (revolute); the arm's task takes the mount
# as its base, so pedestal, torso and head all lie above it
TORSO = """<robot name="torso_arm">
  <link name="pedestal"><collision><origin xyz="0 0 0.2"/><geometry><box size="0.4 0.4 0.4"/>
    </geometry></collision></link>
  <link name="torso"><collision><origin xyz="0 0 0.1"/><geometry><box size="0.2 0.2 0.2"/>
    </geometry></collision></link>
  <link name="head"><collision><geometry><sphere radius="0.05"/></geometry></collision></link>
  <link name="mount"/>
  <link name="arm"><inertial><mass value="1"/><origin xyz="0.2 0 0"/>
    <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.3 0 0"/><geometry><box size="0.2 0.04 0.04"/></geometry>
    </collision></link>
  <joint name="lift" type="prismatic"><parent link="pedestal"/><child link="torso"/>
    <origin xyz="0 0 0.4"/><axis xyz="0 0 1"/><limit lower="0" upper="0.3" velocity="0.1"
    effort="100"/></joint>
  <joint name="head_pan" type="revolute"><parent link="torso"/><child link="head"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1"
    effort="10"/></joint>
  <joint name="mount_joint" type="fixed"><parent link="torso"/><child link="mount"/>
    <origin xyz="0.15 0 0.1" rpy="0 0 0.5"/></joint>
  <joint name="shoulder" type="revolute"><parent link="mount"/><child link="arm"/>
    <axis xyz="0 0 1"/><limit lower="-3.1" upper="3.1" velocity="1" effort="50"/></joint>
</robot>
"""


def _torso_body(folder, held=None):
    (folder / "torso.urdf").write_text(TORSO)
    robot = load_robot(folder / "torso.urdf", base="mount", tool="arm")
    return robot, collision.load_body(robot, held=held)


def test_links_above_the_base_are_placed_in_the_base_frame(tmp_path):
    """The arm's mount as the base: the torso (fixed above it) is placed, the pedestal and
    the head only where their joints are held; each pose is the URDF's tree read upwards."""
    _, bare = _torso_body(tmp_path)
    assert bare.links == ("torso", "arm") and bare.left_out == ("pedestal", "head")
    assert bare.left_out_behind == ("lift", "head_pan")  # URDF order
    torso = bare.offset[0]
    mount_in_torso = np.eye(4)
    mount_in_torso[:3, :3] = rotations.rpy_matrix(np.array([0.0, 0.0, 0.5]))
    mount_in_torso[:3, 3] = [0.15, 0, 0.1]
    assert bare.frame[0] == 0 and torso == pytest.approx(rotations.inverse(mount_in_torso))
    _, held = _torso_body(tmp_path, {"lift": 0.1, "head_pan": 0.3})
    assert held.links == ("pedestal", "torso", "head", "arm") and held.left_out == ()
    pedestal = held.offset[0]
    lift = np.eye(4)
    lift[2, 3] = 0.4 + 0.1
    assert pedestal == pytest.approx(torso @ rotations.inverse(lift))
    head = np.eye(4)
    head[:3, :3] = rotations.rpy_matrix(np.array([0.0, 0.0, 0.3]))
    head[2, 3] = 0.3
    assert held.offset[2] == pytest.approx(torso @ head)
    assert list(held.frame) == [0, 0, 0, 1]  # all but the arm in the base's frame


def test_the_arm_swinging_into_its_own_torso_is_a_contact(tmp_path):
    """Links above the base had been left out of the model: an arm swung round into the
    torso it is mounted on (pointing back at 0.5 + 2.64 rad ≈ π) passed the check."""
    robot, body = _torso_body(tmp_path)
    pairs = link_pairs.self_pairs(robot, body, cell.CollisionSettings())
    index = {link: k for k, link in enumerate(body.links)}
    assert (index["torso"], index["arm"]) in pairs.checked
    text = (
        "robot: torso.urdf\nbase: mount\ntool: {link: arm}\nstart: {joints: [0]}\n"
        "collision: {margin: 0, self: on}\ncontroller: {rate: 100}\n"
        "waypoints:\n  - {name: round, joints: [2.64], duration: 2}\n"
    )
    report = compile_text(text, tmp_path, "t.yaml").report.collision
    assert {(c.link, c.other) for c in report.contacts} == {("torso", "arm")}
    (note,) = report.notes
    assert "not checked: pedestal, head (behind lift, head_pan)" in note
    held = text + "off_chain: {lift: 0.1, head_pan: 0}\n"
    assert compile_text(held, tmp_path, "t.yaml").report.collision.notes == ()


def test_a_task_s_off_chain_values_reach_the_dynamics(arm):
    """Through the compile, not a hand-made map: the fingers' masses are carried where the
    task holds them (2 × 2 kg at y = ±0.05 m: (Σ m y²) more on the swing's inertia)."""
    q, qd, qdd = np.zeros((1, 1)), np.zeros((1, 1)), np.ones((1, 1))
    torque = {}
    for opening in ("0", "50mm"):
        compiled = _compile(arm, f"off_chain: {{finger: {opening}}}\n")
        torque[opening] = dynamics.rnea(compiled.model, q, qd, qdd)[0, 0]
    assert torque["50mm"] - torque["0"] == pytest.approx(2 * 2 * 0.05**2, rel=1e-9)


MIMIC = ARM.replace(
    '<limit lower="0" upper="0.05" velocity="0.1" effort="20"/><mimic joint="finger"/>',
    '<limit lower="-0.05" upper="0.05" velocity="0.1" effort="20"/>'
    '<mimic joint="finger" multiplier="-0.5" offset="0.01"/>',
)


def test_a_mimic_follows_its_leader_by_its_multiplier_and_offset(tmp_path):
    (tmp_path / "arm.urdf").write_text(MIMIC)
    compiled = _compile(tmp_path, "off_chain: {finger: 40mm}\n")
    held = off_chain_values(compiled.task.off_chain, compiled.robot)
    assert held == {"finger": 0.04, "finger_mimic": pytest.approx(-0.5 * 0.04 + 0.01)}
    body = collision.load_body(compiled.robot, held=held)
    right = body.offset[body.links.index("right")]
    assert right[:3, 3] == pytest.approx([0.3, 0.01, 0.0])  # axis −y times the value −0.01 m


# a passive link that mimics a chain joint, and a floating body: neither can be held
ODD = ARM.replace(
    "</robot>",
    """  <link name="linkage"><collision><geometry><sphere radius="0.01"/></geometry></collision>
  </link>
  <joint name="passive" type="revolute"><parent link="hand"/><child link="linkage"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/>
    <mimic joint="swing"/></joint>
  <link name="loose"><collision><geometry><sphere radius="0.01"/></geometry></collision></link>
  <joint name="drift" type="floating"><parent link="base"/><child link="loose"/></joint>
</robot>""",
)


def test_joints_that_cannot_be_held_are_neither_offered_nor_taken(tmp_path):
    """A mimic of a chain joint moves with the arm and a floating joint has no one value:
    the note had named the chain joint (which off_chain: then refused) and a floating
    joint's value was taken and ignored (its link placed at the joint's origin)."""
    (tmp_path / "arm.urdf").write_text(ODD)
    report = _compile(tmp_path).report.collision
    (note,) = report.notes
    assert "not checked: left, right, linkage, loose (behind finger);" in note
    with pytest.raises(TaskError, match=r"joint 'drift' is floating: only revolute") as raised:
        _compile(tmp_path, "off_chain: {drift: 17}\n")
    assert raised.value.hint == "joints off the chain: finger"


# the arm with a wrist camera on a continuous joint and a flap on a revolute one, off the chain
TURRET = ARM.replace(
    "</robot>",
    """  <link name="camera"/><link name="flap"/>
  <joint name="camera_roll" type="continuous">
    <parent link="hand"/><child link="camera"/><axis xyz="1 0 0"/>
  </joint>
  <joint name="flap_hinge" type="revolute">
    <parent link="hand"/><child link="flap"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" velocity="1" effort="1"/>
  </joint>
</robot>""",
)


@pytest.mark.parametrize(
    "value, message",
    [
        ("{camera_roll: 90}", r"off_chain: joint 'camera_roll': 90 rad is more than a turn"),
        ("{flap_hinge: 90}", r"off_chain: joint 'flap_hinge': 90 rad is outside its range"),
    ],
)
def test_a_plain_off_chain_angle_that_reads_as_degrees_is_a_slip(tmp_path, value, message):
    """A way-point's plain 90 on a continuous joint is the slip 'did you mean 90deg?'; the
    same value held off the chain was taken as 90 rad, the camera placed 90 rad round (and
    a revolute joint's told only that 90 is outside its limits)."""
    (tmp_path / "arm.urdf").write_text(TURRET)
    with pytest.raises(TaskError) as raised:
        _compile(tmp_path, f"off_chain: {value}\n")
    assert raised.value.span.line == 12
    assert __import__("re").search(message, str(raised.value)), str(raised.value)
    assert raised.value.hint == "did you mean 90deg?"
    # a unit written out is taken as meant
    robot = load_robot(tmp_path / "arm.urdf", tool="hand")
    held = off_chain_values(
        _compile(tmp_path, "off_chain: {camera_roll: 7rad, flap_hinge: 90deg}\n").task.off_chain,
        robot,
    )
    assert held == {"camera_roll": 7.0, "flap_hinge": pytest.approx(np.pi / 2)}


def test_a_plain_angle_within_a_turn_outside_the_range_is_not_read_as_degrees(tmp_path):
    """-3 on a hinge of [-2, 2] rad is a value in radians on the wrong side (a mirrored
    arm's sign: example-robot-data's TIAGo Pro left arm at -1.5 on [-0.52, 4.71]); it had
    been answered "did you mean -3deg?", which compiles a pose no one meant. Held off the
    chain it is outside its limits; a way-point's is the limit check's."""
    (tmp_path / "arm.urdf").write_text(TURRET)
    with pytest.raises(TaskError) as raised:
        _compile(tmp_path, "off_chain: {flap_hinge: -3}\n")
    assert "flap_hinge = -3 is outside its limits [-2, 2]" in str(raised.value)
    assert "deg" not in str(raised.value) + (raised.value.hint or "")
    with pytest.raises(TaskError, match="did you mean 100deg"):  # beyond a turn: a slip
        _compile(tmp_path, "off_chain: {flap_hinge: 100}\n")


def test_a_value_that_places_nothing_is_refused_at_its_line(tmp_path):
    """A wheel hanging from the pedestal, below the lift: with the arm's mount as the base
    and the lift not held, the wheel's value placed no link and was taken and ignored
    (example-robot-data's TIAGo); now it is bad input naming the joint to give too."""
    wheel = (
        '<link name="wheel"><collision><geometry><sphere radius="0.05"/></geometry>'
        '</collision></link><joint name="wheel_joint" type="continuous"><parent link='
        '"pedestal"/><child link="wheel"/><origin xyz="0.2 0 0.05"/><axis xyz="0 1 0"/>'
        '<limit velocity="1" effort="10"/></joint></robot>'
    )
    (tmp_path / "torso.urdf").write_text(TORSO.replace("</robot>", wheel))
    text = (
        "robot: torso.urdf\nbase: mount\ntool: {link: arm}\nstart: {joints: [0]}\n"
        "collision: {margin: 0, self: on}\ncontroller: {rate: 100}\n"
        "waypoints:\n  - {name: turn, joints: [0.5], duration: 2}\n"
    )
    with pytest.raises(TaskError) as error:
        compile_text(text + "off_chain: {wheel_joint: 0.2}\n", tmp_path, "t.yaml")
    assert error.value.span.line == 9
    assert "'wheel_joint' places nothing: its links hang behind 'lift'" in str(error.value)
    assert "give 'lift' a value too" in str(error.value)
    held = compile_text(text + "off_chain: {lift: 0.1, wheel_joint: 0.2}\n", tmp_path, "t.yaml")
    (note,) = held.report.collision.notes  # the head alone is left out now
    assert "not checked: head (behind head_pan)" in note
