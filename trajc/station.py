"""The station frame and its motion relative to the robot base (the notes: a trajectory is
specified relative to the station frame, which "allows generalisation to moving station
frames", e.g. conveyor belts).

S(t) (4, 4) is the station frame in the base frame at program time t (s); its twist is
[v; ω]: v the velocity of the station's origin and ω its angular velocity, both in the base
frame (m/s, rad/s). A tool pose P written in the station frame is S(t)·P in the base frame;
a tool path P(t) with station-frame twist (v_P, ω_P) composes to S(t)·P(t) with

    v = v_S + ω_S × (R_S·p_P) + R_S·v_P,        ω = ω_S + R_S·ω_P.

Four motions: `Fixed` (the static station), `Conveyor` (constant linear velocity),
`Turntable` (constant rotation about an axis through a centre) and `Profile` (a sampled
pose profile, C² position by a not-a-knot cubic spline, C² orientation by scipy's
RotationSpline). Each is written so that zero motion gives S(t) bit-identical to the fixed
station: a zero-speed conveyor compiles to the bytes of a static frame.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from trajc import inputs
from trajc.errors import Span, TaskError
from trajc.rotations import matrix_quaternion, quaternion_matrix, rpy_matrices, skew


@dataclass(frozen=True)
class Fixed:
    """The station at one pose (4, 4) in the base frame for all time."""

    pose: np.ndarray
    moving = False

    def poses(self, t: np.ndarray) -> np.ndarray:
        return np.broadcast_to(self.pose, (len(np.atleast_1d(t)), 4, 4)).copy()

    def twists(self, t: np.ndarray) -> np.ndarray:
        return np.zeros((len(np.atleast_1d(t)), 6))

    def describe(self) -> dict:
        return {"motion": "fixed", "pose": _pose_dict(self.pose)}

    def label(self) -> str:
        return "fixed"


@dataclass(frozen=True)
class Conveyor:
    """S(t) = Trans(velocity·(t − time))·pose: a belt moving at constant velocity (3,) m/s,
    base frame; the station is at `pose` at program time `time`."""

    pose: np.ndarray
    time: float
    velocity: np.ndarray

    @property
    def moving(self) -> bool:
        return bool(np.any(self.velocity != 0))

    def poses(self, t: np.ndarray) -> np.ndarray:
        t = np.atleast_1d(np.asarray(t, dtype=np.float64))
        out = np.broadcast_to(self.pose, (len(t), 4, 4)).copy()
        out[:, :3, 3] = self.pose[:3, 3] + (t - self.time)[:, None] * self.velocity
        return out

    def twists(self, t: np.ndarray) -> np.ndarray:
        out = np.zeros((len(np.atleast_1d(t)), 6))
        out[:, :3] = self.velocity
        return out

    def describe(self) -> dict:
        return {
            "motion": "conveyor",
            "pose": _pose_dict(self.pose),
            "time": self.time,
            "velocity": self.velocity.tolist(),
        }

    def label(self) -> str:
        speed = float(np.linalg.norm(self.velocity))
        return f"conveyor at {speed:.6g} m/s along {_vector(self.velocity / (speed or 1))}"


@dataclass(frozen=True)
class Turntable:
    """S(t) = Rot(axis, rate·(t − time)) about the line through `centre` · pose: a table
    turning at `rate` rad/s about a unit `axis` (3,), both in the base frame."""

    pose: np.ndarray
    time: float
    axis: np.ndarray
    centre: np.ndarray
    rate: float

    @property
    def moving(self) -> bool:
        return self.rate != 0

    def _turn(self, t: np.ndarray) -> np.ndarray:
        angle = self.rate * (np.atleast_1d(np.asarray(t, dtype=np.float64)) - self.time)
        k = skew(self.axis)
        s, c = np.sin(angle)[:, None, None], np.cos(angle)[:, None, None]
        return np.eye(3) + s * k + (1 - c) * (k @ k)

    def poses(self, t: np.ndarray) -> np.ndarray:
        turn = self._turn(t)
        out = np.broadcast_to(self.pose, (len(turn), 4, 4)).copy()
        out[:, :3, :3] = turn @ self.pose[:3, :3]
        # R·p + (c − R·c): exactly p when R is the identity (zero rate)
        out[:, :3, 3] = turn @ self.pose[:3, 3] + (self.centre - turn @ self.centre)
        return out

    def twists(self, t: np.ndarray) -> np.ndarray:
        omega = self.rate * self.axis
        origin = self.poses(t)[:, :3, 3]
        out = np.zeros((len(origin), 6))
        out[:, :3] = np.cross(omega, origin - self.centre)
        out[:, 3:] = omega
        return out

    def describe(self) -> dict:
        return {
            "motion": "turntable",
            "pose": _pose_dict(self.pose),
            "time": self.time,
            "axis": self.axis.tolist(),
            "centre": self.centre.tolist(),
            "rate": self.rate,
        }

    def label(self) -> str:
        return (
            f"turntable at {math.degrees(self.rate):.6g}°/s about {_vector(self.axis)} "
            f"through {_vector(self.centre)} m"
        )


@dataclass(frozen=True)
class Profile:
    """Station poses sampled over time (a belt of varying speed): rows of `times` (k,) s on
    the profile's clock, positions (k, 3) m and rotations (k, 3, 3) in the base frame. Program
    time t reads the profile at t − `time`. Position: not-a-knot cubic spline (C²);
    orientation: scipy's RotationSpline (C², angular rate continuous)."""

    source: str  # the file as the task names it (relative to the task file)
    span: Span
    time: float
    times: np.ndarray
    positions: np.ndarray
    rotations: np.ndarray
    moving = True
    _splines: tuple = field(default=(), repr=False, compare=False)

    def __post_init__(self) -> None:
        from scipy.interpolate import CubicSpline  # only tasks with a profile pay for scipy
        from scipy.spatial.transform import Rotation, RotationSpline

        position = CubicSpline(self.times, self.positions, axis=0)
        orientation = RotationSpline(self.times, Rotation.from_matrix(self.rotations))
        object.__setattr__(self, "_splines", (position, orientation))

    @property
    def window(self) -> tuple[float, float]:
        """The program times the profile covers."""
        return float(self.times[0] + self.time), float(self.times[-1] + self.time)

    def _clock(self, t: np.ndarray) -> np.ndarray:
        return np.atleast_1d(np.asarray(t, dtype=np.float64)) - self.time

    def poses(self, t: np.ndarray) -> np.ndarray:
        tau = self._clock(t)
        position, orientation = self._splines
        out = np.zeros((len(tau), 4, 4))
        out[:, 3, 3] = 1.0
        out[:, :3, 3] = position(tau)
        out[:, :3, :3] = orientation(tau).as_matrix()
        return out

    def twists(self, t: np.ndarray) -> np.ndarray:
        tau = self._clock(t)
        position, orientation = self._splines
        rotation = orientation(tau).as_matrix()
        body_rate = orientation(tau, 1)  # scipy: angular rate in the rotating (body) frame
        out = np.zeros((len(tau), 6))
        out[:, :3] = position(tau, 1)
        out[:, 3:] = np.einsum("nij,nj->ni", rotation, body_rate)
        return out

    def describe(self) -> dict:
        return {
            "motion": "profile",
            "file": self.source,
            "time": self.time,
            "samples": len(self.times),
            "interpolation": "position: not-a-knot cubic spline; orientation: C2 rotation "
            "spline (scipy RotationSpline)",
        }

    def label(self) -> str:
        lo, hi = self.window
        return f"profile {self.source} ({len(self.times)} samples, t {lo:.6g}–{hi:.6g} s)"


Station = Fixed | Conveyor | Turntable | Profile


def at(station: Station, t: float) -> np.ndarray:
    """S(t) (4, 4)."""
    return station.poses(np.array([float(t)]))[0]


def compose(
    station: Station, t: np.ndarray, poses: np.ndarray, twists: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Base-frame poses (N, 4, 4) and twists (N, 6) of station-frame poses and twists at
    times t (N,): S(t)·P and the rigid-body composition of the module docstring."""
    frame = station.poses(t)
    return frame @ poses, _twists(station, t, frame, poses[:, :3, 3], twists)


def compose_twists(
    station: Station, t: np.ndarray, positions: np.ndarray | None, twists: np.ndarray
) -> np.ndarray:
    """The twists of `compose` alone, (N, 6), from the path's positions (N, 3) in the
    station frame: they enter only through ω_S × (R_S·p), so a station that does not move
    needs none (positions None), and a caller need not evaluate the path's poses."""
    return _twists(station, t, station.poses(t), positions, twists)


def _twists(
    station: Station,
    t: np.ndarray,
    frame: np.ndarray,
    positions: np.ndarray | None,
    twists: np.ndarray,
) -> np.ndarray:
    """v = v_S + ω_S × (R_S·p) + R_S·v_P, ω = ω_S + R_S·ω_P, summed left to right; the
    middle term is left out where the station does not move (then ω_S = 0, and with the
    fixed station's v_S = +0 the sums are bitwise those with the term)."""
    if positions is None and station.moving:
        raise ValueError("a moving station's twists need the path's positions")
    moving = station.twists(t)
    rotation = frame[:, :3, :3]
    out_twist = np.empty_like(twists)
    linear = moving[:, :3]
    if positions is not None:
        linear = linear + np.cross(moving[:, 3:], np.einsum("nij,nj->ni", rotation, positions))
    out_twist[:, :3] = linear + np.einsum("nij,nj->ni", rotation, twists[:, :3])
    out_twist[:, 3:] = moving[:, 3:] + np.einsum("nij,nj->ni", rotation, twists[:, 3:])
    return out_twist


def read_profile(path: Path, span: Span, time: float, written: str = "") -> Profile:
    """A station profile CSV: a header `t,x,y,z,qw,qx,qy,qz` (quaternion) or
    `t,x,y,z,roll,pitch,yaw` (URDF rpy), then one row per sample; s, m, rad; times
    increasing. Errors name the file, line and column."""
    file = str(path)
    inputs.record(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise TaskError(span, f"cannot read station profile {file}: {exc.strerror}") from None
    except UnicodeDecodeError:
        raise TaskError(span, f"station profile {file} is not UTF-8 text") from None
    rows = list(csv.reader(text.splitlines()))
    if not rows:
        raise TaskError(Span(file, 1, 1), "the station profile is empty")
    header = [c.strip() for c in rows[0]]
    forms = {
        ("t", "x", "y", "z", "qw", "qx", "qy", "qz"): "quaternion",
        ("t", "x", "y", "z", "roll", "pitch", "yaw"): "rpy",
    }
    form = forms.get(tuple(header))
    if form is None:
        raise TaskError(
            Span(file, 1, 1),
            f"unknown header {','.join(header)!r}",
            "the first line must be 't,x,y,z,qw,qx,qy,qz' or 't,x,y,z,roll,pitch,yaw' (s, m, rad)",
        )
    values: list[list[float]] = []
    for line, row in enumerate(rows[1:], start=2):
        if not row or all(not c.strip() for c in row):
            continue
        if len(row) != len(header):
            raise TaskError(Span(file, line, 1), f"expected {len(header)} values, got {len(row)}")
        numbers, col = [], 1
        for cell, name in zip(row, header):
            try:
                x = float(cell)
            except ValueError:
                x = math.nan
            if not math.isfinite(x):
                raise TaskError(
                    Span(file, line, col), f"{name} must be a finite number, got {cell.strip()!r}"
                )
            numbers.append(x)
            col += len(cell) + 1
        if values and numbers[0] <= values[-1][0]:
            raise TaskError(
                Span(file, line, 1),
                f"time {numbers[0]:.6g} s is not after the previous sample's {values[-1][0]:.6g} s",
                "times must increase",
            )
        if form == "quaternion" and not np.linalg.norm(numbers[4:]) > 1e-9:
            raise TaskError(Span(file, line, 1), "the quaternion has zero length")
        values.append(numbers)
    if len(values) < 2:
        raise TaskError(Span(file, 1, 1), "a station profile needs at least two samples")
    data = np.array(values)
    if form == "quaternion":
        rotations = np.array([quaternion_matrix(q) for q in data[:, 4:8]])
    else:
        rotations = rpy_matrices(data[:, 4:7])
    return Profile(written or file, span, time, data[:, 0], data[:, 1:4], rotations)


def _pose_dict(t: np.ndarray) -> dict:
    return {
        "xyz": t[:3, 3].tolist(),
        "quaternion": dict(zip("wxyz", matrix_quaternion(t[:3, :3]).tolist())),
    }


def _vector(v: np.ndarray) -> str:
    return "[" + ", ".join(f"{x:.4g}" for x in v) + "]"
