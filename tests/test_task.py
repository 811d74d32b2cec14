"""The task language: bad input gives one line `file:line:col: error: ...` and exit 2 (snapshots
in tests/bad/), and the published JSON Schema agrees with the parser."""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import jsonschema
import pytest
import yaml
from conftest import EXAMPLES, ROOT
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
    expect = expect.replace("@ROOT@", str(ROOT))  # where the snapshot names a resolved path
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
    except (yaml.YAMLError, RecursionError):  # PyYAML itself fails on a thousand levels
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


NUMBER_SPELLINGS = {
    "1e-9": 1e-9,
    "1E3": 1e3,
    ".5": 0.5,
    "+2": 2.0,
    "1.5e3": 1.5e3,  # YAML 1.1 wants a sign in the exponent: a string to PyYAML
    "2.5E+2": 250.0,
    "+.5e+2": 50.0,
    "5e0": 5.0,
    "1_000.5": 1000.5,  # Python's spelling
    "'1e-9'": 1e-9,  # quoted: the user still wrote a number
    "0.25": 0.25,
    "7": 7.0,
}


@pytest.mark.parametrize("written", NUMBER_SPELLINGS, ids=str)
def test_every_float_spelling_is_a_number(written, tmp_path, validator):
    from trajc.task import parse

    text = f"""\
ik: {{position_tolerance: {written}}}
limits: {{jerk: {written}, acceleration: [{written}, 1]}}
gravity: [0, {written}, 0]
start: {{joints: [0, 0]}}
waypoints:
  - {{joints: [1, 0], duration: {written}}}
"""
    task = parse(text, tmp_path / "t.yaml")
    value = NUMBER_SPELLINGS[written]
    assert task.ik.position_tolerance == value
    assert task.jerk_limit.value.value.value == value
    assert task.acceleration_limit.value[0].value.value == value
    assert task.gravity == (0.0, value, 0.0)
    assert task.waypoints[0].duration.value.value == value
    validator.validate(yaml.safe_load(text))  # the schema agrees


@pytest.mark.parametrize("written", ["1e999", "-.inf", ".nan", "1" + "0" * 400, "nan"])
def test_numbers_that_are_not_finite_are_bad_input(written, tmp_path):
    from trajc.errors import TaskError
    from trajc.task import parse

    text = f"start: {{joints: [0, 0]}}\nwaypoints:\n  - {{joints: [1, 0], duration: {written}}}\n"
    with pytest.raises(TaskError, match="not a finite number"):
        parse(text, tmp_path / "t.yaml")


def test_angles_with_a_unit_are_taken_as_written(tmp_path):
    from trajc.task import parse

    text = """\
start: {joints: [0, 0]}
waypoints:
  - {pose: {xyz: [1, 0, 0], rpy: [180deg, 7rad, -6.28]}, duration: 1}
  - {pose: {xyz: [1, 0, 0], axis_angle: {axis: [0, 0, 1], angle: 400deg}}, duration: 1}
"""
    parse(text, tmp_path / "t.yaml")  # no slip: the units say what was meant


@pytest.mark.parametrize(
    ("acceleration", "jerk"), [("2 rad/s²", "90 deg/s³"), ("2 rad/s^2", "90 deg/s^3")]
)
def test_units_with_superscripts_read_as_their_caret_spelling(
    acceleration, jerk, tmp_path, validator
):
    """trajc's docs print rad/s²; its messages and UNITS spell rad/s^2: a unit copied from
    either reads the same, in the parser and in the schema."""
    from trajc.task import parse

    text = (
        f"limits: {{jerk: {jerk}, acceleration: [{acceleration}, {acceleration}]}}\n"
        "start: {joints: [0, 0]}\nwaypoints:\n  - {joints: [1, 0], duration: 1}\n"
    )
    validator.validate(yaml.safe_load(text))
    task = parse(text, tmp_path / "t.yaml")
    assert task.jerk_limit.value.value.value == pytest.approx(math.pi / 2, rel=1e-15)
    assert task.acceleration_limit.value[0].value.value == 2.0


def test_a_joint_value_beyond_its_range_even_in_degrees_is_a_limit_violation(write_task):
    task = write_task(
        "robot: @ROBOTS@/planar2r.urdf\nstart: {joints: [0, 0]}\n"
        "waypoints:\n  - {joints: [500, 0], duration: 1}\n"
    )
    result = run_cli("compile", str(task), "-o", os.devnull)
    assert result.exit_code == 1, result.output  # 500° is beyond ±π too: no slip to suggest
    assert "did you mean" not in result.stderr


LIFT = """<robot name="lift"><link name="base"/><link name="carriage"/>
<joint name="lift" type="prismatic"><parent link="base"/><child link="carriage"/>
<axis xyz="0 0 1"/><limit lower="0" upper="0.31" velocity="0.1" effort="100"/></joint></robot>
"""


@pytest.mark.parametrize(
    ("value", "code"), [("50", 2), ("500", 1), ("50mm", 0), ("0.05", 0), ("3", 1)], ids=str
)
def test_a_plain_prismatic_value_that_reads_as_millimetres_is_a_slip(tmp_path, value, code):
    """PR2's torso (0 to 0.31 m) at a plain 50, meant as 50 mm, was 50 m: exit 1 with a
    dozen violations of a 50 m travel. As a pose's xyz in millimetres, it is now bad input
    with the fix; a value beyond the range in millimetres too, or within ten times its
    farthest limit (3 m: no clear slip), is left to the limit check."""
    (tmp_path / "lift.urdf").write_text(LIFT)
    (tmp_path / "t.yaml").write_text(
        "robot: lift.urdf\nstart: {joints: [0.1]}\n"
        f"waypoints:\n  - {{joints: [{value}], duration: 1}}\n"
    )
    result = run_cli("compile", str(tmp_path / "t.yaml"), "-o", os.devnull)
    assert result.exit_code == code, result.output
    slip = f"t.yaml:4:15: error: joint 'lift': {value} m is outside its range [0, 0.31] m; "
    assert (slip in result.stderr) == (code == 2), result.stderr
    assert ("did you mean 50mm?" in result.stderr) == (code == 2)


def test_a_rate_override_past_the_setpoint_ceiling_names_the_way_point():
    result = run_cli("compile", str(EXAMPLES / "craig_7_1.yaml"), "--rate", "1e7", "-o", "-")
    assert result.exit_code == 2 and result.stdout == ""
    assert result.stderr.startswith(f"{EXAMPLES / 'craig_7_1.yaml'}:")
    assert "needs 3e+07 set-points at 1e+07 Hz, more than the ceiling of 10,000,000" in (
        result.stderr
    )


@pytest.mark.parametrize("duration", [1e12, math.inf, math.nan])
def test_no_time_grid_asks_for_terabytes(duration):
    from trajc.errors import TrajcError
    from trajc.sampling import grid

    with pytest.raises(TrajcError, match="samples, more than trajc holds"):
        grid(duration, 1000.0)


def test_a_choice_given_as_a_boolean_names_the_choices(tmp_path):
    """`attached: true` (YAML reads a boolean) says what the key takes, not "a string"."""
    from trajc.errors import TaskError
    from trajc.task import parse

    text = (
        "start: {joints: [0, 0]}\n"
        "obstacles:\n"
        "  - {name: cleat, sphere: {radius: 0.02}, attached: true,\n"
        "     pose: {xyz: [1, 0, 0], rpy: [0, 0, 0]}}\n"
        "waypoints:\n  - {joints: [1, 0], duration: 1}\n"
    )
    with pytest.raises(TaskError) as err:
        parse(text, tmp_path / "t.yaml")
    assert str(err.value).endswith("attached: expected one of station, base, got 'true'")
    assert str(err.value).startswith(f"{tmp_path / 't.yaml'}:3:")


def _same_tree(a: yaml.Node | None, b: yaml.Node | None) -> int:
    """How many nodes two trees hold, asserting that they agree node for node: kind, tag,
    value, and the line and column of both marks (all the grammar reads)."""
    if a is None or b is None:
        assert a is b
        return 0
    assert type(a) is type(b) and a.tag == b.tag
    for mark in ("start_mark", "end_mark"):
        ma, mb = getattr(a, mark), getattr(b, mark)
        assert (ma.line, ma.column) == (mb.line, mb.column)
    if isinstance(a, yaml.ScalarNode):
        assert a.value == b.value
        return 1
    assert len(a.value) == len(b.value)
    if isinstance(a, yaml.MappingNode):
        pairs = [
            (x, y) for (ka, va), (kb, vb) in zip(a.value, b.value) for x, y in ((ka, kb), (va, vb))
        ]
    else:
        pairs = list(zip(a.value, b.value))
    return 1 + sum(_same_tree(x, y) for x, y in pairs)


def test_libyaml_composes_the_python_loaders_tree_and_leaves_errors_to_it():
    """grammar.compose takes libyaml's tree (9 ms → 0.5 ms a task file): on every YAML file
    of the repository it is the pure-Python loader's, node for node with the same marks;
    the files the Python loader refuses (a control character, nesting past MAX_DEPTH, a
    syntax error) libyaml leaves undecided, so their messages are the Python loader's."""
    from trajc import grammar

    assert yaml.__with_libyaml__  # the PyPI wheels carry it; without it compose is as before
    files = sorted({*ROOT.glob("examples/**/*.yaml"), *ROOT.glob("tests/**/*.yaml")})
    nodes, refused = 0, []
    for path in files:
        text = path.read_text(encoding="utf-8")
        try:
            slow = yaml.compose(text, Loader=grammar._Loader)
        except (yaml.YAMLError, grammar._TooDeep):
            decided, _ = grammar._compose_libyaml(text)
            assert not decided, path
            refused.append(path.name)
            continue
        decided, fast = grammar._compose_libyaml(text)
        assert decided, path
        nodes += _same_tree(slow, fast)
    assert nodes > 3000
    assert {"control_character.yaml", "deep_nesting.yaml", "yaml_syntax.yaml"} <= set(refused)


def test_a_csv_given_as_the_task_is_quoted_short(tmp_path):
    """A set-point CSV passed where the task goes (`trajc check task.csv`) is one YAML
    scalar: the message quoted all of it, 2.3 MB on one line for an 18 s program."""
    from trajc.compiler import compile_task
    from trajc.errors import TaskError

    rows = "\n".join(f"{k / 1000},{k * 1e-4},{-k * 1e-4}" for k in range(20000))
    path = tmp_path / "task.csv"
    path.write_text("time,joint1,joint2\n" + rows + "\n")
    with pytest.raises(TaskError) as raised:
        compile_task(path)
    message = str(raised.value)
    assert message.startswith(f"{path}:1:1: error: expected a mapping, got 'time,joint1,")
    assert message.endswith("…'") and len(message) < 200 + len(str(path))
