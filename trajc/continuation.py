"""IK continuation along a path (`follow`): each geometric sample's IK starts from its
neighbour's solution, so the configuration stays on one branch; the step of a Cartesian run
that `trajc.follow` takes before tracking (`trajc.tracking`) solves every set-point.

The Newton step, the constrained rows, the second-order model of pk's evaluation and the
singularity measures are `trajc.ik`'s; this module only strings them along a path.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from trajc import one_row
from trajc.ik import (
    RANGE_TOLERANCE,
    Solver,
    constrained_rows,
    constrained_twist,
    off_range,
    off_range_cause,
    sigma_min,
)
from trajc.rotations import pose_error

#: Largest joint change (rad or m) between neighbouring geometric samples of a followed path
#: before the step is halved: larger means the solver jumped to another IK branch.
FOLLOW_JUMP = 0.2
FOLLOW_MIN_STEP = 1e-5  # fraction of the path


@dataclass(frozen=True, slots=True)
class FollowFailure:
    """Following a path failed at fraction s: the best errors reached there and why."""

    s: float
    position_error: float
    orientation_error: float
    jump: float
    sigma_min: float  # reach-scaled, of the arm's rank, at the last configuration reached
    cause: str = ""  # set where the path leaves what the arm can do (`off_range_cause`)

    @property
    def branch_jump(self) -> bool:
        """The step failed because the joints would jump (another IK branch)."""
        return self.jump > FOLLOW_JUMP


@dataclass(frozen=True, slots=True)
class FollowResult:
    """A continuation: the fractions s (k,) reached and the joint values there (k, n), and
    `failure` where it stopped short of the path's end (None: it followed all of it)."""

    s: np.ndarray
    q: np.ndarray
    failure: FollowFailure | None = None


def follow(
    solver: Solver,
    poses,
    q_start: np.ndarray,
    fractions: np.ndarray,
    constraint: str,
    length_scale: float,
    coarse: bool | None = None,
) -> FollowResult:
    """Continuation along a path: each geometric sample's IK starts from its neighbour's
    solution, so the configuration stays on one branch. `poses(s)` gives TCP targets. A step
    that fails or jumps more than FOLLOW_JUMP is halved; where a step that small still fails,
    the result says why.

    Where the arm has full rank for the constraint (`coarse`: force on or off), the branch
    is fixed first by one Newton step per sample from its neighbour's pk evaluation
    (`_coarse_step`: one pk call per sample, a few 1e-4 off), and the samples are then
    refined in one batch (`Solver.refine`): plain Newton takes three pk calls per sample,
    one sequential row each. A sample the coarse step does not bring within FOLLOW_COARSE
    is solved by plain Newton there; a path where a step fails, or where the refined answers
    jump or miss, is followed again by plain Newton alone."""
    if coarse is None:
        coarse = solver.full_rank(constraint)
    out_s, out_q = [float(fractions[0])], [np.asarray(q_start, dtype=np.float64)]
    pending = list(fractions[1:][::-1])
    # the targets of the samples asked for, in one batch (a halved step asks for its own)
    ahead = np.asarray(fractions[1:], dtype=np.float64)
    planned = dict(zip(ahead.tolist(), poses(ahead), strict=True)) if len(ahead) else {}
    known = None  # pk's Jacobian and pose at out_q[-1], once a Newton call has returned them
    rough: list[tuple[int, np.ndarray]] = []  # samples the coarse step gave: index, target
    while pending:
        s = pending[-1]
        target = planned[s][None] if s in planned else poses(np.array([s]))
        if coarse:
            if known is None:
                known = solver.jacobian(out_q[-1][None])
            q, jac, pose, near = _coarse_step(solver, target, out_q[-1], known, constraint)
            if near and np.max(np.abs(q[0] - out_q[-1])) <= FOLLOW_JUMP:
                rough.append((len(out_q), target[0]))
                out_s.append(s)
                out_q.append(q[0])
                known = (jac, pose)
                pending.pop()
                continue
        q, jac, pose = solver.newton(
            target, out_q[-1][None], constraint, iterations=60, near=True, start=known
        )
        pos, rot = solver.errors(q, target, constraint)
        jump = float(np.max(np.abs(q[0] - out_q[-1])))
        good = bool(solver.ok(pos, rot)[0]) and jump <= FOLLOW_JUMP
        if good:
            out_s.append(s)
            out_q.append(q[0])
            known = (jac, pose)
            pending.pop()
            continue
        if rough:  # the failure's figures as plain Newton finds them
            return follow(solver, poses, q_start, fractions, constraint, length_scale, False)
        if s - out_s[-1] <= FOLLOW_MIN_STEP:
            failure = _follow_failure(
                solver,
                poses,
                out_s[-1],
                out_q[-1],
                s,
                constraint,
                length_scale,
                (float(pos[0]), float(rot[0]), jump),
            )
            return FollowResult(np.array(out_s), np.array(out_q), failure)
        pending.append((s + out_s[-1]) / 2)
    q = np.array(out_q)
    if rough:
        rows = [k for k, _ in rough]
        targets = np.array([t for _, t in rough])
        refined, jac, pose = solver.newton(targets, q[rows], constraint, near=True)
        # one more step, as plain Newton's last from a few 1e-5 lands far inside the goal: a
        # step that small is carried (`carried`), no pk call
        refined = solver.newton(targets, refined, constraint, near=True, start=(jac, pose))[0]
        q[rows] = refined
        jumps = np.max(np.abs(np.diff(q, axis=0)), axis=1, initial=0.0)
        ok = solver.ok(*solver.errors(refined, targets, constraint))
        if not (np.all(ok) and np.all(jumps <= FOLLOW_JUMP)):
            return follow(solver, poses, q_start, fractions, constraint, length_scale, False)
    return FollowResult(np.array(out_s), q)


#: Largest pose error (m, rad) a continuation sample's coarse step (`_coarse_step`) may
#: leave for the batch refinement: far inside the basin of Newton from close starts, far
#: below the distance between IK branches.
FOLLOW_COARSE = 1e-3


def _coarse_step(solver: Solver, target, q0, known, constraint: str):
    """One damped Gauss–Newton step (`IkSettings.near_damping`) from the previous sample's
    joint values q0 (n,), with pk's TCP Jacobian and pose there `known` ((1, 6, n),
    (1, 4, 4)), towards the TCP target (1, 4, 4), plus the step's second-order error from
    the model of that evaluation: the joint values (1, n), pk's Jacobian and pose there, and
    whether its pose error (pk's) is within FOLLOW_COARSE. A 2 cm, 5° step of the Panda
    leaves ~1e-4. On one row, in `trajc.one_row`'s forms (the batch forms' numpy cost as
    much as pk's call)."""
    lower, upper = solver.robot.limit_array("lower"), solver.robot.limit_array("upper")
    damping, goal = solver.options.near_damping, target[0]
    jac, pose = known[0][0], known[1][0]
    err, rows = one_row.residual(jac, pose, goal, constraint)
    q = np.clip(q0 + one_row.damped_step(rows, err, damping), lower, upper)
    # the step's second-order error, from the model of pk's evaluation at q0 (`modelled`)
    err, rows = one_row.residual(*one_row.modelled(jac, pose, q - q0), goal, constraint)
    q = np.clip(q + one_row.damped_step(rows, err, damping), lower, upper)
    jac_q, pose_q = solver.jacobian(q[None])
    miss = one_row.residual(jac_q[0], pose_q[0], goal, constraint)[0]
    near = bool(np.max(np.abs(miss)) <= FOLLOW_COARSE)
    return q[None], jac_q, pose_q, near


def _follow_failure(solver, poses, s_last, q_last, s, constraint, length_scale, found):
    """Why following stopped at fraction s: σ of the arm's rank at the last configuration
    reached, and whether the step it could not take leaves the range of the Jacobian."""
    jac, pose = solver.jacobian(q_last[None])
    rows = constrained_rows(jac, pose, constraint)
    rank = solver.rank(constraint)
    sigma = sigma_min(rows, length_scale, rank)[0]
    # the step the path demands, from the path itself (the TCP is off it by the IK error)
    here, ahead = poses(np.array([s_last])), poses(np.array([s]))
    step = constrained_twist(pose_error(here, ahead), pose, constraint)
    share = float(off_range(rows, step, rank, length_scale)[0])
    cause = off_range_cause(constraint, share) if share > RANGE_TOLERANCE else ""
    position_error, orientation_error, jump = found
    return FollowFailure(s, position_error, orientation_error, jump, float(sigma), cause)
