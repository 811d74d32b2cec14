"""Errors that mean bad input (exit 2), where in a file they were found, and the exit code
of every outcome."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from enum import IntEnum


class ExitCode(IntEnum):
    """Exit codes of every trajc command."""

    OK = 0  # compiled and valid
    INVALID = 1  # compiled but a limit is violated; nothing written
    BAD_INPUT = 2  # bad task, URDF or usage
    INTERNAL = 3  # a bug in trajc; rerun with --debug for the traceback


@dataclass(frozen=True, slots=True)
class Span:
    """A place in an input file: 1-based line and column (0 = unknown)."""

    file: str
    line: int = 0
    col: int = 0

    def __str__(self) -> str:
        if self.line:
            return f"{self.file}:{self.line}:{self.col}"
        return self.file


class TrajcError(Exception):
    """Base of every error trajc reports to the user as one line (exit code 2)."""

    def __init__(self, message: str, hint: str = "") -> None:
        super().__init__(message)
        self.message, self.hint = message, hint

    def where(self) -> str:
        return "trajc"

    def __str__(self) -> str:
        text = f"{self.where()}: error: {self.message}"
        return f"{text}; {self.hint}" if self.hint else text


class TaskError(TrajcError):
    """Bad task file: the span points at the YAML node that caused it."""

    def __init__(self, span: Span, message: str, hint: str = "") -> None:
        super().__init__(message, hint)
        self.span = span

    def where(self) -> str:
        return str(self.span)


class RobotError(TrajcError):
    """Bad or unusable URDF; `element` names the URDF element, e.g. "joint 'elbow'"."""

    def __init__(self, path: str, element: str, message: str, hint: str = "") -> None:
        super().__init__(f"{element}: {message}" if element else message, hint)
        self.path = path

    def where(self) -> str:
        return self.path


@dataclass(frozen=True, slots=True)
class Infeasibility:
    """The task is well formed but cannot be carried out here: a pose out of reach, a
    Cartesian segment through a singularity, a time-optimal path point no timing passes.
    Not raised: each stage collects these into the Report (STYLE §6), so that `check` lists
    every one it finds, and only the CLI turns them into an exit code (1, not 2)."""

    span: Span
    message: str
    hint: str = ""

    def __str__(self) -> str:
        text = f"{self.span}: error: {self.message}"
        return f"{text}; {self.hint}" if self.hint else text


def did_you_mean(word: str, choices: Sequence[str]) -> str:
    """The remedy "did you mean 'x'?" for the choice nearest `word` (difflib), "" where none is near
    (an unknown name: a task's key or joint, a URDF's link)."""
    import difflib

    near = difflib.get_close_matches(word, choices, n=1, cutoff=0.6)
    return f"did you mean {near[0]!r}?" if near else ""
