"""Record every example's outputs (examples/*.yaml: CSV with all fields, curves JSON) as
tests/golden/outputs.json: a compact record of their numbers (tests/golden/digest.py), which
tests/test_cli.py (`-k recorded_outputs`) compares with a tolerance — across machines the last
bits of the outputs differ (DESIGN.md), so the record holds numbers, not hashes of bytes. The
failing examples (examples/failing/) are not recorded here, their tests assert what `check`
reports.

Run by hand (`python tests/golden/regen_outputs.py`) only when a change alters outputs on
purpose; the commit that does so says why."""

from __future__ import annotations

import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
import digest

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
FIXTURE = Path(__file__).with_name("outputs.json")
FIELDS = "position,velocity,acceleration,effort"


def example_tasks() -> list[Path]:
    return sorted(EXAMPLES.glob("*.yaml"))


def outputs(task: Path) -> dict[str, dict]:
    """The records of the CSV (all fields) and the JSON that `trajc compile` writes."""
    from trajc import writers
    from trajc.compiler import compile_task

    compiled = compile_task(task)
    assert compiled.report.ok, f"{task.name}: {compiled.report.violations[:1]}"
    options = writers.OutputOptions(fields=tuple(FIELDS.split(",")))
    csv, js = compiled.to_bytes("csv", options), compiled.to_bytes("json", options)
    return {"csv": digest.csv_record(csv), "json": digest.json_record(js)}


def main() -> None:
    record = {task.name: outputs(task) for task in example_tasks()}
    # a line per example and format: a change shows which outputs moved
    lines = [
        f"{json.dumps(f'{task}/{fmt}')}: {json.dumps(record[task][fmt], sort_keys=True)}"
        for task in sorted(record)
        for fmt in ("csv", "json")
    ]
    FIXTURE.write_text("{\n" + ",\n".join(lines) + "\n}\n")
    print(f"wrote {FIXTURE} ({len(record)} tasks)", file=sys.stderr)


if __name__ == "__main__":
    main()
