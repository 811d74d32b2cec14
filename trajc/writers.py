"""Emitters: pure functions from a Trajectory to bytes (set-point CSV, curves JSON), and the
atomic file writer that puts them on disk."""

from __future__ import annotations

import errno
import math
import os
import re
import stat
import sys
import tempfile
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from itertools import chain
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import orjson

from trajc import ros2
from trajc.piecewise import Piecewise, derivative, horner
from trajc.sampling import grid, n_periods
from trajc.schemes import SCHEMES
from trajc.schemes.quintic import coefficients as quintic_coefficients
from trajc.trajectory import Trajectory

if TYPE_CHECKING:
    from trajc.compiler import Compiled

FIELDS = ("position", "velocity", "acceleration", "effort")
#: joint torques (len(t), n_joints) at times t, N·m or N
Torques = Callable[[np.ndarray], np.ndarray]
CURVES_FORMAT, CURVES_VERSION = "trajc-curves", 1
CHUNK_ROWS = 20_000


def csv_header(joints: Sequence[str], fields: Sequence[str]) -> str:
    columns = ["time"]
    for field in fields:
        columns += [j if field == "position" else f"{j}.{field}" for j in joints]
    return ",".join(columns)


def csv_chunks(
    traj: Trajectory, fields: Sequence[str], torques: Torques | None = None
) -> Iterator[bytes]:
    """Set-point CSV at the trajectory's rate, streamed in chunks of rows, so memory stays
    flat however long the program. Numbers are shortest round-trip decimals (lossless);
    −0.0 is written as 0.0 so that output does not depend on the sign of a zero. "effort"
    needs `torques`."""
    yield (csv_header(traj.joints, fields) + "\n").encode()
    total = n_periods(traj.duration, traj.rate) + 1
    for first in range(0, total, CHUNK_ROWS):
        t = grid(traj.duration, traj.rate, first, min(first + CHUNK_ROWS, total))
        columns = [t[:, None]] + [_column(traj, t, f, torques) for f in fields]
        yield format_rows(np.hstack(columns) + 0.0)


def _column(traj: Trajectory, t: np.ndarray, field: str, torques: Torques | None) -> np.ndarray:
    """One field of every joint at times t: a derivative of the curve, or the torques."""
    if field != "effort":
        return traj.sample(t, FIELDS.index(field))
    if torques is None:
        raise ValueError("the effort column needs the joint torques")
    return torques(t)


def format_rows(block: np.ndarray) -> bytes:
    """CSV lines for a (rows, columns) float64 block.

    Python's repr is the reference (shortest round-trip) but formats ~1.4 M floats/s here;
    orjson's compiled shortest round-trip formatter does ~20 M/s with the same guarantee
    (exponents read "1e-7" rather than "1e-07"). Its 2-D array output "[[a,b],[c,d]]" is
    turned into lines by one bytes replace."""
    if not np.all(np.isfinite(block)):
        raise ValueError("set-points must be finite")
    text = orjson.dumps(np.ascontiguousarray(block), option=orjson.OPT_SERIALIZE_NUMPY)
    return text[2:-2].replace(b"],[", b"\n") + b"\n"


def curves(
    traj: Trajectory,
    units: dict[str, str],
    segment_effort: Sequence[Sequence[float]] = (),
    station: dict | None = None,
) -> dict:
    """The curves document: per segment its pieces (θ(k), θ(k+1), Δt, θ̇(k), θ̇(k+1) and the
    polynomial coefficients per joint, ascending powers of local time) or, for a Cartesian
    segment's quintic Hermite pieces, its knots (`hermite_knots`); per segment the peak
    |torque| of each joint when computed; the station frame's motion (`station`) that the
    Cartesian curves, written in the station frame, are composed with. Every array is
    formatted once, for all pieces together, so the work is linear in the pieces."""
    curve = traj.curve
    segments = []
    for seg in traj.segments:
        pieces = traj.piece_range(seg)
        entry = _segment(seg, segment_effort)
        if seg.cartesian is not None and seg.time_optimal is None:
            entry["knots"] = hermite_knots(curve, pieces)
        else:  # time-optimal Cartesian segments: degree-6 pieces
            entry["pieces"] = _pieces(curve, pieces, _degree(curve, pieces, seg.scheme))
        segments.append(entry)
    return {
        "format": CURVES_FORMAT,
        "version": CURVES_VERSION,
        "robot": traj.robot,
        "joints": list(traj.joints),
        "units": {"time": "s", "joints": units},
        "rate": traj.rate,
        "duration": traj.duration,
        "polynomial": "q(t) = sum_k coefficients[joint][k] * (t - t0)^k",
        "hermite": HERMITE_FORM,
        **({"station": station} if station is not None else {}),
        "segments": segments,
    }


def _degree(curve, pieces: range, scheme) -> int:
    """The degree a segment's pieces are written with: its scheme's, or the highest power
    they hold where that is more (an lspb run's jerk-limited blends are cubic), so that no
    written coefficient list drops a term."""
    coeffs = curve.coeffs[pieces.start : pieces.stop]
    held = np.nonzero(np.any(coeffs != 0.0, axis=(0, 1)))[0]
    return max(SCHEMES[scheme].degree, int(held[-1]) if len(held) else 0)


#: how a segment's `knots` give its pieces (README, "Outputs")
HERMITE_FORM = (
    "knots: piece i from t[i] to t[i+1] is the quintic with q, v and acceleration a[i] at t[i] "
    "and q, v and acceleration a_before (where listed, else a[i+1]) at t[i+1]"
)


def _pieces(curve, pieces: range, degree: int) -> list[dict]:
    """Pieces i in `pieces`: start and end values and velocities, and coefficients; the start
    by the piece's own polynomial at τ = 0, the end (a left limit) by its own polynomial at
    its duration."""
    i = slice(pieces.start, pieces.stop)
    coeffs, breaks = curve.coeffs[i], curve.breaks[pieces.start : pieces.stop + 1]
    tau0 = np.zeros(len(coeffs))
    q0, v0 = (horner(derivative(coeffs, k), tau0).tolist() for k in (0, 1))
    q1, v1 = (x.tolist() for x in _own_ends(coeffs, np.diff(breaks)))
    t0, dt = breaks[:-1].tolist(), np.diff(breaks).tolist()
    c = coeffs[:, :, : degree + 1].tolist()
    return [
        {"t0": a, "dt": b, "q0": c0, "q1": c1, "v0": d0, "v1": d1, "coefficients": e}
        for a, b, c0, c1, d0, d1, e in zip(t0, dt, q0, q1, v0, v1, c)
    ]


def hermite_knots(curve, pieces: range) -> dict:
    """The knots of quintic pieces `pieces` (consecutive, degree ≤ 5): times `t`, and per
    knot and joint the position `q`, velocity `v` and acceleration `a` (each piece's own
    start; at the last knot the end of the last piece), and `a_before`: the knots where the
    acceleration just before differs from `a` (an lspb blend edge), with that acceleration.
    Each value is stored once; the pieces follow from their end conditions."""
    i = slice(pieces.start, pieces.stop)
    coeffs = curve.coeffs[i]
    if coeffs.shape[2] < 6:
        coeffs = np.pad(coeffs, ((0, 0), (0, 0), (0, 6 - coeffs.shape[2])))
    if np.any(coeffs[:, :, 6:] != 0.0):
        raise ValueError("knots describe quintic pieces only")
    t = curve.breaks[pieces.start : pieces.stop + 1]
    ends = np.stack(_own_ends(coeffs, np.diff(t), orders=3), axis=1)  # (m, 3, n)
    q, v, a = (
        np.vstack([coeffs[:, :, k] * factor, ends[-1, k]])
        for k, factor in ((0, 1.0), (1, 1.0), (2, 2.0))
    )
    before = ends[:-1, 2]  # at knots 1 … m−1, by the piece that ends there
    scale = 1.0 + np.maximum(np.abs(before), np.abs(a[1:-1]))
    step = np.nonzero(np.any(np.abs(before - a[1:-1]) > STEP_TOLERANCE * scale, axis=1))[0]
    return {
        "t": t.tolist(),
        "q": q.tolist(),
        "v": v.tolist(),
        "a": a.tolist(),
        "a_before": {"index": (step + 1).tolist(), "a": before[step].tolist()},
    }


#: a knot's acceleration from the left counts as a step (stored) beyond this relative gap;
#: below it the two differ by the rounding of evaluating the pieces
STEP_TOLERANCE = 1e-9


def curve_of(document: dict) -> Piecewise:
    """The piecewise curve of every joint that a curves document (`curves`) describes: its
    pieces as written, and the quintic Hermite pieces of its segments' knots; the same breaks
    as the trajectory's curve, and its values to the rounding of the quintic's coefficients."""
    breaks: list[float] = []
    blocks: list[np.ndarray] = []
    for seg in document["segments"]:
        if "knots" in seg:
            k = seg["knots"]
            t, q, v, a = (np.array(k[name], dtype=np.float64) for name in "tqva")
            before = a.copy()
            if k["a_before"]["index"]:
                before[k["a_before"]["index"]] = k["a_before"]["a"]
            h = np.diff(t)[:, None]
            blocks.append(quintic_coefficients(q[:-1], q[1:], h, v[:-1], v[1:], a[:-1], before[1:]))
            breaks += t[:-1].tolist()
        else:
            degree = max(len(p["coefficients"][0]) for p in seg["pieces"])
            blocks.append(
                np.array(
                    [
                        [c + [0.0] * (degree - len(c)) for c in p["coefficients"]]
                        for p in seg["pieces"]
                    ],
                    dtype=np.float64,
                )
            )
            breaks += [p["t0"] for p in seg["pieces"]]
    degree = max(b.shape[2] for b in blocks)
    coeffs = np.concatenate([np.pad(b, ((0, 0), (0, 0), (0, degree - b.shape[2]))) for b in blocks])
    return Piecewise(np.array(breaks + [document["duration"]]), coeffs)


def _segment(seg, segment_effort: Sequence[Sequence[float]]) -> dict:
    """A segment's entry, its pieces aside."""
    entry: dict = {
        "index": seg.index + 1,
        "from": seg.start,
        "to": seg.end,
        "space": seg.space,
        "scheme": seg.scheme.value,
        "t0": seg.t0,
        "duration": seg.t1 - seg.t0,
    }
    if segment_effort:
        entry["peak_effort"] = list(segment_effort[seg.index])
    if seg.space_auto:
        entry["space_auto"] = seg.space_auto
    if seg.stop:
        entry["stop"] = seg.stop
    if seg.cartesian is not None:
        pieces = None if seg.time_optimal is None else seg.time_optimal.joint_pieces
        entry["cartesian"] = _cartesian(seg.cartesian, pieces)
    if seg.time_optimal is not None:
        o = seg.time_optimal
        entry["time_optimal"] = {
            "parameterisation": o.parameterisation,
            "s0": o.s0,
            "s1": o.s1,
            "path_length": o.length,
            "bound": None if math.isnan(o.bound) else o.bound,
            "active": [{"s0": a, "s1": b, "constraint": c} for a, b, c in o.active],
        }
    if seg.scurve is not None:
        entry["scurve"] = {
            "synchronisation": seg.scurve.sync,
            "profiles": [
                {
                    "axis": r.axis,
                    "phase_durations": list(r.durations),
                    "binding": list(r.binding),
                    "limit_scale": r.limit_scale,
                }
                for r in seg.scurve.rows
            ],
        }
    return entry


def _cartesian(c, time_optimal: str | None = None) -> dict:
    """The Cartesian curve of a segment (station frame) beside the joint pieces that
    reproduce its set-points: the knots of quintic Hermite pieces at the controller samples,
    with the positions, exact joint velocities and accelerations of IK."""

    def pose(p: tuple[float, ...]) -> dict:
        return {"xyz": list(p[:3]), "quaternion": dict(zip("wxyz", p[3:]))}

    law = c.timing
    out = {
        "frame": "station",
        "path": c.path,
        "orientation": c.orientation,
        "constraint": c.constraint,
        "start": pose(c.start_pose),
        "end": pose(c.end_pose),
        "length": c.length,
        "angle": c.angle,
    }
    if law is not None:
        out["timing"] = {
            "polynomial": "s(t) = sum_k coefficients[k] * (t - t0)^k, s from 0 to 1",
            "pieces": [
                {
                    "t0": float(law.breaks[i]),
                    "dt": float(law.durations[i]),
                    "coefficients": law.coeffs[i, 0].tolist(),
                }
                for i in range(len(law.durations))
            ],
        }
    if c.blend_half_widths is not None:
        out["blends"] = {
            "form": "lines at constant velocity joined by parabolic blends of half-width tau "
            "about each via: p = P + g*v_in + f*v_out, R = exp(f*w_out) exp(g*w_in) R_via, "
            "u = t - t_via, f = (u + tau)^2 / (4 tau), g = u - f",
            "half_width_start": c.blend_half_widths[0],
            "half_width_end": c.blend_half_widths[1],
        }
        if c.via_passing is not None:
            out["blends"]["end_via_passing"] = {
                "position": c.via_passing[0],
                "orientation": c.via_passing[1],
            }
        if c.blend_radius is not None:
            out["blends"]["end_via_radius"] = c.blend_radius
            out["blends"]["end_via_acceleration"] = c.blend_acceleration
        if c.blend_jerk_times is not None:
            out["blends"]["form"] = (
                "lines at constant velocity joined by jerk-limited blends of half-width tau "
                "about each via: p = P + g*v_in + f*v_out, R = exp(f*w_out) exp(g*w_in) R_via, "
                "u = t - t_via, g = u - f, f(u) the position of a velocity ramp from 0 to 1 "
                "over [-tau, tau] whose acceleration rises linearly for jerk_time, holds "
                "1/(2 tau - jerk_time) and falls linearly for jerk_time"
            )
            out["blends"]["jerk_time_start"] = c.blend_jerk_times[0]
            out["blends"]["jerk_time_end"] = c.blend_jerk_times[1]
    return {
        **out,
        "joint_pieces": (
            f"{time_optimal}: the time-optimal timing of the C2 spline through IK solutions"
            if time_optimal is not None
            else "quintic Hermite between IK solutions at the curve's breaks and the controller "
            "samples: the segment's knots"
        ),
        "knot_deviation": {
            "position": c.knot_deviation_position,
            "orientation": c.knot_deviation_orientation,
        },
        "ik_error": {"position": c.position_error, "orientation": c.orientation_error},
        "singularity": {
            "sigma_min": c.sigma_min,
            "t": c.sigma_time,
            "manipulability_min": c.manipulability,
            "manipulability_t": c.manipulability_time,
        },
    }


def _own_ends(coeffs: np.ndarray, tau: np.ndarray, orders: int = 2) -> tuple[np.ndarray, ...]:
    """Value and derivatives up to `orders` − 1 of pieces `coeffs` (m, n, d+1) at their own
    durations tau (m,): the left limits at their ends, (m, n) each."""
    k = np.arange(coeffs.shape[2])
    powers = tau[:, None] ** k  # (m, d+1)
    out = []
    for order in range(orders):
        factor = np.array([math.perm(int(i), order) for i in k], dtype=np.float64)
        shifted = np.zeros_like(powers)
        shifted[:, order:] = powers[:, : k.size - order]
        # batched matmul: the same sums, in the same order, as each piece's own coeffs @ powers
        out.append(np.matmul(coeffs, (shifted * factor)[:, :, None])[:, :, 0])
    return tuple(out)


def json_bytes(document: dict) -> bytes:
    """The document as indented JSON. orjson's compiled encoder (with the shortest
    round-trip floats the CSV has) formats ~50× faster than the json module's indenting
    one, which is pure Python; it would write NaN and ±inf as null, so they are refused
    first, as JSON has no such numbers."""
    _refuse_non_finite(document)
    option = orjson.OPT_INDENT_2 | orjson.OPT_SERIALIZE_NUMPY  # numpy scalars as numbers
    return orjson.dumps(document, option=option) + b"\n"


def _refuse_non_finite(value) -> None:
    """Raise ValueError on a NaN or ±inf anywhere in nested dicts and lists: a list of plain
    numbers, or of lists of them (knots × joints), is checked in one pass, anything else
    element by element."""
    if isinstance(value, dict):
        for item in value.values():
            _refuse_non_finite(item)
    elif isinstance(value, list):
        try:
            finite = all(map(math.isfinite, value))
        except TypeError:  # not only numbers: nested lists, dicts, strings, None
            try:
                finite = all(map(math.isfinite, chain.from_iterable(value)))
            except TypeError:  # deeper, or not only lists of numbers
                for item in value:
                    _refuse_non_finite(item)
                return
        if not finite:
            raise ValueError("the curves document holds a NaN or an infinity")
    elif isinstance(value, np.ndarray | np.floating | float) and not np.all(np.isfinite(value)):
        raise ValueError("the curves document holds a NaN or an infinity")


ROS2_POINTS = ("rate", "knots")


@dataclass(frozen=True, slots=True)
class OutputOptions:
    """What a writer is asked for beyond the program. fields: the CSV's columns (`FIELDS`,
    position first; for ros2, "effort" adds the points' effort). ros2_points: "rate" (every
    set-point) or "knots" (the curve's breaks); ros2_goal: write a FollowJointTrajectory goal;
    goal_tolerance: per joint (position, velocity, acceleration) rad or m and per s, s²;
    goal_time_tolerance: s. The goal's tolerances are written only when given."""

    fields: tuple[str, ...] = ("position",)
    ros2_points: str = "rate"
    ros2_goal: bool = False
    goal_tolerance: tuple[float, float, float] | None = None
    goal_time_tolerance: float | None = None

    def __post_init__(self) -> None:
        if self.ros2_points not in ROS2_POINTS:
            raise ValueError(f"ros2_points must be one of {ROS2_POINTS}, got {self.ros2_points!r}")


#: A writer: the compiled program (its trajectory, which carries the controller rate, its
#: plan and its report) and the options asked for in; the file's bytes out, in chunks.
#: A new output format is one such function and its entry in WRITERS (the CLI's `--format`
#: names are these keys).
Writer = Callable[["Compiled", OutputOptions], Iterator[bytes]]


def setpoints_csv(compiled: Compiled, options: OutputOptions) -> Iterator[bytes]:
    """Set-points at the controller rate, one row per period (`csv_chunks`)."""
    return csv_chunks(_feasible(compiled), options.fields, compiled.torques)


def curves_document(compiled: Compiled) -> dict:
    """The curves document of a compiled program (`curves`), with the clearances where the
    task checks collisions."""
    document = curves(
        _feasible(compiled),
        compiled.units(),
        compiled.report.segment_effort,
        compiled.plan.station.describe(),
    )
    if compiled.report.collision is not None:  # only where the task checks collisions
        document["collision"] = compiled.report.collision.document()
    if compiled.avoided:  # the vias generated around obstacles (trajc.avoidance)
        document["vias"] = [a.document() for a in compiled.avoided]
    return document


def curves_json(compiled: Compiled, options: OutputOptions) -> Iterator[bytes]:
    """The curves document (`curves`); it holds every joint's polynomials, so the CSV's
    `fields` do not apply."""
    yield json_bytes(curves_document(compiled))


def ros2_yaml(compiled: Compiled, options: OutputOptions) -> Iterator[bytes]:
    """A ROS 2 JointTrajectory (or, with `ros2_goal`, a FollowJointTrajectory goal) as the
    YAML `ros2 topic pub` / `ros2 action send_goal` read (`trajc.ros2`): positions,
    velocities and accelerations at every set-point or at the knots, effort when asked."""
    traj = _feasible(compiled)
    effort = "effort" in options.fields
    indent = "  " if options.ros2_goal else ""
    if options.ros2_goal:
        yield b"trajectory:\n"
    yield ros2.trajectory_head(traj.joints, indent)
    if options.ros2_points == "knots":
        t, ns = ros2.knots(traj.curve)
        q, qd, qdd = (traj.sample(t, order) for order in (0, 1, 2))
        yield ros2.points(ns, q, qd, qdd, compiled.torques(t) if effort else None, indent)
    else:
        total = n_periods(traj.duration, traj.rate) + 1
        for first in range(0, total, CHUNK_ROWS):
            last = min(first + CHUNK_ROWS, total)
            t = grid(traj.duration, traj.rate, first, last)
            ns = list(ros2.setpoint_nanoseconds(range(first, last), traj.rate))
            q, qd, qdd = (traj.sample(t, order) for order in (0, 1, 2))
            yield ros2.points(ns, q, qd, qdd, compiled.torques(t) if effort else None, indent)
    if options.ros2_goal:
        yield ros2.goal_tail(traj.joints, options.goal_tolerance, options.goal_time_tolerance)


WRITERS: Mapping[str, Writer] = {"csv": setpoints_csv, "json": curves_json, "ros2": ros2_yaml}
#: each format's file name ending, for outputs written beside the task (never `.yaml`: that
#: would be the task)
SUFFIXES: Mapping[str, str] = {"csv": ".csv", "json": ".json", "ros2": ".ros2.yaml"}


def _feasible(compiled: Compiled) -> Trajectory:
    if compiled.trajectory is None or not compiled.feasible:
        raise ValueError("an infeasible program has no trajectory to write")
    return compiled.trajectory


def write(target: str | Path, chunks: Iterable[bytes]) -> None:
    """Write `chunks` to what `target` names: "-" is stdout; a regular file (or a new one) is
    replaced atomically (temp file in the same folder, then rename), keeping its permissions
    (a new file gets the umask's); a symlink's target is what gets replaced, never the link;
    special files (character devices, FIFOs, /dev/stdout and other /dev/fd/N) are written in
    place. A failure leaves an existing regular file untouched and no partial file behind.

    A reader that closes the pipe early (`-o - | head`) raises BrokenPipeError: that is the
    reader's choice, and the CLI ends quietly on it (exit 0)."""
    destination = _destination(str(target))
    if isinstance(destination, int):
        _write_fd(destination, chunks)
    elif destination.exists() and not destination.is_file():
        _write_in_place(destination, chunks)
    else:
        _replace(destination, chunks)


#: paths that name an open file descriptor of this process rather than a file
_FD_PATHS = {"/dev/stdin": 0, "/dev/stdout": 1, "/dev/stderr": 2}
_FD_PATH = re.compile(r"^/(?:dev/fd|proc/self/fd|proc/(\d+)/fd)/(\d+)$")
_MAX_LINKS = 40  # as Linux's own limit on symlinks followed in one lookup


def _destination(target: str) -> Path | int:
    """What writing to `target` writes to: a file descriptor (for "-", /dev/stdout, /dev/fd/N,
    /proc/self/fd/N, or a link to one of them), or the path at the end of its symlinks."""
    if target == "-":
        return 1
    path = Path(os.path.abspath(target))
    for _ in range(_MAX_LINKS):
        if path.name in ("", ".", ".."):  # a folder: nothing to write to, and no link
            return Path(os.path.realpath(path))
        path = Path(os.path.realpath(path.parent)) / path.name  # folders' links resolved
        fd = _fd_named(str(path))
        if fd is not None:
            return fd
        if not path.is_symlink():
            return path
        path = path.parent / os.readlink(path)
    raise OSError(errno.ELOOP, os.strerror(errno.ELOOP), target)


def _fd_named(path: str) -> int | None:
    if path in _FD_PATHS:
        return _FD_PATHS[path]
    match = _FD_PATH.match(path)
    if match and match.group(1) in (None, str(os.getpid())):
        return int(match.group(2))
    return None


def _write_fd(fd: int, chunks: Iterable[bytes]) -> None:
    """Write to an open descriptor of this process: stdout through sys.stdout (so that its
    buffer, and a replaced sys.stdout, stay in order), any other through a duplicate."""
    if fd == 1:
        out = sys.stdout.buffer
        for chunk in chunks:
            out.write(chunk)
        out.flush()
        return
    with os.fdopen(os.dup(fd), "wb") as f:
        for chunk in chunks:
            f.write(chunk)


def _write_in_place(path: Path, chunks: Iterable[bytes]) -> None:
    """A device or FIFO: opened for writing as it is (it cannot be renamed over, and
    truncating means nothing to it)."""
    with open(path, "wb") as f:
        for chunk in chunks:
            f.write(chunk)


def _replace(path: Path, chunks: Iterable[bytes]) -> None:
    """A regular file, or a new one: written to a temp file beside it, then renamed over it."""
    mode = stat.S_IMODE(path.stat().st_mode) if path.exists() else 0o666 & ~_umask()
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            for chunk in chunks:
                f.write(chunk)
        os.chmod(tmp, mode)
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def _umask() -> int:
    mask = os.umask(0o022)  # the only way to read it is to set it: put it straight back
    os.umask(mask)
    return mask
