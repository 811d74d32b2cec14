"""Batched forward kinematics and geometric Jacobians with pytorch-kinematics, in float64.

The only module that imports torch, and only when a task needs inverse kinematics.

pytorch-kinematics' own URDF parser converts every origin through float32 (its
`urdf._convert_transform` builds the rpy tensor as float32), so `.to(torch.float64)` still
leaves FK wrong by ~1e-7 m. We therefore build its chain from trajc's own float64 parse of the
URDF (`robot.Robot`), frame by frame, and let pk do what it does well: batched FK and
Jacobians. pk also ignores `<mimic>`: the pk chain has one degree of freedom per moving joint of
the chain, and `chain_jacobian` folds mimic columns onto their leaders.
(Regression test: tests/test_kinematics.py compares pk FK with yourdfpy's to 1e-12 m.)
"""

from __future__ import annotations

import copy
import importlib.util
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
import torch

from trajc.robot import Robot


def _import_pk_core():
    """pytorch-kinematics' chain, frame and transforms modules, without its package __init__.

    That __init__ imports pk's URDF and MJCF parsers, its SDF and IK modules and through them
    matplotlib: about 0.7 s of a Cartesian compile's ~3 s, none of it used here (trajc builds
    the chain itself and has its own IK). The package is registered unexecuted only while the
    three modules load, then removed, so a later `import pytorch_kinematics` runs the real
    __init__ (which finds these modules already loaded). Regression test:
    tests/test_ik.py::test_pk_core_import_leaves_the_full_package_importable."""
    if "pytorch_kinematics" in sys.modules:
        import pytorch_kinematics.chain as chain
        import pytorch_kinematics.frame as frame
        import pytorch_kinematics.transforms as transforms

        return chain, frame, transforms
    spec = importlib.util.find_spec("pytorch_kinematics")
    if spec is None:
        raise ImportError("pytorch_kinematics is not installed (pip install pytorch-kinematics)")
    sys.modules["pytorch_kinematics"] = importlib.util.module_from_spec(spec)
    try:
        import pytorch_kinematics.chain as chain
        import pytorch_kinematics.frame as frame
        import pytorch_kinematics.transforms as transforms
    finally:
        del sys.modules["pytorch_kinematics"]
    return chain, frame, transforms


_pk_chain, pk_frame, _pk_transforms = _import_pk_core()

DTYPE = torch.float64
_PK_TYPE = {"revolute": "revolute", "continuous": "revolute", "prismatic": "prismatic"}
#: torch threads for pk's calls. Its FK and Jacobian are many small tensor operations (4×4
#: products over the batch): a second thread costs more in hand-offs than it gains, and where
#: the cores are shared (several compiles under `make -j`, other users) far more. Measured on
#: the project's 2-core machine under load, the Panda's Jacobian: 25 rows 2.3 ms on one thread
#: against 66 ms on two, 10,000 rows 0.86 s against 1.86 s; the answers are bitwise the same.
PK_THREADS = 1
#: Rows per pk call. pk builds (frames, rows, 4, 4) tensors for a batch; beyond a few
#: thousand rows they leave the cache: the Panda's Jacobian at 10,000 rows took 434 ms in one
#: call and 353 ms in chunks of 2,048 (best of 9, loaded 2-core machine), bitwise the same.
PK_ROWS = 2048


#: pk's calls run under torch.inference_mode: no autograd bookkeeping (version counters,
#: views' grad metadata) on its ~100 small tensor operations per call. Measured on the
#: project's loaded 2-core machine, the Panda's Jacobian and pose, median of interleaved
#: calls: 1 row 1.39 → 1.13 ms, 2,048 rows 66.6 → 57.3 ms; the answers are bitwise the same
#: (tests/test_ik.py::test_pk_calls_run_in_inference_mode_with_the_same_answers).


@contextmanager
def _pk_calls() -> Iterator[None]:
    """pk's calls on PK_THREADS threads and in inference mode; the caller's torch thread
    setting is put back after."""
    before = torch.get_num_threads()
    if before != PK_THREADS:
        torch.set_num_threads(PK_THREADS)
    try:
        with torch.inference_mode():
            yield
    finally:
        if before != PK_THREADS:
            torch.set_num_threads(before)


def _transform(matrix: np.ndarray) -> Any:  # pytorch_kinematics Transform3d
    return _pk_transforms.Transform3d(matrix=torch.tensor(matrix[None], dtype=DTYPE), dtype=DTYPE)


_PkFrame: Any = pk_frame.Frame


class _OwnFrame(_PkFrame):
    """A frame of `build_chain`'s own linear chain. pk's SerialChain takes its frames with
    `copy.deepcopy`, one ancestor at a time, each with its whole subtree (tensors
    included), and then replaces every copy's children: for the Panda's 10 frames, 55
    frames and ~90 tensors cloned, 74 % of building the chain (~10 ms of every compile that
    needs IK). These frames belong to no one else and the temporary Chain they are first
    built into is dropped, so the copy need not be deep: the same frame's joint and link
    (pk reassigns the copies' children and only the root's link offset, None already).
    tests/test_ik.py::test_the_chain_of_own_frames_is_pks_deep_copied_one checks that the
    FK and Jacobians are bitwise those of deep-copied frames."""

    def __deepcopy__(self, memo: dict) -> _OwnFrame:
        return copy.copy(self)


def build_chain(robot: Robot, frame: type = _OwnFrame) -> Any:  # pytorch_kinematics SerialChain
    """A pk serial chain base → tool with exact float64 origins and axes from our parse.
    `frame`: the class of its frames (pk's own Frame deep-copies, for the test)."""
    root = frame(robot.base)
    root.joint = pk_frame.Joint(dtype=DTYPE)
    root.link = pk_frame.Link(robot.base)
    parent = root
    for name in robot.chain:
        joint = robot.joint(name)
        child = frame(joint.child)
        child.joint = pk_frame.Joint(
            name,
            offset=_transform(joint.origin),
            joint_type=_PK_TYPE.get(joint.kind, "fixed"),
            axis=torch.tensor(joint.axis, dtype=DTYPE),
            dtype=DTYPE,
        )
        child.link = pk_frame.Link(joint.child)
        parent.children = [child]
        parent = child
    chain = _pk_chain.Chain(root, dtype=DTYPE)
    return _pk_chain.SerialChain(chain, robot.tool, robot.base, dtype=DTYPE)


@dataclass(frozen=True)
class Kinematics:
    """FK and Jacobian of a robot's chain in its actuated coordinates (mimic joints folded)."""

    robot: Robot
    chain: Any  # pytorch_kinematics SerialChain (float64)

    @classmethod
    def of(cls, robot: Robot) -> Kinematics:
        return cls(robot, build_chain(robot))

    @property
    def serial_columns(self) -> bool:
        """The Jacobian's columns are the chain's moving joints in chain order, one each: no
        mimic joint on the chain folds its column onto a leader's."""
        robot = self.robot
        return all(
            robot.joint(n).mimic is None for n in robot.chain if robot.joint(n).kind != "fixed"
        )

    @cached_property
    def _moving(self) -> tuple[list[int], bool]:
        """The chain's moving joints by index in the chain (pk's degrees of freedom), and
        whether they are the actuated joints in order (no mimic joint on the chain): once,
        not at every call (a one-row call is ~1 ms; this was ~40 us of it)."""
        robot = self.robot
        moving = [i for i, n in enumerate(robot.chain) if robot.joint(n).kind != "fixed"]
        own = tuple(robot.chain[i] for i in moving) == tuple(robot.actuated)
        return moving, own

    def _chain_q(self, q: np.ndarray) -> torch.Tensor:
        """pk's joint values (N, dof): the actuated joints' own where they are the chain's
        moving joints in order (no copy through `Robot.chain_values`, ~0.1 ms of a one-row
        call), else every moving chain joint's, mimic joints included."""
        if self._moving[1]:
            return torch.from_numpy(np.ascontiguousarray(q, dtype=np.float64))
        values = self.robot.chain_values(q)
        return torch.from_numpy(np.ascontiguousarray(values[:, self._moving[0]]))

    def fk(self, q: np.ndarray) -> np.ndarray:
        """Tool link poses (N, 4, 4) in the base frame."""
        with _pk_calls():
            t = self.chain.forward_kinematics(self._chain_q(np.atleast_2d(q)))
            return t.get_matrix().numpy()

    def jacobian(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Geometric Jacobians (N, 6, n_joints), rows [v; ω] in the base frame at the tool
        link origin, and the tool link poses (N, 4, 4); pk evaluates them PK_ROWS rows at a
        time (each row's result is the same whatever the batch)."""
        th = self._chain_q(np.atleast_2d(q))
        with _pk_calls():
            if len(th) <= PK_ROWS:
                jac, pose = self.chain.jacobian(th, ret_eef_pose=True)
                return self._fold_mimic(jac.numpy()), pose.numpy()
            jacs, poses = np.empty((len(th), 6, th.shape[1])), np.empty((len(th), 4, 4))
            for start in range(0, len(th), PK_ROWS):
                rows = slice(start, start + PK_ROWS)
                jac, pose = self.chain.jacobian(th[rows], ret_eef_pose=True)
                jacs[rows], poses[rows] = jac.numpy(), pose.numpy()
        return self._fold_mimic(jacs), poses

    def _fold_mimic(self, jac: np.ndarray) -> np.ndarray:
        """pk's columns (one per moving joint of the chain) onto the actuated joints: a mimic
        joint's, times its multiplier, onto its leader's. A new array, always."""
        robot = self.robot
        out = np.zeros(jac.shape[:2] + (robot.n_joints,))  # C order, whatever pk's strides
        if self._moving[1]:
            out += jac  # every column its own joint's, in order: the loop's sums in one
            return out
        index = {name: i for i, name in enumerate(robot.actuated)}
        moving = [robot.chain[i] for i in self._moving[0]]
        for column, name in enumerate(moving):
            mimic = robot.joint(name).mimic
            if mimic is not None:
                out[:, :, index[mimic.leader]] += mimic.multiplier * jac[:, :, column]
            else:
                out[:, :, index[name]] += jac[:, :, column]
        return out
