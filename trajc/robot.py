"""The robot model: a URDF read into joints, limits and inertials, and the chain base → tool.

URDFs are read with the standard library's XML parser into float64 (no meshes are ever
touched). yourdfpy would do the same job, but importing it (trimesh) costs ~0.9 s, more than a
whole joint-space compile; it serves as the independent oracle in the tests instead.
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from trajc._frozen import readonly
from trajc.errors import RobotError, did_you_mean
from trajc.rotations import axis_angle_matrix, rpy_matrix
from trajc.transform_entries import IDENTITY, as_matrix, compose, motion_entries

ACTUATED = ("revolute", "continuous", "prismatic")
KNOWN = (*ACTUATED, "fixed", "floating", "planar")


@dataclass(frozen=True, slots=True)
class JointLimits:
    """Limits of one joint in SI units; inf means unlimited (never None)."""

    lower: float
    upper: float
    velocity: float
    effort: float


@dataclass(frozen=True, slots=True)
class Mimic:
    """value = multiplier · value(leader) + offset."""

    leader: str
    multiplier: float
    offset: float


@dataclass(frozen=True, slots=True)
class Inertial:
    """mass kg; origin (4, 4): COM frame in the link frame; inertia (3, 3) kg·m² about the COM,
    in the COM frame."""

    mass: float
    origin: np.ndarray
    inertia: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "origin", readonly(self.origin))
        object.__setattr__(self, "inertia", readonly(self.inertia))


@dataclass(frozen=True, slots=True)
class Joint:
    """origin (4, 4): child frame in the parent frame at zero; axis (3,) unit, child frame."""

    name: str
    kind: str
    parent: str
    child: str
    origin: np.ndarray
    axis: np.ndarray
    limits: JointLimits
    mimic: Mimic | None
    damping: float
    friction: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "origin", readonly(self.origin))
        object.__setattr__(self, "axis", readonly(self.axis))

    @property
    def is_angular(self) -> bool:
        return self.kind in ("revolute", "continuous")


@dataclass(frozen=True, slots=True)
class Urdf:
    """Everything read from a URDF file, before a chain is chosen."""

    name: str
    path: str
    joints: dict[str, Joint]
    inertials: dict[str, Inertial | None]

    @property
    def root(self) -> str:
        children = {j.child for j in self.joints.values()}
        return next(link for link in self.inertials if link not in children)

    def parent_joints(self) -> dict[str, Joint]:
        """Each link's parent joint, by the child link (the root has none)."""
        return {j.child: j for j in self.joints.values()}

    def joints_above(self, link: str) -> list[Joint]:
        """The joints from `link` up to the root, the nearest first."""
        parent_joint, out = self.parent_joints(), []
        while link in parent_joint:
            out.append(parent_joint[link])
            link = out[-1].parent
        return out


@dataclass(frozen=True, slots=True)
class Robot:
    """A serial chain: `chain` are all joints from base to tool; `actuated` the independent
    ones (revolute, continuous, prismatic, not mimic) in chain order: the CSV columns."""

    urdf: Urdf
    base: str
    tool: str
    chain: tuple[str, ...]
    actuated: tuple[str, ...]

    @property
    def name(self) -> str:
        return self.urdf.name

    @property
    def n_joints(self) -> int:
        return len(self.actuated)

    def joint(self, name: str) -> Joint:
        return self.urdf.joints[name]

    def limit_array(self, field: str) -> np.ndarray:
        """One JointLimits field for every actuated joint, chain order."""
        return np.array([getattr(self.joint(n).limits, field) for n in self.actuated])

    def chain_values(self, q: np.ndarray) -> np.ndarray:
        """Values (..., len(chain)) of every moving chain joint, mimic joints included."""
        return np.stack(self.chain_rows(np.asarray(q, dtype=np.float64)), axis=-1)

    def chain_rows(self, x: np.ndarray, offsets: bool = True, axis: int = -1) -> list[np.ndarray]:
        """Per chain joint, its part of x, the actuated joints' values or rates along `axis`
        (-1: (..., n_joints); 0: joint-major (n_joints, ...)): a mimic joint's is its
        leader's times the multiplier, plus the offset where `offsets` (values; rates have
        none), a fixed joint's zeros."""
        index = {name: i for i, name in enumerate(self.actuated)}
        rows = []
        for name in self.chain:
            joint = self.joint(name)
            if joint.mimic is not None:
                lead = joint.mimic.multiplier * _part(x, index[joint.mimic.leader], axis)
                rows.append(lead + joint.mimic.offset if offsets else lead)
            elif name in index:
                rows.append(_part(x, index[name], axis))
            else:
                rows.append(np.zeros(x.shape[:-1] if axis == -1 else x.shape[1:]))
        return rows

    def reach(self) -> tuple[np.ndarray, float]:
        """The first moving joint's origin (3,) in the base frame, and an upper bound of the
        tool link's distance from it: the sum of the later link offsets plus prismatic travel."""
        pose, total, first = np.eye(4), 0.0, None
        for name in self.chain:
            joint = self.joint(name)
            if first is None:
                pose = pose @ joint.origin
                if joint.kind != "fixed":
                    first = pose[:3, 3].copy()
                continue
            total += float(np.linalg.norm(joint.origin[:3, 3]))
            travel = max(abs(joint.limits.lower), abs(joint.limits.upper))
            if joint.kind == "prismatic" and math.isfinite(travel):  # unknown travel: none
                total += travel
        return (pose[:3, 3] if first is None else first), total

    def fk(self, q: np.ndarray) -> np.ndarray:
        """Tool pose in the base frame, (..., 4, 4), for joint values q (..., n_joints).

        The fixed transforms between moving joints (their origins, fixed joints) are folded
        into one constant each and into the next joint's motion (`motion_entries`), and the
        poses are composed entry by entry (trajc.transform_entries), the exact zeros of the
        constants left out: a rotation about a coordinate axis behind a right-angle origin is
        four entries ±cos θ, ±sin θ and one constant, not a (..., 4, 4) array product."""
        rows = self.chain_rows(np.asarray(q, dtype=np.float64))
        pose, fixed = IDENTITY, np.eye(4)
        for i, name in enumerate(self.chain):
            joint = self.joint(name)
            fixed = fixed @ joint.origin
            if joint.kind != "fixed":
                pose, fixed = compose(pose, motion_entries(fixed, joint, rows[i])), np.eye(4)
        pose = compose(pose, motion_entries(fixed, None, np.zeros(())))
        return as_matrix(pose, np.shape(q)[:-1])


def _part(x: np.ndarray, i: int, axis: int) -> np.ndarray:
    return x[i] if axis == 0 else x[..., i]


def joint_motion(joint: Joint, value: ArrayLike) -> np.ndarray:
    """Transform (..., 4, 4) of a joint's motion by `value` (rad or m) about/along its axis."""
    value = np.asarray(value, dtype=np.float64)
    out = np.broadcast_to(np.eye(4), value.shape + (4, 4)).copy()
    if joint.kind in ("revolute", "continuous"):
        out[..., :3, :3] = axis_angle_matrix(joint.axis, value)
    elif joint.kind == "prismatic":
        out[..., :3, 3] = value[..., None] * joint.axis
    return out


def load(path: Path | str) -> Urdf:
    """Read a URDF file (a Path or a str: `load_robot("arm.urdf")` had raised AttributeError
    'str' object has no attribute 'read_bytes'). Raises RobotError naming the file and
    element on bad input."""
    path = Path(path)
    where = str(path)
    try:
        root = ET.fromstring(path.read_bytes())
    except OSError as exc:
        raise RobotError(where, "", f"cannot read the URDF ({exc.strerror})") from None
    except ET.ParseError as exc:
        line, col = exc.position
        raise RobotError(f"{where}:{line}:{col + 1}", "", f"invalid XML: {exc}") from None
    if root.tag != "robot":
        raise RobotError(where, f"<{root.tag}>", "the root element must be <robot>")
    inertials = {
        _attr(where, el, "name", "link"): _inertial(where, el) for el in root.findall("link")
    }
    joints: dict[str, Joint] = {}
    for el in root.findall("joint"):
        joint = _joint(where, el, inertials)
        if joint.name in joints:
            raise RobotError(where, f"joint '{joint.name}'", "is defined twice")
        joints[joint.name] = joint
    _check_tree(where, joints, inertials)
    return Urdf(root.get("name", path.stem), where, joints, inertials)


def _attr(where: str, el: ET.Element, key: str, what: str) -> str:
    value = el.get(key)
    if not value:
        raise RobotError(where, f"<{what}>", f"has no '{key}' attribute")
    return value


def _floats(where: str, element: str, text: str | None, n: int, default: list[float]) -> np.ndarray:
    if text is None:
        return np.array(default, dtype=np.float64)
    try:
        values = [float(v) for v in text.split()]
    except ValueError:
        values = []
    if len(values) != n or not all(math.isfinite(v) for v in values):
        raise RobotError(where, element, f"expected {n} finite numbers, got {text!r}")
    return np.array(values, dtype=np.float64)


def _origin(where: str, element: str, el: ET.Element | None) -> np.ndarray:
    out = np.eye(4)
    if el is not None:
        out[:3, 3] = _floats(where, f"{element} <origin xyz>", el.get("xyz"), 3, [0, 0, 0])
        out[:3, :3] = rpy_matrix(
            _floats(where, f"{element} <origin rpy>", el.get("rpy"), 3, [0, 0, 0])
        )
    return out


def _number(where: str, element: str, el: ET.Element | None, key: str, default: float) -> float:
    if el is None or el.get(key) is None:
        return default
    return float(_floats(where, f"{element} <{el.tag} {key}>", el.get(key), 1, [])[0])


def _inertial(where: str, link: ET.Element) -> Inertial | None:
    el = link.find("inertial")
    if el is None:
        return None
    element = f"link '{link.get('name')}' <inertial>"
    mass = _number(where, element, el.find("mass"), "value", 0.0)
    i = el.find("inertia")
    keys = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
    ixx, ixy, ixz, iyy, iyz, izz = (_number(where, element, i, k, 0.0) for k in keys)
    inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    return Inertial(mass, _origin(where, element, el.find("origin")), inertia)


def _joint(where: str, el: ET.Element, links: dict[str, Inertial | None]) -> Joint:
    name = _attr(where, el, "name", "joint")
    element = f"joint '{name}'"
    kind = el.get("type", "")
    if kind not in KNOWN:
        raise RobotError(where, element, f"unknown type {kind!r}; expected one of {KNOWN}")
    parent, child = el.find("parent"), el.find("child")
    if parent is None or child is None:
        raise RobotError(where, element, "needs <parent link=...> and <child link=...>")
    axis = _floats(where, f"{element} <axis xyz>", _get(el.find("axis"), "xyz"), 3, [1, 0, 0])
    norm = np.linalg.norm(axis)
    if kind in ACTUATED and norm == 0:
        raise RobotError(where, element, "has a zero <axis>")
    # a <mimic> only means something on a moving joint: on a fixed one (Talos' fingertips)
    # there is nothing to follow, so it is ignored rather than refused
    mimic = el.find("mimic") if kind in ACTUATED else None
    dynamics = el.find("dynamics")
    return Joint(
        name=name,
        kind=kind,
        parent=_attr(where, parent, "link", f"{element} <parent>"),
        child=_attr(where, child, "link", f"{element} <child>"),
        origin=_origin(where, element, el.find("origin")),
        axis=axis / norm if norm else axis,
        limits=_limits(where, element, kind, el.find("limit")),
        mimic=None
        if mimic is None
        else Mimic(
            _attr(where, mimic, "joint", f"{element} <mimic>"),
            _number(where, element, mimic, "multiplier", 1.0),
            _number(where, element, mimic, "offset", 0.0),
        ),
        damping=_number(where, element, dynamics, "damping", 0.0),
        friction=_number(where, element, dynamics, "friction", 0.0),
    )


def _get(el: ET.Element | None, key: str) -> str | None:
    return None if el is None else el.get(key)


def _limits(where: str, element: str, kind: str, el: ET.Element | None) -> JointLimits:
    """A zero or missing velocity or effort is unknown (inf), never a bound of 0; so is a
    position range of lower = upper = 0 (exporters write zeros when they have no value)."""
    inf = math.inf
    velocity = _number(where, element, el, "velocity", inf) or inf
    effort = _number(where, element, el, "effort", inf) or inf
    if kind in ("revolute", "prismatic"):
        if el is None:
            raise RobotError(where, element, f"a {kind} joint needs a <limit> element")
        lower = _number(where, element, el, "lower", 0.0)
        upper = _number(where, element, el, "upper", 0.0)
        if lower > upper:
            raise RobotError(where, f"{element} <limit>", f"lower {lower} > upper {upper}")
        if lower == upper == 0.0:
            return JointLimits(-inf, inf, velocity, effort)
        return JointLimits(lower, upper, velocity, effort)
    # continuous joints have no position limit, whatever <limit> says
    return JointLimits(-inf, inf, velocity, effort)


def _check_tree(where: str, joints: dict[str, Joint], links: dict[str, Inertial | None]) -> None:
    seen_child: dict[str, str] = {}
    for joint in joints.values():
        for link in (joint.parent, joint.child):
            if link not in links:
                raise RobotError(where, f"joint '{joint.name}'", f"names unknown link '{link}'")
        if joint.child in seen_child:
            raise RobotError(
                where,
                f"link '{joint.child}'",
                f"has two parent joints ('{seen_child[joint.child]}', '{joint.name}')",
            )
        seen_child[joint.child] = joint.name
        if joint.mimic and joint.mimic.leader not in joints:
            raise RobotError(
                where,
                f"joint '{joint.name}' <mimic>",
                f"follows unknown joint '{joint.mimic.leader}'",
            )
    roots = [link for link in links if link not in seen_child]
    if not links:
        raise RobotError(where, "", "the URDF defines no links")
    if len(roots) != 1:
        raise RobotError(where, "", f"expected one root link, found {roots or 'none (a cycle)'}")


def select_chain(urdf: Urdf, base: str | None = None, tool: str | None = None) -> Robot:
    """The serial chain from `base` (default: the URDF root) to `tool` (default: the unique
    deepest leaf below the base). Raises RobotError listing the candidates when ambiguous."""
    base = base or urdf.root
    if base not in urdf.inertials:
        raise RobotError(urdf.path, "", f"no link '{base}'", _candidates(urdf, base))
    parent_joint = urdf.parent_joints()
    tool = tool or _deepest_leaf(urdf, base)
    if tool not in urdf.inertials:
        raise RobotError(urdf.path, "", f"no link '{tool}'", _candidates(urdf, tool))
    chain: list[str] = []
    link = tool
    while link != base:
        if link not in parent_joint:
            raise RobotError(urdf.path, "", f"link '{tool}' is not below base link '{base}'")
        joint = parent_joint[link]
        if joint.kind in ("floating", "planar"):
            raise RobotError(
                urdf.path, f"joint '{joint.name}'", f"{joint.kind} joints cannot be on the chain"
            )
        chain.append(joint.name)
        link = joint.parent
    chain.reverse()
    actuated = tuple(
        n for n in chain if urdf.joints[n].kind in ACTUATED and urdf.joints[n].mimic is None
    )
    for name in chain:
        mimic = urdf.joints[name].mimic
        if mimic is not None and mimic.leader not in actuated:
            raise RobotError(
                urdf.path,
                f"joint '{name}' <mimic>",
                f"follows '{mimic.leader}', which is not an independent joint of the chain",
            )
    return Robot(urdf, base, tool, tuple(chain), actuated)


#: Words that mark an actuated joint as the end effector's own (a gripper's jaw, a hand's
#: fingers) rather than the arm's: the default tool stops before the first of them.
EFFECTOR_WORDS = ("gripper", "finger", "jaw", "claw", "thumb", "knuckle")


@dataclass(frozen=True, slots=True)
class Leaf:
    """A link without children below the base: the joints from the base to it (`chain`),
    how many of them are independent (`actuated`), and where the arm ends on that path
    (`arm_end`): the parent link of its first end-effector joint (EFFECTOR_WORDS) where an
    independent joint comes before it, else the leaf itself."""

    link: str
    chain: tuple[str, ...]
    actuated: int
    arm_end: str


@dataclass(frozen=True, slots=True)
class Tree:
    """Every leaf below `base` (URDF order) and the candidate tool links: the arm ends (of
    leaves that some joint moves) that are no ancestor of another arm end, deepest first;
    `default` is the tool link taken when none is named (the unique deepest candidate),
    None when that is ambiguous."""

    base: str
    leaves: tuple[Leaf, ...]
    candidates: tuple[str, ...]
    default: str | None


def tree(urdf: Urdf, base: str | None = None) -> Tree:
    """The kinematic tree below `base` (default: the URDF root)."""
    base = base or urdf.root
    if base not in urdf.inertials:
        raise RobotError(urdf.path, "", f"no link '{base}'", _candidates(urdf, base))
    children: dict[str, list[Joint]] = {}
    for joint in urdf.joints.values():
        children.setdefault(joint.parent, []).append(joint)
    stack: list[tuple[str, tuple[str, ...]]] = [(base, ())]
    leaves, depth = [], {base: 0}
    while stack:
        link, path = stack.pop()
        below = children.get(link, [])
        for joint in reversed(below):
            depth[joint.child] = depth[link] + 1
            stack.append((joint.child, (*path, joint.name)))
        if not below:
            leaves.append(_leaf(urdf, link, path))
    # a leaf that no joint moves (a UR's 'base' frame beside the arm) is no tool
    moved = [leaf for leaf in leaves if leaf.actuated > 0] or leaves
    ends = {leaf.arm_end for leaf in moved}
    ancestors = {link for end in ends for link in _ancestors(urdf, end, base)}
    candidates = sorted(ends - ancestors, key=lambda link: (-depth[link], link))
    return Tree(base, tuple(leaves), tuple(candidates), _default(urdf, base, candidates, depth))


#: Names of flange-like frames, most preferred first (ROS REP-199's tool0, then common ones),
#: matched as whole words of a link name.
FLANGE_WORDS = ("tool0", "flange", "tcp", "end_effector", "eef", "ee_link", "ee", "tool")


def _default(urdf: Urdf, base: str, candidates: list[str], depth: dict[str, int]) -> str | None:
    """The unique deepest candidate; where several are deepest but all ride on the same
    moving link (a UR's ee_link and tool0, a reduced gripper's fixed fingertips), the
    flange-like one among the candidates on that link, else their deepest common ancestor."""
    deepest = [c for c in candidates if depth[c] == depth[candidates[0]]]
    if len(deepest) == 1:
        return deepest[0]
    body = {_moving_body(urdf, c, base) for c in deepest}
    if len(body) != 1:
        return None
    group = [c for c in candidates if _moving_body(urdf, c, base) in body]
    for word in FLANGE_WORDS:
        named = [c for c in group if re.search(rf"(^|[^a-z0-9]){word}($|[^a-z0-9])", c.lower())]
        if len(named) == 1:
            return named[0]
    shared = set.intersection(*({c, *_ancestors(urdf, c, base)} for c in group))
    return max(shared, key=lambda link: depth[link])


def _moving_body(urdf: Urdf, link: str, base: str) -> str:
    """The link a link is rigidly fixed to: the child of the last moving joint above it."""
    parent_joint = urdf.parent_joints()
    while link != base and parent_joint[link].kind == "fixed":
        link = parent_joint[link].parent
    return link


def _leaf(urdf: Urdf, link: str, path: tuple[str, ...]) -> Leaf:
    joints = [urdf.joints[name] for name in path]
    independent = [j.kind in ACTUATED and j.mimic is None for j in joints]
    first = next((k for k, j in enumerate(joints) if _is_effector(j)), None)
    # an effector joint ends the arm only behind an arm joint: where it is the first joint
    # that moves (a finger alone, as example-robot-data's finger_edu), the leaf is the arm
    if first is None or not any(independent[:first]):
        return Leaf(link, path, sum(independent), link)
    return Leaf(link, path, sum(independent), joints[first].parent)


def _is_effector(joint: Joint) -> bool:
    name = joint.name.lower()
    return joint.kind in ACTUATED and any(word in name for word in EFFECTOR_WORDS)


def _ancestors(urdf: Urdf, link: str, base: str) -> list[str]:
    out = []
    for joint in urdf.joints_above(link):
        if link == base:
            break
        link = joint.parent
        out.append(link)
    return out


def _deepest_leaf(urdf: Urdf, base: str) -> str:
    """The default tool link: the tree's unique deepest candidate (an arm's flange rather
    than its gripper's jaw); RobotError listing the candidates when there is none."""
    found = tree(urdf, base)
    if found.default is None:
        raise RobotError(
            urdf.path,
            "",
            f"the tool link is ambiguous: {', '.join(found.candidates)}",
            "choose one with 'tool: {link: NAME}' in the task (or --tool); "
            "'trajc info' lists the tree",
        )
    return found.default


#: a "no link" error lists the first LISTED_LINKS of more than twice as many (Talos has 82;
#: `trajc info` lists them all), all of fewer
LISTED_LINKS = 12


def _candidates(urdf: Urdf, wanted: str) -> str:
    """The remedy of a "no link" error: the nearest name (difflib), and the links, the first
    LISTED_LINKS of a long list (see LISTED_LINKS)."""
    names = list(urdf.inertials)
    if len(names) <= 2 * LISTED_LINKS:
        listed = ", ".join(names)
    else:
        listed = ", ".join(names[:LISTED_LINKS])
        listed += f", … ({len(names) - LISTED_LINKS} more: 'trajc info {urdf.path}' lists them)"
    near = did_you_mean(wanted, names)
    return (f"{near} " if near else "") + "links: " + listed


def load_robot(path: Path | str, base: str | None = None, tool: str | None = None) -> Robot:
    """Read a URDF and select its chain."""
    return select_chain(load(path), base, tool)
