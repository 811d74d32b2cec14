"""An on-disk cache of what trajc derives from a robot's geometry and would derive the same
way again: the sphere covers of meshes and the self-collision sampling's results. For a robot
described by meshes (example-robot-data's Panda) they cost seconds on every compile (about 2 s
of covers and 10 s of sampling), where the bundled robots' primitives cost a fraction of one.

An entry is named by the SHA-256 of everything its computation reads (the mesh's bytes; the
sampled sphere centres, radii and candidate pairs) and of `VERSION`, so a changed input or
rule never meets a stale entry; the cached floats are the computed ones (`.npz`, exact).
Where it lives: `TRAJC_CACHE_DIR`, else `$XDG_CACHE_HOME/trajc`, else `~/.cache/trajc`; an
empty `TRAJC_CACHE_DIR` turns it off. Entries are written atomically (a temporary file
renamed), and a cache that cannot be read or written (a read-only home, a truncated file) is
computed around, never an error.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
import zipfile
from pathlib import Path

import numpy as np

#: the environment variable naming the cache folder ("" turns the cache off)
CACHE_ENV = "TRAJC_CACHE_DIR"
#: raised whenever a cached computation changes its rule, so older entries are not read
VERSION = 1


def directory() -> Path | None:
    """The cache folder, or None where the cache is off."""
    given = os.environ.get(CACHE_ENV)
    if given is not None:
        return Path(given) if given else None
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "trajc"


def digest(kind: str, *parts: np.ndarray | float | str) -> str:
    """The name of an entry: SHA-256 of its kind, VERSION and every input (arrays by dtype,
    shape and bytes, so that two inputs that differ only in shape differ)."""
    h = hashlib.sha256(f"{kind}\0{VERSION}".encode())
    for part in parts:
        if isinstance(part, np.ndarray):
            a = np.ascontiguousarray(part)
            h.update(f"\0{a.dtype.str}{a.shape}".encode())
            h.update(a.tobytes())
        else:
            h.update(f"\0{part!r}".encode())
    return h.hexdigest()


def load(kind: str, name: str) -> dict[str, np.ndarray] | None:
    """The arrays of an entry, or None where there is none (or it cannot be read)."""
    folder = directory()
    if folder is None:
        return None
    try:
        with np.load(folder / kind / f"{name}.npz", allow_pickle=False) as stored:
            return {key: stored[key] for key in stored.files}
    except (OSError, ValueError, EOFError, KeyError, zipfile.BadZipFile):
        return None  # absent, unreadable or truncated: computed again


def store(kind: str, name: str, **arrays: np.ndarray) -> None:
    """Write an entry atomically; a folder that cannot be written leaves it unwritten."""
    folder = directory()
    if folder is None:
        return
    target = folder / kind / f"{name}.npz"
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        handle, temporary = tempfile.mkstemp(dir=target.parent, suffix=".tmp")
        try:
            with os.fdopen(handle, "wb") as out:
                np.savez(out, **arrays)  # type: ignore[arg-type]  # (numpy types allow_pickle as a keyword too)
            os.replace(temporary, target)
        except BaseException:
            Path(temporary).unlink(missing_ok=True)
            raise
    except OSError:
        pass  # a read-only or full disk: the result is still returned, only not kept
