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
    is fixed first by damped Newton steps per sample from its neighbour's answer
    (`_coarse_block`: FOLLOW_BLOCK samples ahead predicted in turn, then one pk call at
    them all; a few 1e-4 off), and the samples are then refined in one batch
    (`Solver.refine`): plain Newton takes three pk calls per sample, one sequential row
    each. The samples of a block are taken up to the first the coarse step does not bring
    within FOLLOW_COARSE (or that jumps), where the next block starts, from pk's evaluation
    at the last taken; a block's first that misses is solved by plain Newton there. A path
    where a step fails, or where the refined answers jump or miss, is followed again by
    plain Newton alone."""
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
            block = [s]  # the samples ahead, in order, whose targets are at hand
            while len(block) < FOLLOW_BLOCK and len(pending) > len(block):
                if (ahead_s := pending[-1 - len(block)]) not in planned:
                    break
                block.append(ahead_s)
            targets = np.concatenate([target] + [planned[b][None] for b in block[1:]])
            q, jac, pose, near = _coarse_block(solver, targets, out_q[-1], known, constraint)
            taken = 0
            for k in range(len(block)):
                if not (near[k] and np.max(np.abs(q[k] - out_q[-1])) <= FOLLOW_JUMP):
                    break
                rough.append((len(out_q), targets[k]))
                out_s.append(block[k])
                out_q.append(q[k])
                pending.pop()
                taken += 1
            if taken:
                known = (jac[taken - 1 : taken], pose[taken - 1 : taken])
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


#: Largest pose error (m, rad) a continuation sample's coarse step (`_coarse_block`) may
#: leave for the batch refinement: far inside the basin of Newton from close starts, far
#: below the distance between IK branches.
FOLLOW_COARSE = 1e-3


#: Samples a continuation's coarse step predicts at once (`_coarse_block`): one pk call
#: evaluates them together, where one sample a call cost a ~1 ms call each (pk's fixed cost:
#: 1 and 4 rows cost about the same).
FOLLOW_BLOCK = 4


def _coarse_block(solver: Solver, targets, q0, known, constraint: str):
    """Damped Gauss–Newton steps (`IkSettings.near_damping`) towards each TCP target
    (m, 4, 4) in turn, the first from the previous sample's joint values q0 (n,) with pk's
    TCP Jacobian and pose there `known` ((1, 6, n), (1, 4, 4)), each next from the last
    one's answer with the model of the evaluation carried there (`one_row.modelled`); each
    sample two steps, the second on the model carried over the first (its second-order
    error). Then one pk call at all m answers: the joint values (m, n), pk's Jacobians and
    poses there, and whether each one's pose error (pk's) is within FOLLOW_COARSE. A 2 cm,
    5° step of the Panda leaves ~1e-4. On one row at a time, in `trajc.one_row`'s forms
    (the batch forms' numpy cost as much as pk's call)."""
    lower, upper = solver.robot.limit_array("lower"), solver.robot.limit_array("upper")
    damping = solver.options.near_damping
    jac, pose = known[0][0], known[1][0]
    q = np.array(q0, dtype=np.float64)
    out = np.empty((len(targets), len(q)))
    for k, goal in enumerate(targets):
        if k:  # the model carried from the last sample's answer to this one's start
            jac, pose = one_row.modelled(jac, pose, out[k - 1] - q)
            q = out[k - 1]
        err, rows = one_row.residual(jac, pose, goal, constraint)
        step = np.clip(q + one_row.damped_step(rows, err, damping), lower, upper)
        # the step's second-order error, from the model carried over it (`modelled`)
        err, rows = one_row.residual(*one_row.modelled(jac, pose, step - q), goal, constraint)
        out[k] = np.clip(step + one_row.damped_step(rows, err, damping), lower, upper)
    jac_q, pose_q = solver.jacobian(out)
    near = np.array(
        [
            np.max(np.abs(one_row.residual(j, p, g, constraint)[0])) <= FOLLOW_COARSE
            for j, p, g in zip(jac_q, pose_q, targets)
        ]
    )
    return out, jac_q, pose_q, near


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
