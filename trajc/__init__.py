"""trajc: a trajectory compiler for robot manipulators.

The library API mirrors the pipeline: `compile_task` (a file), `compile_text` (YAML) and
`compile_document` (a dict) run every stage and return a `Compiled` (set-points, curves,
report, writers); `parse`, `resolve`, `build`, `check` and the writers run one each. Names
are imported on first use so that `import trajc` (and `trajc --help`) stays fast.
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"

_EXPORTS = {
    "compile_task": "trajc.compiler",
    "compile_text": "trajc.compiler",
    "compile_document": "trajc.compiler",
    "Compiled": "trajc.compiler",
    "SetPoints": "trajc.compiler",
    "Session": "trajc.compiler",
    "OutputOptions": "trajc.writers",
    "parse": "trajc.task",
    "Task": "trajc.task",
    "load_robot": "trajc.robot",
    "Robot": "trajc.robot",
    "resolve": "trajc.plan",
    "Plan": "trajc.plan",
    "build": "trajc.lowering",
    "Trajectory": "trajc.trajectory",
    "Piecewise": "trajc.piecewise",
    "check": "trajc.validate",
    "Report": "trajc.validate",
    "Violation": "trajc.validate",
    "Infeasibility": "trajc.errors",
    "Limits": "trajc.limits",
    "WRITERS": "trajc.writers",
    "Scheme": "trajc.schemes",
    "TrajcError": "trajc.errors",
    "TaskError": "trajc.errors",
    "RobotError": "trajc.errors",
}

__all__ = [
    "WRITERS",
    "Compiled",
    "Infeasibility",
    "Limits",
    "OutputOptions",
    "Piecewise",
    "Plan",
    "Report",
    "Robot",
    "RobotError",
    "Scheme",
    "Session",
    "SetPoints",
    "Task",
    "TaskError",
    "TrajcError",
    "Trajectory",
    "Violation",
    "build",
    "check",
    "compile_document",
    "compile_task",
    "compile_text",
    "load_robot",
    "parse",
    "resolve",
]


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        return getattr(importlib.import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module 'trajc' has no attribute {name!r}")
