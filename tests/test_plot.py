"""`trajc plot`: a figure for every example, as PNG and SVG (file type and size here; the
figures themselves are for a person to read)."""

from __future__ import annotations

import pytest
from conftest import EXAMPLES, compiled_example
from typer.testing import CliRunner

from trajc.cli import app

EXAMPLE_TASKS = sorted(EXAMPLES.glob("*.yaml"))


@pytest.mark.parametrize("task", EXAMPLE_TASKS, ids=lambda p: p.stem)
def test_every_example_plots(tmp_path, task):
    """The figure of every example (its compile shared with the other tests of examples);
    the command itself is tried below."""
    from trajc.plot import plot_trajectory

    out = tmp_path / "figure.png"
    plot_trajectory(compiled_example(task.name), out, effort=True, jerk=True)
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 40_000


def test_the_plot_command_writes_the_figure(tmp_path):
    out = tmp_path / "figure.png"
    task = str(EXAMPLES / "ur5e_payload_retime.yaml")
    result = CliRunner().invoke(app, ["plot", task, "-o", str(out), "--effort", "--jerk"])
    assert result.exit_code == 0, result.output
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 40_000


def test_svg_by_format_and_by_suffix(tmp_path):
    task = str(EXAMPLES / "craig_lspb.yaml")
    for args in (["-o", str(tmp_path / "a.svg")], ["-o", str(tmp_path / "b"), "--format", "svg"]):
        assert CliRunner().invoke(app, ["plot", task, *args]).exit_code == 0
    for name in ("a.svg", "b"):
        text = (tmp_path / name).read_text()
        assert text.startswith("<?xml") and "<svg" in text and len(text) > 40_000
        assert "peak/limit" in text or "range used" in text  # the ratio is written, as text


def test_every_scheme_has_a_shade():
    from trajc.plot import SCHEME_COLOURS
    from trajc.schemes import Scheme

    assert {s.value for s in Scheme} <= set(SCHEME_COLOURS)
