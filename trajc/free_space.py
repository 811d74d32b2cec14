"""The planners' free space (Method I, trajc.roadmap; Method II, trajc.potential): the
collision stage's own model (trajc.collision) on the task's scene arrays
(trajc.scene_arrays, packed for the compiled loops of trajc.scene_kernel) — a configuration
is free when every joint is within its limits, the sphere model keeps the task's margin from
every obstacle and no checked self-collision pair's spheres overlap (`FreeSpace.free`,
batched) — with the metric's lever arms ρ_j and the edge checks' per-link and per-pair
levers (`free_space`), and the resolution Δ edges are checked at (`resolution`; see
trajc.roadmap's docstring for the metric's guarantee).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from trajc import scene_kernel
from trajc.cell import Obstacle, RoadmapSettings
from trajc.link_pairs import Pairs
from trajc.robot import Robot
from trajc.robot_body import Body
from trajc.scene_arrays import SceneArrays, prepare
from trajc.sphere_gaps import DETAIL_BAND
from trajc.station import Station

RESOLUTION_M = 0.005  # largest motion of any sphere point between checked configurations
BATCH = 4096  # configurations per collision batch
TOOL_PIECES = 4  # straight steps a tool's travel along an edge is measured in


@dataclass(frozen=True, slots=True)
class FreeSpace:
    """The collision model of one task, for configurations: the scene's arrays (robot,
    body, obstacles placed in the base frame (a moving station's at its reference time),
    the self-collision pairs: trajc.scene_arrays), the obstacle margin (m), joint limits
    (n_joints,), lever arms ρ (n_joints,) m/rad (the metric's: any sphere's), and per
    link (n_joints, L) and per checked pair (n_joints, P) (`link_lever`, `pair_lever`:
    how far a joint's motion moves the link's spheres, or one link's spheres relative to
    the other's, m/rad; see `free_space`); `tool` (3,) m, the TCP in the tool link's frame,
    whose travel the shortening weighs (`tool_travel`)."""

    scene: SceneArrays
    margin: float
    lower: np.ndarray
    upper: np.ndarray
    lever: np.ndarray
    link_lever: np.ndarray
    pair_lever: np.ndarray
    tool: np.ndarray = field(default_factory=lambda: np.zeros(3))
    kernel: scene_kernel.Packed = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        """The scene packed for the planners' loops (trajc.scene_kernel), once."""
        if self.scene is not None:  # a metric alone (tests) has none
            object.__setattr__(self, "kernel", scene_kernel.pack(self.scene))

    @property
    def robot(self) -> Robot:
        return self.scene.robot

    @property
    def body(self) -> Body:
        return self.scene.body

    @property
    def obstacles(self) -> tuple[Obstacle, ...]:
        return self.scene.obstacles

    @property
    def frames(self) -> np.ndarray:
        """(n_obstacles, 4, 4) base frame."""
        return self.scene.frames

    @property
    def pairs(self) -> Pairs:
        return self.scene.pairs

    def link_gaps(self, q: np.ndarray, reach: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """The sphere model's gaps at configurations q (N, n_joints): (N, n_obstacles, L)
        per obstacle and link, (N, P) per checked self-collision pair, m (a link farther
        than margin + reach + sphere_gaps.DETAIL_BAND from an obstacle, a pair farther
        than DETAIL_BAND apart: its bounding spheres' gap, a lower bound)."""
        return self._gaps(q, self.margin + reach + DETAIL_BAND, DETAIL_BAND)

    def _gaps(self, q: np.ndarray, obstacle_below: float, pair_below: float):
        """trajc.scene_kernel.gaps, BATCH configurations at a time."""
        if len(q) <= BATCH:
            return scene_kernel.gaps(self.kernel, q, obstacle_below, pair_below)
        parts = [
            self._gaps(q[k : k + BATCH], obstacle_below, pair_below)
            for k in range(0, len(q), BATCH)
        ]
        return np.concatenate([o for o, _ in parts]), np.concatenate([p for _, p in parts])

    def gaps(
        self, q: np.ndarray, decide: bool = False
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per configuration (N,): least obstacle gap (m), index of that obstacle, least
        self-collision gap (m) of the sphere model; inf where there is none. `decide`: the
        spheres looked at only where a link's bound is below the margin (a pair's below
        0), enough to tell whether the configuration is free (elsewhere the bounds' gaps,
        lower, stand in for the band `link_gaps` details)."""
        if decide:
            per_link, pair_gaps = self._gaps(q, self.margin, 0.0)
        else:
            per_link, pair_gaps = self.link_gaps(q)
        n = len(q)
        if per_link.shape[1] and per_link.shape[2]:
            least = per_link.min(axis=2)
            obstacle, which = least.min(axis=1), least.argmin(axis=1)
        else:
            obstacle, which = np.full(n, np.inf), np.zeros(n, dtype=np.int64)
        own = pair_gaps.min(axis=1) if pair_gaps.shape[1] else np.full(n, np.inf)
        return obstacle, which, own

    def within_limits(self, q: np.ndarray) -> np.ndarray:
        return np.all((q >= self.lower) & (q <= self.upper), axis=1)

    def free(self, q: np.ndarray) -> np.ndarray:
        """(N,) bool: within the joint limits, margin kept from every obstacle, no self
        contact (sphere model): `gaps(q, decide=True)`'s answer, each configuration looked
        at only until it is known to collide (trajc.scene_kernel.free), BATCH at a time."""
        parts = [
            scene_kernel.free(self.kernel, q[k : k + BATCH], self.margin)
            for k in range(0, len(q), BATCH)
        ]
        inside = np.concatenate(parts) if parts else np.zeros(0, dtype=bool)
        return self.within_limits(q) & inside

    def distance(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """The metric d (bound on any sphere point's motion, m) between rows of a and b."""
        return np.abs(a - b) @ self.lever

    def tool_travel(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """(K,) m: how far the tool point (`tool`, the TCP) moves along the straight edge
        from each row of a to the same row of b (K, n_joints), over TOOL_PIECES steps."""
        return scene_kernel.tool_travel(self.kernel, a, b, self.tool, TOOL_PIECES)


def free_space(
    robot: Robot,
    body: Body,
    obstacles: tuple[Obstacle, ...],
    station: Station,
    pairs: Pairs,
    margin: float,
    lower: np.ndarray,
    upper: np.ndarray,
    tool: np.ndarray | None = None,
) -> FreeSpace:
    """The free space of a task (`tool`: the TCP in the tool link's frame, m, (3,); None:
    the tool link's origin); ρ_j per actuated joint from the body's reach (a mimic
    joint's lever counts on its leader, times its multiplier): the largest of any sphere
    (the metric's), of each link's spheres, and per checked pair of the later link's
    spheres about the joints after the earlier link's frame (the joints before it move
    both links together: they change no gap between them)."""
    reach = body.reach  # (n_chain, S)
    per_link = np.zeros((len(robot.chain), len(body.links)))
    for link in range(len(body.links)):
        mine = body.spheres.link == link
        if mine.any():
            per_link[:, link] = reach[:, mine].max(axis=1)
    per_pair = np.zeros((len(robot.chain), len(pairs.checked)))
    for p, (a, c) in enumerate(pairs.checked):
        first = int(min(body.frame[a], body.frame[c]))
        later = c if body.frame[c] >= body.frame[a] else a
        per_pair[first:, p] = per_link[first:, later]
    anywhere = reach.max(axis=1) if reach.shape[1] else np.zeros(len(robot.chain))
    lever = _per_actuated(robot, anywhere[:, None])[:, 0]
    lever = np.where(lever > 0, lever, 1e-3)  # a joint moving no sphere still moves
    scene = prepare(robot, body, obstacles, pairs, station)
    if scene.obstacles:
        scene = replace(scene, cleared=cleared_still_links(scene, margin))
    return FreeSpace(
        scene,
        margin,
        lower,
        upper,
        lever,
        _per_actuated(robot, per_link),
        _per_actuated(robot, per_pair),
        np.zeros(3) if tool is None else np.array(tool, dtype=np.float64).reshape(3),
    )


def cleared_still_links(scene: SceneArrays, margin: float) -> np.ndarray:
    """(O, L) bool: the (obstacle, link) pairs whose gap no configuration changes (a link
    that no chain joint moves, an obstacle that does not move with the station) and that
    the exact geometry keeps `margin` apart. Their sphere gap is the same everywhere, and
    it is looser than the geometry: a UR10's base_link, 20 mm above the floor by the exact
    geometry, was 5.89 mm by its spheres, so every configuration was "not free" within a
    10 mm margin, while the trajectory check (which confirms on the exact geometry) passes
    the same motion. Such a pair is left out of the planners' gaps; one closer than the
    margin stays, and then no configuration is free, as none is."""
    from trajc.exact import ExactDistance
    from trajc.robot_body import link_poses

    robot, body = scene.robot, scene.body
    moving_joint = [robot.joint(name).kind != "fixed" for name in robot.chain]
    still = [
        link
        for link in range(len(body.links))
        if scene.first[link + 1] > scene.first[link] and not any(moving_joint[: body.frame[link]])
    ]
    cleared = np.zeros((len(scene.obstacles), len(body.links)), dtype=bool)
    if not still:
        return cleared
    exact = ExactDistance(body)
    poses = link_poses(robot, body, np.zeros((1, robot.n_joints)))[0]
    for o, obstacle in enumerate(scene.obstacles):
        if scene.moving[o]:
            continue
        for link in still:
            cleared[o, link] = (
                exact.to_obstacle(link, poses[link], obstacle, scene.frames[o]) >= margin
            )
    return cleared


def _per_actuated(robot: Robot, per_chain: np.ndarray) -> np.ndarray:
    """Levers (n_chain, K) of the chain joints as levers (n_joints, K) of the actuated ones
    (a mimic joint's on its leader, times |multiplier|)."""
    index = {name: k for k, name in enumerate(robot.actuated)}
    out = np.zeros((robot.n_joints, per_chain.shape[1]))
    for c, name in enumerate(robot.chain):
        joint = robot.joint(name)
        if joint.mimic is not None:
            out[index[joint.mimic.leader]] += abs(joint.mimic.multiplier) * per_chain[c]
        elif name in index:
            out[index[name]] += per_chain[c]
    return out


def resolution(settings: RoadmapSettings, margin: float) -> float:
    if settings.resolution > 0:
        return settings.resolution
    return min(margin, RESOLUTION_M) if margin > 0 else RESOLUTION_M
