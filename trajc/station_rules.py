"""What a moving station rules out, checked by `plan.resolve` once the runs are known, and
what to tell the user when a path on it fails (beside `trajc.station`, the motion itself).

Joint-space runs next to a Cartesian run start or end at the joint rates that carry the tool
with the station, which a scheme at rest at its run's ends (lspb) cannot; a scheme whose
planner finds the times (time-optimal) cannot run on it, since the way-point times must be
known before IK; the program starts and ends at rest, so it cannot begin or end on the
moving station; retiming would move every way-point on it.
"""

from __future__ import annotations

import numpy as np

from trajc import station as stations
from trajc.errors import TaskError
from trajc.modes import Space
from trajc.runs import Run
from trajc.sampling import TIME_TOLERANCE_S
from trajc.schemes import rules
from trajc.task import Task


def check(task: Task, runs: tuple[Run, ...], times: np.ndarray) -> None:
    """Raise TaskError for the first thing the task's moving station rules out."""
    wps = task.waypoints
    cartesian = [wps[r.first].space is Space.CARTESIAN for r in runs]
    if cartesian[0] or cartesian[-1]:
        w = wps[runs[0].first] if cartesian[0] else wps[runs[-1].first]
        raise TaskError(
            w.space_span,
            f"the program {'starts' if cartesian[0] else 'ends'} with a Cartesian segment on a "
            "moving station: the tool would have to jump to (or from) the station's speed",
            "add a joint-space move at the start and at the end",
        )
    for i, run in enumerate(runs):
        next_to = (i > 0 and cartesian[i - 1]) or (i + 1 < len(runs) and cartesian[i + 1])
        _check_run(task, run, cartesian[i], next_to)
    if isinstance(task.station, stations.Profile):
        lo, hi = task.station.window
        if lo > TIME_TOLERANCE_S or hi < times[-1] - TIME_TOLERANCE_S:
            raise TaskError(
                task.station.span,
                f"the program runs from t=0 to {times[-1]:.6g} s but the station profile "
                f"covers t={lo:.6g}–{hi:.6g} s",
                "extend the profile, or shift it with the station's 'time'",
            )


def _check_run(task: Task, run: Run, cartesian: bool, next_to_cartesian: bool) -> None:
    wps = task.waypoints
    w = wps[run.first]
    scheme = rules(run.scheme)
    if run.retime:
        raise TaskError(
            task.station_span,
            "retiming cannot be combined with a moving station: stretching time moves "
            f"where the part is at every way-point (segment to '{w.name}' asks for it)",
            "lengthen the durations the violation hints name instead",
        )
    if not scheme.timed:
        raise TaskError(
            w.scheme_span,
            f"{run.scheme.value} segments cannot be combined with a moving station: the times "
            "of the way-points on it must be known before IK",
            "give this segment a scheme and a duration",
        )
    if not scheme.moving_ends and not cartesian and next_to_cartesian:
        raise TaskError(
            w.scheme_span,
            f"an {run.scheme.value} joint-space run starts and ends at rest, but next to a "
            "Cartesian segment on a moving station it must move with the station",
            "use cubic, spline or quintic for this move",
        )
    if cartesian:
        for point in (run.first, run.last):
            given = wps[point - 1].velocity if point > 0 else None
            if given is not None:
                raise TaskError(
                    given.span,
                    "on a moving station a Cartesian run starts and ends at rest relative "
                    "to the station, so its joint velocity there is set by the station",
                    "remove 'velocity'",
                )


def hint(station: stations.Station, name: str, t: float) -> str:
    """What to do when a path on a moving station fails at time t: be done before then
    ("" on a fixed station)."""
    if not station.moving:
        return ""
    return (
        f"the station carries the path out of the arm's reach or dexterity by t={t:.6g} s: "
        f"reach '{name}' before then (shorter durations or an earlier 'at'), or shift the "
        "station's 'time' so the part arrives earlier"
    )
