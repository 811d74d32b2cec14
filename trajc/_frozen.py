"""Helpers that keep the values passed between stages immutable."""

from __future__ import annotations

import numpy as np


def readonly(array: np.ndarray) -> np.ndarray:
    """A read-only float64 view; the caller's array is not touched."""
    out = np.array(array, dtype=np.float64, copy=True)
    out.setflags(write=False)
    return out
