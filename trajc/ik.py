"""Batch inverse kinematics: damped least squares (Levenberg–Marquardt) Newton steps on
pytorch-kinematics' batched FK and Jacobian, multi-start, joint limits kept by projection.

Why our own Newton step rather than pk's `PseudoInverseIK`: its answers depend on the other
targets in the batch under early stopping, and it has no per-target seeds (DESIGN.md). Here
every candidate iterates on its own — the batch only vectorises the arithmetic — so a target's
answer is the same whatever else is solved with it, and the random starts are drawn from a
generator seeded per target, never from global state.

Targets are poses of the TCP (the tool link composed with the task's tool offset) in the base
frame. A target constrains the TCP fully ("full"), or its position and the direction of its
z axis, leaving the rotation about that axis free ("axis": symmetric tools, 5-DoF arms), or
only its position ("position": orientation free).

Every answer is verified independently with trajc's own numpy FK (`Robot.fk`), not pk's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from trajc.kinematics import Kinematics
from trajc.robot import Robot
from trajc.rotations import pose_error, skew, turn
from trajc.second_order import CARRY_STEP, carried, jacobian_rate
from trajc.task import IkSettings


@dataclass(frozen=True, slots=True)
class IkSolutions:
    """Per target (n,) and candidate (c,): joint values (n, c, n_joints), errors (n, c) m and
    rad measured by trajc's own FK, and whether each candidate meets the tolerances."""

    q: np.ndarray
    position_error: np.ndarray
    orientation_error: np.ndarray
    ok: np.ndarray


@dataclass(frozen=True)
class Solver:
    """IK of one robot's TCP: the chain's kinematics and the tool offset (4, 4), link frame."""

    kinematics: Kinematics
    offset: np.ndarray
    options: IkSettings

    @classmethod
    def of(cls, robot: Robot, offset: np.ndarray, options: IkSettings) -> Solver:
        return cls(Kinematics.of(robot), np.asarray(offset, dtype=np.float64), options)

    @property
    def robot(self) -> Robot:
        return self.kinematics.robot

    @property
    def length_scale(self) -> float:
        """The reach to the TCP (m) that scales the Jacobian's linear rows (as the plan's)."""
        return self.robot.reach()[1] + float(np.linalg.norm(self.offset[:3, 3]))

    def rank(self, constraint: str) -> int:
        """The rank the arm has for a constraint's rows: a property of the arm, computed
        once (`generic_rank`). A 5-DoF arm whose wrist roll turns about the tool axis has
        rank 4 for position + axis at every configuration."""
        cache = self.__dict__.setdefault("_ranks", {})
        if constraint not in cache:
            cache[constraint] = generic_rank(self, constraint)
        return cache[constraint]

    def tolerance_advice(self, pos: float, rot: float, constraint: str) -> tuple[str, str]:
        """For a way-point missed by a tiny margin (≤ ADVICE_POSITION m, ≤ ADVICE_ANGLE rad):
        which constraint fails by how much, and the `ik:` tolerances that would pass;
        ("", "") otherwise. A 5-DoF arm meets a tool axis only to the rounding of its URDF
        (1.5708 for π/2), typically 1e-6 rad."""
        o = self.options
        if pos > ADVICE_POSITION or rot > ADVICE_ANGLE:
            return "", ""
        what = "the tool axis" if constraint == "axis" else "the orientation"
        misses, keys = [], []
        if rot > o.orientation_tolerance:
            misses.append(f"{what} by {rot:.3g} rad (tolerance {o.orientation_tolerance:.3g} rad)")
            keys.append(f"orientation_tolerance: {_above(rot):.0e} rad")
        if pos > o.position_tolerance:
            misses.append(f"the position by {pos:.3g} m (tolerance {o.position_tolerance:.3g} m)")
            keys.append(f"position_tolerance: {_above(pos):.0e} m")
        rank = self.rank(constraint)
        rows = {"full": 6, "axis": 5, "position": 3}[constraint]
        why = (
            f"; the arm has rank {rank} for these {rows} constraints, so it meets most targets "
            "only approximately (a URDF's rounding, 1.5708 for π/2, is enough to miss)"
            if rank < rows
            else ""
        )
        where = "it misses " + " and ".join(misses) + why
        return where, "if that is close enough, set 'ik: {" + ", ".join(sorted(keys)) + "}'"

    def tcp(self, q: np.ndarray) -> np.ndarray:
        """TCP poses (N, 4, 4) in the base frame by trajc's numpy FK (the verifying FK)."""
        return self.robot.fk(np.atleast_2d(q)) @ self.offset

    def jacobian(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Geometric Jacobians (N, 6, n) of the TCP, rows [v; ω] in the base frame, and the
        TCP poses (N, 4, 4), from pk's batched FK and Jacobian."""
        jac, link = self.kinematics.jacobian(q)
        pose = link @ self.offset
        r = pose[:, :3, 3] - link[:, :3, 3]  # link origin → TCP, base frame
        jac[:, :3] -= skew(r) @ jac[:, 3:]  # v_tcp = v_link + ω × r
        return jac, pose

    def full_rank(self, constraint: str) -> bool:
        """Whether the arm has full rank for a constraint's rows (`rank`): a 5-DoF arm keeping
        a tool axis has not, and steps from close starts only in its strong directions."""
        rows = {"full": 6, "axis": 5, "position": 3}[constraint]
        return self.rank(constraint) >= min(rows, self.robot.n_joints)

    def jacobian_rate(self, q: np.ndarray, qd: np.ndarray, jac: np.ndarray) -> np.ndarray:
        """J̇·q̇ (N, 6), rows [v; ω] in the base frame: how the TCP twist J(q)·q̇ changes as q
        moves at q̇ (N, n) with q̇ held, given the TCP Jacobians `jac` (N, 6, n) at q (N, n).
        Where the Jacobian's columns are the chain's joints in chain order (no mimic joint
        folded onto a leader), from the columns alone (`jacobian_rate`: no pk call); else by
        central differences of J·q̇ along q ± h·q̇ (h = JACOBIAN_RATE_STEP_S, two pk calls)."""
        if self.kinematics.serial_columns:
            return jacobian_rate(jac, qd)
        h = JACOBIAN_RATE_STEP_S
        ahead, behind = self.jacobian(q + h * qd)[0], self.jacobian(q - h * qd)[0]
        return np.einsum("nij,nj->ni", ahead - behind, qd) / (2 * h)

    def errors(
        self,
        q: np.ndarray,
        targets: np.ndarray,
        constraint: str = "full",
        current: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Position (m) and orientation (rad) errors of q against TCP targets, by numpy FK
        (`current`: those FK poses if already computed); for "axis", the angle between the z
        axes; for "position", 0."""
        current = self.tcp(q) if current is None else current
        pos = np.linalg.norm(targets[:, :3, 3] - current[:, :3, 3], axis=1)
        return pos, turn(current, targets, constraint)

    def ok(self, pos: np.ndarray, rot: np.ndarray) -> np.ndarray:
        return (pos <= self.options.position_tolerance) & (
            rot <= self.options.orientation_tolerance
        )

    def solve(
        self,
        targets: np.ndarray,
        seeds: np.ndarray,
        constraint: str = "full",
        target_key: np.ndarray | None = None,
    ) -> IkSolutions:
        """Solve TCP poses `targets` (n, 4, 4) from each seed (n, s, n_joints) and from
        `restarts` random starts per target."""
        options = self.options
        n = len(targets)
        key = np.arange(n) if target_key is None else target_key
        q0 = starts(self.robot, seeds, options, key)
        c = q0.shape[1]
        many = np.repeat(targets, c, axis=0)
        q, _, _ = self.newton(many, q0.reshape(n * c, -1), constraint)
        pos, rot = self.errors(q, many, constraint)
        pos, rot = pos.reshape(n, c), rot.reshape(n, c)
        return IkSolutions(q.reshape(n, c, -1), pos, rot, self.ok(pos, rot))

    def refine(self, targets: np.ndarray, q0: np.ndarray, constraint: str = "full"):
        """Newton from starts close to the answer (n, n_joints), one candidate per target."""
        q, _, _ = self.newton(targets, np.array(q0, dtype=np.float64), constraint, near=True)
        pos, rot = self.errors(q, targets, constraint)
        return IkSolutions(q[:, None], pos[:, None], rot[:, None], self.ok(pos, rot)[:, None])

    def newton(
        self,
        targets: np.ndarray,
        q: np.ndarray,
        constraint: str = "full",
        iterations: int | None = None,
        near: bool = False,
        start: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Levenberg–Marquardt on the pose error; each row independent of the others. Steps
        that do not reduce a row's error are rejected and its damping raised. Returns the joint
        values, and the TCP Jacobians and TCP poses (pk's) there (from close starts, carried
        over a last step of at most CARRY_STEP: `carried`). `start`: the Jacobians and
        poses at q (inside the joint limits) where a previous call returned them, so they
        are not computed again."""
        options = self.options
        robot = self.robot
        lower, upper = robot.limit_array("lower"), robot.limit_array("upper")
        q = np.clip(np.array(q, dtype=np.float64), lower, upper)
        damping = np.full(len(q), options.near_damping if near else options.damping)
        jac, pose = self.jacobian(q) if start is None else (start[0].copy(), start[1].copy())
        err, rows_j = residual(jac, pose, targets, constraint)
        cost = np.einsum("ni,ni->n", err, err)
        tol = options.position_tolerance
        if constraint != "position":
            tol = min(tol, options.orientation_tolerance)
        # converge well inside the tolerance, which trajc's own FK then verifies; from close
        # starts (tracking) half of it is enough and saves an iteration on most rows
        goal = (tol * (0.5 if near else 0.1)) ** 2
        # an arm of lower rank for these rows than they have (a 5-DoF arm keeping a tool
        # axis): from close starts (tracking) it steps only in the directions it has, since
        # in the weak one it would wander (the SO-101's wrist roll drifted by 1 rad along a
        # 10 cm line) chasing an error of the URDF's rounding that no joint removes; random
        # starts use every direction (the weak one places the roll); rows stop at their
        # least squares
        rank = self.rank(constraint)
        deficient = rank < min(rows_j.shape[1:])
        project = deficient and near
        eye = np.eye(rank if project else err.shape[1])
        # a start that has not cut its error by 1% in STALL_ITERATIONS iterations while still far
        # from the goal sits in a local minimum or against a joint limit: let it go; so does one
        # that crawls, still CRAWL_ERROR off and its cost not cut tenfold in as many, and
        # after them in every CRAWL_ITERATIONS (a start in Newton's basin is within a few
        # steps of the goal, not that far)
        stuck = np.zeros(len(q), dtype=bool)
        checkpoint, crawl_checkpoint = cost.copy(), cost.copy()
        for k in range(options.iterations if iterations is None else iterations):
            if k and k % STALL_ITERATIONS == 0:
                stuck |= (cost > 0.99 * checkpoint) & (cost > goal * 1e6)
                checkpoint = cost.copy()
            if k >= STALL_ITERATIONS and (k - STALL_ITERATIONS) % CRAWL_ITERATIONS == 0:
                stuck |= (cost > 0.1 * crawl_checkpoint) & (cost > CRAWL_ERROR**2)
                crawl_checkpoint = cost.copy()
            # from close starts every row takes one step, however close its start: a seed that
            # happened to fall inside the goal would otherwise keep its seed's error (up to half
            # the tolerance) beside neighbours converged far below it, a kink that the C² joint
            # path turns into a jerk spike (3e-6 rad at one SO-101 sample: 2,167 rad/s³)
            active = ((cost > goal) | (near and k == 0)) & ~stuck
            if not np.any(active):
                break
            idx = np.nonzero(active)[0]
            j, e = rows_j[idx], err[idx]
            if project:
                j, e = _projected(j, e, rank, self.length_scale)
            step = _damped_step(j, e, damping[idx], eye)
            # close to an answer (within HOLD_ERROR), a joint at a limit that the step
            # drives further out is held there, and the step taken again without it:
            # clipped instead, the step loses that share of its correction every time, and
            # the start converges linearly (two of the Panda's random starts at
            # benchmarks/panda_cartesian_10s.yaml's start pose held joint 2 at its limit
            # and cut their error by 0.6 an iteration: 1e-2 to 1e-10 in 32 iterations, the
            # multi-start's last). Farther out the clipped steps are kept: they decide
            # where a random start goes, and so which answers the multi-start finds
            here = q[idx]
            outward = ((here <= lower) & (step < 0)) | ((here >= upper) & (step > 0))
            held = outward & (cost[idx] < HOLD_ERROR**2)[:, None]
            again = np.nonzero(held.any(axis=1))[0]
            if len(again):
                free = j[again] * ~held[again][:, None, :]
                step[again] = _damped_step(free, e[again], damping[idx[again]], eye)
            trial = np.clip(here + step, lower, upper)
            carry = np.zeros(len(idx), dtype=bool)
            if near and self.kinematics.serial_columns:
                # from close starts a step of at most CARRY_STEP costs no pk row: pk's
                # Jacobian and pose are carried to where it lands (`carried`, exact to
                # rounding). A row already inside the goal takes its one step (as above)
                # unchecked: so small a step needs no check that it lowers the error (numpy
                # FK verifies the answer). Any other carried step is judged like an evaluated
                # one, by the error at the carried pose: the fine samples of a tracked path
                # whose predicted start is 1e-10 off, and the last step of a coarse sample
                # (4e-5 → ~1e-9 in a step): on benchmarks/panda_cartesian_10s.yaml tracking's
                # fine samples 9,481 → 8,917 pk rows, its coarse ones 3,469 → 3,231
                step = trial - q[idx]
                carry = np.max(np.abs(step), axis=1) <= CARRY_STEP
                inside = carry & (cost[idx] <= goal)
                done = idx[inside]
                jac[done], pose[done] = carried(jac[done], pose[done], step[inside])
                q[done] = trial[inside]
                left = ~inside
                idx, trial, step, carry = idx[left], trial[left], step[left], carry[left]
                if not len(idx):
                    continue
            if np.any(carry):
                tj, tpose = np.empty_like(jac[idx]), np.empty_like(pose[idx])
                tj[carry], tpose[carry] = carried(jac[idx[carry]], pose[idx[carry]], step[carry])
                if not np.all(carry):
                    tj[~carry], tpose[~carry] = self.jacobian(trial[~carry])
            else:
                tj, tpose = self.jacobian(trial)
            terr, trows = residual(tj, tpose, targets[idx], constraint)
            tcost = np.einsum("ni,ni->n", terr, terr)
            before = cost[idx]
            better = tcost < before
            keep = idx[better]
            rows_j[keep] = trows[better]
            q[keep], jac[keep], pose[keep], err[keep], cost[keep] = (
                trial[better],
                tj[better],
                tpose[better],
                terr[better],
                tcost[better],
            )
            if deficient:  # at its least squares: a step that no longer lowers the cost
                stuck[keep[tcost[better] > (1 - 1e-6) * before[better]]] = True
            damping[keep] = np.maximum(damping[keep] / 10, 1e-15)
            worse = idx[~better]
            damping[worse] = np.minimum(damping[worse] * 4, 1e6)
            if deficient:
                stuck[worse[damping[worse] >= 1e6]] = True
        return q, jac, pose


def _damped_step(j: np.ndarray, e: np.ndarray, damping: np.ndarray, eye: np.ndarray):
    """The Levenberg–Marquardt step (N, n) of rows j (N, r, n) towards errors e (N, r):
    Jᵀ·(J·Jᵀ + λ·I)⁻¹·e, λ the damping (N,) times 1 + trace(J·Jᵀ)."""
    jjt = j @ np.swapaxes(j, 1, 2)
    lam = (damping * (1 + np.trace(jjt, axis1=1, axis2=2)))[:, None, None]
    y = np.linalg.solve(jjt + lam * eye, e[:, :, None])[:, :, 0]
    return np.einsum("nji,nj->ni", j, y)


def axis_basis(z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors (N, 3) perpendicular to unit vectors z (N, 3) and to each other."""
    helper = np.where(np.abs(z[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    e1 = np.cross(z, helper)
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    return e1, np.cross(z, e1)


def residual(
    jac: np.ndarray, pose: np.ndarray, target: np.ndarray, constraint: str
) -> tuple[np.ndarray, np.ndarray]:
    """The error (N, r) a constraint leaves and the matching Jacobian rows (N, r, n).
    "axis": the rotation that turns the TCP's z axis onto the target's, in a basis
    perpendicular to it, against the angular rows seen in that basis (rotation about the
    axis is free)."""
    e = pose_error(pose, target)
    rows = constrained_rows(jac, pose, constraint)
    if constraint == "full":
        return e, rows
    if constraint == "position":
        return e[:, :3], rows
    z, zt = pose[:, :3, 2], target[:, :3, 2]
    cross = np.cross(z, zt)
    sin = np.linalg.norm(cross, axis=1)
    angle = np.arctan2(sin, np.einsum("ni,ni->n", z, zt))
    rotation = cross * np.where(sin > 1e-12, angle / np.where(sin > 1e-12, sin, 1.0), 1.0)[:, None]
    basis = np.stack(axis_basis(z), axis=1)  # (N, 2, 3)
    return np.concatenate([e[:, :3], np.einsum("nki,ni->nk", basis, rotation)], axis=1), rows


#: Step (s) of the differences along q ± h·q̇ that give J̇·q̇ where the Jacobian's columns are
#: not the chain's own (`Solver.jacobian_rate`): truncation O(h²), rounding ~1e-16/h.
JACOBIAN_RATE_STEP_S = 1e-6


def constrained_rows(jac: np.ndarray, pose: np.ndarray, constraint: str) -> np.ndarray:
    """The rows (N, r, n) of TCP Jacobians that a constraint holds at poses (N, 4, 4),
    linear rows first; "axis": the angular rows seen in a basis perpendicular to the z axis."""
    if constraint == "full":
        return jac
    if constraint == "position":
        return jac[:, :3]
    basis = np.stack(axis_basis(pose[:, :3, 2]), axis=1)
    return np.concatenate([jac[:, :3], basis @ jac[:, 3:]], axis=1)


#: A way-point missed by no more than this gets the tolerances that would pass (m, rad).
ADVICE_POSITION = 1e-4
ADVICE_ANGLE = 1e-3
#: Random configurations (fixed seed) over which an arm's rank for a constraint is taken.
RANK_SAMPLES = 64
#: A singular direction counts towards an arm's rank when its reach-scaled σ is at least this
#: (or the singularity threshold, if lower) at the median configuration: a direction that is
#: this weak almost everywhere is structure, not a singularity (the SO-101's wrist roll moves
#: its TCP 7.9 mm off the roll axis: σ₅ ≈ 0.007).
RANK_FLOOR = 1e-2
#: Largest share of the path's twist (reach-scaled, relative) that may lie outside the range of
#: the arm's Jacobian before the path is refused as one the arm cannot make.
RANGE_TOLERANCE = 1e-3


def _above(x: float) -> float:
    """The power of ten above 2·x: a tolerance with room to spare."""
    return 10.0 ** math.ceil(math.log10(2 * x))


def generic_rank(solver: Solver, constraint: str) -> int:
    """The arm's rank for a constraint's rows: the number of reach-scaled singular values
    that reach RANK_FLOOR (or the singularity threshold, if lower) at the median of
    RANK_SAMPLES random configurations (seed 0), at least 1."""
    lo, hi = sample_limits(solver.robot)
    q = np.random.default_rng(0).uniform(lo, hi, (RANK_SAMPLES, len(lo)))
    jac, pose = solver.jacobian(q)
    scaled = _scaled(constrained_rows(jac, pose, constraint), solver.length_scale)
    median = np.median(np.linalg.svd(scaled, compute_uv=False), axis=0)
    floor = min(RANK_FLOOR, solver.options.singularity_threshold)
    return max(1, int(np.count_nonzero(median >= floor)))


def _scaled(rows: np.ndarray, length_scale: float) -> np.ndarray:
    return np.concatenate([rows[:, :3] / length_scale, rows[:, 3:]], axis=1)


def _projected(j: np.ndarray, e: np.ndarray, rank: int, length_scale: float):
    """Rows j (N, r, n) and errors e (N, r), reach-scaled, seen in the `rank` strongest
    directions of j: (N, rank, n) and (N, rank)."""
    scale = np.r_[np.full(3, 1 / length_scale), np.ones(j.shape[1] - 3)]
    js = j * scale[None, :, None]
    u = np.linalg.svd(js, full_matrices=False)[0][:, :, :rank]
    ut = np.swapaxes(u, 1, 2)
    return ut @ js, np.einsum("nki,ni->nk", ut, e * scale)


def off_range(rows: np.ndarray, twist: np.ndarray, rank: int, length_scale: float) -> np.ndarray:
    """Share (N,) of each constrained twist (N, r) outside the range of the arm's rank-`rank`
    Jacobian rows (N, r, n), both reach-scaled: 0 where the arm can make the motion, up to 1
    where it cannot make any of it; 0 for a twist of zero."""
    if rank >= rows.shape[1]:
        return np.zeros(len(rows))
    scale = np.r_[np.full(3, 1 / length_scale), np.ones(rows.shape[1] - 3)]
    u = np.linalg.svd(_scaled(rows, length_scale), full_matrices=False)[0][:, :, :rank]
    v = twist * scale
    inside = np.einsum("nik,nk->ni", u, np.einsum("nik,ni->nk", u, v))
    norm = np.linalg.norm(v, axis=1)
    return np.where(norm > 1e-12, np.linalg.norm(v - inside, axis=1) / np.maximum(norm, 1e-300), 0)


def off_range_cause(constraint: str, share: float) -> str:
    """Why a path the Jacobian's range does not hold is refused, for the user."""
    cannot = {
        "axis": "this arm cannot keep the tool axis along this line",
        "full": "this arm cannot hold the tool's orientation along this line",
        "position": "this arm cannot move the tool along this line",
    }[constraint]
    return (
        f"{cannot}: {100 * share:.3g}% of the motion it demands lies outside what the "
        "joints can produce there"
    )


STALL_ITERATIONS = 25
#: Pose error (m and rad together, the norm of Newton's residual) above which a start that has
#: not cut its cost tenfold in STALL_ITERATIONS iterations is let go as crawling. Of the
#: Panda's 25 random starts at benchmarks/panda_cartesian_10s.yaml's start pose, 11 crept
#: along joint limits at errors of 0.1-1 to the last of 200 iterations (the multi-start
#: 0.84-1.38 s → 0.41-0.45 s there, loaded machine). A crawler sometimes escapes and
#: converges after 75-100 iterations (1 or 2 of 26 starts at some of the bundled examples'
#: way-points): those are lost, but none was the answer chosen, and every example's
#: configurations are bitwise those without the rule (the report's count of starts that met
#: the tolerances drops by them).
CRAWL_ERROR = 1e-2
#: After the first STALL_ITERATIONS, a start still CRAWL_ERROR off is let go unless it cuts
#: its cost tenfold in every CRAWL_ITERATIONS: on the benchmark's start pose 8 of the 25
#: random starts crept 0.2-0.6 off from iteration 25 to the check at 50, which kept the
#: multi-start's loop (one pk call an iteration) going; now they are let go at 35 (58 → 36
#: iterations, with HOLD_ERROR), the same 14 starts meet the tolerances, every example's
#: configurations and output bytes are the same.
CRAWL_ITERATIONS = 10
#: Pose error (the norm of Newton's residual) below which a joint at a limit that the step
#: drives further out is held there and the step taken without it (`Solver.newton`).
HOLD_ERROR = 1e-2


def sigma_min(rows: np.ndarray, length_scale: float, rank: int | None = None) -> np.ndarray:
    """The `rank`-th singular value (N,) (default: the smallest) of constrained TCP Jacobian
    rows (N, r, n) (linear rows first) with the linear rows divided by a characteristic
    length (the reach): dimensionless, 0 at a singularity, comparable across arms and between
    translation and rotation. With the arm's rank for the constraint (`Solver.rank`), a
    direction the arm never has (a 5-DoF arm's sixth) is not taken for a singularity."""
    scaled = _scaled(rows, length_scale)
    st = np.swapaxes(scaled, 1, 2)
    gram = scaled @ st if scaled.shape[1] <= scaled.shape[2] else st @ scaled
    index = 0 if rank is None else max(0, gram.shape[1] - rank)
    return np.sqrt(np.maximum(np.linalg.eigvalsh(gram)[:, index], 0.0))


#: Along a path, σ (`sigma_min`) is computed at every SIGMA_STRIDE-th sample (and the last);
#: it bounds its neighbours' from below (`path_sigma_min`), and only samples whose bound does
#: not clear their window's least nor the singularity threshold are computed too.
SIGMA_STRIDE = 8


def path_sigma_min(
    rows: np.ndarray,
    length_scale: float,
    rank: int,
    windows: list[tuple[int, int]],
    threshold: float,
) -> np.ndarray:
    """σ (`sigma_min` of the arm's `rank`) (N,) at the samples of a path (constrained rows
    (N, r, n)), exact wherever a caller can see it: at every sample that could be the least
    of a window (first, last sample, inclusive: each a segment whose least the report names)
    or of the whole path, or lie below `threshold`. Every other sample holds a lower bound
    of its σ that clears those, so the least of any window and of the path, where it lies,
    and every comparison with the threshold are those of σ computed everywhere (bitwise: the
    same eigenvalues of the same rows). Weyl: σ_k(A) ≥ σ_k(B) − ‖A − B‖₂ ≥ σ_k(B) −
    ‖A − B‖_F, from the computed samples either side (SIGMA_STRIDE), less a margin for the
    eigenvalues' rounding (SIGMA_MARGIN). Set-points 1 ms apart differ by ~5e-4 in the
    Frobenius norm but ~2.5e-5 in σ, so a flat stretch needs most of its rows: on the
    10,001 samples of benchmarks/panda_cartesian_10s.yaml 3,151 take eigenvalues (1,251 of
    them every 8th), 43.8 → 27.2 ms."""
    n = len(rows)
    scaled = _scaled(rows, length_scale).reshape(n, -1)
    computed = np.zeros(n, dtype=bool)
    computed[::SIGMA_STRIDE] = True
    computed[-1:] = True
    out = np.zeros(n)
    out[computed] = sigma_min(rows[computed], length_scale, rank)
    anchors = np.nonzero(computed)[0]
    after = np.minimum(np.searchsorted(anchors, np.arange(n)), len(anchors) - 1)
    bound = np.full(n, -np.inf)
    for side in (anchors[after], anchors[np.maximum(after - 1, 0)]):
        near = out[side] - np.linalg.norm(scaled - scaled[side], axis=1)
        np.maximum(bound, near, out=bound)
    bound -= SIGMA_MARGIN * np.linalg.norm(scaled, axis=1).max(initial=0.0)
    needed = ~computed & (bound < threshold)
    for first, last in [*windows, (0, n - 1)]:
        inside = slice(first, last + 1)
        known = computed[inside]
        least = out[inside][known].min() if np.any(known) else np.inf
        needed[inside] |= ~known & (bound[inside] <= least)
    if np.any(needed):
        out[needed] = sigma_min(rows[needed], length_scale, rank)
    rest = ~(computed | needed)
    out[rest] = np.maximum(bound[rest], 0.0)
    return out


#: The margin (× the largest Frobenius norm of the reach-scaled rows) by which
#: `path_sigma_min`'s bounds are lowered for the rounding of the σ they compare: σ is the
#: square root of an eigenvalue good to ~100·ε·‖G‖, so off by up to ~1.5e-7·‖J‖.
SIGMA_MARGIN = 1e-6


def constrained_twist(twists: np.ndarray, pose: np.ndarray, constraint: str) -> np.ndarray:
    """The rows of TCP twists (N, 6) that a constraint holds (as `residual` orders them)."""
    if constraint == "full":
        return twists
    if constraint == "position":
        return twists[:, :3]
    e1, e2 = axis_basis(pose[:, :3, 2])
    w = twists[:, 3:]
    return np.column_stack(
        [twists[:, :3], np.einsum("ni,ni->n", e1, w), np.einsum("ni,ni->n", e2, w)]
    )


def constrained_twist_rate(
    twists: np.ndarray,
    twist_rates: np.ndarray,
    jac: np.ndarray,
    pose: np.ndarray,
    qd: np.ndarray,
    jac_rate: np.ndarray,
    constraint: str,
) -> np.ndarray:
    """How fast the constrained twist the joints still owe, V_c − J_c·q̇, changes along the
    motion with q̇ held: the right side b (N, r) of second-order IK J_c·q̈ = b. Inputs: the
    path's TCP twists V and their time derivatives (N, 6), the TCP Jacobians (N, 6, n) and
    poses (N, 4, 4) at q, the rates q̇ (N, n) and J̇·q̇ (N, 6) (`Solver.jacobian_rate`).
    "full": V̇ − J̇·q̇; "position": its linear rows; "axis" sees the angular rows in the basis
    E perpendicular to the TCP's z axis (`constrained_rows`), which turns with the TCP
    (ż = ω × z, ω = J_ω·q̇): b_ω = Ė·(ω_path − ω) + E·(ω̇_path − (J̇·q̇)_ω)."""
    b = twist_rates - jac_rate
    if constraint == "full":
        return b
    if constraint == "position":
        return b[:, :3]
    omega = np.einsum("nij,nj->ni", jac[:, 3:], qd)
    z = pose[:, :3, 2]
    e1, e2 = axis_basis(z)
    e1_dot, e2_dot = axis_basis_rate(z, np.cross(omega, z), e1)
    owed = twists[:, 3:] - omega
    return np.column_stack(
        [
            b[:, :3],
            np.einsum("ni,ni->n", e1_dot, owed) + np.einsum("ni,ni->n", e1, b[:, 3:]),
            np.einsum("ni,ni->n", e2_dot, owed) + np.einsum("ni,ni->n", e2, b[:, 3:]),
        ]
    )


def axis_basis_rate(
    z: np.ndarray, z_dot: np.ndarray, e1: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Time derivatives (N, 3) of `axis_basis(z)` = (e1, e2) as unit vectors z (N, 3) move at
    z_dot (N, 3) (its helper vector is piecewise constant): e1 = a/|a| with a = z × helper,
    ė1 = (I − e1·e1ᵀ)·ȧ/|a|; e2 = z × e1, ė2 = ż × e1 + z × ė1."""
    helper = np.where(np.abs(z[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    a = np.cross(z, helper)
    a_dot = np.cross(z_dot, helper)
    e1_dot = a_dot - e1 * np.einsum("ni,ni->n", e1, a_dot)[:, None]
    e1_dot /= np.linalg.norm(a, axis=1, keepdims=True)
    return e1_dot, np.cross(z_dot, e1) + np.cross(z, e1_dot)


def sample_limits(robot: Robot) -> tuple[np.ndarray, np.ndarray]:
    """Bounds to draw random starts from: the joint limits, ±π for continuous joints."""
    lower, upper = robot.limit_array("lower"), robot.limit_array("upper")
    return np.where(np.isfinite(lower), lower, -np.pi), np.where(np.isfinite(upper), upper, np.pi)


def starts(
    robot: Robot, seeds: np.ndarray, options: IkSettings, target_key: np.ndarray
) -> np.ndarray:
    """Candidates (n, s + restarts, n_joints): the given seeds (n, s, n_joints) then random
    starts from a generator seeded by (options.seed, target_key[i]) — never by batch position."""
    lo, hi = sample_limits(robot)
    draws = [
        np.random.default_rng([options.seed, int(k)]).uniform(lo, hi, (options.restarts, len(lo)))
        for k in target_key
    ]
    return np.concatenate([seeds, np.stack(draws)], axis=1)
