"""Joint-space interpolation schemes: pure numpy, each lowering a run to a `Piecewise`."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from enum import Enum

from trajc.piecewise import Piecewise
from trajc.schemes import cubic, lspb, quintic, spline
from trajc.schemes.run import RunInput


class Scheme(str, Enum):
    """Interpolation schemes of the task language (`scheme:`)."""

    CUBIC = "cubic"
    SPLINE = "spline"
    LSPB = "lspb"
    QUINTIC = "quintic"
    TIME_OPTIMAL = "time-optimal"  # trajc.timeopt: the fastest timing along the run's path


#: Polynomial degree each scheme's pieces need (the JSON writes this many coefficients + 1).
DEGREE: Mapping[Scheme, int] = {
    Scheme.CUBIC: 3,
    Scheme.SPLINE: 3,
    Scheme.LSPB: 2,
    Scheme.QUINTIC: 5,
    Scheme.TIME_OPTIMAL: 6,  # a cubic in s composed with s(t) quadratic per grid step
}

SCHEMES: Mapping[Scheme, Callable[[RunInput], Piecewise]] = {
    Scheme.CUBIC: cubic.lower_run,
    Scheme.SPLINE: spline.lower_run,
    Scheme.LSPB: lspb.lower_run,
    Scheme.QUINTIC: quintic.lower_run,
}


def lower(scheme: Scheme, run: RunInput) -> Piecewise:
    """Lower one run with its scheme (time-optimal runs are lowered by trajc.timeopt, which
    needs the limits as well)."""
    return SCHEMES[scheme](run)


__all__ = ["DEGREE", "SCHEMES", "RunInput", "Scheme", "lower"]
