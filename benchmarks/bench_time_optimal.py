"""Benchmark (run by hand): time-optimal timing on the 7-DoF Panda through 3 to 10 via points,
trajc's next to toppra's (TOPP-RA) on the same path and the same grid, in the same process:
first under joint velocity and acceleration limits, then also under torque limits scaled down
(`--effort-scale`, default 0.6, with acceleration limits 3× Franka's) so that torque binds.

    python benchmarks/bench_time_optimal.py [--repeat 5] [--grid 1000] [--effort-scale 0.6]

Needs the bench extra (toppra). Both solve the identical path (trajc's chord-length spline,
handed to toppra as its geometric path) with the same inverse dynamics (trajc's RNEA, which
tests check against pinocchio, given to toppra's JointTorqueConstraint). Prints per case: the
durations and their ratio, the largest ratio of |velocity|, |acceleration| and |torque| to
the limit along each trajectory (densely sampled, 200,001 points), and the median solve times
and the median of their ratio in each repeat (the two run back to back, so that the ratio
stays meaningful on a noisy machine). trajc's time includes its between-grid-points
verification (exact peaks, dense torque samples, any re-solve and stretch).

Then, with Franka's published jerk limits as well (`--jerk-only` runs only this part), the
jerk-limited timing (`verified_jerk_profile`) on the same kind of paths (seeded alike;
`--jerk-scale` scales the jerk limits, so that they bind more):
its duration against the velocity+acceleration optimum of the same path (a lower bound; the
ratio), its largest |jerk| (and |velocity|, |acceleration|) over the limit (dense samples of
the emitted curve and the pieces' exact extremes, the larger), the largest step of the
acceleration at a break, and the median compute times of both.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np
import toppra
import toppra.algorithm
import toppra.constraint
from toppra.interpolator import AbstractGeometricPath

from trajc import dynamics, timeopt
from trajc.extremes import piece_extremes
from trajc.limits import Limits
from trajc.optimal import verified_jerk_profile, verified_profile
from trajc.robot import load_robot

URDF = Path(__file__).resolve().parent.parent / "robots" / "panda.urdf"


class Path_(AbstractGeometricPath):
    """trajc's chord-length spline as a toppra geometric path."""

    def __init__(self, path: timeopt.ChordPath) -> None:
        self.path = path

    def __call__(self, s, order=0):
        scalar = np.ndim(s) == 0
        out = self.path.curve.sample(np.atleast_1d(np.asarray(s, dtype=np.float64)), order)
        return out[0] if scalar else out

    @property
    def dof(self) -> int:
        return self.path.curve.n_joints

    @property
    def path_interval(self):
        return np.array([0.0, self.path.length])

    @property
    def waypoints(self):
        return None


def peaks(sample, duration, v, a, model=None, effort=None) -> tuple[float, float, float]:
    t = np.linspace(0, duration, 200_001)
    q, qd, qdd = (sample(t, k) for k in range(3))
    torque = 0.0
    if model is not None:
        torque = float(np.max(np.abs(dynamics.rnea(model, q, qd, qdd)) / effort))
    return float(np.max(np.abs(qd) / v)), float(np.max(np.abs(qdd) / a)), torque


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--grid", type=int, default=1000)
    parser.add_argument("--effort-scale", type=float, default=0.6)
    parser.add_argument("--jerk-only", action="store_true")
    parser.add_argument("--jerk-scale", type=float, default=1.0)  # × Franka's jerk limits
    args = parser.parse_args()
    toppra.setup_logging("WARNING")
    robot = load_robot(URDF)
    if not args.jerk_only:
        against_toppra(robot, args)
    jerk_limited(robot, args.repeat, args.jerk_scale)


def against_toppra(robot, args) -> None:
    """The v+a and v+a+torque rows, trajc beside toppra."""
    model = dynamics.model(robot)
    n = robot.n_joints
    v = robot.limit_array("velocity")
    franka = np.array([15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0])  # published acceleration limits
    lower, upper = robot.limit_array("lower"), robot.limit_array("upper")
    effort = robot.limit_array("effort") * args.effort_scale
    inf = np.full(n, np.inf)
    cases = (
        ("v+a", Limits(lower, upper, v, franka, inf, inf), None),
        ("v+a+torque", Limits(lower, upper, v, 3 * franka, inf, effort), model),
    )
    print(
        f"panda, grid {args.grid}, median of {args.repeat}; torque case: effort x "
        f"{args.effort_scale}, acceleration 3x Franka's"
    )
    print(
        " vias | limits     | T trajc [s] | T toppra [s] | ratio  | peak v/a/tau trajc     | "
        "peak v/a/tau toppra    | t trajc [ms] | t toppra [ms] | ratio"
    )
    rng = np.random.default_rng(7)
    for vias in (3, 5, 10):
        points = rng.uniform(lower * 0.6, upper * 0.6, (vias + 2, n))
        path = timeopt.chord_path(points)
        grid = np.linspace(0, path.length, args.grid + 1)
        for name, limits, torque in cases:
            a = limits.acceleration

            def ours(path=path, limits=limits, torque=torque):
                return verified_profile(path, limits, robot.actuated, torque)[0]

            def theirs(path=path, grid=grid, a=a, torque=torque):
                constraints = [
                    toppra.constraint.JointVelocityConstraint(np.stack([-v, v], axis=1)),
                    toppra.constraint.JointAccelerationConstraint(np.stack([-a, a], axis=1)),
                ]
                if torque is not None:
                    constraints.append(
                        toppra.constraint.JointTorqueConstraint(
                            lambda q, qd, qdd: dynamics.rnea(model, q[None], qd[None], qdd[None])[
                                0
                            ],
                            np.stack([-effort, effort], axis=1),
                            np.zeros(n),
                        )
                    )
                algo = toppra.algorithm.TOPPRA(constraints, Path_(path), gridpoints=grid)
                return algo.compute_trajectory(0, 0)

            t_ours, t_theirs = [], []
            for _ in range(args.repeat):
                start = time.perf_counter()
                profile = ours()
                t_ours.append(time.perf_counter() - start)
                start = time.perf_counter()
                traj = theirs()
                t_theirs.append(time.perf_counter() - start)
            e = effort if torque is not None else None
            curve = timeopt.lower(path, profile, 0.0)
            mine = peaks(curve.sample, profile.duration, v, a, torque, e)
            other = peaks(lambda t, k, traj=traj: traj(t, k), traj.duration, v, a, torque, e)
            mo, mt = statistics.median(t_ours) * 1e3, statistics.median(t_theirs) * 1e3
            paired = statistics.median(a / b for a, b in zip(t_ours, t_theirs, strict=True))
            print(
                f" {vias:4d} | {name:10s} | {profile.duration:11.6f} | {traj.duration:12.6f} | "
                f"{profile.duration / traj.duration:6.4f} | "
                f"{mine[0]:.6f} {mine[1]:.6f} {mine[2]:.6f} | "
                f"{other[0]:.5f} {other[1]:.5f} {other[2]:.5f} | {mo:12.1f} | {mt:13.1f} | "
                f"{paired:.2f}"
            )
            if torque is None:
                raw = timeopt.solve(path, v, a, robot.actuated)  # grid constraints only
                raw_peaks = peaks(timeopt.lower(path, raw, 0.0).sample, raw.duration, v, a)
                print(
                    f"      grid constraints only (unverified): T {raw.duration:.6f} s, ratio "
                    f"{raw.duration / traj.duration:.4f}, peak v/a {raw_peaks[0]:.6f} "
                    f"{raw_peaks[1]:.6f}"
                )


#: Franka's published joint jerk limits (rad/s³), robots/limits/panda.joint_limits.yaml
FRANKA_JERK = np.array([7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0])


def jerk_limited(robot, repeat: int, jerk_scale: float = 1.0) -> None:
    """The jerk-limited rows: duration ratio to the v+a optimum, peak ratios, compute time."""
    n = robot.n_joints
    v = robot.limit_array("velocity")
    franka = np.array([15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0])
    lower, upper = robot.limit_array("lower"), robot.limit_array("upper")
    inf = np.full(n, np.inf)
    va = Limits(lower, upper, v, franka, inf, inf)
    jerk = FRANKA_JERK * jerk_scale
    vaj = Limits(lower, upper, v, franka, jerk, inf)
    print(
        f"\npanda, Franka's v/a/j (jerk x {jerk_scale}), jerk-limited against v+a, "
        f"median of {repeat}"
    )
    print(
        " vias | T v+a [s]  | T jerk [s] | ratio  | peak j ratio   | peak v / a ratio    | "
        "max acc step | t v+a [ms] | t jerk [ms]"
    )
    rng = np.random.default_rng(7)
    for vias in (3, 5, 10):
        points = rng.uniform(lower * 0.6, upper * 0.6, (vias + 2, n))
        path = timeopt.chord_path(points)
        t_va, t_jerk = [], []
        for _ in range(repeat):
            start = time.perf_counter()
            fast = verified_profile(path, va, robot.actuated)[0]
            t_va.append(time.perf_counter() - start)
            start = time.perf_counter()
            profile = verified_jerk_profile(path, vaj, robot.actuated)[0]
            t_jerk.append(time.perf_counter() - start)
        curve = profile.lower(path, 0.0)
        ratios = [_peak_ratio(curve, k, lim) for k, lim in ((1, v), (2, franka), (3, jerk))]
        step = float(np.max(np.abs(curve.at_ends(2)[:-1] - curve.sample(curve.breaks[1:-1], 2))))
        print(
            f" {vias:4d} | {fast.duration:10.6f} | {profile.duration:10.6f} | "
            f"{profile.duration / fast.duration:6.4f} | {ratios[2]:.12f} | "
            f"{ratios[0]:.6f} {ratios[1]:.6f} | {step:12.3g} | "
            f"{statistics.median(t_va) * 1e3:10.1f} | {statistics.median(t_jerk) * 1e3:11.1f}"
        )


def _peak_ratio(curve, order: int, limit: np.ndarray) -> float:
    """The larger of the dense-sample (200,001 points) and exact piece-extreme peak of
    |derivative `order`| over the limit."""
    t = np.linspace(curve.start, curve.end, 200_001)
    dense = np.max(np.abs(curve.sample(t, order)) / limit)
    ext = piece_extremes(curve.coeffs, curve.durations, order)
    exact = np.max(np.maximum(np.abs(ext.lo), np.abs(ext.hi)) / limit)
    return float(max(dense, exact))


if __name__ == "__main__":
    main()
