"""Benchmark (run by hand): scheme scurve's double-S on random straight joint-space lines of
the 7-DoF Panda under Franka's velocity, acceleration and jerk limits (panda.urdf and
robots/panda.joint_limits.yaml), next to ruckig's phase-synchronised profiles of the
same segments, in the same process.

    python benchmarks/bench_scurve.py [--segments 200] [--seed 0] [--moving 0.5]

Needs the bench extra (ruckig). Each segment goes between two configurations drawn uniformly
within the joint ranges, rest to rest, or (a fraction `--moving`) with start and end
velocities along the line (random multiples of Δ within the velocity limits), zero
accelerations. Prints, for the segments where ruckig's phase synchronisation succeeds (its
motion stays on the line; elsewhere it falls back to time synchronisation, leaving the line):
the duration ratio trajc/ruckig, median and max (target ≤ 1 + 1e-6); for the others the ratio
too (trajc keeps the line, ruckig does not: ≥ 1 there); the largest peak |v|, |a|, |j| of
trajc's lowered curves over the limits (densely sampled); and the median computation times
and the median of their ratio per segment (the two run back to back).
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np
import ruckig

from trajc import double_s
from trajc.joint_limits_file import read as read_limits_file
from trajc.robot import load_robot
from trajc.schemes.scurve import segment_curve

ROOT = Path(__file__).resolve().parent.parent
URDF = ROOT / "robots" / "panda.urdf"
LIMITS = ROOT / "robots" / "limits" / "panda.joint_limits.yaml"


def franka_limits(robot):
    found = read_limits_file(LIMITS, robot.actuated)
    v = robot.limit_array("velocity")
    a = np.array([found[("acceleration", n)].value[0] for n in robot.actuated])
    j = np.array([found[("jerk", n)].value[0] for n in robot.actuated])
    return v, a, j


def by_ruckig(q0, q1, v0, v1, vmax, amax, jmax):
    n = len(q0)
    inp = ruckig.InputParameter(n)
    inp.current_position, inp.current_velocity = list(q0), list(v0)
    inp.current_acceleration = [0.0] * n
    inp.target_position, inp.target_velocity = list(q1), list(v1)
    inp.target_acceleration = [0.0] * n
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = list(vmax), list(amax), list(jmax)
    inp.synchronization = ruckig.Synchronization.Phase
    traj = ruckig.Trajectory(n)
    if ruckig.Ruckig(n).calculate(inp, traj) != ruckig.Result.Working:
        raise RuntimeError("ruckig failed")
    return traj


def on_line(traj, q0, q1) -> bool:
    d = q1 - q0
    for t in np.linspace(0, traj.duration, 41):
        q = np.array(traj.at_time(t)[0])
        if np.max(np.abs(q - q0 - ((q - q0) @ d / (d @ d)) * d)) > 1e-9:
            return False
    return True


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--segments", type=int, default=200)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--moving", type=float, default=0.5)
    args = parser.parse_args()
    robot = load_robot(URDF)
    vmax, amax, jmax = franka_limits(robot)
    axes = [double_s.AxisLimits(*x) for x in zip(vmax, amax, jmax)]
    lo, hi = robot.limit_array("lower"), robot.limit_array("upper")
    rng = np.random.default_rng(args.seed)
    phase, fallback, times, peak = [], [], [], 0.0
    for k in range(args.segments):
        q0, q1 = rng.uniform(lo, hi), rng.uniform(lo, hi)
        d = q1 - q0
        v0 = v1 = np.zeros(len(d))
        if k < args.moving * args.segments:
            top = float(np.min(vmax / np.abs(d)))
            s0, s1 = rng.uniform(-1, 1, 2) * top
            v0, v1 = s0 * d, s1 * d
        start = time.perf_counter()
        ours = double_s.synchronised(q0, q1, v0, v1, axes)
        mid = time.perf_counter()
        theirs = by_ruckig(q0, q1, v0, v1, vmax, amax, jmax)
        end = time.perf_counter()
        times.append((mid - start, end - mid))
        ratio = ours.duration / theirs.duration
        (phase if on_line(theirs, q0, q1) else fallback).append(ratio)
        curve = segment_curve(ours, q0, 0.0, ours.duration)
        t = np.linspace(0.0, ours.duration, 20_001)
        for order, limit in ((1, vmax), (2, amax), (3, jmax)):
            peak = max(peak, float(np.max(np.abs(curve.sample(t, order)) / limit)))
    ours_t = statistics.median(t for t, _ in times)
    theirs_t = statistics.median(t for _, t in times)
    per = statistics.median(a / b for a, b in times)
    print(
        f"Panda, Franka v/a/j limits, {args.segments} random lines (seed {args.seed}, "
        f"{args.moving:.0%} with velocities along the line)"
    )
    if phase:
        print(
            f"ruckig phase-synchronised ({len(phase)}): duration trajc/ruckig median "
            f"{statistics.median(phase):.12f}, max {max(phase):.12f}"
        )
    if fallback:
        print(
            f"ruckig fell back to time synchronisation, off the line ({len(fallback)}): "
            f"trajc (on the line)/ruckig median {statistics.median(fallback):.6f}, "
            f"min {min(fallback):.6f}, max {max(fallback):.6f}"
        )
    print(f"trajc peaks / limits (v, a, j; 20,001 samples per segment): max {peak:.12f}")
    print(
        f"computation per segment: trajc {ours_t * 1e3:.3f} ms, ruckig {theirs_t * 1e3:.3f} ms "
        f"(medians); median ratio trajc/ruckig {per:.1f}"
    )


if __name__ == "__main__":
    main()
