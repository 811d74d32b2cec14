"""Segments and runs: how `plan.resolve` groups way-points before anything is solved.

A segment is the motion from one way-point to the next, with the options of its target
way-point. Consecutive segments with the same space and scheme form a *run*, fitted as one
curve (a Cartesian run further needs the same orientation interpolation and constraint, see
`joins_cartesian_run`). Each run's options are checked against its scheme's declared rules
(`trajc.schemes.SCHEMES`), so that no option a scheme would ignore is accepted.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from trajc.errors import Span, TaskError
from trajc.grammar import Node
from trajc.schemes import Scheme, rules
from trajc.task import Constraint, Orientation, Space, Waypoint


@dataclass(frozen=True, slots=True)
class PlannedSegment:
    """Segment `index` from point index to index + 1; span: its target way-point."""

    index: int
    start: str
    end: str
    space: Space
    scheme: Scheme
    span: Span
    at_span: Span | None = None  # set when the target way-point's time is absolute (`at:`)
    retime: bool = False
    space_auto: str = ""  # with `space: auto`: why `space` was chosen
    hold: bool = False  # the tool stays at the previous pose relative to the station
    stop: str = ""  # why the motion stops at the target way-point, ending its run ("": none)


@dataclass(frozen=True, slots=True)
class Run:
    """Consecutive segments with one scheme: points first..last (inclusive).

    scale: the run's time is stretched by this factor (retiming); velocities at its points
    scale by 1/scale, accelerations (and LSPB blends) by 1/scale², so the path is the same."""

    scheme: Scheme
    first: int
    last: int
    retime: bool = False
    scale: float = 1.0


def segments_of(wps: tuple[Waypoint, ...]) -> tuple[PlannedSegment, ...]:
    """One segment per way-point, from the one before (the start first)."""
    names = ("start",) + tuple(w.name for w in wps)
    return tuple(
        PlannedSegment(
            index=i,
            start=names[i],
            end=names[i + 1],
            space=w.space,
            scheme=w.scheme,
            span=w.span,
            at_span=w.at.span if w.at is not None else None,
            retime=w.retime,
            space_auto=w.space_auto,
            hold=w.hold,
            stop=stop_reason(w),
        )
        for i, w in enumerate(wps)
    )


def stop_reason(wp: Waypoint) -> str:
    """Why the motion stops exactly at way-point `wp` (its run ends there), "" where it need
    not: `stop: on`; in a Cartesian segment `velocity: 0` or `blend: {radius: 0}`; or a stop
    trajc chose (`wp.stop_why`, a reversal: trajc.stops). `stop: off` keeps a blend."""
    if wp.stop is not None:
        return "stop: on" if wp.stop.value else ""
    if wp.stop_why:
        return wp.stop_why
    if wp.space is not Space.CARTESIAN:
        return ""
    if wp.blend_radius is not None and wp.blend_radius.value.value == 0:
        return "blend radius 0"
    if wp.velocity is not None and _all_zero(wp.velocity):
        return "velocity: 0"
    return ""


def _all_zero(node: Node) -> bool:
    """Every value a PerJoint node writes is 0."""
    value = node.value
    if isinstance(value, dict):
        items = list(value.values())
    else:
        items = value if isinstance(value, list) else [value]
    return all(item.value.value == 0 for item in items)


def group(segments: tuple[PlannedSegment, ...], wps: tuple[Waypoint, ...]) -> tuple[Run, ...]:
    """The runs of consecutive segments fitted as one curve."""
    runs: list[Run] = []
    for seg in segments:
        same = (
            runs
            and runs[-1].scheme == seg.scheme
            and segments[runs[-1].first].space == seg.space
            and not segments[seg.index - 1].stop
        )
        cartesian = seg.index > 0 and joins_cartesian_run(wps[seg.index - 1], wps[seg.index])
        if same and (seg.space is Space.JOINT or cartesian):
            first = segments[runs[-1].first]
            if seg.retime != first.retime:
                raise TaskError(
                    seg.span,
                    f"'retime' of segment '{seg.start}'→'{seg.end}' differs from the rest of "
                    f"its {seg.scheme.value} run, which is stretched as one curve",
                    "give every segment of the run the same 'retime'",
                )
            runs[-1] = replace(runs[-1], last=seg.index + 1)
        else:
            runs.append(Run(seg.scheme, seg.index, seg.index + 1, seg.retime))
    return tuple(runs)


def joins_cartesian_run(a: Waypoint, b: Waypoint) -> bool:
    """Consecutive Cartesian segments of a blending scheme (lspb) with slerp form one run of
    lines and blends; of a scheme through its vias with euler orientation, one run through
    their vias. A hold is a run of its own."""
    if a.hold or b.hold:
        return False
    kinds = [w.pose.constraint if w.pose is not None else Constraint.FULL for w in (a, b)]
    if not (a.space == b.space == Space.CARTESIAN and a.scheme is b.scheme):
        return False
    if kinds[0] != kinds[1] or not rules(a.scheme).cartesian_vias:
        return False
    if rules(a.scheme).blends:  # lines and blends: slerp on every line
        return a.orientation == b.orientation == Orientation.SLERP
    # through the vias: the position curve of the scheme, orientation by Euler-angle cubics
    return a.orientation == b.orientation == Orientation.EULER


def check(run: Run, wps, velocities: np.ndarray, blend: np.ndarray) -> None:
    """Reject options the run's scheme (or space) would otherwise have to ignore."""
    if wps[run.first].space is Space.CARTESIAN:
        _check_cartesian(run, wps, velocities)
        return
    scheme = rules(run.scheme)
    for w in wps[run.first : run.last]:
        for node, key in ((w.blend_angular, "angular_acceleration"), (w.blend_radius, "radius")):
            if node is not None:
                raise TaskError(node.span, f"'{key}' blends Cartesian segments only")
    for point in range(max(run.first, 1), run.last + 1):
        wp = wps[point - 1]
        interior = run.first < point < run.last
        if wp.velocity is not None and interior and not scheme.via_velocity:
            raise TaskError(
                wp.velocity.span,
                f"'velocity' at '{wp.name}' inside a {run.scheme.value} run is set by the scheme",
                "remove it, or change the scheme of one adjacent segment to end the run here",
            )
        at_run_end = wp.velocity is not None and not interior
        if at_run_end and not scheme.moving_ends and np.any(velocities[point] != 0):
            raise TaskError(
                wp.velocity.span,
                f"an {run.scheme.value} run starts and ends at rest; a non-zero 'velocity' "
                "cannot be met",
            )
        if wp.acceleration is not None and not scheme.accelerations:
            raise TaskError(
                wp.acceleration.span, "'acceleration' at a way-point needs scheme 'quintic'"
            )
    if scheme.blends:
        for point in range(run.first, run.last + 1):
            if np.any(np.isinf(blend[point])):
                wp = wps[max(point, 1) - 1]
                raise TaskError(
                    wp.scheme_span,
                    f"{run.scheme.value} segment to '{wp.name}' needs a blend acceleration",
                    "give 'blend: {acceleration: ...}' or 'limits: {acceleration: ...}'",
                )


def _check_cartesian(run: Run, wps, velocities: np.ndarray) -> None:
    scheme = rules(run.scheme)
    for w in wps[run.first : run.last]:
        if not scheme.timed and scheme.lower is not None and w.duration is None:
            raise TaskError(
                w.span,
                f"a Cartesian {run.scheme.value} segment needs a 'duration': its timing law "
                "s(t) is not found from the joint limits",
                "give 'duration', or use 'space: joint' for the least duration",
            )
    for point in range(run.first, run.last + 1):
        given = wps[point - 1].velocity if point > 0 else None
        interior = run.first < point < run.last
        if given is not None and (interior or np.any(velocities[point] != 0)):
            raise TaskError(
                given.span,
                "a Cartesian run starts and ends at rest and sets its own velocity at "
                f"its vias; 'velocity' at '{wps[point - 1].name}' cannot be met",
            )
    for w in wps[run.first : run.last]:
        if w.acceleration is not None:
            raise TaskError(w.acceleration.span, "'acceleration' needs a joint-space quintic")


def blend_radii(wps) -> np.ndarray:
    """(m+1,) the blend radius at each point of a Cartesian run of way-points `wps` (m,), m:
    the start's first; inf where none is given (the blend acceleration alone sets the
    blend)."""
    radii = [w.blend_radius.value.value if w.blend_radius is not None else math.inf for w in wps]
    return np.array([math.inf, *radii])


def blend_ceiling(wps) -> float:
    """The most a blend radius may raise a Cartesian run's tool blend acceleration to, m/s²:
    the least `blend: {max_acceleration}` of its segments, inf where none is given."""
    given = [w.blend_max.value.value for w in wps if w.blend_max is not None]
    return min(given, default=math.inf)


def tool_blend(wps) -> tuple[float, float]:
    """The tool's blend accelerations of a Cartesian run (m/s², rad/s²): one value for the
    run; (NaN, inf) for a scheme that does not blend."""
    first = wps[0]
    if not rules(first.scheme).blends:
        return math.nan, math.inf
    found = []
    for wp in wps:
        node = wp.blend_acceleration
        if node is None or not isinstance(node.value, Node):
            raise TaskError(
                node.span if node is not None else wp.scheme_span,
                f"Cartesian {wp.scheme.value} segment to '{wp.name}' needs one blend "
                "acceleration of the tool",
                "give 'blend: {acceleration: ...}' in m/s^2 (rad/s^2 for a pure rotation)",
            )
        angular = wp.blend_angular.value.value if wp.blend_angular is not None else math.inf
        found.append((node.value.value.value, angular, node.span))
    for a, alpha, span in found[1:]:
        if (a, alpha) != found[0][:2]:
            raise TaskError(
                span,
                f"the segments of a Cartesian {first.scheme.value} run share one blend",
                "give every segment of the run the same 'blend'",
            )
    return found[0][0], found[0][1]
