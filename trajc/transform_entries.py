"""Rigid transforms along samples, entry by entry (`Entries`): each entry of a rotation or
translation an array along the samples, a constant, or None where it is exactly zero, so
that composing a chain's joints skips the products that a right-angle origin's zeros make
(trajc.robot's numpy FK, trajc.dynamics' RNEA)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from trajc.robot import Joint

#: an entry of a transform along samples: an array (...), a constant, or None (exactly zero)
Entry = np.ndarray | float | None
#: a rigid transform along samples, entry by entry: rotation rows of columns, translation
Entries = tuple[tuple[tuple[Entry, ...], ...], tuple[Entry, ...]]

IDENTITY: Entries = (((1.0, None, None), (None, 1.0, None), (None, None, 1.0)), (None,) * 3)


def motion_entries(origin: np.ndarray, joint: Joint | None, value: np.ndarray) -> Entries:
    """origin (4, 4) @ joint_motion(joint, value) as `Entries` (joint None: the origin alone).
    For a unit axis a, R0·Rot(a, θ) = cos θ·R0(I − aaᵀ) + sin θ·R0[a]× + R0aaᵀ; a
    prismatic joint moves the origin by value·R0a."""
    r0, p0 = origin[:3, :3], origin[:3, 3]
    if joint is not None and joint.kind in ("revolute", "continuous"):
        a = joint.axis / np.linalg.norm(joint.axis)
        x, y, z = a
        along = np.outer(r0 @ a, a)
        turn = r0 @ np.array([[0, -z, y], [z, 0, -x], [-y, x, 0]])
        cos, sin = np.cos(value), np.sin(value)
        rot = tuple(
            tuple(
                _sum_of(((r0[i, j] - along[i, j], cos), (turn[i, j], sin)), along[i, j])
                for j in range(3)
            )
            for i in range(3)
        )
        return rot, tuple(_constant(v) for v in p0)
    rot = tuple(tuple(_constant(v) for v in row) for row in r0)
    if joint is not None and joint.kind == "prismatic":
        slide = r0 @ joint.axis
        return rot, tuple(_sum_of(((slide[i], value),), p0[i]) for i in range(3))
    return rot, tuple(_constant(v) for v in p0)


def _constant(v: float) -> float | None:
    return float(v) if v != 0 else None


def _sum_of(terms, constant: float) -> Entry:
    """Σ coefficient·array + constant, left to right, the zero coefficients left out."""
    out: Entry = None
    for c, x in terms:
        if c != 0:
            term = x if c == 1 else -x if c == -1 else c * x
            out = term if out is None else out + term
    if constant != 0:
        out = float(constant) if out is None else out + constant
    return out


def _product(a: Entry, b: Entry) -> Entry:
    """a·b, None where either is zero, the other where one is the constant 1."""
    if a is None or b is None:
        return None
    if isinstance(b, float) and b == 1.0:
        return a
    if isinstance(a, float) and a == 1.0:
        return b
    return a * b


def _dot(pairs) -> Entry:
    """Σ a·b over pairs of entries, left to right, the zeros left out."""
    out: Entry = None
    for a, b in pairs:
        term = _product(a, b)
        if term is not None:
            out = term if out is None else out + term
    return out


def compose(first: Entries, second: Entries) -> Entries:
    """The transform `first` @ `second`, entry by entry."""
    (r, p), (r2, p2) = first, second
    rot = tuple(tuple(_dot(zip(r[i], (row[k] for row in r2))) for k in range(3)) for i in range(3))
    pos = tuple(_dot(list(zip(r[i], p2)) + [(p[i], 1.0)]) for i in range(3))
    return rot, pos


def as_matrix(t: Entries, shape: tuple[int, ...]) -> np.ndarray:
    """The transform as arrays (*shape, 4, 4)."""
    out = np.zeros(shape + (4, 4))
    rot, pos = t
    for i in range(3):
        for j in range(3):
            if rot[i][j] is not None:
                out[..., i, j] = rot[i][j]
        if pos[i] is not None:
            out[..., i, 3] = pos[i]
    out[..., 3, 3] = 1.0
    return out
