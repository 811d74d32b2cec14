"""The cell as a task describes it, plain data: its obstacles (`obstacles:`), how the motion
is checked against them and against itself (`collision:`, trajc.collision) and how via
points are planned around them (`roadmap:`, trajc.roadmap and trajc.potential).

trajc.task builds these; the modules that use them import them from here, so that a task
without obstacles loads none of the collision and planning code (its sphere model, scene
arrays, edge checks and shortening: ~50–90 ms of every process)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from trajc._frozen import readonly
from trajc.errors import Span
from trajc.geometry import Shape

SELF_SAMPLES = 2000  # random configurations of the self-collision pair rule (`collision:`)
NODES = 600  # roadmap samples at most (before the collision check)
NEIGHBOURS = 12  # roadmap edges per node (k nearest)
SEED = 0  # of the roadmap's samples


@dataclass(frozen=True, slots=True)
class Obstacle:
    """A solid in the cell: `shape` at `pose` (4, 4) in the station frame (frame "station",
    at the station's reference time) or the base frame ("base"); `attached`: it moves with
    the station."""

    name: str
    shape: Shape
    pose: np.ndarray
    frame: str
    attached: bool
    span: Span

    def __post_init__(self) -> None:
        object.__setattr__(self, "pose", readonly(self.pose))


@dataclass(frozen=True, slots=True)
class CollisionSettings:
    """`collision:` — margin m (obstacles); self: check self-collision; ignore / check: link
    pairs to leave out / to check whatever the sampling says; seed and samples of the
    sampling rule."""

    margin: float = 0.0
    self_check: bool = True
    ignore: tuple[tuple[str, str], ...] = ()
    check: tuple[tuple[str, str], ...] = ()
    seed: int = 0
    samples: int = SELF_SAMPLES
    span: Span | None = None


@dataclass(frozen=True, slots=True)
class RoadmapSettings:
    """`roadmap:` — samples (at most: the first roadmap has trajc.roadmap's FIRST_NODES,
    doubled while no path is found), neighbours per node, the seed of the samples, Δ (m; 0:
    from the margin, see trajc.roadmap's docstring)."""

    nodes: int = NODES
    neighbours: int = NEIGHBOURS
    seed: int = SEED
    resolution: float = 0.0
