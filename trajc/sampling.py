"""The controller's time grid: set-points at exactly k / rate (never an accumulated period)."""

from __future__ import annotations

import math

import numpy as np

from trajc.errors import TrajcError

TIME_TOLERANCE_S = 1e-9  # 0.1 + 0.2 s at 1 kHz is 300 periods, not 301
#: most set-points one program may have (2 h 46 min at 1 kHz): validation holds the samples
#: in memory (the CSV is streamed), about 0.1–0.3 kB per set-point. `trajc.task` checks the
#: written durations against it and names the way-point that crosses it.
MAX_SETPOINTS = 10_000_000
#: most samples of any one time grid: retiming samples torques at 4× the controller rate.
#: This stops durations that trajc computes (time-optimal) from asking for terabytes.
MAX_SAMPLES = 8 * MAX_SETPOINTS


def n_periods(duration: float, rate: float) -> int:
    """Whole periods that cover `duration` (rounded up, within TIME_TOLERANCE_S); more than
    MAX_SAMPLES (or an infinite count) is bad input, not an allocation to try."""
    periods = (duration - TIME_TOLERANCE_S) * rate
    if not periods <= MAX_SAMPLES:
        raise TrajcError(
            f"{duration:.6g} s at {rate:g} Hz needs {periods:.4g} samples, more than "
            f"trajc holds ({MAX_SAMPLES:,}; a program may have {MAX_SETPOINTS:,} set-points)",
            "shorten the program, lower the rate, or split the task",
        )
    return max(0, math.ceil(periods))


def grid(duration: float, rate: float, first: int = 0, last: int | None = None) -> np.ndarray:
    """Times k / rate for k in [first, last) (default: every row, 0 … n_periods inclusive)."""
    stop = n_periods(duration, rate) + 1 if last is None else last
    return np.arange(first, stop, dtype=np.float64) / rate


def hold_time(duration: float, rate: float) -> float:
    """How long the final state is held to reach the next whole period (0 when exact)."""
    return max(0.0, n_periods(duration, rate) / rate - duration)
