"""The controller's time grid: set-points at exactly k / rate (never an accumulated period)."""

from __future__ import annotations

import math

import numpy as np

TIME_TOLERANCE_S = 1e-9  # 0.1 + 0.2 s at 1 kHz is 300 periods, not 301


def n_periods(duration: float, rate: float) -> int:
    """Whole periods that cover `duration` (rounded up, within TIME_TOLERANCE_S)."""
    return max(0, math.ceil((duration - TIME_TOLERANCE_S) * rate))


def grid(duration: float, rate: float, first: int = 0, last: int | None = None) -> np.ndarray:
    """Times k / rate for k in [first, last) (default: every row, 0 … n_periods inclusive)."""
    stop = n_periods(duration, rate) + 1 if last is None else last
    return np.arange(first, stop, dtype=np.float64) / rate


def hold_time(duration: float, rate: float) -> float:
    """How long the final state is held to reach the next whole period (0 when exact)."""
    return max(0.0, n_periods(duration, rate) / rate - duration)
