"""Benchmark (run by hand): the limit checks of a compiled program, `validate.check`, and
their parts, next to the compile in process of the same program, in the same run.

    python benchmarks/bench_validate.py [TASK] [--repeat 5]

TASK defaults to benchmarks/panda_cartesian_10s.yaml (10,001 set-points over 10,000 quintic
Hermite pieces). Prints CPU-time medians: the compile in process, `validate.check`, and of
the check its exact kinematic extremes (orders 0-3), the effort times and their torques (the
inverse dynamics there: the largest share), the breaks' values; the check's share of the
compile; and trajc's batched RNEA per torque sample next to pinocchio's `rnea` in a Python
loop over the same states (the reference for the torque check's cost per sample).
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from trajc import dynamics, validate
from trajc.compiler import compile_task

HERE = Path(__file__).resolve().parent
TASK = HERE / "panda_cartesian_10s.yaml"


def cpu_median(f: Callable[[], object], repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.process_time()
        f()
        times.append(time.process_time() - start)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("task", nargs="?", type=Path, default=TASK)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    compiled = compile_task(args.task)
    traj, plan, model = compiled.trajectory, compiled.plan, compiled.model
    assert traj is not None, "the task is infeasible: nothing to check"

    def inverse(q, qd, qdd):
        return dynamics.rnea(model, q, qd, qdd)

    limits, rate, r = plan.limits, plan.rate, args.repeat
    t = validate.effort_times(traj, rate)
    sampler = traj.curve.sampler((0, 1, 2))
    rows = {
        "compile in process": cpu_median(lambda: compile_task(args.task), r),
        "validate.check": cpu_median(lambda: validate.check(traj, limits, inverse, rate), r),
        "  kinematic extremes, orders 0-3": cpu_median(
            lambda: [validate.kinematic_extremes(traj, k) for k in range(4)], r
        ),
        "  effort times (with their v, a extremes)": cpu_median(
            lambda: validate.effort_times(traj, rate), r
        ),
        f"  torques at the {len(t):,} effort times": cpu_median(
            lambda: validate.torques(traj, t, inverse, sampler), r
        ),
        "  q, q̇, q̈ at both sides of every break": cpu_median(
            lambda: validate.break_values(traj.curve.sampler((0, 1, 2))), r
        ),
    }
    m = traj.curve.coeffs.shape[0]
    print(f"{args.task.name}: {m:,} pieces, {len(traj.joints)} joints; CPU s, median of {r}")
    for name, value in rows.items():
        print(f"  {name:<44} {value:8.3f} s")
    share = rows["validate.check"] / rows["compile in process"]
    print(f"  check / compile in process                   {share:8.2f}")
    reference_rnea(model, traj, t[: min(len(t), 5000)], r)


def reference_rnea(model: dynamics.Model, traj, t: np.ndarray, repeat: int) -> None:
    """trajc's RNEA per sample against pinocchio's, one call per sample, same states."""
    try:
        import pinocchio as pin
    except ImportError:
        print("  (pinocchio not installed: no reference RNEA)")
        return
    robot = model.robot
    pmodel = pin.buildModelFromUrdf(str(robot.urdf.path))
    pdata = pmodel.createData()
    order = [pmodel.idx_vs[pmodel.getJointId(n)] for n in robot.actuated]
    if order != list(range(robot.n_joints)) or pmodel.nv != robot.n_joints:
        print("  (pinocchio's joints are not trajc's: no reference RNEA)")
        return
    q, qd, qdd = traj.samples(t, (0, 1, 2))
    ours = cpu_median(lambda: dynamics.rnea(model, q, qd, qdd), repeat)
    theirs = cpu_median(
        lambda: [pin.rnea(pmodel, pdata, q[k], qd[k], qdd[k]) for k in range(len(t))], repeat
    )
    n = len(t)
    print(
        f"  RNEA per sample ({n:,} of the effort states): trajc {ours / n * 1e6:.2f} µs, "
        f"pinocchio loop {theirs / n * 1e6:.2f} µs, ratio {ours / theirs:.2f}"
    )


if __name__ == "__main__":
    main()
