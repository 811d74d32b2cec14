"""Broad phase over a sequence of configurations (a trajectory's set-points, an edge's
checked configurations): lower bounds, per block of consecutive configurations, of every
link's gap to each obstacle and of every checked link pair's gap, from the forward
kinematics of one reference configuration per block.

Bound (the lever-arm argument of trajc.collision): between two configurations of the chain,
a point at distance ≤ ρ_j from joint j's axis moves at most Σ_j ρ_j·|Δq_j|. Body.bound_reach
holds ρ of each link's bounding-sphere centre, so within a block the centre stays within
M = max_k Σ_j ρ_j·|q_j(k) − q_j(ref)| of where it is at the block's reference configuration;
the ball about that point of radius R + M + I (R the bounding radius, I the largest swept
inflation of the link's spheres in the block) contains the link's inflated spheres at every
configuration of the block. Signed distances are 1-Lipschitz, so that ball's gap to an
obstacle (less the obstacle's own largest inflation in the block) is at most every gap
`sphere_gaps.sphere_gaps` reports for the link in the block (its bound's or its spheres'), and
the gap between two such balls at most the pair's. A block whose bounds clear the
thresholds cannot hold a contact, and a least clearance lies in a block whose bound does not
exceed it: exact (sphere model) gaps are needed only there.

Obstacles whose pose changes over the sequence get bound −inf (their blocks are always
examined).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from trajc._frozen import readonly
from trajc.cell import Obstacle
from trajc.link_pairs import Pairs
from trajc.robot import Robot
from trajc.robot_body import Body, link_poses
from trajc.sphere_gaps import (
    Placement,
    distance,
    fixed_obstacle_gaps,
    pair_gaps,
    sphere_obstacle_gaps,
    spheres_of,
)

BLOCK = 16  # configurations per block
SLACK = 1e-9  # m taken off every bound: rounding never lifts a bound above a gap


@dataclass(frozen=True, slots=True)
class Bounds:
    """Blocks of rows [starts[i], stops[i]) with reference row ref[i]; lower bounds (m) of
    the sphere model's gaps within each: `obstacle` (n_obstacles, n_blocks, L) per link,
    `pair` (n_blocks, P) per checked pair."""

    starts: np.ndarray
    stops: np.ndarray
    ref: np.ndarray  # (n_blocks,) each block's reference row
    obstacle: np.ndarray
    pair: np.ndarray

    def __post_init__(self) -> None:
        for name in ("starts", "stops", "ref"):
            index = np.array(getattr(self, name), dtype=np.int64, copy=True)
            index.setflags(write=False)
            object.__setattr__(self, name, index)
        for name in ("obstacle", "pair"):
            object.__setattr__(self, name, readonly(getattr(self, name)))


def link_inflation(b: Body, steps: np.ndarray) -> np.ndarray:
    """The largest swept inflation (N, L) of each link's spheres, m, from the joint steps
    δ (N, n_chain) (see collision.swept_steps)."""
    infl = steps @ b.reach
    out = np.zeros((len(steps), len(b.links)))
    for link in range(len(b.links)):
        mine = b.spheres.link == link
        if mine.any():
            out[:, link] = infl[:, mine].max(axis=1)
    return out


def bounds(
    robot: Robot,
    b: Body,
    q: np.ndarray,
    inflation: np.ndarray,
    obstacles: tuple[Obstacle, ...],
    frames: list[np.ndarray],
    moving: list[np.ndarray],
    pairs: Pairs,
    centres: np.ndarray | None = None,
    block: int = BLOCK,
) -> Bounds:
    """Lower bounds per block (see the module docstring) for configurations q (N,
    n_joints) in sequence, each link's swept inflation (N, L) m, obstacle frames (N, 4, 4)
    and inflations (N,) m; `centres` (L, N, 3): the links' bounding-sphere centres where
    already placed (else placed here at the reference configurations)."""
    n = len(q)
    starts = np.arange(0, n, block)
    stops = np.minimum(starts + block, n)
    ref = (starts + stops - 1) // 2
    values = robot.chain_values(q)
    rows_ref = np.repeat(ref, stops - starts)  # each row's block's reference row
    motion = np.abs(values - values[rows_ref]) @ b.bound_reach  # (N, L), m
    motion = np.where(np.isnan(motion), np.inf, motion)  # 0·inf: a joint of unbounded travel
    radius = b.bound_radii + np.maximum.reduceat(motion + inflation, starts, axis=0)
    if centres is not None:
        centre = centres[:, ref].swapaxes(0, 1)  # (n_blocks, L, 3)
    else:
        poses = link_poses(robot, b, q[ref])
        rot, bc = poses[..., :3, :3], b.bound_centres
        centre = poses[..., :3, 3] + rot[..., 0] * bc[:, 0, None] + rot[..., 1] * bc[:, 1, None]
        centre += rot[..., 2] * bc[:, 2, None]
    per_obstacle = np.empty((len(obstacles), len(starts), len(b.links)))
    for k, (o, frame, extra) in enumerate(zip(obstacles, frames, moving)):
        if not (frame.strides[0] == 0 or np.all(frame == frame[0])):
            per_obstacle[k] = -np.inf
            continue
        fixed = np.broadcast_to(frame[0], (len(starts), 4, 4))
        gap = sphere_obstacle_gaps(o.shape, fixed, centre, radius)
        per_obstacle[k] = gap - np.maximum.reduceat(extra, starts)[:, None] - SLACK
    per_pair = np.empty((len(starts), len(pairs.checked)))
    for p, (la, lc) in enumerate(pairs.checked):
        gap = distance(centre[:, la], centre[:, lc]) - radius[:, la] - radius[:, lc]
        per_pair[:, p] = gap - SLACK
    return Bounds(starts, stops, ref, per_obstacle, per_pair)


def culled(
    lower: np.ndarray, segment: np.ndarray, bb: Bounds, upper: np.ndarray, floor: float
) -> np.ndarray:
    """(n_blocks, K) bool: which parts (links of an obstacle, or checked pairs) can be left
    out of a target's pass in which block: where their bound over the block (`lower`
    (n_blocks, K)) exceeds `upper` (S,), a gap the target reaches in the segment, for every
    segment the block's rows lie in (so they cannot hold a segment's least gap, nor tie
    with it), and is at least `floor` (so they hold no contact either). `segment` (N,):
    each row's segment index, in order."""
    highest = np.maximum.reduceat(upper[segment], bb.starts)  # (n_blocks,)
    return (lower > highest[:, None]) & (lower >= floor)


def sphere_pairs(
    b: Body, pl: Placement, values: np.ndarray, bb: Bounds, pair: tuple[int, int]
) -> tuple[np.ndarray, np.ndarray]:
    """The sphere pairs (i, j) (indices among the links' spheres, (K,) each) of a checked
    link pair that can hold the pair's least sphere gap at some row of the blocks: the
    others are left out of it (they cannot be the least, nor tie with it).

    In the frame of the link whose chain frame comes first (f), the other link's sphere j
    moves between a block's reference row r and its row k by at most
    M_j(k) = Σ_{joints ≥ f} ρ_j·|Δq| (the joints before f move both links together). With
    D_ij = |c_i(r) − c_j(r)| − r_i − r_j, sphere pair ij's gap at k (swept inflations I
    subtracted) lies in [D_ij − M − I_i − I_j, D_ij + M]; a pair whose lower end over the
    block exceeds the least upper end over the pairs is never the least there."""
    la, lc = pair
    s = b.spheres
    ia, ic = np.nonzero(s.link == la)[0], np.nonzero(s.link == lc)[0]
    ref = bb.ref
    ca, _ = spheres_of(b, pl, la, ref)
    cc, _ = spheres_of(b, pl, lc, ref)
    d = distance(ca[:, :, None], cc[:, None]) - s.radii[ia, None] - s.radii[None, ic]
    first = int(min(b.frame[la], b.frame[lc]))
    c_moves = bool(b.frame[lc] >= b.frame[la])  # whose spheres move relative to the other
    rows_ref = np.repeat(ref, bb.stops - bb.starts)
    step = np.abs(values[:, first:] - values[rows_ref, first:])
    motion = step @ b.reach[first:, ic if c_moves else ia]  # (N, m)
    motion = np.where(np.isnan(motion), np.inf, motion)
    motion = np.maximum.reduceat(motion, bb.starts, axis=0)  # (n_blocks, m)
    m = motion[:, None, :] if c_moves else motion[:, :, None]
    infl_a = np.maximum.reduceat(pl.infl[la], bb.starts, axis=0)  # (n_blocks, m_a)
    infl_c = np.maximum.reduceat(pl.infl[lc], bb.starts, axis=0)
    lower = d - m - infl_a[:, :, None] - infl_c[:, None, :] - SLACK
    upper = (d + m).min(axis=(1, 2))
    i, j = np.nonzero((lower <= upper[:, None, None]).any(axis=0))
    return i, j


def segment_upper(values: np.ndarray, rows: np.ndarray, segment: np.ndarray, n: int):
    """(n,) per segment: the least of `values` (exact gaps of the target at `rows`); inf
    for a segment none of the rows falls in."""
    out = np.full(n, np.inf)
    np.minimum.at(out, segment[rows], values)
    return out


class Passes:
    """Which rows of a chunk of set-points each link (per obstacle) and each checked pair
    must be computed at: a part is left out of a block where its bound there exceeds a gap
    the target is seen to reach in the block's segment (computed exactly at the blocks'
    reference rows, for the part whose bound is the least in each block) and clears the
    threshold (margin; 0 for pairs). What is left out is then neither a contact nor the
    segment's least gap, nor tied with it: the reported clearances and contacts are those
    of computing every part everywhere. A pair's spheres are further narrowed to the
    sphere pairs that can hold its least (`sphere_pairs`)."""

    def __init__(self, robot, b, q, pl, obstacles, frames, extras, pairs, owner) -> None:
        self.b, self.pl, self.pairs = b, pl, pairs
        self.obstacles, self.frames, self.extras = obstacles, frames, extras
        self.segment = owner - owner[0]
        self.n_segments = int(self.segment[-1]) + 1
        self.values = robot.chain_values(q)
        inflation = (pl.radius - b.bound_radii[:, None]).T
        self.bb = bounds(
            robot, b, q, inflation, obstacles, frames, extras, pairs, centres=pl.centre
        )

    def _rows(
        self, lower: np.ndarray, seen: np.ndarray, at: np.ndarray, floor: float
    ) -> list[np.ndarray]:
        """Per part, the rows to compute, from its bounds (n_blocks, K) and gaps `seen` of
        the target at rows `at`."""
        bb = self.bb
        upper = segment_upper(seen, at, self.segment, self.n_segments)
        cull = culled(lower, self.segment, bb, upper, floor)  # (n_blocks, K)
        keep = np.repeat(~cull, bb.stops - bb.starts, axis=0)  # (N, K)
        return [np.nonzero(keep[:, k])[0] for k in range(lower.shape[1])]

    def _nearest(self, lower: np.ndarray) -> list[np.ndarray]:
        """Per part, the reference rows of the blocks where its bound is the least of all
        parts' (where the target's gap is seen: one part per block)."""
        nearest = lower.argmin(axis=1)
        return [self.bb.ref[nearest == k] for k in range(lower.shape[1])]

    def obstacle_rows(self, margin: float) -> list[list[np.ndarray] | None]:
        """Per obstacle, per link the rows to compute (None: all, a moving obstacle)."""
        out: list[list[np.ndarray] | None] = []
        for k, o in enumerate(self.obstacles):
            lower = self.bb.obstacle[k]
            if not np.isfinite(lower).all():
                out.append(None)
                continue
            seen = fixed_obstacle_gaps(
                self.b, self.pl, o, self.frames[k], self.extras[k], margin, self._nearest(lower)
            )
            out.append(self._rows(lower, seen.value, seen.row, margin))
        return out

    def pair_rows(self) -> list[np.ndarray]:
        """Per checked pair, the rows to compute."""
        at = self._nearest(self.bb.pair)
        gaps = pair_gaps(self.b, self.pl, self.pairs, at)
        seen = np.concatenate([gaps[rows, p] for p, rows in enumerate(at)])
        return self._rows(self.bb.pair, seen, np.concatenate(at), 0.0)

    def sphere_pairs(self, rows: list[np.ndarray]) -> list[tuple[np.ndarray, np.ndarray] | None]:
        """Per checked pair with rows to compute, the sphere pairs that can hold its least
        gap there (trajc.broadphase.sphere_pairs)."""
        return [
            sphere_pairs(self.b, self.pl, self.values, self.bb, pair) if len(r) else None
            for pair, r in zip(self.pairs.checked, rows)
        ]
