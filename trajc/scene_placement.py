"""The collision scene's body placed at N configurations (trajc.scene_arrays' first pass):
the chain's values from the columns found once, every link's frame in the base frame (the
products of robot_body.link_transforms, in their order), and the spheres' centres where a
pass looks at them (sphere_gaps._apply's arithmetic), so that every gap the planners read is
the trajectory check's number.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from trajc.sphere_gaps import _apply

if TYPE_CHECKING:
    from trajc.scene_arrays import SceneArrays


def chain_values(scene: SceneArrays, q: np.ndarray) -> np.ndarray:
    """Robot.chain_values' numbers (N, n_chain) from the columns found once (`prepare`):
    an actuated joint's column of q, a mimic joint's multiplier·leader + offset, 0 else."""
    values = q[:, np.maximum(scene.chain_column, 0)]
    values[:, scene.chain_column < 0] = 0.0
    for c, leader, multiplier, offset in scene.mimics:
        values[:, c] = multiplier * q[:, leader] + offset
    return values


_IDENTITY = np.eye(3)
_IDENTITY.setflags(write=False)

#: link_frames places at most this many configurations a pass: its work arrays then stay in
#: cache (on the shelf scene, 1024 rows cost 3.6 ms at once and 1.8 ms in two passes)
FRAME_ROWS = 512


def link_frames(scene: SceneArrays, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rotations (L, N, 3, 3) and positions (L, N, 3) of the body's links in the base frame
    at configurations q (N, n_joints): robot_body.link_transforms' numbers (the same
    products, sums and their order), every frame's product written in place into one
    array (no per-joint or per-link allocation), the chain's values from columns found
    once (`chain_values`). A revolute joint's R·A, R·B, R·C come from one stacked product
    as three contiguous (3N, 3) blocks (the elementwise passes on them run contiguous: on
    columns of a (3N, 9) product they ran ~4× slower), and sin θ, 1 − cos θ only for the
    revolute joints. FRAME_ROWS configurations at a time (the same floats: each row's are
    its own)."""
    if len(q) > FRAME_ROWS:
        parts = [link_frames(scene, q[k : k + FRAME_ROWS]) for k in range(0, len(q), FRAME_ROWS)]
        return (
            np.concatenate([rot for rot, _ in parts], axis=1),
            np.concatenate([pos for _, pos in parts], axis=1),
        )
    n = len(q)
    values = chain_values(scene, q)
    turning = [i for i, j in enumerate(scene.joints) if j.revolute]
    # per revolute joint and configuration, sin θ and 1 − cos θ repeated for the 9 entries
    # of its rotation (one contiguous pass per product, as the (N, 3, 3) products'
    # broadcasts give)
    angle = values.T[turning]  # (T, N)
    factors = np.empty((len(turning), 2, n, 9))
    factors[:, 0] = np.sin(angle)[..., None]
    np.subtract(1.0, np.cos(angle)[..., None], out=factors[:, 1])
    factor = factors.reshape(len(turning), 2, 3 * n, 3)
    n_frames = len(scene.joints) + 1
    rot = np.empty((n_frames, 3 * n, 3))  # frame f's rotations (N, 3, 3) as (3N, 3) rows
    position = np.empty((n_frames, n, 3))
    rot[0].reshape(n, 3, 3)[...] = _IDENTITY
    position[0] = 0.0
    terms = np.empty((3, 3 * n, 3))  # R·A, R·B, R·C
    t = 0
    for i, j in enumerate(scene.joints):
        flat, out = rot[i], rot[i + 1]
        np.add(position[i], (flat @ j.offset).reshape(n, 3), out=position[i + 1])
        if j.revolute:  # A + sin θ·B, then + (1 − cos θ)·C: the sum's order
            np.matmul(flat, j.terms, out=terms)
            np.multiply(terms[1:], factor[t], out=terms[1:])
            np.add(terms[0], terms[1], out=out)
            out += terms[2]
            t += 1
        else:
            np.matmul(flat, j.rotation, out=out)
        if j.prismatic:
            position[i + 1] += values[:, i, None] * (out @ j.axis).reshape(n, 3)
    frames = rot.reshape(n_frames, n, 3, 3)
    if scene.frames_are_links:
        return frames, position
    out_rot, out_pos = frames[scene.body.frame], position[scene.body.frame]
    for link, off in enumerate(scene.link_offset):
        if off is not None:
            flat = out_rot[link].reshape(-1, 3)
            out_pos[link] = out_pos[link] + (flat @ off[:3, 3]).reshape(n, 3)
            out_rot[link] = (flat @ off[:3, :3]).reshape(n, 3, 3)
    return out_rot, out_pos


#: up to this many configurations, the spheres of a model of up to GATHER_SPHERES are placed
#: all at once (one gather of every sphere's link frame); beyond, or for more spheres (mesh
#: covers), link by link (one gather per link, shared by its spheres, only the entries
#: looked at); the two cost the same at ~100-150 rows with one to six links looked at per
#: row on the bundled Panda (62 spheres)
GATHER_ROWS = 96
GATHER_SPHERES = 256


def _sphere_centres(
    scene: SceneArrays, rot, pos, rows: np.ndarray, link: np.ndarray, row: np.ndarray
) -> np.ndarray:
    """The centres (S, R, 3), sphere-major, of the spheres at configurations `rows` (R,),
    base frame (sphere_gaps._apply's arithmetic, t + R₀·x + R₁·y + R₂·z in that order: the
    numbers of sphere_gaps.spheres_of), set for the entries (link, row) given (sorted by
    link, then row), the others left unset (or set, for a few rows: all at once). Read them
    with `spheres_at`."""
    if len(rows) <= GATHER_ROWS and len(scene.radii) <= GATHER_SPHERES:
        # one flat gather (np.take: ~2× faster than indexing by two arrays); t + R₀·x as
        # R₀·x added to t, the same float
        n_links, n = rot.shape[:2]
        which, local = scene.link[:, None] * n + rows[None, :], scene.centres[:, None, :]
        r = np.take(rot.reshape(n_links * n, 3, 3), which, axis=0)  # (S, R, 3, 3)
        out = np.take(pos.reshape(n_links * n, 3), which, axis=0)
        out += r[..., 0] * local[..., 0, None]
        out += r[..., 1] * local[..., 1, None]
        out += r[..., 2] * local[..., 2, None]
        return out
    out = np.empty((len(scene.radii), len(rows), 3))
    if not len(link):
        return out
    starts = np.flatnonzero(np.concatenate(([True], link[1:] != link[:-1])))
    for lo, hi in zip(starts, np.append(starts[1:], len(link))):
        k = link[lo]
        a, b = scene.first[k], scene.first[k + 1]
        if b > a:
            mine = row[lo:hi]
            at = np.searchsorted(rows, mine)
            out[a:b, at] = _apply(rot[k, mine], pos[k, mine], scene.centres[a:b]).swapaxes(0, 1)
    return out


def spheres_at(placed: np.ndarray, sphere: np.ndarray, at: np.ndarray) -> np.ndarray:
    """(K, 3): the centres of spheres `sphere` (K,) at rows `at` (K,) of `placed` (S, R,
    3) (`_sphere_centres`), by one flat gather (np.take: 3-6x faster than indexing by two
    arrays, at 2,000-100,000 entries)."""
    return np.take(placed.reshape(-1, 3), sphere * placed.shape[1] + at, axis=0)
