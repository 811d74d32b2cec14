from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import settings

ROOT = Path(__file__).resolve().parent.parent
ROBOTS = ROOT / "robots"
EXAMPLES = ROOT / "examples"
DATA = Path(__file__).resolve().parent / "data"

settings.register_profile("ci", max_examples=200, deadline=None)
settings.register_profile("dev", max_examples=60, deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci" if os.environ.get("CI") else "dev"))


@pytest.fixture
def write_task(tmp_path):
    """Write a task file next to a copy-free reference to the bundled robots."""

    def write(text: str, name: str = "task.yaml") -> Path:
        path = tmp_path / name
        path.write_text(text.replace("@ROBOTS@", str(ROBOTS)))
        return path

    return write


@pytest.fixture(scope="session")
def bare_robots(tmp_path_factory) -> Path:
    """The bundled URDFs alone, without the acceleration and jerk figures beside them: a
    robot as a URDF describes it (no acceleration or jerk limit known)."""
    import shutil

    folder = tmp_path_factory.mktemp("bare_robots")
    for urdf in ROBOTS.glob("*.urdf"):
        shutil.copy(urdf, folder / urdf.name)
    return folder
