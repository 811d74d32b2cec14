"""Benchmark (run by hand): inverse dynamics for 10,000 samples on the 7-DoF Panda, trajc's
batched RNEA next to a Python loop over pinocchio's `pin.rnea`, in the same process.

    python benchmarks/bench_dynamics.py [--samples 10000] [--repeat 7]

Prints the largest torque difference (accuracy) and the median time of each with their ratio.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np
import pinocchio as pin

from trajc import dynamics
from trajc.robot import load_robot

URDF = Path(__file__).resolve().parent.parent / "robots" / "panda.urdf"


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--samples", type=int, default=10_000)
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args()
    robot = load_robot(URDF)
    model = dynamics.model(robot)
    pmodel = pin.buildModelFromUrdf(str(URDF))
    pdata = pmodel.createData()
    order = [pmodel.idx_vs[pmodel.getJointId(n)] for n in robot.actuated]
    assert order == list(range(7))
    rng = np.random.default_rng(0)
    lo, hi = robot.limit_array("lower"), robot.limit_array("upper")
    q = rng.uniform(lo, hi, (args.samples, 7))
    qd, qdd = rng.normal(size=(2, args.samples, 7)) * 2

    def ours() -> np.ndarray:
        return dynamics.rnea(model, q, qd, qdd)

    def loop() -> np.ndarray:
        return np.array([pin.rnea(pmodel, pdata, q[k], qd[k], qdd[k]) for k in range(len(q))])

    times = {"trajc": [], "pin loop": []}
    for _ in range(args.repeat):
        for name, fn in (("trajc", ours), ("pin loop", loop)):
            t0 = time.perf_counter()
            result = fn()
            times[name].append(time.perf_counter() - t0)
            if name == "trajc":
                a = result
            else:
                b = result
    med = {k: statistics.median(v) for k, v in times.items()}
    print(f"inverse dynamics, panda, {args.samples} samples, median of {args.repeat}:")
    error, peak = np.abs(a - b).max(), np.abs(b).max()
    print(f"  max |τ_trajc − τ_pin| = {error:.3g} N·m (peak |τ| {peak:.3g} N·m)")
    for name, t in med.items():
        print(f"  {name:<9} {t * 1e3:8.2f} ms  ({t / args.samples * 1e6:.2f} µs/sample)")
    print(f"  ratio trajc / pin loop = {med['trajc'] / med['pin loop']:.2f}")


if __name__ == "__main__":
    main()
