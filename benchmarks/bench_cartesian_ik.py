"""Benchmark (run by hand): a Cartesian program on the 7-DoF Panda, 10 s at 1 kHz (10,001
set-points), five straight lspb segments with slerp (benchmarks/panda_cartesian_10s.yaml),
next to the Robotics Toolbox for Python's C++ LM solver on the same poses, in the same run.

    python benchmarks/bench_cartesian_ik.py [--repeat 5]

The Toolbox runs twice: at its default tolerance (its answers ~1e-3 m and rad off) and at
EQUAL_ACCURACY_TOL, where they are within trajc's 1e-9; the second gives the ratios at equal
accuracy.

Needs the bench extra (`pip install -e '.[bench]'`: roboticstoolbox-python). Prints medians:
trajc's whole `trajc compile` process, its import of torch and pytorch-kinematics (from
`python -X importtime`, separate runs of the same command), its stages in process
(geometric continuation, set-point IK, the rest; the first two also in CPU time, the steadier
figure on a shared machine), set-points per second of the IK stage, the largest pose error
of the set-points by trajc's numpy FK; the Toolbox script's whole process and solve loop,
its poses per second and its largest error; and the three ratios of issue 16 item 1
(targets ≤ 1): IK stage (continuation + set-point IK) / the Toolbox's solve loop,
compile in process / 0.5 s, trajc's own share of the whole process (the whole minus the torch
and pytorch-kinematics imports) / the Toolbox script's whole process. Also the rows pk
evaluates (Jacobian and pose) in one compile, per stage ("rest": the start-pose multi-start,
second-order IK at run ends, the rank), and the floor: one pk evaluation of the Jacobian
and pose at every set-point, which the rates q̇ = J⁺·V need, against the Toolbox's loop.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from trajc import continuation, rotations, tracking
from trajc.compiler import compile_task
from trajc.kinematics import Kinematics
from trajc.sampling import grid

#: The issue's target for the in-process compile of this program (s).
COMPILE_TARGET_S = 0.5
#: ik_LM's `tol` (on E = ½·eᵀWe) at which the Toolbox's answers reach trajc's accuracy: the
#: loosest of 1e-6 (its default: 1.3e-3 m off), 1e-12, 1e-16, 1e-18 (1.4e-9 m), 5e-19
#: (9.8e-10 m, 1.0e-9 rad), 2e-19, 1e-19 that keeps every pose of this program within 1e-9 m
#: and 1e-9 rad by trajc's numpy FK (measured 2026-12-16; the run prints the error it got).
EQUAL_ACCURACY_TOL = 5e-19
HERE = Path(__file__).resolve().parent
TASK = HERE / "panda_cartesian_10s.yaml"
URDF = HERE.parent / "robots" / "panda.urdf"


#: The stage running now ("rest" outside follow and track), for the pk row counts.
RUNNING = ["rest"]


def timed(stage: dict[str, float], name: str, f):
    """Wall time of a stage in stage[name], its CPU time (this process) in stage[name + " cpu"]:
    on a shared machine the CPU time is the steadier figure to compare."""

    def wrapper(*args, **kwargs):
        start, start_cpu = time.perf_counter(), time.process_time()
        RUNNING.append(name)
        try:
            return f(*args, **kwargs)
        finally:
            RUNNING.pop()
            stage[name] += time.perf_counter() - start
            stage[name + " cpu"] += time.process_time() - start_cpu

    return wrapper


def counted(rows: dict[str, list[int]], f):
    """pk's Jacobian-and-pose evaluations: rows and calls per stage (the IK's currency)."""

    def wrapper(self, q):
        count = rows.setdefault(RUNNING[-1], [0, 0])
        count[0] += len(np.atleast_2d(q))
        count[1] += 1
        return f(self, q)

    return wrapper


def setpoint_targets(compiled) -> tuple[np.ndarray, np.ndarray]:
    """Times (N,) of every set-point and the TCP pose the path asks for there (N, 4, 4)."""
    plan = compiled.plan
    t = grid(compiled.trajectory.duration, plan.rate)
    poses = np.empty((len(t), 4, 4))
    for run in plan.runs:
        curve = plan.cartesian[run.first].spec.curve(plan.times[run.first : run.last + 1])
        inside = (t >= curve.t0) & (t <= curve.t1)
        poses[inside] = curve.poses(t[inside])
    return t, poses


def heavy_imports(stderr: str) -> float:
    """Seconds `python -X importtime` spent importing torch and pytorch-kinematics: the
    cumulative time of each such module not imported inside another one counted."""
    rows = []
    for line in stderr.splitlines():
        if not line.startswith("import time:") or "imported package" in line:
            continue
        _, cumulative, name = line.split("|")
        depth = (len(name) - len(name.lstrip(" ")) - 1) // 2
        rows.append((depth, int(cumulative), name.strip()))
    total, inside = 0, None  # post-order (children first): reversed, a parent comes first
    for depth, cumulative, name in reversed(rows):
        if inside is not None and depth > inside:
            continue
        inside = None
        if name == "torch" or name.split(".")[0] == "pytorch_kinematics":
            total += cumulative
            inside = depth
    return total * 1e-6


def pose_errors(robot, q: np.ndarray, targets: np.ndarray, offset: np.ndarray):
    e = rotations.pose_error(robot.fk(q) @ offset, targets)
    return np.linalg.norm(e[:, :3], axis=1), np.linalg.norm(e[:, 3:], axis=1)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()

    stage = dict.fromkeys(("follow", "track", "follow cpu", "track cpu"), 0.0)
    continuation.follow = timed(stage, "follow", continuation.follow)
    tracking.track = timed(stage, "track", tracking.track)
    compiled = compile_task(TASK)  # warm: imports and first-call costs out of the figures
    pk_rows: dict[str, list[int]] = {}
    evaluate = Kinematics.jacobian
    Kinematics.jacobian = counted(pk_rows, evaluate)  # type: ignore[method-assign]
    compile_task(TASK)
    Kinematics.jacobian = evaluate  # type: ignore[method-assign]
    follows, tracks, totals = [], [], []
    cpu: list[tuple[float, float]] = []  # (follow, track) CPU time
    for _ in range(args.repeat):
        stage.update(dict.fromkeys(stage, 0.0))
        start = time.perf_counter()
        compiled = compile_task(TASK)
        totals.append(time.perf_counter() - start)
        follows.append(stage["follow"])
        tracks.append(stage["track"])
        cpu.append((stage["follow cpu"], stage["track cpu"]))
    t, targets = setpoint_targets(compiled)
    q = compiled.trajectory.sample(t)
    offset = compiled.task.tool_offset
    trajc_pos, trajc_rot = pose_errors(compiled.robot, q, targets, offset)

    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        np.save(out / "poses.npy", targets @ rotations.inverse(offset))
        np.save(out / "q0.npy", compiled.plan.positions[0])
        trajc_proc, trajc_imports, floor = [], [], []
        toolbox: list[tuple[float, float, int]] = []  # (whole process, solve loop, iterations)
        toolbox_equal: list[tuple[float, float, int]] = []
        command = ["-m", "trajc", "compile", str(TASK), "-o", str(out / "t.csv")]
        for _ in range(args.repeat):
            start = time.perf_counter()
            compiled.plan.solver.jacobian(q)  # the floor: one pk evaluation per set-point
            floor.append(time.perf_counter() - start)
            start = time.perf_counter()
            subprocess.run([sys.executable, *command], check=True)
            trajc_proc.append(time.perf_counter() - start)
            traced = subprocess.run(
                [sys.executable, "-X", "importtime", *command],
                check=True,
                capture_output=True,
                text=True,
            )
            trajc_imports.append(heavy_imports(traced.stderr))
            for tol, runs in ((None, toolbox), (EQUAL_ACCURACY_TOL, toolbox_equal)):
                start = time.perf_counter()
                done = subprocess.run(
                    [
                        sys.executable,
                        str(HERE / "rtb_ik.py"),
                        str(URDF),
                        str(out / "poses.npy"),
                        str(out / "q0.npy"),
                        str(out / f"rtb{tol}.npy"),
                        *([] if tol is None else [repr(tol)]),
                    ],
                    check=True,
                    capture_output=True,
                    text=True,
                )
                seconds, iterations = done.stdout.strip().splitlines()[-2:]
                runs.append((time.perf_counter() - start, float(seconds), int(iterations)))
        errors = {
            tol: pose_errors(compiled.robot, np.load(out / f"rtb{tol}.npy"), targets, offset)
            for tol in (None, EQUAL_ACCURACY_TOL)
        }

    n = len(t)
    med = statistics.median
    ik_time = med(tracks)
    stage_time = med([f + t for f, t in zip(follows, tracks, strict=True)])
    own = med(trajc_proc) - med(trajc_imports)
    print(
        f"program: {TASK.name}, {n} set-points, robot {compiled.robot.name}, "
        f"median of {args.repeat}"
    )
    print("trajc")
    print(f"  whole process (trajc compile → CSV)   {med(trajc_proc):8.3f} s")
    print(f"    of which torch + pk imports         {med(trajc_imports):8.3f} s")
    print(f"    trajc's own share                   {own:8.3f} s")
    print(f"  compile in process                    {med(totals):8.3f} s")
    print(f"    geometric continuation (follow)     {med(follows):8.3f} s")
    print(
        f"    set-point IK (track)                {ik_time:8.3f} s  "
        f"= {n / ik_time:,.0f} set-points/s"
    )
    cpu_follow, cpu_track = med([f for f, _ in cpu]), med([t for _, t in cpu])
    cpu_stage = med([f + t for f, t in cpu])
    print(
        f"    CPU time: follow {cpu_follow:.3f} s, track {cpu_track:.3f} s, "
        f"IK stage {cpu_stage:.3f} s"
    )
    rest = med(totals) - med(follows) - ik_time
    print(f"    rest (plan, Hermite, validation)    {rest:8.3f} s")
    print(
        f"  max pose error (numpy FK)             {trajc_pos.max():.3g} m, "
        f"{trajc_rot.max():.3g} rad"
    )
    total_rows = sum(r for r, _ in pk_rows.values())
    calls = sum(c for _, c in pk_rows.values())
    print(f"  pk Jacobian + pose rows per compile   {total_rows:8,d} in {calls} calls")
    for name in ("follow", "track", "rest"):
        r, c = pk_rows.get(name, [0, 0])
        print(f"    {name:34s}{r:8,d} in {c} calls")
    print(
        f"  floor: one pk Jacobian + pose per set-point {med(floor):8.3f} s "
        f"= {n / med(floor):,.0f} rows/s (the rates q̇ = J⁺·V need it)"
    )
    rtb_proc = [whole for whole, _, _ in toolbox]
    rtb_loop = [loop for _, loop, _ in toolbox]
    for title, runs, tol in (
        ("Robotics Toolbox ik_LM (C++), seeded with the previous solution", toolbox, None),
        (
            f"the same at tol={EQUAL_ACCURACY_TOL:g} (trajc's 1e-9 accuracy)",
            toolbox_equal,
            EQUAL_ACCURACY_TOL,
        ),
    ):
        loop = med([s for _, s, _ in runs])
        print(title)
        print(f"  whole process (import, load, solve)   {med([w for w, _, _ in runs]):8.3f} s")
        print(f"  solve loop                            {loop:8.3f} s  = {n / loop:,.0f} poses/s")
        print(f"  LM iterations                         {med([i for _, _, i in runs]):8,.0f}")
        pos, rot = errors[tol]
        print(f"  max pose error (numpy FK)             {pos.max():.3g} m, {rot.max():.3g} rad")
        if tol is not None and max(pos.max(), rot.max()) > 1e-9:
            print("  (above 1e-9: EQUAL_ACCURACY_TOL no longer matches trajc's accuracy here)")
    print("ratios (issue 16 item 1: each ≤ 1)")
    print(f"  IK stage (follow + track) / solve loop {stage_time / med(rtb_loop):7.3f}")
    target = f"compile in process / {COMPILE_TARGET_S} s"
    print(f"  {target:38s}{med(totals) / COMPILE_TARGET_S:8.3f}")
    print(f"  trajc's own share / toolbox whole     {own / med(rtb_proc):8.3f}")
    print("other ratios")
    print(f"  set-point IK (track) / solve loop     {ik_time / med(rtb_loop):8.3f}")
    print(f"  floor / solve loop                    {med(floor) / med(rtb_loop):8.3f}")
    print(f"  whole process trajc / toolbox         {med(trajc_proc) / med(rtb_proc):8.3f}")
    equal_loop = med([s for _, s, _ in toolbox_equal])
    equal_whole = med([w for w, _, _ in toolbox_equal])
    print(f"against the Toolbox at trajc's accuracy (tol={EQUAL_ACCURACY_TOL:g})")
    print(f"  IK stage (follow + track) / solve loop {stage_time / equal_loop:7.3f}")
    print(f"  trajc's own share / toolbox whole     {own / equal_whole:8.3f}")


if __name__ == "__main__":
    main()
