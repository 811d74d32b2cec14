"""Benchmark (run by hand, not a test): compile throughput and start-up cost.

    python benchmarks/bench_compile.py [--repeat 3] [--only json]

1. A joint-space task on the 7-DoF Panda with 1,000,000 set-points (1000 s at 1 kHz, spline
   through 200 way-points), positions + velocities + accelerations: wall time and peak RSS
   of the whole `trajc compile` process.
2. Whole-process wall time of `trajc --help` and of a small joint-space compile, next to
   `python -c pass` and `python -c "import torch"` measured in the same run.
3. The curves JSON against the CSV, whole `trajc compile` processes: the weld seam
   (examples/ur5e_weld_seam.yaml, Cartesian) at 250, 500 and 1000 Hz and panda_lspb_lines;
   the JSON's time over the CSV's (target ≤ 1.5) and its size; and each writer alone in
   process, the JSON's per set-point (flat across the rates if it is linear in the program).

Timings on shared machines are noisy: medians of --repeat runs, and ratios to the reference
commands measured in the same run.
"""

from __future__ import annotations

import argparse
import math
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
PY = sys.executable
TRAJC = [PY, "-m", "trajc"]


def big_task(folder: Path, n_waypoints: int = 200, segment_s: float = 5.0) -> Path:
    rng = np.random.default_rng(1)
    lower = np.array([-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973])
    upper = np.array([2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973])
    mid, half = (lower + upper) / 2, (upper - lower) / 2
    lines = [
        f"robot: {ROOT / 'robots' / 'panda.urdf'}",
        "controller: {rate: 1000}",
        "defaults: {scheme: spline}",
        f"start: {{joints: {mid.round(4).tolist()}}}",
        "waypoints:",
    ]
    for k in range(n_waypoints):
        q = mid + 0.3 * half * rng.uniform(-1, 1, 7)
        lines.append(f"  - {{name: w{k}, joints: {q.round(4).tolist()}, duration: {segment_s}}}")
    path = folder / "big.yaml"
    path.write_text("\n".join(lines) + "\n")
    return path


def run(cmd: list[str], quiet: bool = False) -> tuple[float, float]:
    """Wall time (s) and peak RSS (MB) of one child process (quiet: its stderr dropped)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    t0 = time.perf_counter()
    stderr = subprocess.DEVNULL if quiet else None
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=stderr, cwd=ROOT)
    wall = time.perf_counter() - t0
    # ru_maxrss of children is the max over all children so far: run the big one first
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    return wall, max(peak, before) / 1024


def median_wall(cmd: list[str], repeat: int) -> float:
    return statistics.median(run(cmd)[0] for _ in range(repeat))


def weld_seam_at(folder: Path, rate: int) -> Path:
    """examples/ur5e_weld_seam.yaml at another controller rate, beside its robot path."""
    text = (ROOT / "examples" / "ur5e_weld_seam.yaml").read_text()
    text = text.replace("robot: ../robots/", f"robot: {ROOT / 'robots'}/")
    text = text.replace("controller: {rate: 500}", f"controller: {{rate: {rate}}}")
    path = folder / f"weld_{rate}.yaml"
    path.write_text(text)
    return path


def json_rows(repeat: int) -> None:
    """Whole `trajc compile` to CSV and to JSON, medians of `repeat` runs, alternated so that
    both meet the same load."""
    print("curves JSON against the CSV (whole process, median wall):")
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        tasks = [(f"ur5e_weld_seam at {r} Hz", weld_seam_at(folder, r)) for r in (250, 500, 1000)]
        tasks.append(("panda_lspb_lines", ROOT / "examples" / "panda_lspb_lines.yaml"))
        for name, task in tasks:
            walls: dict[str, list[float]] = {"csv": [], "json": []}
            for _ in range(repeat):
                for fmt in walls:
                    out = folder / f"out.{fmt}"
                    cmd = TRAJC + ["compile", str(task), "--format", fmt, "-o", str(out)]
                    walls[fmt].append(run(cmd, quiet=True)[0])
            rows = sum(1 for _ in (folder / "out.csv").open()) - 1
            csv_s, json_s = (statistics.median(walls[f]) for f in ("csv", "json"))
            size = (folder / "out.json").stat().st_size / 1e6
            writer = writer_times(task, repeat)
            print(
                f"  {name:<26} {rows:>6} set-points  CSV {csv_s:6.2f} s  JSON {json_s:6.2f} s "
                f"({json_s / csv_s:.2f} x CSV, {size:.2f} MB); writers in process: CSV "
                f"{writer['csv'] * 1e3:5.0f} ms, JSON {writer['json'] * 1e3:5.0f} ms "
                f"= {writer['json'] / rows * 1e6:4.1f} µs/set-point"
            )


def writer_times(task: Path, repeat: int) -> dict[str, float]:
    """Median time (s) of each writer alone, in process, on one compile of `task`."""
    from trajc.compiler import compile_task

    compiled = compile_task(task)
    times: dict[str, list[float]] = {"csv": [], "json": []}
    for _ in range(max(repeat, 3)):
        for fmt, samples in times.items():
            start = time.perf_counter()
            compiled.to_bytes(fmt)
            samples.append(time.perf_counter() - start)
    return {fmt: statistics.median(samples) for fmt, samples in times.items()}


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--only", choices=("json",), help="run only the JSON rows")
    args = parser.parse_args()
    if args.only == "json":
        json_rows(args.repeat)
        return
    with tempfile.TemporaryDirectory() as tmp:
        task = big_task(Path(tmp))
        out = Path(tmp) / "big.csv"
        cmd = TRAJC + [
            "compile",
            str(task),
            "-o",
            str(out),
            "--fields",
            "position,velocity,acceleration",
        ]
        wall, peak = run(cmd)
        walls = [wall] + [run(cmd)[0] for _ in range(args.repeat - 1)]
        rows = sum(1 for _ in out.open()) - 1
        size = out.stat().st_size / 1e6
        print(f"1M compile: {rows} set-points x 7 joints x 3 fields, {size:.0f} MB CSV")
        print(
            f"  wall median {statistics.median(walls):.2f} s over {len(walls)} runs "
            f"(min {min(walls):.2f}, max {max(walls):.2f}); peak RSS {peak:.0f} MB"
        )
        print(f"  throughput {rows / statistics.median(walls) / 1e6:.2f} M set-points/s")

    small = TRAJC + ["compile", "examples/ur5e_palletize.yaml", "-o", os.devnull]
    reference = {
        "python -c pass": [PY, "-c", "pass"],
        "python -c 'import torch'": [PY, "-c", "import torch"],
        "trajc --help": TRAJC + ["--help"],
        "trajc compile ur5e_palletize (5,301 set-points)": small,
    }
    times = {}
    for name, cmd in reference.items():
        try:
            times[name] = median_wall(cmd, max(args.repeat, 5))
        except subprocess.CalledProcessError:
            times[name] = float("nan")
    base = times["python -c pass"]
    torch = times["python -c 'import torch'"]
    print("start-up (median wall, whole process):")
    for name, t in times.items():
        rel = "" if math.isnan(torch) else f"  = {t / torch:.2f} x import torch"
        print(f"  {name:<48} {t:.3f} s  ({t / base:.1f} x python -c pass){rel}")
    json_rows(args.repeat)


if __name__ == "__main__":
    main()
