"""Benchmark (run by hand): this checkout's limit-check kernels against another checkout's
(a reference: main, or the commit before a change), in the same process, on the same data.

    python benchmarks/bench_against.py REF_ROOT [TASK] [--repeat 9]

REF_ROOT is the other checkout's root (e.g. a `git worktree` or `git archive` of main); its
trajc/dynamics.py, trajc/extremes.py, trajc/piecewise.py, trajc/robot.py and
trajc/rotations.py are loaded beside this checkout's, under other names (the rest of trajc
is this checkout's). TASK defaults to benchmarks/panda_cartesian_10s.yaml. First it checks
whether both give the same numbers, bit for bit, and where not, how far apart they are:
the torques at the check's effort times (`validate.effort_times`), the exact extremes of
orders 0-3, the samples of q, q̇, q̈ there, the verifying FK's poses at the set-points and
the rotation maps of their orientations; then it prints CPU-time medians, alternating
reference and this checkout run by run (the machine is shared), and the ratio this /
reference of each kernel:

- the torques at the effort times (`validate.torques`, RNEA in batches),
- the extremes of orders 0-3 (`extremes.piece_extremes`),
- the check's sampler, its effort-time samples and break values (`Piecewise.sampler`),
- the verifying FK at the set-points (`Robot.fk`, what `ik.tcp` checks IK with),
- `rotations.log` of the set-points' orientations and `rotations.exp` of those vectors.
"""

from __future__ import annotations

import argparse
import importlib.util
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path
from types import ModuleType

import numpy as np

from trajc import dynamics, extremes, rotations, validate
from trajc import robot as robot_module
from trajc.compiler import compile_task
from trajc.sampling import grid

HERE = Path(__file__).resolve().parent
TASK = HERE / "panda_cartesian_10s.yaml"
STATE = (0, 1, 2)
CHUNK = 10_000


def reference_module(root: Path, name: str) -> ModuleType:
    """trajc/<name>.py of the checkout at root, as a module of its own."""
    alias = f"reference_{name}"
    spec = importlib.util.spec_from_file_location(alias, root / "trajc" / f"{name}.py")
    assert spec is not None and spec.loader is not None, f"no trajc/{name}.py under {root}"
    module = importlib.util.module_from_spec(spec)
    sys.modules[alias] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


def bitwise(a: np.ndarray, b: np.ndarray) -> bool:
    return a.shape == b.shape and np.array_equal(a.view(np.int64), b.view(np.int64))


def apart(a: np.ndarray, b: np.ndarray) -> str:
    """How far two results are: 'bitwise', or the largest difference, absolute and relative
    to the reference's largest magnitude."""
    if bitwise(a, b):
        return "bitwise"
    d = float(np.abs(a - b).max())
    return f"{d:.2e} ({d / max(float(np.abs(a).max()), 1e-300):.1e} of its largest)"


def alternating(pairs: dict[str, tuple[Callable[[], object], Callable[[], object]]], repeat: int):
    """CPU-time medians (reference, this) of each kernel, the two run in turn."""
    times = {name: ([], []) for name in pairs}
    for _ in range(repeat):
        for name, (ref, new) in pairs.items():
            for k, f in enumerate((ref, new)):
                start = time.process_time()
                f()
                times[name][k].append(time.process_time() - start)
    return {name: (statistics.median(a), statistics.median(b)) for name, (a, b) in times.items()}


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("reference", type=Path, help="root of the reference checkout")
    parser.add_argument("task", nargs="?", type=Path, default=TASK)
    parser.add_argument("--repeat", type=int, default=9)
    args = parser.parse_args()
    ref_dynamics = reference_module(args.reference, "dynamics")
    ref_extremes = reference_module(args.reference, "extremes")
    ref_piecewise = reference_module(args.reference, "piecewise")
    ref_robot = reference_module(args.reference, "robot")
    ref_rotations = reference_module(args.reference, "rotations")
    compiled = compile_task(args.task)
    traj, plan = compiled.trajectory, compiled.plan
    assert traj is not None, "the task is infeasible: nothing to check"
    curve = traj.curve
    model = compiled.model  # the reference's RNEA reads the same bodies (payload included)
    ref_model = ref_dynamics.Model(model.robot, model.bodies, model.gravity)
    t = validate.effort_times(traj, plan.rate)

    def ref_sampler():
        return ref_piecewise.Piecewise(curve.breaks, curve.coeffs).sampler(STATE)

    def new_sampler():
        return curve.sampler(STATE)

    def torques(rnea, m):
        return validate.torques(
            traj, t, lambda q, qd, qdd: rnea(m, q, qd, qdd), curve.sampler(STATE)
        )

    def orders(module):
        return [module.piece_extremes(curve.coeffs, curve.durations, k) for k in range(4)]

    def sampled(make):
        sampler = make()
        out = [sampler.samples(t[s : s + CHUNK], STATE) for s in range(0, len(t), CHUNK)]
        return out, [sampler.at_ends(k) for k in STATE], [sampler.at_starts(k) for k in STATE]

    q = traj.sample(grid(traj.duration, plan.rate), 0)  # the set-points

    def fk(module):  # the reference's fk on this checkout's robot (the same URDF data)
        return module.Robot.fk(compiled.robot, q)

    orientations = fk(robot_module)[:, :3, :3]
    vectors = rotations.log(orientations)

    same = True
    for a, b in zip(orders(ref_extremes), orders(extremes)):
        same &= all(bitwise(getattr(a, n), getattr(b, n)) for n in ("lo", "lo_t", "hi", "hi_t"))
    (ref_s, ref_ends, ref_starts), (new_s, new_ends, new_starts) = (
        sampled(ref_sampler),
        sampled(new_sampler),
    )
    for x, y in zip(ref_s, new_s):
        same &= all(bitwise(a, b) for a, b in zip(x, y))
    same &= all(bitwise(a, b) for a, b in zip(ref_ends + ref_starts, new_ends + new_starts))
    print(
        f"{args.task.name}: {curve.coeffs.shape[0]:,} pieces, {len(t):,} effort times, "
        f"{len(q):,} set-points; reference {args.reference}\n"
        f"  extremes, samples, break values bit for bit: {same}\n"
        f"  torques: {apart(torques(ref_dynamics.rnea, ref_model), torques(dynamics.rnea, model))}"
        f"\n  fk poses: {apart(fk(ref_robot), fk(robot_module))}\n"
        f"  log: {apart(ref_rotations.log(orientations), vectors)}; "
        f"exp: {apart(ref_rotations.exp(vectors), rotations.exp(vectors))}"
    )
    medians = alternating(
        {
            f"torques at the {len(t):,} effort times": (
                lambda: torques(ref_dynamics.rnea, ref_model),
                lambda: torques(dynamics.rnea, model),
            ),
            "extremes, orders 0-3": (lambda: orders(ref_extremes), lambda: orders(extremes)),
            "sampler, effort-time samples, break values": (
                lambda: sampled(ref_sampler),
                lambda: sampled(new_sampler),
            ),
            f"verifying FK at the {len(q):,} set-points": (
                lambda: fk(ref_robot),
                lambda: fk(robot_module),
            ),
            "rotations.log, exp of the set-points": (
                lambda: ref_rotations.exp(ref_rotations.log(orientations)),
                lambda: rotations.exp(rotations.log(orientations)),
            ),
        },
        args.repeat,
    )
    print(f"CPU s, median of {args.repeat} (reference, this, this / reference):")
    for name, (ref, new) in medians.items():
        print(f"  {name:<44} {ref:8.3f} {new:8.3f} {new / ref:8.2f}")


if __name__ == "__main__":
    main()
