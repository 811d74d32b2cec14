"""The public surface is single-sourced and every name in it exists."""

from __future__ import annotations

import importlib

import trajc
from trajc.cli import EXIT_CODE_HELP, ExitCode, app
from trajc.validate import LimitKind
from trajc.writers import CURVES_FORMAT, CURVES_VERSION


def test_every_exported_name_imports():
    for name in trajc.__all__:
        assert getattr(trajc, name) is getattr(importlib.import_module(trajc._EXPORTS[name]), name)
    assert sorted(trajc.__all__) == sorted(trajc._EXPORTS)


def test_exit_code_table_in_help_comes_from_the_enum():
    assert [f"{c.value} " in EXIT_CODE_HELP for c in ExitCode] == [True] * len(ExitCode)
    assert EXIT_CODE_HELP in app.info.help


def test_limit_kinds_and_curves_format():
    assert [k.value for k in LimitKind] == [
        "position",
        "velocity",
        "acceleration",
        "jerk",
        "effort",
    ]
    assert (CURVES_FORMAT, CURVES_VERSION) == ("trajc-curves", 1)


def test_every_format_has_a_writer_and_every_writer_a_format():
    from trajc.cli import Format
    from trajc.writers import SUFFIXES, WRITERS

    assert [f.value for f in Format] == list(WRITERS) == list(SUFFIXES)


def test_every_scheme_is_declared_once_with_its_rules():
    from trajc.schemes import LOWERED, SCHEMES, Scheme

    assert set(SCHEMES) == set(Scheme)
    # the schemes the grammar lets go without duration: time-optimal (timed by its planner)
    # and scurve (least durations by trajc.scurve_runs, lowered with them)
    assert [s for s in Scheme if not SCHEMES[s].timed] == [Scheme.TIME_OPTIMAL, Scheme.SCURVE]
    assert set(LOWERED) == {s for s in Scheme if SCHEMES[s].lower is not None}
