"""Grouped entries: arrays of (entry, member) rows, entries in order, as the prepared scene's
gap passes build them (trajc.scene_arrays, trajc.pair_gaps): every member of each entry's
group, and each entry's least."""

from __future__ import annotations

import numpy as np


def expand(first: np.ndarray, group: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For entries each of one group (group (E,), group g's members first[g]:first[g + 1]):
    every (entry, member) pair, entries in order: entry index (K,), member index (K,)."""
    count = first[group + 1] - first[group]
    entry = np.repeat(np.arange(len(group)), count)
    offsets = np.concatenate(([0], np.cumsum(count)[:-1]))
    member = first[group][entry] + np.arange(int(count.sum())) - offsets[entry]
    return entry, member


def least_per_entry(values: np.ndarray, entry: np.ndarray, n_entries: int) -> np.ndarray:
    """The least of `values` (K,) per entry (entry (K,) sorted, every entry present)."""
    starts = np.searchsorted(entry, np.arange(n_entries))
    return np.minimum.reduceat(values, starts)


def first_least(entry: np.ndarray, values: np.ndarray, n_entries: int) -> np.ndarray:
    """Per entry (entry (K,) sorted, every entry present), the index of its first least."""
    starts = np.searchsorted(entry, np.arange(n_entries))
    least = np.minimum.reduceat(values, starts)
    index = np.where(values == least[entry], np.arange(len(values)), len(values))
    return np.minimum.reduceat(index, starts)
