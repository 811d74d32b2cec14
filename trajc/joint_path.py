"""The joint path of a time-optimal Cartesian segment: its SE(3) path mapped through IK, so
that `trajc.optimal` can time it like a joint-space run.

IK at 1001 path fractions σ (one batch, seeded by the continuation `trajc.follow` found),
joined by the C² spline through them in s = σ·measure with the exact end slopes J⁺·dX/ds.
The spline is checked against the path at every midpoint, where it strays most; so the
time-optimal timing of this joint path keeps the tool on the Cartesian path to the IK
tolerances.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from trajc import timeopt
from trajc.errors import Infeasibility, TaskError
from trajc.follow import CartesianRun
from trajc.task import Waypoint
from trajc.trajectory import CartesianStats, path_ends

if TYPE_CHECKING:  # torch: imported only where IK runs
    from trajc.ik import Solver


@dataclass(frozen=True)
class IkContext:
    """What IK along a path needs besides the path: the solver (trajc.ik.Solver), the arm's
    reach (m, scales the Jacobian's angular rows) and the least σ_min allowed."""

    solver: Solver
    length_scale: float
    singularity_threshold: float


@dataclass(frozen=True)
class JointPath:
    """The chord path to time (s = σ·measure, measure: the segment's length in m, or its
    angle in rad for a pure rotation) and what IK met along it: at the samples and at the
    midpoints of the spline through them; its σ_min and least manipulability lie at path
    positions `stats_at` (s), turned into times once the path is timed. `infeasible` where
    IK fails on the path, nears a singularity, or the spline strays from it (then there is
    no path to time)."""

    path: timeopt.ChordPath | None
    stats: CartesianStats | None
    stats_at: tuple[float, float] = (math.nan, math.nan)
    infeasible: Infeasibility | None = None


def of_cartesian(cart: CartesianRun, context: IkContext, wp: Waypoint) -> JointPath:
    """The joint path a time-optimal Cartesian segment fixes (see the module docstring)."""
    from trajc import tracking

    solver, spec = context.solver, cart.spec
    curve = spec.curve(np.array([0.0, 1.0]))  # geometric: time is the path fraction σ
    measure = curve.path.length if curve.path.length > 1e-12 else curve.path.angle
    if not measure > 1e-12:
        raise TaskError(wp.scheme_span, "a time-optimal Cartesian segment needs a path to time")
    sigma = np.linspace(0.0, 1.0, timeopt.GRID_POINTS + 1)
    tracked = tracking.track(
        solver,
        curve.poses(sigma),
        curve.twist(sigma),
        sigma,
        np.ones_like(sigma),
        cart.followed_u,
        cart.followed_q,
        spec.constraint,
        context.length_scale,
        cart.followed_slopes,
    )
    failed = _check_samples(tracked, sigma, context, wp)
    if failed is not None:
        return JointPath(None, None, infeasible=failed)
    ends = tracked.qd[[0, -1]] / measure  # dq/ds = J⁺·dX/dσ / measure
    joints = timeopt.spline_through(sigma * measure, tracked.q, ends[0], ends[1])
    mid = (sigma[:-1] + sigma[1:]) / 2
    dev_p, dev_r = solver.errors(joints.sample(mid * measure), curve.poses(mid), spec.constraint)
    if not np.all(solver.ok(dev_p, dev_r)):
        k = int(np.argmax(dev_p))
        strays = Infeasibility(
            wp.space_span,
            f"time-optimal Cartesian segment to '{wp.name}': the joint path through its IK "
            f"samples strays {dev_p[k]:.3g} m, {dev_r[k]:.3g} rad from the line at "
            f"{100 * mid[k]:.3g}% of it",
            "use a scheme with a duration, or 'space: joint', for this move",
        )
        return JointPath(None, None, infeasible=strays)
    lowest, least = int(np.argmin(tracked.sigma_min)), int(np.argmin(tracked.manipulability))
    start, end = spec.points[0], spec.points[-1]
    stats = CartesianStats(
        position_error=float(tracked.position_error.max()),
        orientation_error=float(tracked.orientation_error.max()),
        sigma_min=float(tracked.sigma_min[lowest]),
        sigma_time=math.nan,
        manipulability=float(tracked.manipulability[least]),
        manipulability_time=math.nan,
        knot_deviation_position=float(dev_p.max()),
        knot_deviation_orientation=float(dev_r.max()),
        **path_ends(start, end, spec.orientation, spec.constraint),
    )
    at = (float(sigma[lowest] * measure), float(sigma[least] * measure))
    return JointPath(timeopt.ChordPath(np.array([0.0, measure]), joints), stats, at)


def _check_samples(
    tracked, sigma: np.ndarray, context: IkContext, wp: Waypoint
) -> Infeasibility | None:
    """Where IK failed at a sample, or came too near a singularity (None: nowhere)."""
    bad = ~context.solver.ok(tracked.position_error, tracked.orientation_error)
    low = tracked.sigma_min < context.singularity_threshold
    if not (np.any(bad) or np.any(low)):
        return None
    k = int(np.argmax(bad | low))
    cause = (
        f"IK fails there (error {tracked.position_error[k]:.3g} m, "
        f"{tracked.orientation_error[k]:.3g} rad)"
        if bad[k]
        else f"it passes a singularity (σ_min {tracked.sigma_min[k]:.3g}, threshold "
        f"{context.singularity_threshold:.3g})"
    )
    return Infeasibility(
        wp.space_span,
        f"time-optimal Cartesian segment to '{wp.name}' at {100 * sigma[k]:.3g}% of its "
        f"path: {cause}",
        "add a way-point, or use 'space: joint' for this move",
    )
