"""The on-disk cache of mesh covers and self-collision sampling (trajc.disk_cache): the same
answers from the cache as computed, nothing stale, and a cache that cannot be used is no
error."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import ROBOTS

from trajc import cell, collision, disk_cache, link_pairs, mesh_cover, spheres
from trajc.geometry import Mesh


@pytest.fixture
def cache(tmp_path, monkeypatch) -> Path:
    folder = tmp_path / "cache"
    monkeypatch.setenv(disk_cache.CACHE_ENV, str(folder))
    return folder


def _panda():
    from trajc.robot import load_robot

    robot = load_robot(ROBOTS / "panda.urdf")
    return robot, collision.load_body(robot)


def test_self_pairs_come_back_from_the_cache_as_computed(cache, monkeypatch):
    robot, b = _panda()
    settings = cell.CollisionSettings()
    computed = link_pairs.self_pairs(robot, b, settings)
    assert len(list((cache / "self-pairs").glob("*.npz"))) == 1

    def must_not_run(*args):
        raise AssertionError("the cached shares were not used")

    monkeypatch.setattr(link_pairs, "_in_contact", must_not_run)
    # the entry's name is that of the inputs: no sphere is placed to find it
    monkeypatch.setattr(link_pairs, "link_poses", must_not_run)
    monkeypatch.setattr(link_pairs, "sphere_centres", must_not_run)
    assert link_pairs.self_pairs(robot, b, settings) == computed
    # another seed samples other configurations: a new entry, not the old one
    with pytest.raises(AssertionError, match="not used"):
        link_pairs.self_pairs(robot, b, cell.CollisionSettings(seed=1))


def test_self_pairs_of_other_geometry_are_not_the_cached_ones(cache, monkeypatch):
    """What the sampled spheres are placed from (a joint's origin, a sphere's centre) names
    the entry: another robot or body is computed, not read."""
    from dataclasses import replace

    robot, b = _panda()
    settings = cell.CollisionSettings()
    link_pairs.self_pairs(robot, b, settings)
    real = link_pairs._in_contact
    calls = []

    def counted(*args):
        calls.append(1)
        return real(*args)

    monkeypatch.setattr(link_pairs, "_in_contact", counted)
    moved = np.array(b.spheres.centres, copy=True)
    moved[0, 2] += 1e-6
    link_pairs.self_pairs(robot, replace(b, spheres=replace(b.spheres, centres=moved)), settings)
    assert calls
    calls.clear()
    name = robot.chain[2]
    origin = np.array(robot.joint(name).origin, copy=True)
    origin[0, 3] += 1e-6
    joints = dict(robot.urdf.joints)
    joints[name] = replace(robot.joint(name), origin=origin)
    link_pairs.self_pairs(replace(robot, urdf=replace(robot.urdf, joints=joints)), b, settings)
    assert calls
    assert len(list((cache / "self-pairs").glob("*.npz"))) == 3


def test_a_truncated_entry_is_computed_again(cache):
    robot, b = _panda()
    computed = link_pairs.self_pairs(robot, b, cell.CollisionSettings())
    (entry,) = (cache / "self-pairs").glob("*.npz")
    entry.write_bytes(entry.read_bytes()[:100])
    assert link_pairs.self_pairs(robot, b, cell.CollisionSettings()) == computed
    assert len(entry.read_bytes()) > 100  # and written anew


def test_an_unwritable_or_disabled_cache_is_no_error(tmp_path, monkeypatch):
    robot, b = _panda()
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    monkeypatch.setenv(disk_cache.CACHE_ENV, str(blocker / "cache"))
    computed = link_pairs.self_pairs(robot, b, cell.CollisionSettings())
    monkeypatch.setenv(disk_cache.CACHE_ENV, "")
    assert disk_cache.directory() is None
    assert link_pairs.self_pairs(robot, b, cell.CollisionSettings()) == computed


def test_a_mesh_cover_comes_back_from_the_disk_bit_for_bit(cache, monkeypatch):
    vertices = np.array([[0, 0, 0], [0.1, 0, 0], [0, 0.1, 0], [0, 0, 0.1]], dtype=float)
    faces = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    mesh = Mesh(vertices, faces, "tetrahedron")
    computed = spheres.cover(mesh)
    assert len(computed[0]) > 0
    monkeypatch.setattr(spheres, "_MESH_CACHE", {})  # a new process: only the disk has it
    monkeypatch.setattr(mesh_cover, "cover", None)  # would fail if called
    kept = spheres.cover(mesh)
    assert all(np.array_equal(a, b) for a, b in zip(computed, kept, strict=True))
    assert len(list((cache / "mesh-cover").glob("*.npz"))) == 1
