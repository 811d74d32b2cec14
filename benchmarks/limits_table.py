"""Per bundled example: its peak acceleration and jerk against its robot's figures (the
joint_limits.yaml beside the URDF, or the task's), the joint where the ratio peaks, and the
violations by kind. Run by hand: `python benchmarks/limits_table.py` (prints a table)."""

from __future__ import annotations

import collections
import math
from pathlib import Path

import trajc
from trajc.validate import LimitKind

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def worst(peaks, kind: LimitKind):
    """The peak of `kind` with the largest |value|/limit (a known limit only)."""
    known = [p for p in peaks if p.kind is kind and math.isfinite(p.limit) and p.limit > 0]
    return max(known, key=lambda p: abs(p.value) / p.limit, default=None)


def main() -> None:
    print(f"{'example':28s} {'acceleration':>26s} {'jerk':>32s}  violations")
    for task in sorted(EXAMPLES.glob("*.yaml")):
        report = trajc.compile_task(task).report
        if report.infeasible:
            print(f"{task.stem:28s} infeasible: {report.infeasible[0].message[:80]}")
            continue
        cells = []
        for kind in (LimitKind.ACCELERATION, LimitKind.JERK):
            p = worst(report.peaks, kind)
            cells.append(
                "unknown"
                if p is None
                else f"{abs(p.value):9.4g}/{p.limit:<6g} ({abs(p.value) / p.limit:6.3f}) {p.joint}"
            )
        kinds = dict(collections.Counter(v.kind.value for v in report.violations))
        print(f"{task.stem:28s} {cells[0]:>26s}  {cells[1]:>32s}  {kinds or 'none'}")


if __name__ == "__main__":
    main()
