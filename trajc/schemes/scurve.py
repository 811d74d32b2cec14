"""Jerk-limited double-S segments (`scheme: scurve`; Biagiotti & Melchiorri §3.4), lowered
with their times given: the math is `trajc.double_s`, the least durations are found before
(`trajc.scurve_runs`, a step of `plan.resolve`).

Every segment starts and ends with zero acceleration (so the acceleration is continuous at
every via, C²) at the velocities of its run's points: as given, else the cubic rule at the
vias (`cubic.via_velocities`) and rest at the run's ends. Its joints are synchronised by
`double_s.synchronised`: one profile along the straight joint-space line where the boundary
velocities are multiples of the displacement (rest to rest included), else one profile per
joint of the common duration. Pieces: one cubic per phase (zero-length phases dropped).

A run without joint limits (the timing law s(t) of a Cartesian segment, 0 → 1 from rest to
rest) has the double-S of B&M's preassigned duration and phase proportions: a third of the
time accelerating, a third of that (T/9) at each jerk phase, a third cruising.
"""

from __future__ import annotations

import math

import numpy as np

from trajc import double_s
from trajc.double_s import AxisLimits, Synchronised
from trajc.piecewise import Piecewise, concat, merge_joints
from trajc.schemes.cubic import via_velocities
from trajc.schemes.run import RunInput

#: B&M §3.4 (preassigned duration): Ta = α·T accelerating, Tj = β·Ta at each jerk phase
_ALPHA, _BETA = 1.0 / 3.0, 1.0 / 3.0


def boundary_velocities(run: RunInput) -> np.ndarray:
    """(n, n_joints) the velocity at every point of the run: given, else the cubic rule."""
    return via_velocities(run.times, run.positions, run.velocities)


def axis_limits(run: RunInput) -> list[AxisLimits]:
    """Per joint: the run's velocity, acceleration and jerk limits (inf where unknown)."""
    assert run.limits is not None
    v, a, j = run.limits
    return [AxisLimits(float(x), float(y), float(z)) for x, y, z in zip(v, a, j)]


def solve_run(run: RunInput) -> tuple[Synchronised, ...]:
    """Every segment of a run with limits, each of its given duration (times). Raises
    double_s.Infeasible (with the segment in `.args`) where one does not fit."""
    velocities = boundary_velocities(run)
    limits = axis_limits(run)
    out = []
    for k, duration in enumerate(np.diff(run.times)):
        out.append(
            double_s.synchronised(
                run.positions[k],
                run.positions[k + 1],
                velocities[k],
                velocities[k + 1],
                limits,
                float(duration),
            )
        )
    return tuple(out)


def segment_curve(sync: Synchronised, q0: np.ndarray, t0: float, t1: float) -> Piecewise:
    """One segment's curve over [t0, t1]: a cubic piece per phase of each joint."""
    parts = []
    for durations, coeffs in double_s.axis_coefficients(sync, q0):
        breaks, c = double_s.pieces(durations, coeffs, t0, t1)
        parts.append(Piecewise(breaks, c[:, None, :]))
    if sync.line is not None:  # every joint shares the phases
        return Piecewise(parts[0].breaks, np.concatenate([p.coeffs for p in parts], axis=1))
    return merge_joints(parts)


def lower_run(run: RunInput) -> Piecewise:
    """A run of double-S segments through its points at its times, C² at the vias."""
    if run.limits is None:
        return _preassigned(run)
    syncs = solve_run(run)
    return concat(
        [
            segment_curve(s, run.positions[k], float(run.times[k]), float(run.times[k + 1]))
            for k, s in enumerate(syncs)
        ]
    )


def preassigned_durations(duration: float) -> tuple[float, ...]:
    """The seven phase durations (s) of the preassigned double-S of `duration` (a Cartesian
    segment's timing law): Tj, Ta − 2Tj, Tj, T − 2Ta, Tj, Ta − 2Tj, Tj with Ta = αT, Tj = βTa."""
    ta = _ALPHA * duration
    tj = _BETA * ta
    return (tj, ta - 2 * tj, tj, duration - 2 * ta, tj, ta - 2 * tj, tj)


_SMALLEST_NORMAL = float(np.finfo(np.float64).tiny)  # 2.2e-308


def _preassigned(run: RunInput) -> Piecewise:
    """Rest to rest over each segment with B&M's preassigned phase proportions, no limits."""
    parts = []
    for k, duration in enumerate(np.diff(run.times)):
        t = float(duration)
        syncs, moving = [], False
        for j in range(run.positions.shape[1]):
            h = abs(float(run.positions[k + 1, j] - run.positions[k, j]))
            a, b = _ALPHA, _BETA
            lim = AxisLimits(
                h / ((1 - a) * t),
                h / (a * (1 - a) * (1 - b) * t * t),
                h / (a * a * b * (1 - a) * (1 - b) * t**3),
            )
            # still, or a move so small (≲ 1e-290 rad) that it or its limits are subnormal
            # floats, whose few bits make the limits disagree (or underflow to 0)
            if min(h, lim.velocity, lim.acceleration, lim.jerk) < _SMALLEST_NORMAL:
                lim = AxisLimits(math.inf, math.inf, math.inf)
            else:
                moving = True
            syncs.append(lim)
        if not moving:  # no motion (or none a float's limits can hold): hold the point
            still = np.zeros((1, run.positions.shape[1], 4))
            still[0, :, 0] = run.positions[k]
            parts.append(Piecewise(run.times[k : k + 2].copy(), still))
            continue
        sync = double_s.synchronised(
            run.positions[k],
            run.positions[k + 1],
            np.zeros(len(syncs)),
            np.zeros(len(syncs)),
            syncs,
            t,
        )
        parts.append(
            segment_curve(sync, run.positions[k], float(run.times[k]), float(run.times[k + 1]))
        )
    return concat(parts)
