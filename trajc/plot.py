"""The three panels of the notes' Example 7.1 figure: position, velocity and acceleration
per joint against time, with way-points marked and limits shaded."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from trajc.sampling import grid
from trajc.validate import LimitKind, unit


def plot_trajectory(compiled, output: Path, effort: bool = False) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    traj, limits = compiled.trajectory, compiled.plan.limits
    t = grid(traj.duration, max(compiled.plan.rate, 2000 / max(traj.duration, 1e-9)))
    panels = [
        ("position", lambda k: traj.sample(k, 0), (limits.lower, limits.upper)),
        ("velocity", lambda k: traj.sample(k, 1), (-limits.velocity, limits.velocity)),
        ("acceleration", lambda k: traj.sample(k, 2), (-limits.acceleration, limits.acceleration)),
    ]
    if effort:
        panels.append(("effort", compiled.torques, (-limits.effort, limits.effort)))
    n = len(traj.joints)
    fig, axes = plt.subplots(
        len(panels), n, figsize=(3.2 * n, 2.5 * len(panels)), sharex=True, squeeze=False
    )
    times = compiled.plan.times
    for row, (title, evaluate, (lower, upper)) in enumerate(panels):
        values = evaluate(t)
        # positions: the way-points as written (LSPB approaches its vias without passing them)
        at_wp = compiled.plan.positions if row == 0 else evaluate(times)
        for j, joint in enumerate(traj.joints):
            ax = axes[row, j]
            ax.plot(t, values[:, j], lw=1.2)
            ax.plot(times, at_wp[:, j], "o", ms=3.5, color="k")
            _shade(ax, values[:, j], lower[j], upper[j])
            kind = LimitKind(title)
            ax.set_ylabel(f"{title} [{unit(kind, compiled.robot.joint(joint).is_angular)}]")
            if row == 0:
                ax.set_title(joint, fontsize=9)
            if row == len(panels) - 1:
                ax.set_xlabel("time [s]")
            for tw in times:
                ax.axvline(tw, color="0.85", lw=0.6, zorder=0)
    fig.suptitle(f"{compiled.task.path.name} — {traj.robot}")
    fig.tight_layout()
    fig.savefig(output, dpi=110)
    plt.close(fig)


def _shade(ax, values: np.ndarray, lower: float, upper: float) -> None:
    """Shade the forbidden region beyond each finite limit; keep the data in view."""
    lo, hi = float(np.min(values)), float(np.max(values))
    span = max(hi - lo, 0.05 * max(1.0, abs(hi)))  # a constant signal still gets an axis
    view_lo, view_hi = lo - 0.15 * span, hi + 0.15 * span
    if np.isfinite(upper):
        view_hi = max(view_hi, upper + 0.05 * span) if upper - hi < 0.5 * span else view_hi
        ax.axhspan(upper, max(view_hi, upper) + span, color="tab:red", alpha=0.15, lw=0)
    if np.isfinite(lower):
        view_lo = min(view_lo, lower - 0.05 * span) if lo - lower < 0.5 * span else view_lo
        ax.axhspan(min(view_lo, lower) - span, lower, color="tab:red", alpha=0.15, lw=0)
    ax.set_ylim(view_lo, view_hi)
