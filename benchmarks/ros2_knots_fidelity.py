"""How closely a joint_trajectory_controller's quintic spline between the `--ros2-points knots`
points reproduces each example's compiled curve: per example the largest position (and
velocity) difference over 64 samples per knot interval, against the curve itself.

    python benchmarks/ros2_knots_fidelity.py [examples/*.yaml]

The controller, given position, velocity and acceleration at both ends of an interval, fits
the quintic that meets all six (ros2_controllers' joint_trajectory_controller); this script
fits the same quintic to the points `trajc compile --format ros2 --ros2-points knots` writes.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

import trajc
from trajc import ros2

ROOT = Path(__file__).resolve().parent.parent
SAMPLES = 64


def quintic(h: np.ndarray, y0: np.ndarray, y1: np.ndarray) -> np.ndarray:
    """Coefficients (m, n_joints, 6) of the quintic through (p, v, a) at 0 and at h (m,)."""
    p0, v0, a0 = y0
    p1, v1, a1 = y1
    h = h[:, None]
    c3 = (20 * (p1 - p0) - (8 * v1 + 12 * v0) * h - (3 * a0 - a1) * h**2) / (2 * h**3)
    c4 = (30 * (p0 - p1) + (14 * v1 + 16 * v0) * h + (3 * a0 - 2 * a1) * h**2) / (2 * h**4)
    c5 = (12 * (p1 - p0) - (6 * v1 + 6 * v0) * h - (a0 - a1) * h**2) / (2 * h**5)
    return np.stack([p0, v0, a0 / 2, c3, c4, c5], axis=-1)


def fidelity(task: Path) -> tuple[int, float, float, str]:
    result = trajc.compile_task(task)
    traj = result.trajectory
    t, _ = ros2.knots(traj.curve)
    y = [traj.sample(t, k) for k in (0, 1, 2)]
    c = quintic(np.diff(t), [v[:-1] for v in y], [v[1:] for v in y])
    tau = np.linspace(0, 1, SAMPLES)[None, :] * np.diff(t)[:, None]  # (m, s)
    powers = tau[..., None] ** np.arange(6)  # (m, s, 6)
    q = np.einsum("msk,mjk->msj", powers, c)
    dq = np.einsum("msk,mjk->msj", powers[..., :5] * np.arange(1, 6), c[..., 1:])
    at = (t[:-1, None] + tau).reshape(-1)
    want_q = traj.sample(at, 0).reshape(q.shape)
    want_v = traj.sample(at, 1).reshape(q.shape)
    units = set(result.units().values())
    return (
        len(t),
        float(np.max(np.abs(q - want_q))),
        float(np.max(np.abs(dq - want_v))),
        "/".join(sorted(units)),
    )


def main() -> None:
    tasks = [Path(a) for a in sys.argv[1:]] or sorted((ROOT / "examples").glob("*.yaml"))
    print(f"{'example':34} {'knots':>6} {'max |Δq|':>10} {'max |Δq̇|':>10}  unit")
    for task in tasks:
        n, dq, dv, unit = fidelity(task)
        print(f"{task.stem:34} {n:6d} {dq:10.2e} {dv:10.2e}  {unit}")


if __name__ == "__main__":
    main()
