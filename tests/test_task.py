"""The task language: bad input gives one line `file:line:col: error: ...` and exit 2 (snapshots
in tests/bad/), and the published JSON Schema agrees with the parser."""

from __future__ import annotations

import json
import os
from pathlib import Path

import jsonschema
import pytest
import yaml
from conftest import EXAMPLES
from typer.testing import CliRunner

from trajc.cli import app
from trajc.task import schema

BAD = Path(__file__).resolve().parent / "bad"
BAD_CASES = sorted(BAD.glob("*.yaml"))


def expectation(path: Path) -> tuple[str, bool]:
    lines = path.read_text().splitlines()
    expect = next(line for line in lines if line.startswith("# expect: "))[len("# expect: ") :]
    return expect, any(line.startswith("# schema: valid") for line in lines)


def run_cli(*args: str):
    return CliRunner().invoke(app, list(args))


@pytest.mark.parametrize("case", BAD_CASES, ids=lambda p: p.stem)
def test_bad_task_snapshot(case: Path, monkeypatch):
    monkeypatch.chdir(BAD)
    expect, _ = expectation(case)
    result = run_cli("compile", case.name, "-o", os.devnull)
    assert result.exit_code == 2, result.output
    assert result.stderr.strip() == f"{case.name}:{expect}"
    assert "Traceback" not in result.output


@pytest.fixture(scope="module")
def validator():
    return jsonschema.Draft202012Validator(schema())


def test_schema_is_valid_json_schema():
    jsonschema.Draft202012Validator.check_schema(schema())
    assert schema()["properties"]["waypoints"]["items"]["additionalProperties"] is False


@pytest.mark.parametrize("example", sorted(EXAMPLES.glob("*.yaml")), ids=lambda p: p.stem)
def test_every_example_passes_the_schema(example: Path, validator):
    validator.validate(yaml.safe_load(example.read_text()))


@pytest.mark.parametrize("case", BAD_CASES, ids=lambda p: p.stem)
def test_bad_cases_fail_the_schema_unless_semantic(case: Path, validator):
    _, semantic = expectation(case)
    try:
        document = yaml.safe_load(case.read_text())
    except yaml.YAMLError:
        assert not semantic
        return
    errors = list(validator.iter_errors(document))
    # Semantic cases (time order, joint counts and names, units per joint type, files) need the
    # robot or arithmetic the schema cannot express; every other bad case must fail it.
    assert bool(errors) != semantic, [e.message for e in errors]


def test_schema_command_prints_the_same_schema():
    result = run_cli("schema")
    assert result.exit_code == 0
    assert json.loads(result.stdout) == schema()
