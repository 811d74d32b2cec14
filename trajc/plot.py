"""The notes' Example 7.1 figure, made to be read: position, velocity and acceleration (and on
request jerk and joint torque) against time, every joint in one panel per quantity; way-point
names on the time axis; segments shaded by scheme and hatched where Cartesian; each joint's
limits as dashed lines and the largest peak/limit ratio written in each panel (also when the
limit lies outside the view); for tasks with Cartesian segments a TCP speed panel (linear and
angular, base frame)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from trajc.sampling import grid
from trajc.validate import LimitKind, unit

#: image formats `trajc plot --format` offers (matplotlib's names)
FORMATS = ("png", "svg", "pdf")
#: segment shading per scheme (colour-blind-safe Okabe–Ito hues)
SCHEME_COLOURS = {
    "cubic": "#56B4E9",
    "spline": "#009E73",
    "lspb": "#E69F00",
    "quintic": "#CC79A7",
    "time-optimal": "#D55E00",
    "scurve": "#0072B2",
}
_PANEL_ORDER = {LimitKind.POSITION: 0, LimitKind.VELOCITY: 1, LimitKind.ACCELERATION: 2}


def plot_trajectory(
    compiled,
    output: Path,
    effort: bool = False,
    jerk: bool = False,
    fmt: str | None = None,
) -> None:
    """Write the figure of a compiled (feasible) program to `output` as `fmt` (png, svg or
    pdf; default: output's suffix, else png)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    traj, limits = compiled.trajectory, compiled.plan.limits
    t = grid(traj.duration, max(compiled.plan.rate, 2000 / max(traj.duration, 1e-9)))
    panels = [
        (LimitKind.POSITION, traj.sample(t, 0), (limits.lower, limits.upper)),
        (LimitKind.VELOCITY, traj.sample(t, 1), _symmetric(limits.velocity)),
        (LimitKind.ACCELERATION, traj.sample(t, 2), _symmetric(limits.acceleration)),
    ]
    if jerk:
        panels.append((LimitKind.JERK, traj.sample(t, 3), _symmetric(limits.jerk)))
    if effort:
        panels.append((LimitKind.EFFORT, compiled.torques(t), _symmetric(limits.effort)))
    cartesian = any(s.cartesian is not None for s in traj.segments)
    rows = len(panels) + (1 if cartesian else 0)
    fig, axes = plt.subplots(rows, 1, figsize=(10, 1.0 + 2.1 * rows), sharex=True, squeeze=False)
    axes = axes[:, 0]
    colours = joint_colours()
    angular = [compiled.robot.joint(j).is_angular for j in traj.joints]
    for ax, (kind, values, (lower, upper)) in zip(axes, panels):
        for j, joint in enumerate(traj.joints):
            colour = colours[j % len(colours)]
            ax.plot(t, values[:, j], lw=1.3, color=colour, label=joint)
        view = _view(values)
        for j in range(len(traj.joints)):
            colour = colours[j % len(colours)]
            for limit in (lower[j], upper[j]):
                if math.isfinite(limit):
                    ax.axhline(limit, color=colour, lw=0.9, ls="--", alpha=0.8)
                    view = _widen(view, limit, values)
        ax.set_ylim(*view)
        ax.set_ylabel(f"{kind.value}\n[{_unit(kind, angular)}]", fontsize=9)
        _ratio_text(ax, compiled.report.peaks, kind, view)
    if cartesian:
        _tcp_panel(axes[-1], compiled, t)
    for ax in axes:
        _shade_segments(ax, traj)
        ax.grid(True, lw=0.3, alpha=0.5)
        ax.tick_params(labelsize=8)
    _waypoint_axis(axes[0], traj)
    axes[-1].set_xlabel("time [s]")
    axes[-1].set_xlim(0.0, traj.duration)
    schemes = sorted({s.scheme.value for s in traj.segments})
    handles, _ = axes[0].get_legend_handles_labels()
    handles += [Patch(color=SCHEME_COLOURS.get(s, "0.8"), alpha=0.35, label=s) for s in schemes]
    if cartesian:
        handles.append(Patch(facecolor="white", edgecolor="0.4", hatch="///", label="Cartesian"))
    legend = axes[0].legend(
        handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8,
        frameon=False, title="joints, segments",
    )  # fmt: skip
    fig.suptitle(f"{compiled.task.path.name} — {traj.robot}", fontsize=11)
    # the legend hangs beside the first panel: its height is no panel's, and tight_layout,
    # counting it, spaced every row by what it hangs below that panel (a 13-joint arm's
    # panels were a third gaps); it gets its width on the right instead
    legend.set_in_layout(False)
    fig.tight_layout()
    width = legend.get_window_extent().width / fig.bbox.width
    fig.tight_layout(rect=(0.0, 0.0, 1.0 - width - 0.01, 1.0))
    save_figure(fig, output, fmt, dpi=110)
    plt.close(fig)


def joint_colours() -> list:
    """A colour per joint: tab10's ten, then tab20's lighter shade of each (tab20's even
    entries are tab10's), so up to 20 joints are told apart; tab10 alone gave the 11th
    joint the 1st one's colour (a human model's 13-joint arm)."""
    from matplotlib import colormaps

    tab20 = colormaps["tab20"]
    return [tab20(2 * i) for i in range(10)] + [tab20(2 * i + 1) for i in range(10)]


def save_figure(fig, output: Path, fmt: str | None, dpi: int, format_option: bool = True) -> None:
    """Write a figure as `-o` writes (trajc.writers.write): "-" is stdout, a file is replaced
    atomically, a FIFO written in place; `fmt` (png, svg, pdf) defaults to `output`'s
    suffix, else png (another suffix is bad input: x.jpg got PNG bytes). matplotlib's
    savefig(path) would create a file named "-". A path that cannot be written is bad input
    (TrajcError, exit 2), as for compile. format_option: whether the command has --format
    (the hint names it)."""
    from io import BytesIO

    from trajc.errors import TrajcError
    from trajc.writers import write

    chosen = fmt or (output.suffix.lstrip(".").lower() if output.suffix else "png")
    if chosen not in FORMATS:  # x.jpg held PNG bytes: a file that lies about its kind
        raise TrajcError(
            f"cannot tell the image format of {output}: '.{chosen}' is none of "
            + ", ".join(FORMATS),
            "name the file .png, .svg or .pdf" + (", or give --format" if format_option else ""),
        )
    image = BytesIO()
    fig.savefig(image, dpi=dpi, format=chosen)
    try:
        write(output, [image.getvalue()])
    except BrokenPipeError:
        raise  # the reader's choice: the CLI ends quietly
    except OSError as exc:
        raise TrajcError(f"cannot write {output}: {exc.strerror}") from None


def _symmetric(limit: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return -limit, limit


def _unit(kind: LimitKind, angular: list[bool]) -> str:
    units = sorted({unit(kind, a) for a in angular})
    return " or ".join(units)


#: the view's margin below the data and above it, as shares of the data's span: above, the
#: panel's text (top left, on a white box) has the top ~10 % of the panel to itself (with
#: 0.12 the box hid a curve's peak in the first seconds, panda_lspb_lines' TCP speed)
MARGIN_BELOW, MARGIN_ABOVE = 0.12, 0.25


def _view(values: np.ndarray) -> tuple[float, float]:
    lo, hi = float(np.min(values)), float(np.max(values))
    span = max(hi - lo, 0.05 * max(1.0, abs(hi)))  # a constant signal still gets an axis
    return lo - MARGIN_BELOW * span, hi + MARGIN_ABOVE * span


def _widen(view: tuple[float, float], limit: float, values: np.ndarray) -> tuple[float, float]:
    """Bring a limit into view when it is near the data (within half the data's span);
    farther limits stay out of view (the panel's text gives the ratio)."""
    lo, hi = view
    span = hi - lo
    if lo - 0.5 * span <= limit <= hi + 0.5 * span:
        return min(lo, limit - 0.05 * span), max(hi, limit + 0.05 * span)
    return view


def _ratio_text(ax, peaks, kind: LimitKind, view: tuple[float, float]) -> None:
    text, alarm = ratio_text(peaks, kind, view)
    ax.text(
        0.005, 0.97, text, transform=ax.transAxes, va="top", ha="left", fontsize=8,
        color="tab:red" if alarm else "0.15",
        bbox={"facecolor": "white", "alpha": 0.8, "lw": 0, "pad": 1.5},
    )  # fmt: skip


def ratio_text(peaks, kind: LimitKind, view: tuple[float, float]) -> tuple[str, bool]:
    """A panel's text: the largest peak/limit ratio among its joints, and where that limit
    lies: beyond the view for every joint, or for the joint with that ratio (its dashed line
    not drawn, so another joint's line the curve crosses is not its limit); and whether a
    limit is exceeded (the text in red)."""
    known = [p for p in peaks if p.kind is kind and math.isfinite(p.limit)]
    if not known:
        return "no limit known", False
    worst = max(known, key=lambda p: p.ratio)
    what = "range used" if kind is LimitKind.POSITION else "peak/limit"
    text = f"{what} {worst.ratio:.2f} ({worst.joint}, t={worst.time:.3g} s)"
    # a position peak's limit is the end of the range it comes nearer
    hidden = [p for p in known if not view[0] <= p.limit <= view[1]]
    if len(hidden) == len(known):
        text += "; limits beyond the view"
    elif kind is not LimitKind.POSITION:
        bound = math.copysign(worst.limit, worst.value)  # the line its peak runs towards
        if not view[0] <= bound <= view[1]:
            text += f"; its limit {bound:.4g} beyond the view"
    return text, max(p.ratio for p in known) > 1 + 1e-9


def _shade_segments(ax, traj) -> None:
    for s in traj.segments:
        colour = SCHEME_COLOURS.get(s.scheme.value, "0.8")
        ax.axvspan(s.t0, s.t1, color=colour, alpha=0.12, lw=0, zorder=0)
        if s.cartesian is not None:
            ax.axvspan(s.t0, s.t1, facecolor="none", edgecolor="0.6", hatch="///", lw=0, zorder=0)
    for s in traj.segments:
        ax.axvline(s.t0, color="0.55", lw=0.6, zorder=1)
    ax.axvline(traj.duration, color="0.55", lw=0.6, zorder=1)


def _waypoint_axis(ax, traj) -> None:
    """Way-point names at their times along the top of the first panel."""
    times = [traj.segments[0].t0] + [s.t1 for s in traj.segments]
    names = [traj.segments[0].start] + [s.end for s in traj.segments]
    top = ax.secondary_xaxis("top")
    top.set_xticks(times, names, rotation=35, ha="left", fontsize=7)
    top.tick_params(length=2, pad=1)


def _tcp_panel(ax, compiled, t: np.ndarray) -> None:
    """TCP speed (m/s) and angular speed (rad/s, right axis) in the base frame, by central
    differences of the FK poses at the plot's samples."""
    q = compiled.trajectory.sample(t, 0)
    poses = compiled.robot.fk(q) @ compiled.task.tool_offset
    dt = np.gradient(t)
    speed = np.linalg.norm(np.gradient(poses[:, :3, 3], axis=0), axis=1) / dt
    relative = np.einsum("nji,njk->nik", poses[:-1, :3, :3], poses[1:, :3, :3])
    cos = np.clip((np.trace(relative, axis1=1, axis2=2) - 1) / 2, -1.0, 1.0)
    turn = np.arccos(cos) / np.diff(t)
    omega = np.concatenate([[turn[0]], (turn[:-1] + turn[1:]) / 2, [turn[-1]]])
    ax.plot(t, speed, color="k", lw=1.3, label="TCP speed")
    ax.set_ylabel("TCP speed\n[m/s]", fontsize=9)
    ax.set_ylim(*_view(np.concatenate([speed, [0.0]])[:, None]))
    right = ax.twinx()
    right.plot(t, omega, color="tab:purple", lw=1.0, ls="-.", label="angular")
    right.set_ylabel("angular [rad/s]", fontsize=9, color="tab:purple")
    right.set_ylim(*_view(np.concatenate([omega, [0.0]])[:, None]))
    right.tick_params(labelsize=8, colors="tab:purple")
    peak = f"peak {float(np.max(speed)):.3g} m/s, {float(np.max(omega)):.3g} rad/s (base frame)"
    ax.text(
        0.005, 0.97, peak, transform=ax.transAxes, va="top", ha="left", fontsize=8,
        bbox={"facecolor": "white", "alpha": 0.8, "lw": 0, "pad": 1.5},
    )  # fmt: skip
