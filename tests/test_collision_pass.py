"""Collision checking as a new user meets it: the check runs on one BLAS thread whatever
the process's default, and what a first pass over the README's collision section found."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from threadpoolctl import threadpool_info, threadpool_limits

from trajc import collision, compiler, exact

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


def _blas_threads() -> set[int]:
    return {lib["num_threads"] for lib in threadpool_info() if lib["user_api"] == "blas"}


def test_the_check_runs_on_one_blas_thread_and_restores_the_default(monkeypatch):
    seen: list[set[int]] = []
    confirm = exact.confirm

    def spy(*args, **kwargs):
        seen.append(_blas_threads())
        return confirm(*args, **kwargs)

    monkeypatch.setattr(exact, "confirm", spy)
    with threadpool_limits(2, user_api="blas"):
        compiled = compiler.compile_task(EXAMPLES / "table_pick_panda.yaml")
        after = _blas_threads()
    assert compiled.report.collision is not None
    assert seen == [{1}]
    assert after == {2}


def test_self_pair_sampling_runs_on_one_blas_thread(monkeypatch):
    seen: list[set[int]] = []
    link_poses = collision.link_poses

    def spy(*args, **kwargs):
        seen.append(_blas_threads())
        return link_poses(*args, **kwargs)

    robot = compiler.compile_task(EXAMPLES / "pick_place_panda.yaml").robot
    body = collision.load_body(robot)
    monkeypatch.setattr(collision, "link_poses", spy)
    with threadpool_limits(2, user_api="blas"):
        collision.self_pairs(robot, body, collision.Settings(samples=50))
    assert seen == [{1}]


def test_mesh_shapes_reach_coal_without_pinocchio():
    """coal's addSubModel takes numpy arrays only once pinocchio has registered eigenpy's
    std::vector converters: a mesh obstacle the spheres flagged crashed the CLI (exit 3).
    A box as a mesh is now as far from a ball as the box itself, in a process that never
    imports pinocchio."""
    code = (
        "import sys, numpy as np, trimesh, coal\n"
        "from trajc.exact import coal_shape\n"
        "from trajc.geometry import Box, Mesh\n"
        "m = trimesh.creation.box(extents=(0.12, 0.06, 0.12))\n"
        "mesh = coal_shape(Mesh(np.asarray(m.vertices), np.asarray(m.faces), 'box'))\n"
        "box, ball = coal_shape(Box((0.12, 0.06, 0.12))), coal.Sphere(0.02)\n"
        "at, ask = coal.Transform3s(), coal.DistanceRequest()\n"
        "for x in (0.3, 0.1, 0.081):\n"
        "    there = coal.Transform3s(np.eye(3), np.array([x, 0.01, -0.02]))\n"
        "    d = [coal.distance(g, at, ball, there, ask, coal.DistanceResult())\n"
        "         for g in (mesh, box)]\n"
        "    print(repr(d[0]), repr(d[1]))\n"
        "print('pinocchio' in sys.modules)\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT
    )
    *rows, imported = done.stdout.split("\n")[:-1]
    assert imported == "False"
    for row, x in zip(rows, (0.3, 0.1, 0.081)):
        mesh, box = map(float, row.split())
        assert mesh == pytest.approx(box, abs=1e-9)
        assert box == pytest.approx(x - 0.06 - 0.02, abs=1e-9)
