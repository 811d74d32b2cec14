"""Lower a Plan to a Trajectory: each run through its scheme, joined at the way-points."""

from __future__ import annotations

import math

import numpy as np

from trajc.errors import TaskError
from trajc.piecewise import Piecewise, concat, split_at
from trajc.plan import Plan, Run
from trajc.schemes import lower
from trajc.schemes.lspb import LspbInfeasible, min_single_acceleration
from trajc.trajectory import SegmentInfo, Trajectory


def build(plan: Plan) -> Trajectory:
    """The trajectory of a plan; breaks at every way-point time."""
    curve = split_at(concat([_lower_run(plan, run) for run in plan.runs]), plan.times)
    segments = tuple(
        SegmentInfo(
            s.index,
            s.start,
            s.end,
            float(plan.times[s.index]),
            float(plan.times[s.index + 1]),
            s.space,
            s.scheme,
            s.span,
        )
        for s in plan.segments
    )
    return Trajectory(plan.robot.name, plan.robot.actuated, curve, segments)


def _lower_run(plan: Plan, run: Run) -> Piecewise:
    try:
        return lower(run.scheme, plan.run_input(run))
    except LspbInfeasible as exc:
        raise _lspb_error(plan, run, exc) from None


def _lspb_error(plan: Plan, run: Run, exc: LspbInfeasible) -> TaskError:
    seg = plan.segments[run.first + exc.segment]
    joint = plan.robot.actuated[exc.joint]
    given = float(np.max(plan.blend[run.first : run.last + 1, exc.joint]))
    hint = f"raise the blend acceleration of {joint} to ≥ {exc.acceleration:.6g}"
    if run.last - run.first == 1:
        delta = plan.positions[run.last, exc.joint] - plan.positions[run.first, exc.joint]
        duration = plan.times[run.last] - plan.times[run.first]
        needed = min_single_acceleration(delta, duration)
        hint = (
            f"needs θ̈ ≥ 4|Δθ|/t² = {needed:.6g}; raise the blend acceleration or lengthen "
            f"the duration to ≥ {math.sqrt(4 * abs(delta) / given):.6g} s"
        )
    return TaskError(
        seg.span,
        f"segment {seg.index + 1} '{seg.start}'→'{seg.end}': lspb blend acceleration {given:.6g} "
        f"of {joint} leaves no time for the linear phase",
        hint,
    )
