"""Plain-text tables for `trajc check` and `trajc info`."""

from __future__ import annotations

import math

from trajc.modes import Constraint
from trajc.robot import ACTUATED, Joint, Robot, Tree, Urdf
from trajc.validate import unit


def _fmt(x: float) -> str:
    return "inf" if math.isinf(x) else f"{x:.6g}"


def _grid(rows: list[list[str]]) -> str:
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def table(compiled) -> str:
    """Peak of every quantity per joint: value, time, limit, where the limit came from, ratio
    (`-` where the limit is unknown: the peak is shown, not checked)."""
    rows = [["joint", "quantity", "peak", "unit", "at t [s]", "limit", "limit source", "ratio"]]
    limits = compiled.plan.limits
    for p in compiled.report.peaks:
        angular = compiled.robot.joint(p.joint).is_angular
        flag = "  VIOLATED" if p.ratio > 1 + 1e-9 else ""
        ratio = "-" if math.isinf(p.limit) else f"{p.ratio:.4f}{flag}"
        rows.append(
            [
                p.joint,
                p.kind.value,
                _fmt(p.value),
                unit(p.kind, angular),
                _fmt(p.time),
                _fmt(p.limit),
                limits.source(p.kind.value, p.joint) or "-",
                ratio,
            ]
        )
    traj = compiled.trajectory
    head = (
        f"{compiled.task.path}: {len(traj.segments)} segments, {traj.duration:.6g} s, "
        f"{compiled.plan.rate:g} Hz, robot {traj.robot}"
    )
    found = compiled.report.violations
    collided = compiled.report.collision.contacts if compiled.report.collision else ()
    status = "ok" if compiled.report.ok else f"{len(found) + len(collided)} violation(s)"
    avoided = [line for a in compiled.avoided for line in a.lines()]
    extra = "".join(
        line + "\n" for line in [*ik_lines(compiled), *avoided, *collision_lines(compiled)]
    )
    return f"{head}\n{_grid(rows)}\n{extra}result: {status}"


def collision_lines(compiled) -> list[str]:
    """The least clearance per segment and obstacle (and between links) by the sphere model
    (a lower bound: swept motion included), when collisions were checked."""
    c = compiled.report.collision
    if c is None:
        return []
    traj = compiled.trajectory
    out = [
        f"collision: {c.spheres} spheres, margin {c.margin * 1e3:.4g} mm, "
        f"{len(c.pairs)} self-collision link pairs checked; {c.dismissed} set-point(s) the "
        "spheres flagged were cleared on the exact geometry"
    ]
    for k in c.clearances:
        seg = traj.segments[k.segment]
        where = f"{k.link}–{k.link_b}" if k.other == "self" else k.link
        against = "itself" if k.other == "self" else f"'{k.other}'"
        line = (
            f"clearance: {seg.label} from {against}: ≥ {k.value * 1e3:.4g} mm at "
            f"t={k.time:.6g} s ({where})"
        )
        if k.value < c.margin and not _found_contact(c.contacts, k):
            # the spheres' bound below the margin (−9.5 mm "from itself" read as a contact,
            # newcomer11's PR2): every set-point they flagged was measured exactly and kept it
            line += "; the spheres' bound: the exact geometry keeps the margin"
        out.append(line)
    return out


def _found_contact(contacts, k) -> bool:
    """Whether a contact was confirmed in clearance k's segment against its obstacle (or
    between links, for "self")."""
    return any(
        x.segment == k.segment
        and (x.self_collision if k.other == "self" else not x.self_collision and x.other == k.other)
        for x in contacts
    )


def _plural(kind: str) -> str:
    """'boxes', 'meshes', 'spheres', 'cylinders'."""
    return kind + ("es" if kind.endswith(("x", "s", "sh")) else "s")


def collision_table(body, pairs) -> str:
    """`trajc info --collision`: every link's collision shapes, its sphere model (count,
    covering error: how far outside the geometry the spheres reach) and the self-collision
    pairs the sampling rule keeps."""
    from trajc.geometry import describe
    from trajc.spheres import covering_errors

    s = body.spheres
    errors = covering_errors(s, body.geometry)
    rows = [["link", "shapes", "spheres", "covering error [mm]"]]
    for k, link in enumerate(body.links):
        kinds: dict[str, int] = {}
        for placed in body.geometry[link]:
            kind = describe(placed.shape).split(" ")[0]
            kinds[kind] = kinds.get(kind, 0) + 1
        shapes = ", ".join(f"{n} {_plural(k) if n > 1 else k}" for k, n in kinds.items())
        rows.append([link, shapes, str(s.counts[k]), f"{errors[k] * 1e3:.3g}"])
    checked = ", ".join(f"{body.links[a]}–{body.links[c]}" for a, c in pairs.checked)
    reasons: dict[str, int] = {}
    for why in pairs.excluded.values():
        reasons[why] = reasons.get(why, 0) + 1
    left = ", ".join(f"{n} {why}" for why, n in sorted(reasons.items()))
    lines = [
        f"collision model: {len(s.radii)} spheres containing the <collision> geometry",
        _grid(rows),
        f"self-collision pairs checked ({len(pairs.checked)}): {checked or 'none'}",
        f"pairs left out: {left or 'none'} (sampling rule: random configurations, seed 0)",
    ]
    if body.left_out:
        behind = f" (behind {', '.join(body.left_out_behind)}: a task's 'off_chain:' places them)"
        lines.append(
            "not on the chain (not checked): "
            + ", ".join(body.left_out)
            + (behind if body.left_out_behind else "")
        )
    return "\n".join(lines)


def collision_document(body, pairs) -> dict:
    """`trajc info --collision --format json`: the sphere model per link in the sidecar's
    form ({link: [[x, y, z, r], ...]}, m, link frame: a `<urdf stem>.spheres.yaml` to start
    tuning from), each link's covering error (m), the self-collision pairs checked and why
    each other pair is left out."""
    from trajc.spheres import covering_errors

    s = body.spheres
    return {
        "spheres": {
            link: [[*map(float, c), float(r)] for c, r in zip(s.centres[mine], s.radii[mine])]
            for link, mine in ((link, s.link == k) for k, link in enumerate(body.links))
        },
        "covering_error": dict(zip(body.links, covering_errors(s, body.geometry))),
        "self_pairs": [[body.links[a], body.links[c]] for a, c in pairs.checked],
        "left_out": [
            {"links": [body.links[a], body.links[c]], "why": why}
            for (a, c), why in sorted(pairs.excluded.items())
        ],
        "not_on_chain": list(body.left_out),
        "not_on_chain_behind": list(body.left_out_behind),
    }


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
        if seg.scurve is not None:
            out.extend(scurve_lines(seg))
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
            f"{c.manipulability:.4g} at t={c.manipulability_time:.6g} s" + _passing(seg)
        )
    return out


def _passing(seg) -> str:
    """How a Cartesian segment meets its end via: the blend's passing distance (and the
    radius it keeps, the acceleration that costs), or why it stops there."""
    c = seg.cartesian
    if c.via_passing is None:
        return f"; stops at '{seg.end}' ({seg.stop})" if seg.stop else ""
    out = f"; blends past '{seg.end}' at {c.via_passing[0]:.3g} m, {c.via_passing[1]:.3g} rad"
    if c.blend_radius is not None:
        out += (
            f" (radius {c.blend_radius:.3g} m; blend acceleration {c.blend_acceleration:.4g} m/s^2)"
        )
    return out


def scurve_lines(seg) -> list[str]:
    """A double-S segment: how its joints are synchronised, and per profile the seven phase
    durations with the limit each runs at."""
    c = seg.scurve
    how = (
        "phase-synchronised on the straight joint-space line"
        if c.sync == "phase"
        else "the timing law s(t) of the Cartesian path, B&M's preassigned phase proportions"
        if c.sync == "path"
        else "time-synchronised (the boundary velocities leave the line)"
    )
    out = [f"scurve: {seg.label}: {seg.t1 - seg.t0:.6g} s, {how}"]
    for row in c.rows:
        phases = ", ".join(
            f"{d:.4g}" + (f" {b}" if b else "") for d, b in zip(row.durations, row.binding)
        )
        scaled = (
            f" (limits ÷ λ, λ², λ³, λ = {row.limit_scale:.6g})" if row.limit_scale != 1.0 else ""
        )
        out.append(f"scurve:   {row.axis} phases [s]: {phases}{scaled}")
    return out


#: Units of a joint's position, velocity and effort limits, by whether it turns.
_UNITS = {True: ("rad", "rad/s", "N·m"), False: ("m", "m/s", "N")}


def _limit(x: float) -> str:
    """A limit as printed: ±inf where there is none (continuous joints, unknown values)."""
    if math.isinf(x):
        return "+inf" if x > 0 else "-inf"
    return f"{x:.6g}"


def _header_units(robot: Robot) -> tuple[str, ...]:
    kinds = {robot.joint(n).is_angular for n in robot.chain if robot.joint(n).kind != "fixed"}
    if len(kinds) == 1:
        return _UNITS[kinds.pop()]
    return tuple(f"{a} or {b}" for a, b in zip(_UNITS[True], _UNITS[False]))


def robot_table(robot: Robot) -> str:
    """The chain from base to tool and each actuated joint's limits, with units."""
    pos, vel, eff = _header_units(robot)
    rows = [
        [
            "joint",
            "type",
            f"lower [{pos}]",
            f"upper [{pos}]",
            f"velocity [{vel}]",
            f"effort [{eff}]",
            "note",
        ]
    ]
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
                _limit(lim.lower),
                _limit(lim.upper),
                _limit(lim.velocity),
                _limit(lim.effort),
                note,
            ]
        )
    head = (
        f"robot {robot.name}: chain {robot.base} → {robot.tool}, "
        f"{robot.n_joints} actuated joints (CSV columns in this order; "
        "+inf: no limit or none given)"
    )
    return f"{head}\n{_grid(rows)}"


def tree_table(urdf: Urdf, found: Tree) -> str:
    """Every leaf of the kinematic tree with its chain, and the candidate tool links."""
    rows = [["leaf", "joints", "actuated", "arm ends at", "actuated joints, base → leaf"]]
    for leaf in found.leaves:
        names = [n for n in leaf.chain if _independent(urdf.joints[n])]
        rows.append(
            [
                leaf.link,
                str(len(leaf.chain)),
                str(leaf.actuated),
                "" if leaf.arm_end == leaf.link else leaf.arm_end,
                ", ".join(names) or "-",
            ]
        )
    head = (
        f"robot {urdf.name}: {len(urdf.inertials)} links, {len(urdf.joints)} joints; "
        f"tree below {found.base}: {len(found.leaves)} "
        + ("leaf" if len(found.leaves) == 1 else "leaves")
    )
    if found.default is not None:
        tail = f"candidate tool links: {', '.join(found.candidates)}; default: {found.default}"
        if found.default not in found.candidates:
            tail += " (the frame the deepest candidates share on the arm's last link)"
    else:
        tail = (
            f"candidate tool links: {', '.join(found.candidates)}; no unique default: "
            "choose one with --tool NAME (in a task: 'tool: {link: NAME}')"
        )
    return f"{head}\n{_grid(rows)}\n{tail}"


def _independent(joint: Joint) -> bool:
    return joint.kind in ACTUATED and joint.mimic is None


def _json_limit(x: float) -> float | None:
    return None if math.isinf(x) else x


def robot_document(urdf: Urdf, found: Tree | None, robot: Robot | None) -> dict:
    """`trajc info --format json`: the tree (when no tool was named) and the chain (when
    there is one). Limits in SI units (rad, m, rad/s, m/s, N·m, N); null: no limit."""
    doc: dict = {"format": "trajc-robot", "version": 1, "robot": urdf.name, "urdf": urdf.path}
    if found is not None:
        doc["base"] = found.base
        doc["leaves"] = [
            {
                "link": leaf.link,
                "joints": list(leaf.chain),
                "actuated": leaf.actuated,
                "arm_end": leaf.arm_end,
            }
            for leaf in found.leaves
        ]
        doc["candidates"] = list(found.candidates)
        doc["default_tool"] = found.default
    if robot is not None:
        doc["chain"] = {
            "base": robot.base,
            "tool": robot.tool,
            "actuated": list(robot.actuated),
            "joints": [_joint_document(robot.joint(n)) for n in robot.chain],
        }
    return doc


def _joint_document(joint: Joint) -> dict:
    lim = joint.limits
    out: dict = {"name": joint.name, "type": joint.kind}
    if joint.kind != "fixed":
        pos, vel, eff = _UNITS[joint.is_angular]
        out["units"] = {"position": pos, "velocity": vel, "effort": eff}
        out["lower"], out["upper"] = _json_limit(lim.lower), _json_limit(lim.upper)
        out["velocity"], out["effort"] = _json_limit(lim.velocity), _json_limit(lim.effort)
    if joint.mimic is not None:
        out["mimic"] = {
            "joint": joint.mimic.leader,
            "multiplier": joint.mimic.multiplier,
            "offset": joint.mimic.offset,
        }
    return out


#: the summary line's name for each limit kind whose peak it gives
_SUMMARY_KINDS = {"velocity": "v", "acceleration": "a", "jerk": "j", "effort": "τ"}


def summary(compiled, targets: list[str]) -> str:
    """The one line a compile ends with: what was written, how many set-points over how
    long, and per limit kind the largest peak/limit ratio of any joint (kinds without a
    known limit left out): `wrote t.csv: 10,001 set-points, 10.000 s, 7 joints, peaks v 0.81
    a 0.64 τ 0.47 of limits`."""
    from trajc.sampling import n_periods

    traj = compiled.trajectory
    names = ", ".join("<stdout>" if t == "-" else t for t in targets)
    worst: dict[str, float] = {}
    for p in compiled.report.peaks:
        kind = p.kind.value
        if kind in _SUMMARY_KINDS and math.isfinite(p.limit) and math.isfinite(p.ratio):
            worst[kind] = max(worst.get(kind, 0.0), p.ratio)
    peaks = " ".join(f"{_SUMMARY_KINDS[k]} {worst[k]:.2f}" for k in _SUMMARY_KINDS if k in worst)
    setpoints = n_periods(traj.duration, traj.rate) + 1
    return (
        f"wrote {names}: {setpoints:,} set-points, {traj.duration:.3f} s, "
        f"{len(traj.joints)} joints, "
        + (f"peaks {peaks} of limits" if peaks else "no velocity, acceleration or torque limit")
    )
