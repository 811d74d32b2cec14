"""Benchmark (run by hand): time-optimal timing on the 7-DoF Panda through 3 to 10 via points
under joint velocity and acceleration limits, trajc's next to toppra's (TOPP-RA) on the same
path and the same grid, in the same process.

    python benchmarks/bench_time_optimal.py [--repeat 5] [--grid 1000]

Needs the bench extra (toppra). Both solve the identical path (trajc's chord-length spline,
handed to toppra as its geometric path). Prints per case: the durations and their ratio, the
largest ratio of |velocity| and |acceleration| to the limit along each trajectory (densely
sampled, 200,001 points), and the median solve times and their ratio. trajc's time includes
its between-grid-points verification (exact peaks, re-solve, stretch).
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

from trajc import timeopt
from trajc.plan import Limits, _verified_profile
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


def peaks(sample, duration: float, v: np.ndarray, a: np.ndarray) -> tuple[float, float]:
    t = np.linspace(0, duration, 200_001)
    return (
        float(np.max(np.abs(sample(t, 1)) / v)),
        float(np.max(np.abs(sample(t, 2)) / a)),
    )


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--grid", type=int, default=1000)
    args = parser.parse_args()
    toppra.setup_logging("WARNING")
    robot = load_robot(URDF)
    n = robot.n_joints
    v = robot.limit_array("velocity")
    a = np.array([15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0])  # Franka's published limits
    lower, upper = robot.limit_array("lower"), robot.limit_array("upper")
    limits = Limits(lower, upper, v, a, np.full(n, np.inf), np.full(n, np.inf))
    rng = np.random.default_rng(7)
    print(f"panda, velocity and acceleration limits, grid {args.grid}, median of {args.repeat}")
    print(
        " vias | T trajc [s] | T toppra [s] | ratio  | peak v/a trajc    | "
        "peak v/a toppra   | t trajc [ms] | t toppra [ms] | ratio"
    )
    for vias in (3, 5, 10):
        points = rng.uniform(lower * 0.6, upper * 0.6, (vias + 2, n))
        path = timeopt.chord_path(points)
        grid = np.linspace(0, path.length, args.grid + 1)

        def ours(path=path):
            return _verified_profile(path, limits, robot.actuated)[0]

        def theirs(path=path, grid=grid):
            constraints = [
                toppra.constraint.JointVelocityConstraint(np.stack([-v, v], axis=1)),
                toppra.constraint.JointAccelerationConstraint(np.stack([-a, a], axis=1)),
            ]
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
        raw = timeopt.solve(path, v, a, robot.actuated)  # grid constraints only, unverified
        raw_peaks = peaks(timeopt.lower(path, raw, 0.0).sample, raw.duration, v, a)
        curve = timeopt.lower(path, profile, 0.0)
        mine = peaks(curve.sample, profile.duration, v, a)
        other = peaks(lambda t, k, traj=traj: traj(t, k), traj.duration, v, a)
        mo, mt = statistics.median(t_ours) * 1e3, statistics.median(t_theirs) * 1e3
        print(
            f" {vias:4d} | {profile.duration:11.6f} | {traj.duration:12.6f} | "
            f"{profile.duration / traj.duration:6.4f} | {mine[0]:.6f} {mine[1]:.6f} | "
            f"{other[0]:.6f} {other[1]:.6f} | {mo:12.1f} | {mt:13.1f} | {mo / mt:.2f}"
        )
        print(
            f"      grid constraints only (unverified): T {raw.duration:.6f} s, ratio "
            f"{raw.duration / traj.duration:.4f}, peak v/a {raw_peaks[0]:.6f} {raw_peaks[1]:.6f}"
        )


if __name__ == "__main__":
    main()
