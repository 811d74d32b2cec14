"""A compact record of an output's numbers, compared with a tolerance (DESIGN.md, "Set-point
CSV": the same input on the same machine and install gives the same bytes, but across machines
the last bits may differ — OpenBLAS and torch pick their kernels per CPU — so golden files
compare numbers, and byte identity is tested by compiling twice).

Measured (2026-12-17), every example compiled on one machine (AMD EPYC, AVX2) with its default
kernels and again with OpenBLAS's Sandybridge or Prescott kernel and torch's default capability
(numpy's AVX2/FMA kernels off changed nothing): 3 of 26 examples the same bytes; the others'
CSV values differ by at most 4.8e-8 (relative, or absolute below 1; ur5e_time_optimal_line's
accelerations), their JSON knots by 1.7e-10; a quintic's t⁵ coefficient of a 1 ms piece by up
to 1.5, which moves the curve by 1.5·dt⁵ ≈ 1e-15 rad — coefficients are therefore recorded as
their contribution c_k·dtᵏ.

A record: for the CSV its header, row count and, per column, the least, greatest and mean
value and the values at SAMPLES evenly spaced rows; for the JSON its skeleton (every float
replaced by 0: keys, strings, integers but the search counts, list lengths, compared exactly)
and, per kind of number
(its path with the list indices left out), their count, least, greatest, mean and SAMPLES of
them in document order.
"""

from __future__ import annotations

import hashlib
import io
import json
import math
from typing import Any

import numpy as np

SAMPLES = 9
ATOL = 1e-6  # in the output's own units (rad, m, s, rad/s, N·m …)
RTOL = 1e-6
#: The planners' search figures (`vias[].search`: configurations checked, roadmap nodes, …)
#: are counts, not motion: an edge stands for ⌈d/Δ⌉ + 1 configurations, and d/Δ at a whole
#: number flips with the last bit (measured: ur5e_around_post's 130,516 against 130,533 with
#: OpenBLAS's Prescott kernel and torch's default capability, its motion the same to 1.7e-12).
#: They are recorded as numbers and compared within this share.
COUNT_RTOL = 1e-3


def csv_record(data: bytes) -> dict[str, Any]:
    text = data.decode()
    header, _, body = text.partition("\n")
    rows = np.loadtxt(io.StringIO(body), delimiter=",", ndmin=2)
    return {"header": header, "rows": len(rows), **_summary(rows, SAMPLES)}


def json_record(data: bytes) -> dict[str, Any]:
    document = json.loads(data)
    numbers: dict[str, list[float]] = {}
    skeleton = _walk(document, "", numbers)
    text = json.dumps(skeleton, sort_keys=True, separators=(",", ":"))
    kinds = {
        path: {**_summary(np.array(values), SAMPLES), "count": len(values)}
        for path, values in sorted(numbers.items())
    }
    return {"skeleton": hashlib.sha256(text.encode()).hexdigest(), "numbers": kinds}


def _summary(values: np.ndarray, samples: int) -> dict[str, Any]:
    """Least, greatest, mean (per column of a 2-D array) and the values at `samples` evenly
    spaced rows."""
    at = np.unique(np.linspace(0, len(values) - 1, samples).round().astype(int))
    return {
        "min": values.min(axis=0).tolist(),
        "max": values.max(axis=0).tolist(),
        "mean": values.mean(axis=0).tolist(),
        "sample": values[at].tolist(),
    }


def _walk(node: Any, path: str, numbers: dict[str, list[float]]) -> Any:
    """The skeleton of node (floats as 0.0), its floats collected per path; a piece's
    coefficients as their contribution c_k·dtᵏ over the piece."""
    if isinstance(node, dict):
        scale = node.get("dt") if "coefficients" in node else None
        out = {}
        for key, value in node.items():
            if key == "coefficients" and isinstance(scale, float):
                value = _contributions(value, scale)
            out[key] = _walk(value, f"{path}/{key}", numbers)
        return out
    if isinstance(node, list):
        return [_walk(value, f"{path}[]", numbers) for value in node]
    if isinstance(node, float) or (isinstance(node, int) and "/search/" in path):
        numbers.setdefault(path, []).append(float(node))
        return 0.0
    return node


def _contributions(coefficients: list, dt: float) -> list:
    if coefficients and isinstance(coefficients[0], list):
        return [_contributions(row, dt) for row in coefficients]
    return [float(c) * dt**k for k, c in enumerate(coefficients)]


def differences(recorded: Any, now: Any, where: str = "") -> list[str]:
    """Where `now` departs from `recorded`: a structure or string that differs, or a number
    off by more than ATOL + RTOL·|recorded| (first 10)."""
    out: list[str] = []
    _compare(recorded, now, where, out)
    return out[:10]


def _compare(a: Any, b: Any, where: str, out: list[str]) -> None:
    if isinstance(a, dict) and isinstance(b, dict):
        if a.keys() != b.keys():
            out.append(f"{where}: keys {sorted(a)} != {sorted(b)}")
            return
        for key in a:
            _compare(a[key], b[key], f"{where}/{key}", out)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append(f"{where}: {len(a)} values recorded, {len(b)} now")
            return
        for k, (x, y) in enumerate(zip(a, b)):
            _compare(x, y, f"{where}[{k}]", out)
    elif isinstance(a, float) and isinstance(b, float | int):
        rtol = COUNT_RTOL if "/search/" in where else RTOL
        if not (abs(a - b) <= ATOL + rtol * abs(a) or (math.isinf(a) and a == b)):
            out.append(f"{where}: recorded {a!r}, now {b!r}")
    elif a != b:
        out.append(f"{where}: recorded {a!r}, now {b!r}")
