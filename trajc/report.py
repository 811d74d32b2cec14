"""Plain-text tables for `trajc check` and `trajc info`."""

from __future__ import annotations

import math

from trajc.modes import Constraint
from trajc.robot import Robot
from trajc.validate import unit


def _fmt(x: float) -> str:
    return "inf" if math.isinf(x) else f"{x:.6g}"


def _grid(rows: list[list[str]]) -> str:
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def table(compiled) -> str:
    """Peak of every limited quantity per joint: value, time, limit, ratio."""
    rows = [["joint", "quantity", "peak", "unit", "at t [s]", "limit", "ratio"]]
    for p in compiled.report.peaks:
        angular = compiled.robot.joint(p.joint).is_angular
        flag = "  VIOLATED" if p.ratio > 1 + 1e-9 else ""
        rows.append(
            [
                p.joint,
                p.kind.value,
                _fmt(p.value),
                unit(p.kind, angular),
                _fmt(p.time),
                _fmt(p.limit),
                f"{p.ratio:.4f}{flag}",
            ]
        )
    traj = compiled.trajectory
    head = (
        f"{compiled.task.path}: {len(traj.segments)} segments, {traj.duration:.6g} s, "
        f"{compiled.plan.rate:g} Hz, robot {traj.robot}"
    )
    status = "ok" if compiled.report.ok else f"{len(compiled.report.violations)} violation(s)"
    extra = "".join(line + "\n" for line in ik_lines(compiled))
    return f"{head}\n{_grid(rows)}\n{extra}result: {status}"


def _orientation(constraint: Constraint, error: float) -> str:
    if constraint is Constraint.POSITION:
        return ", orientation free"
    if constraint is Constraint.AXIS:
        return f", tool axis {error:.3g} rad (rotation about it free)"
    return f", {error:.3g} rad"


def ik_lines(compiled) -> list[str]:
    """What IK achieved: per pose way-point and per Cartesian segment; a moving station."""
    out = []
    station = compiled.plan.station
    if station.moving:
        out.append(
            f"station: {station.label()}; poses are relative to it at their times, joint-space "
            "segments move relative to the base between them"
        )
    for w in compiled.plan.ik:
        error = f"{w.position_error:.3g} m" + _orientation(w.constraint, w.orientation_error)
        out.append(
            f"ik: way-point '{w.name}': error {error} ({w.solutions} of {w.starts} starts "
            "met the tolerances)"
        )
    for seg in compiled.trajectory.segments:
        o = seg.time_optimal
        if o is not None:
            took = seg.t1 - seg.t0
            speed = (
                f"bound {o.bound:.6g} s, {o.bound / took:.3g}× faster"
                if not math.isnan(o.bound)
                else "no user timing"
            )
            where = "; ".join(f"s {a:.4g}–{b:.4g}: {c}" for a, b, c in o.active)
            out.append(f"time-optimal: {seg.label}: {took:.6g} s ({speed}); {where}")
        if seg.space_auto:
            out.append(f"auto: {seg.label}: {seg.space} space ({seg.space_auto})")
        c = seg.cartesian
        if c is None:
            continue
        turn = (
            "orientation free"
            if c.constraint is Constraint.POSITION
            else f"{math.degrees(c.angle):.4g}° {c.orientation}"
            + (", rotation about the tool axis free" if c.constraint is Constraint.AXIS else "")
        )
        path = (
            f"hold {seg.t1 - seg.t0:.6g} s, still relative to the station"
            if c.path == "hold"
            else f"line {c.length:.4g} m, {turn}"
        )
        out.append(
            f"cartesian: {seg.label}: {path}; IK error ≤ "
            f"{c.position_error:.3g} m"
            + _orientation(c.constraint, c.orientation_error)
            + "; Hermite deviation ≤ "
            f"{c.knot_deviation_position:.3g} m, {c.knot_deviation_orientation:.3g} rad; "
            f"σ_min {c.sigma_min:.4g} at t={c.sigma_time:.6g} s; manipulability ≥ "
            f"{c.manipulability:.4g} at t={c.manipulability_time:.6g} s"
            + (
                f"; blends past '{seg.end}' at {c.via_passing[0]:.3g} m, {c.via_passing[1]:.3g} rad"
                if c.via_passing is not None
                else ""
            )
        )
    return out


def robot_table(robot: Robot) -> str:
    """The chain from base to tool and each actuated joint's limits."""
    rows = [["joint", "type", "lower", "upper", "velocity", "effort", "note"]]
    for name in robot.chain:
        j = robot.joint(name)
        note = f"mimics {j.mimic.leader}" if j.mimic else ""
        lim = j.limits
        if j.kind == "fixed":
            rows.append([name, j.kind, "", "", "", "", note])
            continue
        rows.append(
            [
                name,
                j.kind,
                _fmt(lim.lower),
                _fmt(lim.upper),
                _fmt(lim.velocity),
                _fmt(lim.effort),
                note,
            ]
        )
    head = (
        f"robot {robot.name}: chain {robot.base} → {robot.tool}, "
        f"{robot.n_joints} actuated joints (CSV columns in this order)"
    )
    return f"{head}\n{_grid(rows)}"
