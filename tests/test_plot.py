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


def test_plot_finds_package_meshes_through_package_path(tmp_path):
    """A robot whose links are package:// meshes (every ROS description package) plots a
    task with obstacles only when its meshes are found: `plot` takes --package-path as
    `compile`, `check` and `scene` do, and without it says which file it missed (exit 2)."""
    import trimesh

    meshes = tmp_path / "ws" / "arm_description" / "meshes"
    meshes.mkdir(parents=True)
    trimesh.creation.box((0.05, 0.05, 0.3)).export(meshes / "forearm.stl")
    (tmp_path / "arm.urdf").write_text(
        '<robot name="arm"><link name="base"/><link name="forearm"><inertial><mass value="1"/>'
        '<origin xyz="0 0 0.15"/><inertia ixx="0.01" iyy="0.01" izz="0.001" ixy="0" ixz="0"'
        ' iyz="0"/></inertial><collision><origin xyz="0 0 0.15"/><geometry>'
        '<mesh filename="package://arm_description/meshes/forearm.stl"/></geometry>'
        '</collision></link><joint name="j" type="revolute"><parent link="base"/>'
        '<child link="forearm"/><axis xyz="1 0 0"/>'
        '<limit lower="-2" upper="2" velocity="2" effort="50"/></joint></robot>'
    )
    task = tmp_path / "t.yaml"
    task.write_text(
        "robot: arm.urdf\ntool: {link: forearm}\nstart: {joints: [0]}\n"
        "obstacles:\n  - {name: post, box: {size: [0.1, 0.1, 0.1]},"
        " pose: {xyz: [0, 0.5, 0], rpy: [0, 0, 0]}}\n"
        "waypoints:\n  - {name: a, joints: [1.0], duration: 2}\n"
    )
    out = tmp_path / "figure.png"
    found = CliRunner().invoke(
        app, ["plot", str(task), "-o", str(out), "--package-path", str(tmp_path / "ws")]
    )
    assert found.exit_code == 0, found.output
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    out.unlink()
    missed = CliRunner().invoke(app, ["plot", str(task), "-o", str(out)])
    assert missed.exit_code == 2 and "forearm.stl" in missed.output, missed.output
    assert "--package-path" in missed.output and not out.exists()


def test_every_command_that_compiles_a_task_takes_package_path():
    """compile, check, plot and scene all read the task's robot, meshes included."""
    import typer.main

    group = typer.main.get_command(app)
    for name in ("compile", "check", "plot", "scene"):
        options = {o for p in group.commands[name].params for o in getattr(p, "opts", ())}
        assert "--package-path" in options, name


def test_position_limits_drawn_in_view_are_not_said_to_be_beyond_it():
    """example-robot-data's Panda, every joint within half its range from the middle: its
    position panel drew the limits (near the data, brought into view) and said "limits
    beyond the view", the rule for positions having been the share of the range (< 0.5),
    not the view. The view decides, as for the other panels."""
    from trajc.plot import ratio_text
    from trajc.validate import LimitKind, Peak

    position = LimitKind.POSITION
    peaks = [
        Peak(position, "panda_joint7", 1.3718, 2.5, 2.8973, 0.47),
        Peak(position, "panda_joint4", -2.2, 0.0, -3.0718, 0.42),
    ]
    text, _ = ratio_text(peaks, position, (-3.3, 4.0))
    assert text == "range used 0.47 (panda_joint7, t=2.5 s)"
    far, _ = ratio_text(peaks, position, (-2.5, 1.5))
    assert far.endswith("; limits beyond the view")


def test_the_text_says_when_the_worst_joints_own_limit_is_out_of_view():
    """UR10-like torques: the shoulder's -110 N·m against its ±330 N·m, drawn in a view that
    holds the wrists' ±54 N·m lines; the curve crosses those, so the text must say that the
    shoulder's own line is not drawn. Where every limit is out of view, it says that once."""
    from trajc.plot import ratio_text
    from trajc.validate import LimitKind, Peak

    effort = LimitKind.EFFORT
    peaks = [
        Peak(effort, "shoulder", -110.0, 8.8, 330.0, 110 / 330),
        Peak(effort, "wrist", 5.0, 1.0, 54.0, 5 / 54),
    ]
    text, alarm = ratio_text(peaks, effort, (-150.0, 60.0))
    assert text == "peak/limit 0.33 (shoulder, t=8.8 s); its limit -330 beyond the view"
    assert not alarm
    shown, _ = ratio_text(peaks, effort, (-400.0, 60.0))
    assert shown == "peak/limit 0.33 (shoulder, t=8.8 s)"
    none, _ = ratio_text(peaks, effort, (-20.0, 20.0))
    assert none.endswith("; limits beyond the view") and "its limit" not in none
    over, alarm = ratio_text([Peak(effort, "wrist", 60.0, 1.0, 54.0, 60 / 54)], effort, (0, 70))
    assert alarm and over == "peak/limit 1.11 (wrist, t=1 s)"


def test_plot_to_stdout_writes_the_image_there(tmp_path, monkeypatch):
    """`-o -` is stdout, as for compile: `trajc plot task -o - | display` wrote nothing to
    stdout, exited 0 and left a file named '-' in the current folder (matplotlib's savefig
    of a path). Now the image goes to the stream (png unless --format says otherwise)."""
    monkeypatch.chdir(tmp_path)
    task = str(EXAMPLES / "craig_7_1.yaml")
    png = CliRunner().invoke(app, ["plot", task, "-o", "-"])
    assert png.exit_code == 0, png.output
    assert png.stdout_bytes[:8] == b"\x89PNG\r\n\x1a\n" and len(png.stdout_bytes) > 40_000
    svg = CliRunner().invoke(app, ["plot", task, "-o", "-", "--format", "svg"])
    assert svg.exit_code == 0 and svg.stdout_bytes.startswith(b"<?xml")
    assert not (tmp_path / "-").exists()


@pytest.mark.parametrize("name", ["craig_7_1.yaml", "panda_lspb_lines.yaml", "via_spline.yaml"])
def test_no_curve_runs_under_a_panels_text(monkeypatch, name):
    """Each panel's text sits top left on a white box; the view left 12 % of the data's span
    above it, so a peak early in the program ran under the box (panda_lspb_lines' TCP speed
    at 0.163 m/s for its first 1.5 s looked cut off at the panel's top). No sample of any
    curve lies behind a panel's text; and with more than ten joints each has its own colour
    (tab10 alone gave the 11th the 1st one's)."""
    import matplotlib.pyplot as plt
    import numpy as np

    import trajc.plot
    from trajc.plot import joint_colours, plot_trajectory

    figures = []
    monkeypatch.setattr(trajc.plot, "save_figure", lambda fig, *a, **k: figures.append(fig))
    monkeypatch.setattr(plt, "close", lambda fig: None)
    plot_trajectory(compiled_example(name), EXAMPLES / "unused.png", effort=True, jerk=True)
    (fig,) = figures
    fig.canvas.draw()  # places the texts' boxes
    renderer = fig.canvas.get_renderer()
    for ax in fig.axes:  # a twin axis (TCP angular speed) shares its panel's text
        same = [a for a in fig.axes if a.get_position().bounds == ax.get_position().bounds]
        texts = [t for a in same for t in a.texts]
        boxes = [(t.get_bbox_patch() or t).get_window_extent(renderer) for t in texts]
        for line in (c for c in ax.get_lines() if not c.get_label().startswith("_")):
            xy = ax.transData.transform(np.column_stack(line.get_data()))
            for box in boxes:
                near = xy[:, 1] >= box.y0 - line.get_linewidth()  # points ~ pixels here
                under = (xy[:, 0] >= box.x0) & (xy[:, 0] <= box.x1) & near
                assert not under.any(), (name, ax.get_ylabel(), line.get_label())
    assert len({tuple(c) for c in joint_colours()}) == 20


def test_an_image_path_that_cannot_be_written_is_bad_input(tmp_path):
    """`trajc plot task -o missing/x.png` (or -o a folder) was exit 3, 'internal error:
    FileNotFoundError ... rerun with --debug'; compile says 'cannot write' and exits 2."""
    task = str(EXAMPLES / "craig_7_1.yaml")
    for target in (tmp_path / "missing" / "x.png", tmp_path):
        result = CliRunner().invoke(app, ["plot", task, "-o", str(target)])
        assert result.exit_code == 2, result.output
        assert f"cannot write {target}" in result.output and "internal" not in result.output


def test_an_image_named_for_another_format_is_bad_input(tmp_path):
    """`plot -o x.jpg` wrote PNG bytes under a .jpg name: now exit 2 naming the formats, and
    nothing written; --format chooses one whatever the name."""
    task = str(EXAMPLES / "craig_7_1.yaml")
    target = tmp_path / "x.jpg"
    result = CliRunner().invoke(app, ["plot", task, "-o", str(target)])
    assert result.exit_code == 2, result.output
    assert "png, svg, pdf" in result.output and not target.exists()
    result = CliRunner().invoke(app, ["plot", task, "-o", str(target), "--format", "svg"])
    assert result.exit_code == 0, result.output
    assert target.read_bytes().lstrip().startswith((b"<?xml", b"<svg"))
