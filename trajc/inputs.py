"""The files a compile reads, recorded for make (`trajc compile --depfile`).

Every reader of an input file (task, URDF, joint_limits.yaml, station profile, mesh) calls
`record(path)` as it opens it; `recording()` collects those paths for the compile it wraps.
A context variable holds the list, so nested or concurrent compiles keep theirs apart, and a
read outside any recording costs one lookup.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from pathlib import Path

_READ: ContextVar[list[Path] | None] = ContextVar("trajc_inputs_read", default=None)


def record(path: Path) -> None:
    """Note that the current compile reads `path` (a no-op outside `recording`)."""
    read = _READ.get()
    if read is not None and path not in read:
        read.append(path)


@contextmanager
def recording() -> Iterator[list[Path]]:
    """The files read inside the block, in the order first read, each once."""
    read: list[Path] = []
    token = _READ.set(read)
    try:
        yield read
    finally:
        _READ.reset(token)


def make_rule(targets: list[str], prerequisites: list[Path], source: Path | None = None) -> str:
    """A make rule `targets: prerequisites` in GCC's `-MD -MP` form: one prerequisite per
    continued line, then an empty rule for each but `source` (the task file), so that a file
    that is deleted or renamed makes the targets rebuild rather than stop make with "No rule
    to make target". Spaces, `#` and `$` in names are escaped."""
    head = " ".join(_escape(t) for t in targets) + ":"
    rule = " \\\n ".join([head, *(_escape(str(p)) for p in prerequisites)]) + "\n"
    return rule + "".join(f"\n{_escape(str(p))}:\n" for p in prerequisites if p != source)


def _escape(name: str) -> str:
    return name.replace("$", "$$").replace("#", "\\#").replace(" ", "\\ ")
