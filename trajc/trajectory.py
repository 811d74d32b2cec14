"""The compiled trajectory: one piecewise-polynomial curve plus the segment table over it."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from trajc import rotations
from trajc.errors import Span
from trajc.modes import Constraint, Orientation, Space
from trajc.piecewise import Piecewise, Sampler
from trajc.schemes import Scheme


@dataclass(frozen=True, slots=True)
class CartesianStats:
    """What IK met along a Cartesian segment's set-points: largest pose errors (m, rad, by
    numpy FK), the smallest singular value of the reach-scaled Jacobian and the smallest
    manipulability with their times (s), the largest deviation of the cubic Hermite pieces
    from exact IK between knots (m, rad of the TCP), and the path's length and angle."""

    position_error: float
    orientation_error: float
    sigma_min: float
    sigma_time: float
    manipulability: float
    manipulability_time: float
    knot_deviation_position: float
    knot_deviation_orientation: float
    length: float
    angle: float
    start_pose: tuple[float, ...]  # TCP xyz + quaternion wxyz, station frame
    end_pose: tuple[float, ...]
    orientation: Orientation = Orientation.SLERP
    constraint: Constraint = Constraint.FULL  # what IK held
    timing: Piecewise | None = None  # s(t), 0 → 1 over the segment, absolute time
    blend_half_widths: tuple[float, float] | None = None  # lspb runs: at its start and end, s
    via_passing: tuple[float, float] | None = None  # closest approach to its end via: m, rad
    # where a `blend: {radius}` bounds the blend at its end via: the radius (m), and the
    # tool's linear acceleration in that blend (m/s², above the run's where the radius binds)
    blend_radius: float | None = None
    blend_acceleration: float | None = None
    path: str = "line"  # or "hold": the tool stays still relative to the station
    # jerk-limited lspb windows: the jerk phase of the windows at its start and end, s
    blend_jerk_times: tuple[float, float] | None = None


def path_ends(
    start: np.ndarray, end: np.ndarray, orientation: Orientation, constraint: Constraint
) -> dict:
    """The CartesianStats fields of a segment's geometry from its end poses (4, 4): length
    (m), angle (rad, as IK sees it), the poses as tuples, orientation and constraint."""
    return {
        "length": float(np.linalg.norm(end[:3, 3] - start[:3, 3])),
        "angle": float(rotations.turn(start[None], end[None], constraint)[0]),
        "start_pose": rotations.pose_tuple(start),
        "end_pose": rotations.pose_tuple(end),
        "orientation": orientation,
        "constraint": constraint,
    }


@dataclass(frozen=True, slots=True)
class TimeOptimalInfo:
    """A time-optimal segment: its stretch of the run's chord-length path (s0, s1 of
    `length`, m or rad), the user's duration bound (NaN: none) and which constraint binds
    where: (s_from, s_to, what) intervals."""

    s0: float
    s1: float
    length: float
    bound: float
    active: tuple[tuple[float, float, str], ...]
    joint_pieces: str = "degree-6 pieces"  # what they are (`Profile.pieces`)
    parameterisation: str = (
        "chord length: s is the joint-space distance along the C2 spline through the run's points"
    )


@dataclass(frozen=True, slots=True)
class PhaseRow:
    """One double-S profile of a segment: `axis` ("line": the normalised profile s: 0 → 1
    every joint follows along the straight line; else a joint's name), its seven phase
    durations (s) and what limit each phase runs at ("" for a phase of zero length): the
    limits divided by limit_scale, its square and cube (λ > 1: a given duration longer than
    the least, the least profile under limits scaled down uniformly in time)."""

    axis: str
    durations: tuple[float, ...]
    binding: tuple[str, ...]
    limit_scale: float = 1.0


@dataclass(frozen=True, slots=True)
class ScurveInfo:
    """A jerk-limited (double-S) segment: `sync` "phase" (one row, the line's profile),
    "time" (one row per joint, leaving the line between the ends) or "path" (one row, a
    Cartesian segment's timing law s: 0 → 1)."""

    sync: str
    rows: tuple[PhaseRow, ...]


@dataclass(frozen=True, slots=True)
class SegmentInfo:
    """Segment `index` runs from way-point `start` to way-point `end` over [t0, t1] s.

    span: where the target way-point was written (its options define the segment)."""

    index: int
    start: str
    end: str
    t0: float
    t1: float
    space: Space
    scheme: Scheme
    span: Span | None = None
    cartesian: CartesianStats | None = None
    space_auto: str = ""  # with `space: auto`: why `space` was chosen
    stop: str = ""  # why the motion stops at its end way-point inside Cartesian motion
    time_optimal: TimeOptimalInfo | None = None
    scurve: ScurveInfo | None = None

    @property
    def label(self) -> str:
        return f"segment {self.index + 1} '{self.start}'→'{self.end}'"


@dataclass(frozen=True, slots=True)
class Trajectory:
    """joints: actuated joint names, chain order; curve: all joints, breaks at every way-point
    time (no piece straddles a way-point); segments: in time order, covering the curve;
    rate: the controller rate its set-points are written at."""

    robot: str
    joints: tuple[str, ...]
    curve: Piecewise
    segments: tuple[SegmentInfo, ...]
    rate: float  # the controller's set-points per second, Hz

    @property
    def duration(self) -> float:
        return self.curve.end

    def sample(self, t: np.ndarray, order: int = 0) -> np.ndarray:
        """Derivative `order` at times t (n,) s → (n, n_joints); held constant past the end."""
        return self.samples(t, (order,))[0]

    def samples(
        self, t: np.ndarray, orders: Sequence[int], sampler: Sampler | None = None
    ) -> tuple[np.ndarray, ...]:
        """`sample(t, order)` for each of `orders`, the pieces located once; `sampler`: the
        curve's `Piecewise.sampler` for (at least) those orders, where one is at hand."""
        sampler = sampler or self.curve.sampler(orders)
        values = sampler.samples(t, orders)
        past = np.asarray(t) > self.curve.end
        for order, value in zip(orders, values):
            if order > 0:
                value[past] = 0.0
        return values

    def segment_at(self, t: float) -> SegmentInfo:
        """The segment that owns time t (right-continuous; the last owns the end)."""
        starts = np.array([s.t0 for s in self.segments])
        idx = int(np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(starts) - 1))
        return self.segments[idx]

    def piece_range(self, segment: SegmentInfo) -> range:
        """Indices of the curve's pieces inside a segment."""
        b = self.curve.breaks
        first = int(np.searchsorted(b, segment.t0, side="left"))
        last = int(np.searchsorted(b, segment.t1, side="left"))
        return range(first, last)
