"""Piecewise polynomials in local time: the one curve type every scheme lowers to.

A `Piecewise` holds `breaks` (m+1,) in seconds and `coeffs` (m, n_joints, degree+1):
piece i covers [breaks[i], breaks[i+1]] and joint j follows

    θ_j(t) = Σ_k coeffs[i, j, k] · τ^k,   τ = t − breaks[i]   (ascending powers, local time)

Evaluation is right-continuous at a break (the later piece is used), except at the final time.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from itertools import pairwise
from math import comb, perm

import numpy as np

from trajc._frozen import readonly


@dataclass(frozen=True, slots=True)
class Piecewise:
    """breaks: (m+1,) s, strictly increasing; coeffs: (m, n_joints, degree+1), local time."""

    breaks: np.ndarray
    coeffs: np.ndarray

    def __post_init__(self) -> None:
        breaks = readonly(np.asarray(self.breaks, dtype=np.float64))
        coeffs = readonly(np.asarray(self.coeffs, dtype=np.float64))
        if coeffs.ndim != 3 or breaks.shape != (coeffs.shape[0] + 1,):
            raise ValueError(f"breaks {breaks.shape} do not fit coeffs {coeffs.shape}")
        if np.any(np.diff(breaks) <= 0):
            raise ValueError("breaks must be strictly increasing")
        object.__setattr__(self, "breaks", breaks)
        object.__setattr__(self, "coeffs", coeffs)

    @property
    def n_joints(self) -> int:
        return self.coeffs.shape[1]

    @property
    def degree(self) -> int:
        return self.coeffs.shape[2] - 1

    @property
    def start(self) -> float:
        return float(self.breaks[0])

    @property
    def end(self) -> float:
        return float(self.breaks[-1])

    @property
    def durations(self) -> np.ndarray:
        return np.diff(self.breaks)

    def piece_index(self, t: np.ndarray) -> np.ndarray:
        """Index of the piece that owns each time (right-continuous, last piece owns the end)."""
        idx = np.searchsorted(self.breaks, t, side="right") - 1
        return np.clip(idx, 0, len(self.breaks) - 2)

    def sample(self, t: np.ndarray, order: int = 0) -> np.ndarray:
        """Derivative `order` at times t (n,) → (n, n_joints). Times outside are clamped.
        Times in order over pieces much longer than their spacing (a controller grid over
        joint-space segments) are evaluated piece by piece: the same numbers, without
        copying a piece's coefficients to every time."""
        return self.sampler((order,)).samples(t, (order,))[0]

    def sampler(self, orders: Sequence[int]) -> Sampler:
        """The derivatives `orders` made ready to be sampled many times (`Sampler`); a
        derivative's top `order` powers, zero by construction, are left out (Horner's rule
        added +0 to +0 there: the same values)."""
        columns = []
        for order in orders:
            coeffs = derivative(self.coeffs, order)
            live = max(coeffs.shape[2] - order, 1)
            columns.append(tuple(coeffs[:, :, k] for k in range(live)))
        return Sampler(self.breaks, tuple(orders), tuple(columns))

    def at_ends(self, order: int = 0) -> np.ndarray:
        """Derivative `order` at the end of every piece by its own polynomial (m, n_joints):
        the left limits at the breaks, which `sample` (right-continuous) does not give."""
        return horner(derivative(self.coeffs, order), self.durations)

    def with_degree(self, degree: int) -> Piecewise:
        """The same curve with coefficients padded (never truncated) to `degree`."""
        pad = degree - self.degree
        if pad < 0:
            raise ValueError("cannot lower the degree of a piecewise polynomial")
        return Piecewise(self.breaks, np.pad(self.coeffs, ((0, 0), (0, 0), (0, pad))))


BY_PIECE = 64  # times per piece from which `sample` evaluates piece by piece


@dataclass(frozen=True, slots=True)
class Sampler:
    """A curve's derivatives `orders`, each one's coefficients found once and held as one
    contiguous (m, n_joints) array per power of τ (what an evaluation gathers by piece), so
    that several orders at the same times, or the same orders at many batches of times,
    locate the pieces once and do not re-derive the curve. `samples(t, orders)` gives,
    value for value, `Piecewise.sample(t, order)` for each order: Horner's rule in the same
    operations, τ^d's coefficient first."""

    breaks: np.ndarray  # (m+1,) s
    orders: tuple[int, ...]
    columns: tuple[tuple[np.ndarray, ...], ...]  # per order, per power k: (m, n_joints)

    def __post_init__(self) -> None:  # read-only, contiguous copies
        object.__setattr__(self, "breaks", readonly(self.breaks))
        columns = tuple(tuple(readonly(c) for c in order) for order in self.columns)
        object.__setattr__(self, "columns", columns)

    def samples(self, t: np.ndarray, orders: Sequence[int]) -> tuple[np.ndarray, ...]:
        """Derivatives `orders` (a subset of `self.orders`) at times t (n,), each (n,
        n_joints); times outside the curve are clamped."""
        breaks = self.breaks
        t = np.clip(np.asarray(t, dtype=np.float64), breaks[0], breaks[-1])
        idx = np.clip(np.searchsorted(breaks, t, side="right") - 1, 0, len(breaks) - 2)
        tau = t - breaks[idx]
        by_piece = (
            t.ndim == 1 and len(t) >= BY_PIECE * (len(breaks) - 1) and np.all(idx[1:] >= idx[:-1])
        )
        out = []
        for order in orders:
            columns = self.columns[self.orders.index(order)]
            if by_piece:
                out.append(_horner_by_piece(columns, idx, tau))
            else:
                out.append(_horner_gathered(columns, idx, tau))
        return tuple(out)

    def at_starts(self, order: int) -> np.ndarray:
        """Derivative `order` (one of `self.orders`) at the start of every piece (m,
        n_joints): `samples(breaks[:-1], (order,))[0]`, right-continuous at the breaks."""
        columns = self.columns[self.orders.index(order)]
        return _horner_gathered(columns, None, np.zeros(len(columns[0])))

    def at_ends(self, order: int) -> np.ndarray:
        """Derivative `order` at the end of every piece by its own polynomial (m, n_joints):
        `Piecewise.at_ends(order)`, the left limits at the breaks."""
        columns = self.columns[self.orders.index(order)]
        return _horner_gathered(columns, None, np.diff(self.breaks))


def _horner_gathered(columns: tuple[np.ndarray, ...], idx: np.ndarray | None, tau: np.ndarray):
    """`horner(coeffs[idx], tau)` → (n, n_joints), gathering one power's coefficients
    (m, n_joints) at a time: elementwise the same operations; idx None: every piece at its
    own τ (m,), nothing gathered."""
    out = np.zeros((len(tau), columns[0].shape[1]))
    tau = tau[:, None]
    for k in range(len(columns) - 1, -1, -1):
        out *= tau
        out += columns[k] if idx is None else columns[k].take(idx, axis=0)
    return out


def _horner_by_piece(columns: tuple[np.ndarray, ...], idx: np.ndarray, tau: np.ndarray):
    """`horner(coeffs[idx], tau)` for `idx` (n,) in order, each piece's times at once with
    its coefficients broadcast: elementwise the same operations."""
    out = np.empty((len(tau), columns[0].shape[1]))
    starts = np.searchsorted(idx, np.arange(len(columns[0]) + 1))
    for i in np.nonzero(np.diff(starts))[0]:
        rows = slice(starts[i], starts[i + 1])
        value = np.zeros((starts[i + 1] - starts[i], columns[0].shape[1]))
        t = tau[rows, None]
        for k in range(len(columns) - 1, -1, -1):
            value = value * t + columns[k][i]
        out[rows] = value
    return out


def horner(coeffs: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """Evaluate coeffs (n, n_joints, d+1) at tau (n,) → (n, n_joints)."""
    out = np.zeros(coeffs.shape[:2])
    tau = tau[:, None]
    for k in range(coeffs.shape[2] - 1, -1, -1):
        out = out * tau + coeffs[:, :, k]
    return out


def derivative(coeffs: np.ndarray, order: int) -> np.ndarray:
    """Coefficients of the order-th derivative, same trailing length (padded with zeros)."""
    coeffs = np.asarray(coeffs, dtype=np.float64)
    n = coeffs.shape[-1]
    out = np.zeros_like(coeffs)
    if order < n:  # d^order/dτ^order of τ^k is k!/(k − order)!·τ^(k − order)
        k = np.arange(order, n)
        factor = np.array([perm(int(i), order) for i in k], dtype=np.float64)
        out[..., : n - order] = coeffs[..., order:] * factor
    return out


def shift(coeffs: np.ndarray, delta: float) -> np.ndarray:
    """Re-express Σ c_k τ^k in τ' = τ − delta (Taylor shift). coeffs (..., d+1)."""
    n = coeffs.shape[-1]
    # new_k = Σ_{m≥k} c_m · C(m, k) · delta^(m−k)
    mat = np.zeros((n, n))
    for k in range(n):
        for m in range(k, n):
            mat[m, k] = comb(m, k) * delta ** (m - k)
    return coeffs @ mat


def merge_joints(parts: list[Piecewise]) -> Piecewise:
    """Stack single- or multi-joint curves over one time span onto the union of their breaks."""
    degree = max(p.degree for p in parts)
    parts = [p.with_degree(degree) for p in parts]
    breaks = np.unique(np.concatenate([p.breaks for p in parts]))
    starts = breaks[:-1]
    blocks = []
    for p in parts:
        idx = np.searchsorted(p.breaks, starts, side="right") - 1
        idx = np.clip(idx, 0, len(p.breaks) - 2)
        blocks.append(np.stack([shift(p.coeffs[i], s - p.breaks[i]) for i, s in zip(idx, starts)]))
    return Piecewise(breaks, np.concatenate(blocks, axis=1))


def concat(parts: list[Piecewise]) -> Piecewise:
    """Join curves end to start in time; each must begin where the previous one ends."""
    degree = max(p.degree for p in parts)
    parts = [p.with_degree(degree) for p in parts]
    for a, b in pairwise(parts):
        if a.breaks[-1] != b.breaks[0]:
            raise ValueError(f"curves do not meet: {a.breaks[-1]} != {b.breaks[0]}")
    breaks = np.concatenate([parts[0].breaks] + [p.breaks[1:] for p in parts[1:]])
    return Piecewise(breaks, np.concatenate([p.coeffs for p in parts], axis=0))


def split_at(curve: Piecewise, times: np.ndarray) -> Piecewise:
    """Insert extra breaks (e.g. way-point times) so that no piece straddles them."""
    inside = times[(times > curve.breaks[0]) & (times < curve.breaks[-1])]
    breaks = np.unique(np.concatenate([curve.breaks, inside]))
    if len(breaks) == len(curve.breaks):
        return curve
    starts = breaks[:-1]
    idx = curve.piece_index(starts)
    coeffs = np.stack([shift(curve.coeffs[i], s - curve.breaks[i]) for i, s in zip(idx, starts)])
    return Piecewise(breaks, coeffs)
