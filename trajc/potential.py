"""Method II of way-point generation: gradient descent in joint space on an attractive
potential toward the goal plus repulsive potentials from the obstacles and the robot itself.

    U(q) = U_att(q) + η·Σ_{o,l} φ(g_ol(q) − margin) + η·Σ_p φ(g_p(q))
    U_att = |q − q_g|_W  (conic: a pull of the same strength near the goal as far from it)
    φ(d) = ½·(1/d − 1/d₀)² for 0 < d < d₀, 0 beyond (∞ at and below 0); d₀ = INFLUENCE_M
    for the obstacles, collision.DETAIL_BAND for the self pairs

|x|_W = |W·x| with W = diag(ρ) the lever arms of trajc.roadmap's metric (m per rad); g_ol the
sphere model's gap of link l to obstacle o, g_p that of self-collision pair p (trajc.collision,
the same model as the collision stage). ∇U by central differences in joint space, the 2n + 1
configurations of a step evaluated in one batch; within d₀ every gap is the spheres' own
(the collision model's broad phase reaches that far), so U is continuous.

Step control: each step moves Δ (trajc.roadmap's resolution, metric length) along −∇U
normalised in the metric, clipped to the joint limits; a step that is not free or does not
lower U is halved (down to Δ/64), a good one lets it grow back to Δ. So consecutive
configurations are at most Δ apart and each is checked: the path holds the same guarantee as
a roadmap edge. Every CONNECT_EVERY steps (and within Δ of the goal) the straight edge to the
goal is tried (checked like a roadmap edge): the repulsion of an obstacle near the goal need
not hold the descent off it. The descent ends at the goal, or in a
local minimum: no progress toward the goal (the least distance to it not improved by Δ)
over WINDOW steps, or the step shrunk to its least. The path found is shortened like the
roadmap's (trajc.shortcut, checked edges).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from trajc.cell import SEED, RoadmapSettings
from trajc.edge_checks import edges_free
from trajc.free_space import FreeSpace, resolution
from trajc.shortcut import shortcut
from trajc.sphere_gaps import DETAIL_BAND

INFLUENCE_M = 0.05  # d₀: the distance at which an obstacle starts to push
ETA = 2e-4  # η, m²: the repulsion's weight against the pull (U in m)
WINDOW = 60  # steps without progress toward the goal: a local minimum
MAX_STEPS = 4000
DIFF_RAD = 1e-5  # finite-difference step of ∇U, rad (m for a prismatic joint)
CONNECT_EVERY = 10  # steps between tries of the straight edge to the goal


@dataclass(frozen=True, slots=True)
class Descent:
    """path (k, n_joints) from start to goal, shortened (empty where it stopped); raw: the
    descent's configurations; steps taken, configurations checked; where it stopped:
    `stuck` (n_joints,) a local minimum, its distance to the goal (metric, m), the
    obstacles nearest there (name, sphere gap m), closest first, and what else pushes or
    holds it there: the joints at a limit (indices), and the self-collision pair nearest
    within the repulsion's reach (DETAIL_BAND: its links' indices into Body.links, gap m)."""

    path: np.ndarray
    raw: np.ndarray
    steps: int
    checked: int
    stuck: np.ndarray | None = None
    remaining: float = 0.0
    nearest: tuple[tuple[str, float], ...] = ()
    failure: str = ""
    at_limit: tuple[int, ...] = ()
    own_pair: tuple[int, int, float] | None = None


def _repulsion(d: np.ndarray, reach: float) -> np.ndarray:
    """φ(d) elementwise with d₀ = reach (see the module docstring), summed over all axes
    but the first."""
    inv = np.where(d > 0, 1.0 / np.maximum(d, 1e-300), np.inf)
    phi = np.where(d < reach, 0.5 * (inv - 1.0 / reach) ** 2, 0.0)
    return phi.reshape(len(d), -1).sum(axis=1)


def potential(fs: FreeSpace, q: np.ndarray, goal: np.ndarray) -> np.ndarray:
    """U (N,) at configurations q (N, n_joints), m."""
    attract = np.linalg.norm((q - goal) * fs.lever, axis=1)
    per_link, pairs = fs.link_gaps(q, INFLUENCE_M)
    repel = _repulsion(per_link - fs.margin, INFLUENCE_M) + _repulsion(pairs, DETAIL_BAND)
    return attract + ETA * repel


def descend(
    fs: FreeSpace, start: np.ndarray, goal: np.ndarray, settings: RoadmapSettings
) -> Descent:
    """The descent from start to goal (see the module docstring)."""
    delta = resolution(settings, fs.margin)
    n = len(start)
    ends_free = fs.free(np.stack([start, goal]))
    if not ends_free.all():
        which = " and ".join(s for s, ok in zip(("start", "goal"), ends_free) if not ok)
        return Descent(np.empty((0, n)), np.empty((0, n)), 0, 2, failure=which)
    direct, checked = edges_free(fs, [(start, goal)], delta)
    if direct[0]:
        return Descent(np.stack([start, goal]), np.stack([start, goal]), 0, checked)
    eye = np.eye(n) * DIFF_RAD
    q = start.copy()
    path = [q]
    u = float(potential(fs, q[None], goal)[0])
    step = delta
    best = np.inf
    since = 0
    steps = 0
    while steps < MAX_STEPS:
        remaining = float(fs.distance(q[None], goal[None])[0])
        if remaining <= delta or steps % CONNECT_EVERY == 0:
            ok, count = edges_free(fs, [(q, goal)], delta)
            checked += count
            if ok[0]:
                path.append(goal)
                raw = np.array(path)
                short, count = shortcut(fs, raw, delta, SEED)
                return Descent(short, raw, steps, checked + count)
        if remaining < best - delta:
            best, since = remaining, 0
        else:
            since += 1
        if since > WINDOW or step < delta / 64:
            return _stuck(fs, np.array(path), q, remaining, steps, checked)
        around = potential(fs, np.concatenate([q + eye, q - eye]), goal)
        checked += 2 * n
        grad = (around[:n] - around[n:]) / (2 * DIFF_RAD)
        if not np.all(np.isfinite(grad)):
            return _stuck(fs, np.array(path), q, remaining, steps, checked)
        # steepest descent in the metric: Δq ∝ W⁻²·∇U, scaled to a metric length `step`
        direction = -grad / fs.lever**2
        length = float(np.abs(direction) @ fs.lever)
        if length == 0:
            return _stuck(fs, np.array(path), q, remaining, steps, checked)
        candidate = np.clip(q + direction * (step / length), fs.lower, fs.upper)
        uc = float(potential(fs, candidate[None], goal)[0])
        checked += 1
        steps += 1
        if np.isfinite(uc) and uc < u and fs.free(candidate[None])[0]:
            q, u = candidate, uc
            path.append(q)
            step = min(delta, step * 2)
        else:
            step /= 2
    remaining = float(fs.distance(q[None], goal[None])[0])
    return _stuck(fs, np.array(path), q, remaining, steps, checked)


def _stuck(fs: FreeSpace, raw, q, remaining: float, steps: int, checked: int) -> Descent:
    """The local minimum at q, with what stands around it (see `Descent`): the repulsion
    has three sources, and the obstacles are not always the one that holds it (PR2's arms
    stopped against each other and a joint limit, its message named only 'post' 154 mm
    away)."""
    per_link, pair_gaps = fs.link_gaps(q[None])
    least = per_link[0].min(axis=1) if per_link.shape[2] else np.full(len(fs.obstacles), np.inf)
    order = np.argsort(least, kind="stable")[:2]
    nearest = tuple((fs.obstacles[k].name, float(least[k])) for k in order)
    at_limit = tuple(int(j) for j in np.nonzero((q <= fs.lower) | (q >= fs.upper))[0])
    own_pair = None
    if pair_gaps.shape[1] and pair_gaps[0].min() < DETAIL_BAND:
        k = int(np.argmin(pair_gaps[0]))
        a, b = fs.pairs.checked[k]
        own_pair = (a, b, float(pair_gaps[0, k]))
    empty = np.empty((0, len(q)))
    return Descent(
        empty, raw, steps, checked, q, remaining, nearest, "local minimum", at_limit, own_pair
    )
