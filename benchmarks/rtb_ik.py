"""The reference for bench_cartesian_ik.py, run as its own process: the Robotics Toolbox for
Python's C++ Levenberg–Marquardt IK (`ETS.ik_LM`) on the same tool-link poses, each seeded with
the previous solution — what a user of the Toolbox would write.

    python benchmarks/rtb_ik.py URDF POSES.npy Q0.npy OUT.npy [TOL]

TOL is ik_LM's `tol` on its residual E = ½·eᵀWe (default the Toolbox's own, 1e-6, which
leaves poses ~1e-3 m and rad off). Prints the solve time in seconds, then the LM iterations
summed over the poses, on stdout. The Toolbox refuses URDFs whose meshes are
missing, so <visual> and <collision> are stripped first.
"""

from __future__ import annotations

import re
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np


def main() -> None:
    urdf, poses_path, q0_path, out_path = sys.argv[1:5]
    options = {"tol": float(sys.argv[5])} if len(sys.argv) > 5 else {}
    warnings.simplefilter("ignore")
    import roboticstoolbox as rtb

    text = Path(urdf).read_text()
    text = re.sub(r"<visual>.*?</visual>|<collision>.*?</collision>", "", text, flags=re.S)
    with tempfile.NamedTemporaryFile("w", suffix=".urdf", delete=False) as f:
        f.write(text)
    robot = rtb.Robot.URDF(f.name)
    Path(f.name).unlink()
    ets = robot.ets(end="panda_link8")
    poses, q = np.load(poses_path), np.load(q0_path)
    out = np.empty((len(poses), len(q)))
    iterations = 0
    start = time.perf_counter()
    for k, pose in enumerate(poses):
        solution = ets.ik_LM(pose, q0=q, **options)
        q = solution.q
        iterations += solution.iterations
        out[k] = q
    print(time.perf_counter() - start)
    print(iterations)
    np.save(out_path, out)


if __name__ == "__main__":
    main()
