"""Benchmark (run by hand, not a test): ten Cartesian tasks compiled by one `trajc compile`
invocation against ten invocations, one per task, both to CSV and JSON.

    python benchmarks/bench_many_tasks.py [--repeat 3]

One process imports numpy, torch and pytorch-kinematics once and builds each robot's IK
kinematics once (`trajc.compiler.Session`); ten processes pay that ten times. Each run writes
into a fresh copy of the examples. Timings on a shared machine are noisy: the medians of
--repeat runs of each, alternated, and their ratio.
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TRAJC = [sys.executable, "-m", "trajc"]
#: the examples with Cartesian segments (IK along the path)
CARTESIAN = (
    "belt_profile_ur5e",
    "conveyor_pick_ur5e",
    "panda_lspb_lines",
    "pick_place_panda",
    "pick_place_ur5e",
    "planar2r_position",
    "so101_pick",
    "turntable_inspect_panda",
    "ur5e_time_optimal_line",
    "ur5e_weld_seam",
)


def tree(folder: Path) -> list[Path]:
    shutil.copytree(ROOT / "robots", folder / "robots")
    shutil.copytree(ROOT / "examples", folder / "examples")
    return [folder / "examples" / f"{name}.yaml" for name in CARTESIAN]


def timed(commands: list[list[str]]) -> float:
    start = time.perf_counter()
    for command in commands:
        subprocess.run(command, check=True, capture_output=True)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    fmt = ["--format", "csv,json", "-q"]
    one, ten = [], []
    for k in range(args.repeat):
        with tempfile.TemporaryDirectory() as a, tempfile.TemporaryDirectory() as b:
            tasks = tree(Path(a))
            one.append(timed([[*TRAJC, "compile", *map(str, tasks), *fmt]]))
            tasks = tree(Path(b))
            ten.append(timed([[*TRAJC, "compile", str(t), *fmt] for t in tasks]))
        print(f"  repeat {k + 1}: one {one[-1]:.2f} s, ten {ten[-1]:.2f} s", flush=True)
    m1, m10 = statistics.median(one), statistics.median(ten)
    print(f"{len(CARTESIAN)} Cartesian tasks, --format csv,json, {args.repeat} repeats")
    print(f"  one invocation : median {m1:7.2f} s  {[round(x, 2) for x in one]}")
    print(f"  ten invocations: median {m10:7.2f} s  {[round(x, 2) for x in ten]}")
    print(f"  ratio one/ten  : {m1 / m10:.3f}  (saves {m10 - m1:.1f} s)")


if __name__ == "__main__":
    main()
