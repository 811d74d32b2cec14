"""Record the sha256 of every example's outputs (examples/*.yaml: CSV with all fields,
curves JSON) as tests/golden/outputs.json; the failing examples (examples/failing/) are not
recorded here, their tests assert what `check` reports.

Run by hand (`python tests/golden/regen_outputs.py`) only when a change alters outputs on
purpose; the commit that does so says why. tests/test_cli.py (`-k recorded_bytes`) compares
against it."""

from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
FIXTURE = Path(__file__).with_name("outputs.json")
FIELDS = "position,velocity,acceleration,effort"


def example_tasks() -> list[Path]:
    return sorted(EXAMPLES.glob("*.yaml"))


def outputs(task: Path) -> dict[str, str]:
    """sha256 of the CSV (all fields) and the JSON that `trajc compile` writes for a task."""
    from trajc import writers
    from trajc.compiler import compile_task

    compiled = compile_task(task)
    assert compiled.report.ok, f"{task.name}: {compiled.report.violations[:1]}"
    options = writers.OutputOptions(fields=tuple(FIELDS.split(",")))
    csv, js = compiled.to_bytes("csv", options), compiled.to_bytes("json", options)
    return {"csv": hashlib.sha256(csv).hexdigest(), "json": hashlib.sha256(js).hexdigest()}


def main() -> None:
    record = {task.name: outputs(task) for task in example_tasks()}
    FIXTURE.write_text(json.dumps(record, indent=1, sort_keys=True) + "\n")
    print(f"wrote {FIXTURE} ({len(record)} tasks)", file=sys.stderr)


if __name__ == "__main__":
    main()
