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
`collision.sphere_gaps` reports for the link in the block (its bound's or its spheres'), and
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
from trajc.collision import (
    Body,
    Obstacle,
    Pairs,
    _distance,
    link_poses,
    sphere_obstacle_gaps,
)
from trajc.robot import Robot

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
        gap = _distance(centre[:, la], centre[:, lc]) - radius[:, la] - radius[:, lc]
        per_pair[:, p] = gap - SLACK
    return Bounds(starts, stops, ref, per_obstacle, per_pair)


def culled(
    lower: np.ndarray, segment: np.ndarray, bb: Bounds, upper: np.ndarray, floor: float
) -> np.ndarray:
    """(S, K) bool: which parts (links of an obstacle, or checked pairs) can be left out of
    a target's pass in which segment: where their bound over the segment's blocks (`lower`
    (n_blocks, K)) exceeds `upper` (S,), a gap the target reaches in the segment (so they
    cannot hold its least gap), and is at least `floor` (so they hold no contact either).
    `segment` (N,): each row's segment index, S − 1 the largest."""
    first, last = segment[bb.starts], segment[bb.stops - 1]
    out = np.zeros((len(upper), lower.shape[1]), dtype=bool)
    for s in range(int(segment[0]), int(segment[-1]) + 1):  # rows run in segment order
        blocks = (first <= s) & (last >= s)
        least = lower[blocks].min(axis=0)
        out[s] = (least > upper[s]) & (least >= floor)
    return out


def segment_upper(values: np.ndarray, rows: np.ndarray, segment: np.ndarray, n: int):
    """(n,) per segment: the least of `values` (exact gaps of the target at `rows`); inf
    for a segment none of the rows falls in."""
    out = np.full(n, np.inf)
    np.minimum.at(out, segment[rows], values)
    return out
