"""Write the bundled URDFs from their published parameter tables (run: python robots/generate.py).

Every number below is cited in robots/README.md. The URDFs are generated, not hand-edited, so
that the DH tables stay the single source; tests/test_robots.py checks that the committed
files match this script's output.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
PI = math.pi


@dataclass(frozen=True)
class Link:
    """mass kg; com m and inertia kg·m² (ixx, ixy, ixz, iyy, iyz, izz) about the COM, both in
    the frame the source table uses (see `frame_to_link` for how that maps to the link)."""

    mass: float
    com: tuple[float, float, float]
    inertia: tuple[float, float, float, float, float, float]


@dataclass(frozen=True)
class Actuator:
    lower: float
    upper: float
    velocity: float
    effort: float


def fmt(x: float) -> str:
    return repr(float(round(x, 15)) + 0.0)


def vec(v) -> str:
    return " ".join(fmt(x) for x in v)


def cylinder(mass: float, radius: float, length: float, axis: int) -> tuple[float, ...]:
    """Solid cylinder about its COM, axis 0/1/2 = x/y/z: (ixx, ixy, ixz, iyy, iyz, izz)."""
    along, across = mass * radius**2 / 2, mass * (3 * radius**2 + length**2) / 12
    d = [across] * 3
    d[axis] = along
    return (d[0], 0.0, 0.0, d[1], 0.0, d[2])


def inertial_xml(link: Link, xyz, rpy) -> str:
    i = link.inertia
    return (
        f'    <inertial>\n      <origin xyz="{vec(xyz)}" rpy="{vec(rpy)}"/>\n'
        f'      <mass value="{fmt(link.mass)}"/>\n'
        f'      <inertia ixx="{fmt(i[0])}" ixy="{fmt(i[1])}" ixz="{fmt(i[2])}" '
        f'iyy="{fmt(i[3])}" iyz="{fmt(i[4])}" izz="{fmt(i[5])}"/>\n    </inertial>\n'
    )


#: rpy that turns a URDF cylinder (axis z) onto a link axis
AXIS_RPY = {"x": (0.0, PI / 2, 0.0), "y": (PI / 2, 0.0, 0.0), "z": (0.0, 0.0, 0.0)}


@dataclass(frozen=True)
class Shape:
    """A collision primitive: kind "cylinder" (dims radius, length; along `axis`) or "sphere"
    (dims radius), centred at xyz [m] in the frame its table uses."""

    kind: str
    dims: tuple[float, ...]
    xyz: tuple[float, float, float]
    axis: str = "z"


def capsule(radius: float, length: float, xyz, axis: str = "z") -> tuple[Shape, ...]:
    """franka_description's `collision_capsule`: a cylinder of `length` between the centres of
    two spheres of the same radius, along `axis`."""
    k = "xyz".index(axis)
    ends = [list(xyz), list(xyz)]
    ends[0][k] += length / 2
    ends[1][k] -= length / 2
    return (
        Shape("cylinder", (radius, length), tuple(xyz), axis),
        Shape("sphere", (radius,), tuple(ends[0])),
        Shape("sphere", (radius,), tuple(ends[1])),
    )


def matrix_rpy(r: np.ndarray) -> tuple[float, float, float]:
    """URDF rpy (R = Rz(y)·Ry(p)·Rx(r)) of a rotation matrix (away from pitch ±π/2)."""
    pitch = math.asin(max(-1.0, min(1.0, -r[2, 0])))
    if abs(abs(pitch) - PI / 2) < 1e-12:  # gimbal lock: all of the turn in roll
        return (math.atan2(-r[1, 2], r[1, 1]), pitch, 0.0)
    return (math.atan2(r[2, 1], r[2, 2]), pitch, math.atan2(r[1, 0], r[0, 0]))


def rpy_rotation(rpy) -> np.ndarray:
    r, p, y = rpy
    rx = np.array([[1, 0, 0], [0, math.cos(r), -math.sin(r)], [0, math.sin(r), math.cos(r)]])
    ry = np.array([[math.cos(p), 0, math.sin(p)], [0, 1, 0], [-math.sin(p), 0, math.cos(p)]])
    rz = np.array([[math.cos(y), -math.sin(y), 0], [math.sin(y), math.cos(y), 0], [0, 0, 1]])
    return rz @ ry @ rx


def collision_xml(shapes, frame: np.ndarray | None = None) -> str:
    """<collision> elements of shapes given in `frame` (4, 4; default the link frame)."""
    frame = np.eye(4) if frame is None else frame
    out = ""
    for s in shapes:
        xyz = frame[:3, :3] @ np.array(s.xyz, dtype=float) + frame[:3, 3]
        rpy = (0.0, 0.0, 0.0)
        if s.kind == "cylinder":
            rpy = matrix_rpy(frame[:3, :3] @ rpy_rotation(AXIS_RPY[s.axis]))
        geometry = (
            f'<cylinder radius="{fmt(s.dims[0])}" length="{fmt(s.dims[1])}"/>'
            if s.kind == "cylinder"
            else f'<sphere radius="{fmt(s.dims[0])}"/>'
        )
        out += (
            f'    <collision>\n      <origin xyz="{vec(xyz)}" rpy="{vec(rpy)}"/>\n'
            f"      <geometry>{geometry}</geometry>\n    </collision>\n"
        )
    return out


def joint_xml(name, parent, child, xyz, rpy, kind="revolute", act: Actuator | None = None) -> str:
    out = (
        f'  <joint name="{name}" type="{kind}">\n    <parent link="{parent}"/>\n'
        f'    <child link="{child}"/>\n    <origin xyz="{vec(xyz)}" rpy="{vec(rpy)}"/>\n'
    )
    if kind != "fixed":
        out += '    <axis xyz="0 0 1"/>\n'
        out += (
            f'    <limit lower="{fmt(act.lower)}" upper="{fmt(act.upper)}" '
            f'velocity="{fmt(act.velocity)}" effort="{fmt(act.effort)}"/>\n'
        )
    return out + "  </joint>\n"


def urdf(name: str, body: str, source: str) -> str:
    return (
        f'<?xml version="1.0"?>\n<!-- Generated by robots/generate.py from {source}. '
        f"Do not edit; see robots/README.md. -->\n"
        f'<robot name="{name}">\n{body}</robot>\n'
    )


# --- 2R planar arm ------------------------------------------------------------------------
# Textbook two-link planar arm (Craig §3, Fig. 3.6 geometry) in the x–y plane, joints about z.
PLANAR_LENGTHS = (0.5, 0.4)
PLANAR_MASSES = (2.0, 1.2)
PLANAR_RADIUS = 0.03
PLANAR_ACT = Actuator(-PI, PI, PI, 30.0)


def planar2r() -> str:
    body = '  <link name="base"/>\n'
    for k, (length, mass) in enumerate(zip(PLANAR_LENGTHS, PLANAR_MASSES), start=1):
        rod = Link(mass, (length / 2, 0, 0), cylinder(mass, PLANAR_RADIUS, length, axis=0))
        body += f'  <link name="link{k}">\n{inertial_xml(rod, rod.com, (0, 0, 0))}  </link>\n'
    body += '  <link name="tip"/>\n'
    body += joint_xml("joint1", "base", "link1", (0, 0, 0), (0, 0, 0), act=PLANAR_ACT)
    body += joint_xml(
        "joint2", "link1", "link2", (PLANAR_LENGTHS[0], 0, 0), (0, 0, 0), act=PLANAR_ACT
    )
    body += joint_xml("tip_joint", "link2", "tip", (PLANAR_LENGTHS[1], 0, 0), (0, 0, 0), "fixed")
    return urdf("planar2r", body, "the textbook 2R planar arm")


# --- UR5e ------------------------------------------------------------------------------------
# Universal Robots, "DH parameters for calculations of kinematics and dynamics" (UR5e rows).
UR5E_DH = {  # standard DH: a [m], d [m], alpha [rad]
    "a": (0.0, -0.425, -0.3922, 0.0, 0.0, 0.0),
    "d": (0.1625, 0.0, 0.0, 0.1333, 0.0997, 0.0996),
    "alpha": (PI / 2, 0.0, 0.0, PI / 2, -PI / 2, 0.0),
}
UR5E_MASS = (3.761, 8.058, 2.846, 1.37, 1.3, 0.365)
UR5E_COM = (  # centre of mass in DH frame i [m]
    (0.0, -0.02561, 0.00193),
    (0.2125, 0.0, 0.11336),
    (0.15, 0.0, 0.0265),
    (0.0, -0.0018, 0.01634),
    (0.0, 0.0018, 0.01634),
    (0.0, 0.0, -0.001159),
)
# UR's table gives no inertia tensors: solid cylinders about the COM (radius, length, axis in
# DH frame i) stand in, with ur_description's link radii and the DH link lengths.
UR5E_CYLINDER = (
    (0.06, 0.15, 1),
    (0.06, 0.425, 0),
    (0.06, 0.3922, 0),
    (0.06, 0.12, 1),
    (0.06, 0.12, 1),
    (0.0375, 0.0345, 2),
)
# Collision primitives fitted to the UR5e's outline (ur_description's collision meshes and
# UR's published dimension drawing: base Ø 149 mm, size-3 joints Ø ~128 mm, size-1 wrist
# joints Ø ~90 mm, tubes Ø ~100 / 76 mm, flange Ø 75 mm), each in DH frame i (index 0: the
# base frame), enlarged to enclose the housings. z_i is joint i+1's axis; the upper arm lies
# at z ≈ +0.14 m of the shoulder axis and the forearm at z ≈ +0.02 m (the shoulder and elbow
# offsets that the DH table folds into d4).
UR5E_SHAPES: tuple[tuple[Shape, ...], ...] = (
    (Shape("cylinder", (0.076, 0.09), (0.0, 0.0, 0.045)),),
    (
        Shape("cylinder", (0.066, 0.13), (0.0, -0.03, 0.0), "y"),  # joint-1 housing
        Shape("cylinder", (0.066, 0.15), (0.0, 0.0, 0.03)),  # joint-2 housing
    ),
    (
        Shape("cylinder", (0.063, 0.07), (0.425, 0.0, 0.14)),  # shoulder end
        Shape("cylinder", (0.051, 0.36), (0.2125, 0.0, 0.14), "x"),  # upper arm tube
        Shape("cylinder", (0.059, 0.12), (0.0, 0.0, 0.10)),  # elbow housing
    ),
    (
        Shape("cylinder", (0.051, 0.07), (0.3922, 0.0, 0.02)),  # elbow end
        Shape("cylinder", (0.039, 0.33), (0.196, 0.0, 0.02), "x"),  # forearm tube
        Shape("cylinder", (0.046, 0.13), (0.0, 0.0, 0.05)),  # wrist-1 housing
    ),
    (
        Shape("cylinder", (0.046, 0.09), (0.0, 0.0, 0.0)),  # wrist-2 housing
        Shape("cylinder", (0.046, 0.05), (0.0, -0.04, 0.0), "y"),
    ),
    (
        Shape("cylinder", (0.046, 0.06), (0.0, 0.05, 0.0), "y"),
        Shape("cylinder", (0.046, 0.10), (0.0, 0.0, 0.005)),  # wrist-3 housing
    ),
    (Shape("cylinder", (0.038, 0.04), (0.0, 0.0, -0.02)),),  # tool flange
)
UR5E_NAMES = ("shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3")
# UR5e technical specification: ±360° on every joint, 180°/s; torques from the UR5e user
# manual's joint sizes (size 3: 150 N·m, size 1: 28 N·m).
UR5E_ACT = tuple(Actuator(-2 * PI, 2 * PI, PI, e) for e in (150, 150, 150, 28, 28, 28))


def dh_offset(a: float, d: float, alpha: float) -> np.ndarray:
    """Tz(d)·Tx(a)·Rx(α): DH frame i in the URDF link frame i (= frame i−1 rotated by θ_i)."""
    t = np.eye(4)
    c, s = math.cos(alpha), math.sin(alpha)
    t[:3, :3] = [[1, 0, 0], [0, c, -s], [0, s, c]]
    t[:3, 3] = [a, 0, d]
    return t


def ur5e() -> str:
    links = ["base_link"] + [f"{n}_link" for n in UR5E_NAMES] + ["flange"]
    body = f'  <link name="base_link">\n{collision_xml(UR5E_SHAPES[0])}  </link>\n'
    for i in range(6):
        a, d, alpha = (UR5E_DH[k][i] for k in ("a", "d", "alpha"))
        offset = dh_offset(a, d, alpha)
        com = offset @ np.array([*UR5E_COM[i], 1.0])
        r, length, axis = UR5E_CYLINDER[i]
        link = Link(UR5E_MASS[i], UR5E_COM[i], cylinder(UR5E_MASS[i], r, length, axis))
        inertial = inertial_xml(link, com[:3], (alpha, 0, 0))
        collision = collision_xml(UR5E_SHAPES[i + 1], offset)
        body += f'  <link name="{links[i + 1]}">\n{inertial}{collision}  </link>\n'
    body += '  <link name="flange"/>\n'
    for i in range(6):
        if i == 0:
            xyz, rpy = (0, 0, 0), (0, 0, 0)
        else:
            a, d, alpha = (UR5E_DH[k][i - 1] for k in ("a", "d", "alpha"))
            xyz, rpy = (a, 0, d), (alpha, 0, 0)
        body += joint_xml(
            f"{UR5E_NAMES[i]}_joint", links[i], links[i + 1], xyz, rpy, act=UR5E_ACT[i]
        )
    a, d, alpha = (UR5E_DH[k][5] for k in ("a", "d", "alpha"))
    body += joint_xml("flange_joint", links[6], "flange", (a, 0, d), (alpha, 0, 0), "fixed")
    return urdf("ur5e", body, "Universal Robots' published UR5e DH and dynamics tables")


# --- Franka Emika Panda ----------------------------------------------------------------------
# Franka Control Interface documentation, "Robot and interface specifications": modified
# (Craig) DH parameters, joint limits, velocity and torque limits.
PANDA_MDH = {  # a_{i-1} [m], d_i [m], alpha_{i-1} [rad]; last row is the flange
    "a": (0.0, 0.0, 0.0, 0.0825, -0.0825, 0.0, 0.088, 0.0),
    "d": (0.333, 0.0, 0.316, 0.0, 0.384, 0.0, 0.0, 0.107),
    "alpha": (0.0, -PI / 2, PI / 2, PI / 2, -PI / 2, PI / 2, PI / 2, 0.0),
}
PANDA_LOWER = (-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973)
PANDA_UPPER = (2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973)
PANDA_VELOCITY = (2.1750, 2.1750, 2.1750, 2.1750, 2.6100, 2.6100, 2.6100)
PANDA_EFFORT = (87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0)
# Gaz, Cognetti, Oliva, Robuffo Giordano, De Luca, "Dynamic identification of the Franka
# Emika Panda robot with retrieval of feasible parameters using penalty-based optimization",
# IEEE RA-L 4(4), 2019, as published in franka_description's inertials (link frames = MDH
# frames): mass, COM, inertia about the COM (ixx, ixy, ixz, iyy, iyz, izz).
PANDA_LINKS = (
    Link(
        4.970684,
        (3.875e-03, 2.081e-03, -4.762e-02),
        (7.0337e-01, -1.3900e-04, 6.7720e-03, 7.0661e-01, 1.9169e-02, 9.1170e-03),
    ),
    Link(
        0.646926,
        (-3.141e-03, -2.872e-02, 3.495e-03),
        (7.9620e-03, -3.9250e-03, 1.0254e-02, 2.8110e-02, 7.0400e-04, 2.5995e-02),
    ),
    Link(
        3.228604,
        (2.7518e-02, 3.9252e-02, -6.6502e-02),
        (3.7242e-02, -4.7610e-03, -1.1396e-02, 3.6155e-02, -1.2805e-02, 1.0830e-02),
    ),
    Link(
        3.587895,
        (-5.317e-02, 1.04419e-01, 2.7454e-02),
        (2.5853e-02, 7.7960e-03, -1.3320e-03, 1.9552e-02, 8.6410e-03, 2.8323e-02),
    ),
    Link(
        1.225946,
        (-1.1953e-02, 4.1065e-02, -3.8437e-02),
        (3.5549e-02, -2.1170e-03, -4.0370e-03, 2.9474e-02, 2.2900e-04, 8.6270e-03),
    ),
    Link(
        1.666555,
        (6.0149e-02, -1.4117e-02, -1.0517e-02),
        (1.9640e-03, 1.0900e-04, -1.1580e-03, 4.3540e-03, 3.4100e-04, 5.4330e-03),
    ),
    Link(
        7.35522e-01,
        (1.0517e-02, -4.252e-03, 6.1597e-02),
        (1.2516e-02, -4.2800e-04, -1.1960e-03, 1.0027e-02, -7.4100e-04, 4.8150e-03),
    ),
)


# franka_description's coarse collision capsules (robots/common/franka_arm.xacro,
# `self_collision_geometries`, safety_distance 0), in the link frames: radius, length between
# the sphere centres, centre, axis. Link 7's are given in a frame turned π/4 about its z axis
# (`rpy="0 0 ${pi/4}"`); their second capsule lies along that frame's x.
PANDA_CAPSULES: tuple[tuple[tuple[float, float, tuple[float, float, float], str], ...], ...] = (
    ((0.06, 0.03, (-0.075, 0.0, 0.06), "x"),),
    ((0.06, 0.283, (0.0, 0.0, -0.1915), "z"),),
    ((0.06, 0.12, (0.0, 0.0, 0.0), "z"),),
    ((0.06, 0.15, (0.0, 0.0, -0.145), "z"),),
    ((0.06, 0.12, (0.0, 0.0, 0.0), "z"),),
    ((0.06, 0.10, (0.0, 0.0, -0.26), "z"), (0.025, 0.14, (0.0, 0.08, -0.13), "z")),
    ((0.05, 0.08, (0.0, 0.0, -0.03), "z"),),
    ((0.04, 0.14, (0.0, 0.0, 0.01), "z"), (0.03, 0.01, (0.06, 0.0, 0.082), "x")),
)
PANDA_LINK7_SC_YAW = PI / 4


def panda_collision(i: int) -> str:
    frame = np.eye(4)
    if i == 7:
        frame[:3, :3] = rpy_rotation((0.0, 0.0, PANDA_LINK7_SC_YAW))
    shapes = [s for r, n, xyz, axis in PANDA_CAPSULES[i] for s in capsule(r, n, xyz, axis)]
    return collision_xml(shapes, frame)


def mdh_origin(a: float, d: float, alpha: float) -> tuple[tuple, tuple]:
    """Rx(α)·Tx(a)·Tz(d) as a URDF origin: xyz = (a, −sin α·d, cos α·d), rpy = (α, 0, 0)."""
    return (a, -math.sin(alpha) * d, math.cos(alpha) * d), (alpha, 0.0, 0.0)


def panda() -> str:
    links = [f"panda_link{i}" for i in range(9)]
    body = f'  <link name="panda_link0">\n{panda_collision(0)}  </link>\n'
    for i, link in enumerate(PANDA_LINKS, start=1):
        inertial = inertial_xml(link, link.com, (0, 0, 0))
        body += f'  <link name="{links[i]}">\n{inertial}{panda_collision(i)}  </link>\n'
    body += '  <link name="panda_link8"/>\n'
    for i in range(8):
        xyz, rpy = mdh_origin(*(PANDA_MDH[k][i] for k in ("a", "d", "alpha")))
        if i == 7:
            body += joint_xml("panda_joint8", links[7], links[8], xyz, rpy, "fixed")
            continue
        act = Actuator(PANDA_LOWER[i], PANDA_UPPER[i], PANDA_VELOCITY[i], PANDA_EFFORT[i])
        body += joint_xml(f"panda_joint{i + 1}", links[i], links[i + 1], xyz, rpy, act=act)
    return urdf("panda", body, "Franka's published kinematics and limits, Gaz et al. (2019)")


GENERATORS = {"planar2r.urdf": planar2r, "ur5e.urdf": ur5e, "panda.urdf": panda}


def main() -> None:
    for name, make in GENERATORS.items():
        (HERE / name).write_text(make())
        print(f"wrote robots/{name}")


if __name__ == "__main__":
    main()
