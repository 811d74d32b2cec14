"""The self-collision pairs a check looks at: the link pairs that MoveIt's Setup Assistant
would check. Adjacent links (sharing a joint) and links of one rigid body are never checked,
and of the others, those in contact in none of `samples` random configurations (uniform
within the joint limits, a fixed seed) or in at least 95 % of them (by the sphere model,
contact meaning spheres overlap) are left out; `ignore` and `check` override. Self-collision
uses no margin (the links' geometry is their own safety volume).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from trajc.blas import one_blas_thread
from trajc.robot import Robot
from trajc.robot_body import Body, link_poses
from trajc.sphere_gaps import distance, sphere_centres

if TYPE_CHECKING:
    from trajc.cell import CollisionSettings

ALWAYS = 0.95  # fraction of random configurations in contact: "always in contact"


@dataclass(frozen=True, slots=True)
class Pairs:
    """Link pairs checked for self-collision (indices into Body.links, a < b) and why each
    other pair is not: {(a, b): "adjacent" | "same body" | "never" | "always" | "ignored"}."""

    checked: tuple[tuple[int, int], ...]
    excluded: dict[tuple[int, int], str]


@one_blas_thread()
def self_pairs(robot: Robot, b: Body, settings: CollisionSettings) -> Pairs:
    """The sampling rule (see the module docstring): deterministic for a seed."""
    links = b.links
    n = len(links)
    index = {link: k for k, link in enumerate(links)}
    excluded: dict[tuple[int, int], str] = {}
    for joint in robot.urdf.joints.values():
        if joint.parent in index and joint.child in index:
            a, c = sorted((index[joint.parent], index[joint.child]))
            excluded[(a, c)] = "adjacent"
    # links of one rigid body (same chain frame) never move relative to each other; links
    # whose frames are joined by fixed joints only are adjacent through them
    for a in range(n):
        for c in range(a + 1, n):
            if b.frame[a] == b.frame[c] and (a, c) not in excluded:
                excluded[(a, c)] = "same body"
            elif abs(int(b.frame[a]) - int(b.frame[c])) == 1 and _joined(robot, b, a, c):
                excluded.setdefault((a, c), "adjacent")
    candidates = [(a, c) for a in range(n) for c in range(a + 1, n) if (a, c) not in excluded]
    rng = np.random.default_rng(settings.seed)
    lower = np.array([robot.joint(j).limits.lower for j in robot.actuated])
    upper = np.array([robot.joint(j).limits.upper for j in robot.actuated])
    lower = np.where(np.isfinite(lower), lower, -math.pi)
    upper = np.where(np.isfinite(upper), upper, math.pi)
    q = rng.uniform(lower, upper, size=(settings.samples, robot.n_joints))
    for (a, c), hits in zip(candidates, _contact_shares(robot, b, q, candidates)):
        if hits == 0.0:
            excluded[(a, c)] = "never"
        elif hits >= ALWAYS:
            excluded[(a, c)] = "always"
    for names, reason in ((settings.ignore, "ignored"), (settings.check, "")):
        for x, y in names:
            key = tuple(sorted((index[x], index[y])))
            if reason:
                excluded[key] = reason  # type: ignore[index]
            else:
                excluded.pop(key, None)  # type: ignore[arg-type]
    checked = tuple((a, c) for a in range(n) for c in range(a + 1, n) if (a, c) not in excluded)
    return Pairs(checked, excluded)


def _contact_shares(
    robot: Robot, b: Body, q: np.ndarray, candidates: list[tuple[int, int]]
) -> np.ndarray:
    """The share of the sampled configurations q (S, n_joints) in which each candidate pair
    is in contact (len(candidates),): a mesh robot's sampling costs seconds, so the shares
    are kept on disk (`trajc.disk_cache`) under the digest of everything they are computed
    from: the chain's joint values at the samples (mimics applied), each chain joint's
    origin, axis and kind, the body's frames, offsets and spheres, the candidates; the
    spheres are placed (`link_poses`, `sphere_centres`) only where there is no entry."""
    from trajc import disk_cache

    pairs = np.array(candidates, dtype=np.int64).reshape(-1, 2)
    s = b.spheres
    joints = [robot.joint(name) for name in robot.chain]
    name = disk_cache.digest(
        "self-pairs",
        robot.chain_values(q),
        np.array([j.origin for j in joints], dtype=np.float64).reshape(-1, 4, 4),
        np.array([j.axis for j in joints], dtype=np.float64).reshape(-1, 3),
        " ".join(j.kind for j in joints),
        np.asarray(b.frame),
        np.asarray(b.offset, dtype=np.float64),
        s.link,
        s.centres,
        s.radii,
        b.bound_centres,
        b.bound_radii,
        pairs,
        CONTACT_BATCH,
    )
    kept = disk_cache.load("self-pairs", name)
    if kept is not None and kept["shares"].shape == (len(pairs),):
        return kept["shares"]
    poses = link_poses(robot, b, q)
    centres = sphere_centres(b, poses)
    bounds = np.einsum("nlij,lj->nli", poses[..., :3, :3], b.bound_centres) + poses[..., :3, 3]
    shares = np.array([np.mean(_in_contact(b, centres, bounds, a, c)) for a, c in candidates])
    disk_cache.store("self-pairs", name, shares=shares)
    return shares


#: sphere gaps computed at once at most in `_in_contact` (memory: 8 bytes each, ×4)
CONTACT_BATCH = 1 << 20


def _in_contact(b: Body, centres: np.ndarray, bounds: np.ndarray, a: int, c: int) -> np.ndarray:
    """(S,) bool: whether any sphere of link a overlaps one of link c, at S configurations
    (sphere centres (S, n, 3), links' bounding-sphere centres (S, L, 3), base frame). A
    sphere farther from the other link's bounding sphere than both radii overlaps none of
    its spheres: only the spheres near the other link are paired, a batch of configurations
    at a time (a mesh link has hundreds of spheres: all pairs at 2000 configurations would
    be GBs)."""
    s = b.spheres
    ia, ic = np.nonzero(s.link == a)[0], np.nonzero(s.link == c)[0]
    ca, cc = centres[:, ia], centres[:, ic]
    near_a = distance(ca, bounds[:, c, None]) - s.radii[ia] - b.bound_radii[c] <= 1e-9
    near_c = distance(cc, bounds[:, a, None]) - s.radii[ic] - b.bound_radii[a] <= 1e-9
    out = np.zeros(len(centres), dtype=bool)
    rows = np.nonzero(near_a.any(axis=1) & near_c.any(axis=1))[0]
    step = max(1, CONTACT_BATCH // max(1, len(ia) * len(ic)))
    for start in range(0, len(rows), step):
        at = rows[start : start + step]
        i = np.nonzero(near_a[at].any(axis=0))[0]
        j = np.nonzero(near_c[at].any(axis=0))[0]
        gap = distance(ca[at][:, i, None], cc[at][:, None, j])
        gap -= s.radii[ia[i], None] + s.radii[None, ic[j]]
        out[at] = gap.min(axis=(1, 2)) < 0
    return out


def _joined(robot: Robot, b: Body, a: int, c: int) -> bool:
    """Whether the chain joint between the two links' frames connects them directly."""
    f = max(int(b.frame[a]), int(b.frame[c]))
    joint = robot.joint(robot.chain[f - 1])
    return {b.links[a], b.links[c]} >= {joint.child} and joint.parent in (b.links[a], b.links[c])
