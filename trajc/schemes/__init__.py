"""Interpolation schemes: each declared once, here, with the rules the rest of trajc reads.

A scheme is a pure-numpy module that lowers a run (`RunInput`) to a `Piecewise`, plus one
`SchemeRules` entry in `SCHEMES`: the run checks (plan), the grammar (task), the lowering and
the writers read these rules and test no scheme by name. A new scheme is one module and one
entry here.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from enum import Enum

from trajc.piecewise import Piecewise
from trajc.schemes import cubic, lspb, quintic, scurve, spline
from trajc.schemes.run import RunInput


class Scheme(str, Enum):
    """Interpolation schemes of the task language (`scheme:`)."""

    CUBIC = "cubic"
    SPLINE = "spline"
    LSPB = "lspb"
    QUINTIC = "quintic"
    TIME_OPTIMAL = "time-optimal"  # trajc.optimal: the fastest timing along the run's path
    SCURVE = "scurve"  # double-S, jerk-limited; least durations by trajc.scurve_runs


@dataclass(frozen=True, slots=True)
class SchemeRules:
    """What a scheme promises and needs.

    lower: lowers a run with its times given; None for a scheme whose planner finds the
      times (time-optimal: `trajc.optimal`, which needs the limits as well).
    degree: polynomial degree of its pieces in time (the JSON writes degree + 1 coefficients;
      lspb: 3 where a jerk limit makes its blends jerk-limited, trajc.schemes.jerk_blends).
    continuity: k of the C^k continuity at the vias inside a run.
    via_velocity: a way-point `velocity:` is taken at a via inside a run (else the scheme
      sets it there).
    moving_ends: a run may start or end moving (a non-zero `velocity:` at its ends); else it
      starts and ends at rest.
    accelerations: a way-point `acceleration:` is taken.
    timed: every segment needs `duration` or `at`; else its planner computes the duration
      (and `at` cannot be met); a `duration` given is a bound (time-optimal) or, with
      `lower`, the segment's duration (scurve: `trajc.scurve_runs` computes the others).
    needs_acceleration_limit: needs `limits.acceleration` for every joint.
    needs_jerk_limit: needs velocity, acceleration and jerk limits of every joint it moves.
    phases: the profiles of a run's segments, for the report (scurve: its seven phases).
    cartesian_vias: consecutive Cartesian segments of it form one run through their vias;
      else each is a run of its own, from rest to rest (its timing law needs no limits).
    blends: approaches its vias by parabolic blends (needs a blend acceleration); a
      Cartesian run of it is lines joined by blends, slerp on every line (else a Cartesian
      run passes through its vias with Euler-angle orientation).
    """

    lower: Callable[[RunInput], Piecewise] | None
    degree: int
    continuity: int
    via_velocity: bool
    moving_ends: bool
    accelerations: bool = False
    timed: bool = True
    needs_acceleration_limit: bool = False
    blends: bool = False
    needs_jerk_limit: bool = False
    cartesian_vias: bool = True
    phases: Callable[[RunInput], tuple] | None = None


SCHEMES: Mapping[Scheme, SchemeRules] = {
    Scheme.CUBIC: SchemeRules(cubic.lower_run, 3, 1, via_velocity=True, moving_ends=True),
    Scheme.SPLINE: SchemeRules(spline.lower_run, 3, 2, via_velocity=False, moving_ends=True),
    Scheme.LSPB: SchemeRules(
        lspb.lower_run, 2, 1, via_velocity=False, moving_ends=False, blends=True
    ),
    Scheme.QUINTIC: SchemeRules(
        quintic.lower_run, 5, 2, via_velocity=True, moving_ends=True, accelerations=True
    ),
    Scheme.TIME_OPTIMAL: SchemeRules(
        None,
        6,  # a cubic in s composed with s(t) quadratic per grid step (quintics: jerk-limited)
        1,
        via_velocity=False,
        moving_ends=True,
        timed=False,
        needs_acceleration_limit=True,
    ),
    Scheme.SCURVE: SchemeRules(
        scurve.lower_run,
        3,
        2,  # zero acceleration at every via
        via_velocity=True,
        moving_ends=True,
        timed=False,
        needs_jerk_limit=True,
        cartesian_vias=False,
        phases=scurve.solve_run,
    ),
}

#: the schemes that lower a run with given times (`lower`)
LOWERED: tuple[Scheme, ...] = tuple(s for s, rules in SCHEMES.items() if rules.lower is not None)


def rules(scheme: Scheme) -> SchemeRules:
    return SCHEMES[scheme]


def lower(scheme: Scheme, run: RunInput) -> Piecewise:
    """Lower one run with its scheme (one of `LOWERED`)."""
    lowering = SCHEMES[scheme].lower
    if lowering is None:
        raise ValueError(f"{scheme.value} runs are timed by their planner, not lowered here")
    return lowering(run)


__all__ = ["LOWERED", "SCHEMES", "RunInput", "Scheme", "SchemeRules", "lower", "rules"]
