"""The reference for bench_cartesian_ik.py, run as its own process: the Robotics Toolbox for
Python's C++ Levenberg–Marquardt IK (`ETS.ik_LM`) on the same tool-link poses, each seeded with
the previous solution — what a user of the Toolbox would write.

    python benchmarks/rtb_ik.py URDF POSES.npy Q0.npy OUT.npy

Prints the solve time in seconds on stdout. The Toolbox refuses URDFs whose meshes are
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
    start = time.perf_counter()
    for k, pose in enumerate(poses):
        q = ets.ik_LM(pose, q0=q)[0]
        out[k] = q
    print(time.perf_counter() - start)
    np.save(out_path, out)


if __name__ == "__main__":
    main()
