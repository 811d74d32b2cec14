"""Check a trajectory against joint limits, exactly: every polynomial piece is examined at its
ends and at the real roots of its next derivative, so a limit exceeded between two set-points
is found as surely as one exceeded at a set-point."""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

import numpy as np

from trajc.errors import Span
from trajc.piecewise import derivative
from trajc.plan import Limits
from trajc.trajectory import Trajectory

_REL, _ABS = 1e-9, 1e-12  # a value this close to its limit is within it (rounding)


class LimitKind(str, Enum):
    POSITION = "position"
    VELOCITY = "velocity"
    ACCELERATION = "acceleration"


UNITS = {LimitKind.POSITION: "", LimitKind.VELOCITY: "/s", LimitKind.ACCELERATION: "/s^2"}


@dataclass(frozen=True, slots=True)
class Violation:
    """The worst excess of one limit by one joint within one segment."""

    kind: LimitKind
    segment: int
    start: str
    end: str
    time: float
    joint: str
    value: float
    limit: float
    span: Span | None

    def message(self, angular: bool) -> str:
        unit = ("rad" if angular else "m") + UNITS[self.kind]
        where = f"{self.span}: " if self.span else ""
        return (
            f"{where}segment {self.segment + 1} '{self.start}'→'{self.end}': {self.joint} "
            f"{self.kind.value} {self.value:.6g} {unit} at t={self.time:.6g} s exceeds "
            f"the limit {self.limit:.6g} {unit}"
        )


@dataclass(frozen=True, slots=True)
class Peak:
    """The extreme of one quantity for one joint over the whole trajectory; ratio = value /
    limit (for position: the fraction of the half-range used, 1 = at a limit)."""

    kind: LimitKind
    joint: str
    value: float
    time: float
    limit: float
    ratio: float


@dataclass(frozen=True, slots=True)
class Report:
    peaks: tuple[Peak, ...]
    violations: tuple[Violation, ...]
    notes: tuple[str, ...] = ()

    @property
    def ok(self) -> bool:
        return not self.violations


@dataclass(frozen=True, slots=True)
class Extremes:
    """Per piece and joint: the min and max of a derivative and where they occur (local τ)."""

    lo: np.ndarray
    lo_tau: np.ndarray
    hi: np.ndarray
    hi_tau: np.ndarray


def piece_extremes(coeffs: np.ndarray, durations: np.ndarray, order: int) -> Extremes:
    """Exact extremes of derivative `order` on each piece: coeffs (m, n_joints, d+1)."""
    f = derivative(coeffs, order)
    df = derivative(coeffs, order + 1)
    m, nj, width = coeffs.shape
    taus = [np.zeros((m, nj)), np.broadcast_to(durations[:, None], (m, nj))]
    roots = _real_roots(df.reshape(m * nj, width)).reshape(m, nj, -1)
    taus += [roots[:, :, k] for k in range(roots.shape[2])]
    candidates = np.stack(taus, axis=-1)  # (m, nj, c), NaN where no root
    inside = ~np.isnan(candidates) & (candidates >= 0) & (candidates <= durations[:, None, None])
    tau = np.where(inside, candidates, 0.0)
    values = np.zeros_like(tau)
    for k in range(width - 1, -1, -1):
        values = values * tau + f[:, :, k : k + 1]
    lo_v = np.where(inside, values, np.inf)
    hi_v = np.where(inside, values, -np.inf)
    lo_i, hi_i = np.argmin(lo_v, axis=-1), np.argmax(hi_v, axis=-1)
    return Extremes(_pick(lo_v, lo_i), _pick(tau, lo_i), _pick(hi_v, hi_i), _pick(tau, hi_i))


def _pick(values: np.ndarray, index: np.ndarray) -> np.ndarray:
    return np.take_along_axis(values, index[..., None], axis=-1)[..., 0]


def _real_roots(polys: np.ndarray) -> np.ndarray:
    """Real roots of each ascending polynomial (N, d+1) → (N, d), NaN-padded (batched
    companion-matrix eigenvalues, grouped by effective degree)."""
    n, width = polys.shape
    out = np.full((n, max(width - 1, 1)), np.nan)
    nonzero = np.abs(polys) > 0
    degree = np.where(nonzero.any(axis=1), width - 1 - np.argmax(nonzero[:, ::-1], axis=1), 0)
    for d in range(1, width):
        rows = np.nonzero(degree == d)[0]
        if len(rows) == 0:
            continue
        p = polys[rows, : d + 1]
        companion = np.zeros((len(rows), d, d))
        companion[:, 0, :] = -p[:, d - 1 :: -1] / p[:, d : d + 1]
        if d > 1:
            companion[:, np.arange(1, d), np.arange(d - 1)] = 1.0
        eig = np.linalg.eigvals(companion)
        real = np.abs(eig.imag) <= 1e-9 * np.maximum(1.0, np.abs(eig.real))
        out[rows, :d] = np.where(real, eig.real, np.nan)
    return out


def check(traj: Trajectory, limits: Limits) -> Report:
    """Every limit on every piece; one Violation per (limit, joint, segment) at its worst."""
    curve = traj.curve
    durations = curve.durations
    starts = curve.breaks[:-1]
    peaks: list[Peak] = []
    violations: list[Violation] = []
    bounds = {
        LimitKind.POSITION: (limits.lower, limits.upper),
        LimitKind.VELOCITY: (-limits.velocity, limits.velocity),
        LimitKind.ACCELERATION: (-limits.acceleration, limits.acceleration),
    }
    for order, kind in enumerate(LimitKind):
        ext = piece_extremes(curve.coeffs, durations, order)
        lower, upper = bounds[kind]
        for j, joint in enumerate(traj.joints):
            peaks.append(_peak(kind, joint, ext, j, starts, lower[j], upper[j]))
            violations += _violations(traj, kind, joint, ext, j, starts, lower[j], upper[j])
    violations.sort(key=lambda v: (v.time, v.joint))
    return Report(tuple(peaks), tuple(violations))


def _peak(kind, joint, ext: Extremes, j, starts, lower, upper) -> Peak:
    i_hi, i_lo = int(np.argmax(ext.hi[:, j])), int(np.argmin(ext.lo[:, j]))
    hi, lo = ext.hi[i_hi, j], ext.lo[i_lo, j]
    if kind is LimitKind.POSITION and np.isfinite(upper - lower):
        mid, half = (upper + lower) / 2, (upper - lower) / 2
        ratio = max(hi - mid, mid - lo) / half if half else 1.0
        use_hi = hi - mid >= mid - lo
        limit = upper if use_hi else lower
    elif kind is LimitKind.POSITION:  # continuous joint: no position limit
        use_hi, limit, ratio = hi >= -lo, upper, 0.0
    else:
        use_hi = hi >= -lo
        limit = upper
        ratio = max(hi, -lo) / upper if np.isfinite(upper) and upper > 0 else 0.0
    i = i_hi if use_hi else i_lo
    value, tau = (hi, ext.hi_tau[i, j]) if use_hi else (lo, ext.lo_tau[i, j])
    return Peak(kind, joint, float(value), float(starts[i] + tau), float(limit), float(ratio))


def _violations(traj, kind, joint, ext: Extremes, j, starts, lower, upper) -> list[Violation]:
    out = []
    over = ext.hi[:, j] > upper + _REL * abs(upper) + _ABS
    under = ext.lo[:, j] < lower - _REL * abs(lower) - _ABS
    for seg in traj.segments:
        pieces = np.array(traj.piece_range(seg))
        excess = np.concatenate(
            [
                np.where(over[pieces], ext.hi[pieces, j] - upper, -np.inf),
                np.where(under[pieces], lower - ext.lo[pieces, j], -np.inf),
            ]
        )
        if not np.isfinite(excess.max()):
            continue
        k = int(np.argmax(excess))
        high = k < len(pieces)
        i = pieces[k % len(pieces)]
        value = ext.hi[i, j] if high else ext.lo[i, j]
        tau = ext.hi_tau[i, j] if high else ext.lo_tau[i, j]
        limit = upper if high else lower
        out.append(
            Violation(
                kind,
                seg.index,
                seg.start,
                seg.end,
                float(starts[i] + tau),
                joint,
                float(value),
                float(abs(limit) if kind is not LimitKind.POSITION else limit),
                seg.span,
            )
        )
    return out
