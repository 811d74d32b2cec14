"""The Python API: a task as a file, YAML text or a dict → a result with set-points, curves,
report and writers; nothing printed, no exit codes."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml
from conftest import EXAMPLES, compiled_example

import trajc
from trajc.errors import TaskError


@pytest.mark.parametrize("name", ["craig_7_1.yaml", "planar2r_position.yaml"])
def test_setpoints_are_the_csv_values(name, capsys):
    result = compiled_example(name)
    assert result.report.ok
    fields = ("position", "velocity", "acceleration", "effort")
    csv = result.to_bytes("csv", trajc.OutputOptions(fields)).decode().splitlines()
    rows = np.array([[float(x) for x in line.split(",")] for line in csv[1:]])
    sp = result.setpoints(effort=True)
    n = len(sp.joints)
    assert sp.time.tolist() == rows[:, 0].tolist()  # exact: both are k / rate
    for i, values in enumerate((sp.position, sp.velocity, sp.acceleration, sp.effort)):
        assert values.tolist() == rows[:, 1 + i * n : 1 + (i + 1) * n].tolist()
    assert not sp.position.flags.writeable
    assert json.loads(result.to_bytes("json")) == result.curves()
    assert capsys.readouterr() == ("", "")  # the library prints nothing


def test_text_and_dict_compile_as_the_file_does():
    path = EXAMPLES / "craig_7_1.yaml"
    text = path.read_text()
    by_file = trajc.compile_task(path).to_bytes()
    assert trajc.compile_text(text, base=EXAMPLES).to_bytes() == by_file
    assert trajc.compile_document(yaml.safe_load(text), base=EXAMPLES).to_bytes() == by_file
    assert [p.name for p in trajc.compile_task(path).inputs] == [
        "craig_7_1.yaml",
        "planar2r.urdf",
        "planar2r.joint_limits.yaml",
    ]


def test_errors_name_the_source_and_infeasible_results_refuse_to_write(tmp_path):
    text = (EXAMPLES / "craig_7_1.yaml").read_text()
    with pytest.raises(TaskError) as err:
        trajc.compile_text(text.replace("waypoints:", "waypoint:"), base=EXAMPLES)
    assert str(err.value).startswith("<string>:")
    with pytest.raises(TaskError, match="not found"):  # relative to base, not the cwd
        trajc.compile_text(text, base=tmp_path)
    with pytest.raises(ValueError, match="unknown format"):
        trajc.compile_task(EXAMPLES / "craig_7_1.yaml").to_bytes("xml")
    far = text.replace(
        "waypoints:", "waypoints:\n  - {pose: {xyz: [5, 0, 0], orientation: free}, duration: 1}"
    )
    infeasible = trajc.compile_text(far, base=EXAMPLES)  # out of reach: a value, not a raise
    assert infeasible.report.infeasible and not infeasible.report.ok
    with pytest.raises(ValueError, match="infeasible"):
        infeasible.write(tmp_path / "x.csv")
    assert not (tmp_path / "x.csv").exists()
