"""The sphere model's gaps at a sequence of configurations: the spheres placed (`placement`:
per link its rotations, positions, its spheres' swept inflations and its bounding sphere),
their signed gaps to an obstacle shape (`sphere_obstacle_gaps`: closed forms for the
primitives, a mesh through its own sphere cover), per link to an obstacle (`obstacle_gaps`,
`fixed_obstacle_gaps`: the bounding sphere's gap, or near the obstacle its spheres' least)
and per checked link pair (`pair_gaps`). All numbers are elementwise in the configurations:
computing a row alone gives the same float as computing it with all the others.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from trajc.geometry import Mesh, Shape, signed_distance
from trajc.spheres import cover

if TYPE_CHECKING:
    from trajc.cell import Obstacle
    from trajc.link_pairs import Pairs
    from trajc.robot_body import Body


def _apply(rot: np.ndarray, trans: np.ndarray, local: np.ndarray) -> np.ndarray:
    """Points local (m, 3) placed by rotations (K, 3, 3) and translations (K, 3) → (K, m, 3)."""
    out = trans[:, None, :] + rot[:, None, :, 0] * local[None, :, 0, None]
    out += rot[:, None, :, 1] * local[None, :, 1, None]
    out += rot[:, None, :, 2] * local[None, :, 2, None]
    return out


def sphere_centres(b: Body, poses: np.ndarray) -> np.ndarray:
    """Sphere centres (N, n, 3) in the base frame from link poses (N, L, 4, 4) (the model's
    spheres come grouped by link, in link order)."""
    s = b.spheres
    parts = []
    for link in range(len(b.links)):
        local = s.centres[s.link == link]  # (m, 3)
        parts.append(_apply(poses[:, link, :3, :3], poses[:, link, :3, 3], local))
    return np.concatenate(parts, axis=1)


def distance(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """|a − b| over the last axis (of length 3), with broadcasting: √((x·x + y·y) + z·z),
    x, y, z the differences, computed in place (three temporaries, not nine)."""
    x = a[..., 0] - b[..., 0]
    x *= x
    y = a[..., 1] - b[..., 1]
    y *= y
    x += y
    z = a[..., 2] - b[..., 2]
    z *= z
    x += z
    return np.sqrt(x, out=x) if isinstance(x, np.ndarray) else np.sqrt(x)


def sphere_obstacle_gaps(
    shape: Shape, frames: np.ndarray, centres: np.ndarray, radii: np.ndarray
) -> np.ndarray:
    """Signed gaps (N, n) m between spheres (centres (N, n, 3), radii (n,) or (N, n), base
    frame) and an obstacle shape at frames (N, 4, 4): closed forms for the primitives; a
    mesh through its own sphere cover (so a gap ≤ the true one)."""
    if frames.strides[0] == 0 or np.all(frames == frames[0]):  # one pose for all set-points
        shifted = (centres - frames[0, :3, 3]).reshape(-1, 3)
        local = (shifted @ frames[0, :3, :3]).reshape(centres.shape)
    else:
        local = (centres - frames[:, None, :3, 3]) @ frames[:, :3, :3]
    if not isinstance(shape, Mesh):
        return signed_distance(shape, local) - radii
    c, r = cover(shape)
    out = np.full(local.shape[:2], np.inf)
    for k in range(0, len(c), 16):
        d = distance(local[:, :, None, :], c[None, None, k : k + 16])
        out = np.minimum(out, (d - r[k : k + 16]).min(axis=-1))
    return out - radii


#: gaps below margin + this are computed sphere by sphere (above it, the links' bounding
#: spheres' gap is reported: a lower bound), m
DETAIL_BAND = 0.02


@dataclass(frozen=True, slots=True)
class Placement:
    """The sphere model placed at N configurations, link by link (contiguous arrays, the
    layout the gap passes read fastest): rotations `rot` (N, 3, 3) and positions `pos`
    (N, 3) per link, base frame; its spheres' swept inflations `infl` (N, m) m; each
    link's bounding sphere: `centre` (L, N, 3) base frame and `radius` (L, N) m, inflation
    included."""

    rot: tuple[np.ndarray, ...]
    pos: tuple[np.ndarray, ...]
    infl: tuple[np.ndarray, ...]
    centre: np.ndarray
    radius: np.ndarray


def placement(
    b: Body, rots: list[np.ndarray], poss: list[np.ndarray], steps: np.ndarray
) -> Placement:
    """The body at its links' rotations and positions (`link_transforms`), swept by the
    joint steps δ (N, n_chain)."""
    s = b.spheres
    n, n_links = len(steps), len(b.links)
    mine = [np.nonzero(s.link == link)[0] for link in range(n_links)]
    centre = np.empty((n_links, n, 3))
    radius = np.empty((n_links, n))
    bc = b.bound_centres  # (L, 3), link frames
    infl = []
    for link, (rot, pos) in enumerate(zip(rots, poss)):
        c = pos + rot[..., 0] * bc[link, 0] + rot[..., 1] * bc[link, 1]
        c += rot[..., 2] * bc[link, 2]
        centre[link] = c
        # the link's spheres' inflations (a product per link: the same numbers as the
        # whole product's columns, faster), and their largest, sphere by sphere (a
        # reduction over a short axis is slow in numpy)
        own = _product(steps, b.reach[:, mine[link]])  # (N, m)
        infl.append(own)
        largest = np.zeros(n)
        for i in range(own.shape[1]):
            np.maximum(largest, own[:, i], out=largest)
        radius[link] = b.bound_radii[link] + largest
    return Placement(tuple(rots), tuple(poss), tuple(infl), centre, radius)


def _product(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a @ b for b of one or more columns, each column the number a product with more
    columns gives it (numpy takes a one-column product to BLAS's matrix-vector routine,
    whose sums round otherwise)."""
    if b.shape[1] == 1:
        return (a @ np.repeat(b, 2, axis=1))[:, :1]
    return a @ b


def spheres_of(
    b: Body, pl: Placement, link: int, rows: np.ndarray, which: np.ndarray | None = None
):
    """Centres (K, m, 3) and inflated radii (K, m) of a link's spheres (`which` of them,
    indices among the link's, default all) at `rows` (placed there only: elementwise, so
    the same numbers as placing them everywhere)."""
    mine = np.nonzero(b.spheres.link == link)[0]
    infl = pl.infl[link][rows]  # (K, m)
    if which is not None:
        mine, infl = mine[which], infl[:, which]
    c = _apply(pl.rot[link][rows], pl.pos[link][rows], b.spheres.centres[mine])
    return c, b.spheres.radii[mine] + infl


def _fixed(frame: np.ndarray) -> bool:
    """Whether an obstacle's frames (N, 4, 4) are one pose for every set-point."""
    return frame.strides[0] == 0 or bool(np.all(frame == frame[0]))


@dataclass(frozen=True, slots=True)
class LinkGaps:
    """Gaps of a fixed obstacle computed for some (link, row) entries, link by link and in
    row order within a link: `link` (K,), `row` (K,) into the placed configurations,
    `value` (K,) m (as `obstacle_gaps` defines them)."""

    link: np.ndarray
    row: np.ndarray
    value: np.ndarray


def fixed_obstacle_gaps(
    b: Body,
    pl: Placement,
    o: Obstacle,
    frame: np.ndarray,
    extra: np.ndarray,
    margin: float,
    rows: list[np.ndarray],
) -> LinkGaps:
    """`obstacle_gaps` of an obstacle at one pose (`frame` (N, 4, 4), all equal) for the
    rows given per link (sorted), computed as a whole: one signed-distance pass over the
    entries' bounding spheres, then the spheres of the entries within margin +
    DETAIL_BAND, link by link."""
    n = pl.radius.shape[1]
    link = np.repeat(np.arange(len(rows)), [len(r) for r in rows])
    row = np.concatenate(rows) if rows else np.zeros(0, dtype=np.int64)
    flat = link * n + row
    centre = pl.centre.reshape(-1, 3)[flat][None]
    value = sphere_obstacle_gaps(o.shape, frame[:1], centre, pl.radius.reshape(-1)[flat][None])
    value = value[0]
    if extra.any():  # a fixed obstacle's zeros change nothing: skip the pass
        value = value - extra[row]
    near = np.nonzero(value < margin + DETAIL_BAND)[0]
    if len(near):
        bounds = np.searchsorted(link[near], np.arange(len(rows) + 1))
        for k in range(len(rows)):
            sel = near[bounds[k] : bounds[k + 1]]
            if len(sel):
                at = row[sel]
                c, r = spheres_of(b, pl, k, at)
                detail = sphere_obstacle_gaps(o.shape, frame[at], c, r) - extra[at, None]
                value[sel] = detail.min(axis=1)
    return LinkGaps(link, row, value)


def obstacle_gaps(
    b: Body,
    pl: Placement,
    o: Obstacle,
    frame: np.ndarray,
    extra: np.ndarray,
    margin: float,
    rows: list[np.ndarray] | None = None,
) -> np.ndarray:
    """(N, L) per link, m: the gap of its bounding sphere to the obstacle at `frame` (N, 4,
    4), or where that comes within margin + DETAIL_BAND, its spheres' least gap; the
    obstacle's own swept inflation `extra` (N,) subtracted. `rows`: per link, the rows to
    compute (the others are inf; a fixed obstacle only), default all."""
    fixed = _fixed(frame)
    if rows is not None and fixed:
        part = fixed_obstacle_gaps(b, pl, o, frame, extra, margin, rows)
        g = np.full(pl.radius.shape, np.inf)
        g[part.link, part.row] = part.value
        return g.T
    if fixed:
        g = sphere_obstacle_gaps(o.shape, frame[:1], pl.centre, pl.radius)  # (L, N)
    else:  # per set-point poses: (N, L) order
        g = sphere_obstacle_gaps(o.shape, frame, pl.centre.swapaxes(0, 1), pl.radius.T).T
    if extra.any():  # a fixed obstacle's zeros change nothing: skip the pass
        g = g - extra[None, :]
    for link in range(len(b.links)):
        near = np.nonzero(g[link] < margin + DETAIL_BAND)[0]
        if len(near):
            c, r = spheres_of(b, pl, link, near)
            detail = sphere_obstacle_gaps(o.shape, frame[near], c, r) - extra[near, None]
            g[link, near] = detail.min(axis=1)
    return g.T


def pair_gaps(
    b: Body,
    pl: Placement,
    pairs: Pairs,
    rows: list[np.ndarray] | None = None,
    spheres: list[tuple[np.ndarray, np.ndarray] | None] | None = None,
) -> np.ndarray:
    """(N, P) per checked pair, m: its bounding spheres' gap, or where that is below
    DETAIL_BAND, its spheres' least gap. `rows`: per pair, the rows to compute (the others
    are inf), default all; `spheres`: per pair, the sphere pairs (i, j) (indices among each
    link's spheres) that can hold its least gap at those rows (trajc.broadphase's
    `sphere_pairs`; the others are left out of the least), default (None) all."""
    n = pl.centre.shape[1]
    out = np.full((len(pairs.checked), n), np.inf)
    for p, (la, lc) in enumerate(pairs.checked):
        at = np.arange(n) if rows is None else rows[p]
        if not len(at):
            continue
        pick = slice(None) if rows is None else at  # a view where every row is computed
        ca, cc = pl.centre[la, pick], pl.centre[lc, pick]
        least = distance(ca, cc) - pl.radius[la, pick] - pl.radius[lc, pick]
        near = np.nonzero(least < DETAIL_BAND)[0]
        if len(near) and spheres is not None and spheres[p] is not None:
            i, j = spheres[p]  # type: ignore[misc]
            used_a, i = np.unique(i, return_inverse=True)
            used_c, j = np.unique(j, return_inverse=True)
            ca, ra = spheres_of(b, pl, la, at[near], used_a)
            cc, rc = spheres_of(b, pl, lc, at[near], used_c)
            gap = distance(ca[:, i], cc[:, j]) - ra[:, i] - rc[:, j]
            least[near] = gap.min(axis=1)
        elif len(near):
            ca, ra = spheres_of(b, pl, la, at[near])
            cc, rc = spheres_of(b, pl, lc, at[near])
            gap = distance(ca[:, :, None], cc[:, None]) - ra[:, :, None] - rc[:, None]
            least[near] = gap.min(axis=(1, 2))
        out[p, at] = least
    return out.T


def sphere_gaps(
    b: Body,
    poses: np.ndarray,
    steps: np.ndarray,
    obstacles: tuple[Obstacle, ...],
    frames: list[np.ndarray],
    moving: list[np.ndarray],
    pairs: Pairs,
    margin: float,
) -> tuple[list[np.ndarray], np.ndarray]:
    """The sphere model's gaps at N configurations: per obstacle (N, L) per link, and (N, P)
    per checked link pair, m, the swept inflation (`steps` δ (N, n_chain), `moving` (N,) per
    obstacle) subtracted. Broad phase: each link's bounding sphere; its spheres are examined
    only where that comes within margin + DETAIL_BAND (else the bound's gap stands, lower)."""
    rots = [np.ascontiguousarray(poses[:, link, :3, :3]) for link in range(len(b.links))]
    poss = [np.ascontiguousarray(poses[:, link, :3, 3]) for link in range(len(b.links))]
    pl = placement(b, rots, poss, steps)
    link_gaps = [
        obstacle_gaps(b, pl, o, frame, extra, margin)
        for o, frame, extra in zip(obstacles, frames, moving)
    ]
    return link_gaps, pair_gaps(b, pl, pairs)


def least_per_row(found: LinkGaps, n: int, n_links: int) -> tuple[np.ndarray, np.ndarray]:
    """Per row (n,): the least gap of the entries and its link (the first link of the least
    where several tie; inf and 0 where no entry is), as an argmin over the links of the
    (n, L) gaps with inf for entries not computed gives."""
    least = np.full(n, np.inf)
    worst = np.zeros(n, dtype=np.int64)
    bounds = np.searchsorted(found.link, np.arange(n_links + 1))
    for k in range(n_links):
        row, value = found.row[bounds[k] : bounds[k + 1]], found.value[bounds[k] : bounds[k + 1]]
        lower = value < least[row]
        least[row[lower]] = value[lower]
        worst[row[lower]] = k
    return least, worst
