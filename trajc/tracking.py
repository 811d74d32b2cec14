"""Tracking: IK at every sample of a timed path, seeded from the geometric continuation
(`trajc.continuation.follow`), and the joint rates and accelerations that keep the TCP on the path —
q̇ = J⁺·V + (I − J⁺J)·q̇_fd and its second-order counterpart, with the null-space motion a
redundant arm's samples make.

The Newton step, the constrained rows and the singularity measures are `trajc.ik`'s; this
module only strings them along a path.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from trajc import cubic_spline
from trajc.ik import (
    Solver,
    constrained_rows,
    constrained_twist,
    constrained_twist_rate,
    off_range,
    path_sigma_min,
)


@dataclass(frozen=True, slots=True)
class Tracked:
    """IK along a timed path, per sample (N,): joint values and velocities (N, n), pose errors
    by numpy FK, smallest singular value of the reach-scaled Jacobian (exact where it could
    be a window's least or below the singularity threshold, else a lower bound clearing
    both: `ik.path_sigma_min`) and manipulability."""

    q: np.ndarray
    qd: np.ndarray
    position_error: np.ndarray
    orientation_error: np.ndarray
    sigma_min: np.ndarray
    manipulability: np.ndarray
    off_range: np.ndarray  # share of the path's twist the arm cannot make (`off_range`)
    # TCP Jacobians (N, 6, n) and poses (N, 4, 4) at q: pk's, or carried to q from pk's over
    # a last step of ≤ second_order.CARRY_STEP (to rounding); numpy FK verifies the poses
    jacobian: np.ndarray | None = None
    pk_pose: np.ndarray | None = None


def track(
    solver: Solver,
    poses: np.ndarray,
    twists: np.ndarray,
    s: np.ndarray,
    s_dot: np.ndarray,
    followed_s: np.ndarray,
    followed_q: np.ndarray,
    constraint: str,
    length_scale: float,
    followed_slopes: np.ndarray | None = None,
    progress: tuple[np.ndarray, np.ndarray] | None = None,
    seeds: np.ndarray | None = None,
    breaks: np.ndarray | None = None,
    windows: list[tuple[int, int]] | None = None,
) -> Tracked:
    """IK at every sample of a timed path in one batch, each seeded by interpolating the
    geometric continuation (`follow`) at its coordinate s, so every sample lands on the
    followed branch. Velocities: q̇ = J⁺·V + (I − J⁺J)·q̇_fd — the exact TCP twist, and for
    redundant arms the null-space motion the samples themselves make, differenced in
    `progress` (the path measure at the samples and its rate, `sample_rates`; default s
    and ṡ). `seeds` (N, n), where given, replace the interpolated ones; `breaks`: sample
    indices where the path's derivatives may jump (`solve_samples`); `windows`: the
    stretches (first, last sample) whose least σ a caller reads (default: the whole path).
    """
    if seeds is None:
        seeds = interpolate(s, followed_s, followed_q, followed_slopes)
    q, jac, pk_pose = solve_samples(solver, poses, seeds, s, constraint, breaks)
    pose = solver.tcp(q)
    pos, rot = solver.errors(q, poses, constraint, pose)
    j = constrained_rows(jac, pose, constraint)
    qd_fd = sample_rates(q, *(progress or (s, s_dot)), breaks)
    twist = constrained_twist(twists, pose, constraint)
    rank = solver.rank(constraint)
    qd, manip = _rates(j, twist, qd_fd, rank, length_scale)
    share = off_range(j, twist, rank, length_scale)
    threshold = solver.options.singularity_threshold
    sigma = path_sigma_min(j, length_scale, rank, windows or [(0, len(s) - 1)], threshold)
    return Tracked(q, qd, pos, rot, sigma, manip, share, jac, pk_pose)


#: Every COARSE_STRIDE-th sample of a long path is solved first; the rest start from the
#: C² spline through those answers, one spline per stretch between the path's breaks.
#: Measured on the 10,001 set-points of benchmarks/panda_cartesian_10s.yaml: the
#: continuation's seeds are off by 4e-5 (median; p90 1.6e-3), three Newton steps; the
#: spline through the coarse answers by ~1e-11, one step.
COARSE_STRIDE = 8


def solve_samples(
    solver: Solver,
    poses: np.ndarray,
    seeds: np.ndarray,
    s: np.ndarray,
    constraint: str,
    breaks: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Newton from close starts at every sample of a path (poses (N, 4, 4), seeds (N, n) at
    path coordinates s (N,), non-decreasing): joint values, pk's TCP Jacobians and poses
    there, as `Solver.newton` returns them. A long stretch is solved coarse to fine (see
    COARSE_STRIDE): the predictor brings the fine samples' starts within ~1e-10 of their
    answers, so each takes the one Newton step every close start takes (the coarse ones one
    more), and that step is so small that pk's Jacobian and pose are carried to it
    (`second_order.carried`): pk evaluates a fine sample once, at its start. `breaks`:
    sample indices where the path's derivatives may jump (its pieces' ends: a blend edge
    bends the path), which no spline spans (two that meet at one share their slope there:
    `_joined_slopes`); a stretch between them too short for the predictor is solved from
    the seeds.
    The null-space part of an answer is that of its start, as with Newton alone."""
    coarse, stretches = _coarse_samples(len(s), np.array([] if breaks is None else breaks))
    q, jac, pose = solver.newton(poses[coarse], seeds[coarse], constraint, near=True)
    if not stretches:
        return q, jac, pose
    # one more step, as every fine sample takes one from its close start: a coarse answer
    # left anywhere inside the goal (up to half the tolerance) beside exact neighbours is a
    # kink the quintic pieces turn into jerk (5e-10 rad over 1 ms knots: ~30 rad/s³); a step
    # that small is carried (`second_order.carried`), so it costs no pk row
    q, jac, pose = solver.newton(poses[coarse], q, constraint, near=True, start=(jac, pose))
    out_q = np.empty_like(seeds)
    out_q[coarse] = q
    fine = ~coarse
    joins = _joined_slopes(s, out_q, coarse, stretches)
    for a, b in stretches:  # the ends, a and b, are coarse samples
        nodes = np.nonzero(coarse[a : b + 1])[0] + a
        inside = np.nonzero(fine[a : b + 1])[0] + a
        out_q[inside] = _through(s[nodes], out_q[nodes], s[inside], joins.get(a), joins.get(b))
    q_f, jac_f, pose_f = solver.newton(poses[fine], out_q[fine], constraint, near=True)
    out_q[fine] = q_f
    out_jac = np.empty((len(s), *jac.shape[1:]))
    out_pose = np.empty((len(s), 4, 4))
    out_jac[coarse], out_pose[coarse] = jac, pose
    out_jac[fine], out_pose[fine] = jac_f, pose_f
    return out_q, out_jac, out_pose


def _coarse_samples(n: int, breaks: np.ndarray) -> tuple[np.ndarray, list[tuple[int, int]]]:
    """Which of n samples are solved first (N,), and the stretches (first, last sample)
    whose other samples are predicted from them: between consecutive breaks (and the
    ends), those with at least four coarse samples; shorter ones are all coarse."""
    ends = np.unique(np.concatenate([[0, n - 1], breaks]).astype(int).clip(0, n - 1))
    coarse = np.zeros(n, dtype=bool)
    stretches = []
    for a, b in itertools.pairwise(ends):
        if b - a < 3 * COARSE_STRIDE:
            coarse[a : b + 1] = True
            continue
        coarse[a : b + 1 : COARSE_STRIDE] = True
        coarse[b] = True
        stretches.append((int(a), int(b)))
    coarse[ends] = True
    return coarse, stretches


def _through(
    xs: np.ndarray,
    ys: np.ndarray,
    x: np.ndarray,
    start_slope: np.ndarray | None = None,
    end_slope: np.ndarray | None = None,
) -> np.ndarray:
    """The C² cubic spline through samples ys (k, n) at non-decreasing xs (k,), at x, its
    ends clamped to the slopes given (not-a-knot where None); samples of a hold (no
    progress) collapse to their first."""
    keep = _progress(xs)
    if np.count_nonzero(keep) < 4:
        return interpolate(x, xs[keep], ys[keep])
    return cubic_spline.through(
        xs[keep], ys[keep], np.clip(x, xs[0], xs[-1]), start_slope, end_slope
    )


def _progress(xs: np.ndarray) -> np.ndarray:
    """The samples that advance along the path (a hold's repeats collapse to its first)."""
    return np.concatenate([[True], np.diff(xs) > 1e-12 * max(abs(xs[-1]), 1.0)])


def _joined_slopes(
    s: np.ndarray, q: np.ndarray, coarse: np.ndarray, stretches: list[tuple[int, int]]
) -> dict[int, np.ndarray]:
    """dq/ds (n,) at each sample where two stretches meet (a break between them: the path's
    second derivative may jump there, its slope does not), shared by both splines: the mean
    of their own not-a-knot slopes there. Each on its own, the two splines met at the
    break's answer with slopes of their own, and a redundant arm's samples, whose null-space
    part is their seed's, turned with a kink there: on example-robot-data's TIAGo (8 joints)
    a 497 rad/s³ jerk in the two pieces at a Cartesian blend's jerk-phase end, against
    ~30 rad/s³ beside them."""
    joins: dict[int, np.ndarray] = {}
    for (a1, b1), (a2, b2) in itertools.pairwise(stretches):
        if a2 != b1:  # all-coarse samples between them: no spline meets another
            continue
        slopes = []
        for lo, hi, end in ((a1, b1, -1), (a2, b2, 0)):
            nodes = np.nonzero(coarse[lo : hi + 1])[0] + lo
            keep = _progress(s[nodes])
            if np.count_nonzero(keep) < 4:
                break
            slopes.append(cubic_spline.knot_slopes(s[nodes][keep], q[nodes][keep])[end])
        if len(slopes) == 2:
            joins[b1] = (slopes[0] + slopes[1]) / 2
    return joins


def sample_rates(
    q: np.ndarray, s: np.ndarray, s_dot: np.ndarray, breaks: np.ndarray | None = None
) -> np.ndarray:
    """Finite-difference joint rates dq/ds·ṡ (N, n) of samples q (N, n) at path coordinates
    s (N,) advancing at ṡ (N,). With a coordinate that measures progress along the path
    (`cartesian.path_measure`), not time, the estimate vanishes where the tool stops, so
    the null-space motion a redundant arm's samples make stops with it (a time coordinate
    left the Panda's joint 1 turning at 0.0225 rad/s as its TCP came to rest, then forced
    to 0 in one period: −92 rad/s²). A hold (ds = 0) has no rate.

    Where s advances at every sample, dq/ds is the slope of the quartic through five
    neighbouring samples (`_five_point_slopes`), none across a break (sample indices where
    the path's derivatives may jump; at a break itself the mean of the two sides'). The
    three-point difference's error, h²·q‴/6, is what the rates' null-space part kept: on a
    Panda line under a 100 rad/s³ jerk limit 4e-6 rad/s against the samples' own motion,
    which the quintic pieces between the 1 ms knots met with a jerk swinging ±240 rad/s³
    within each piece, where the set-points' accelerations change at 24 rad/s³."""
    if len(q) <= 2:
        return np.zeros_like(q)
    if np.all(np.diff(s) > 0):
        return _five_point_slopes(q, s, breaks) * s_dot[:, None]
    fd = np.gradient(q, axis=0)
    ds = np.gradient(s)
    return fd / np.where(np.abs(ds) > 0, ds, 1.0)[:, None] * s_dot[:, None]


def _five_point_slopes(y: np.ndarray, x: np.ndarray, breaks: np.ndarray | None) -> np.ndarray:
    """dy/dx (N, n) at increasing x (N,) (`five_point_sides`), at a break the mean of its
    two sides' (a slope that does not jump there)."""
    before, after = five_point_sides(y, x, breaks)
    return (before + after) / 2


def five_point_sides(
    y: np.ndarray, x: np.ndarray, breaks: np.ndarray | None
) -> tuple[np.ndarray, np.ndarray]:
    """dy/dx (N, n) at increasing x (N,) just before and just after each sample: the
    derivative of the polynomial through five consecutive samples of the stretch between
    breaks (sample indices) that the side lies in, centred where it can be, else shifted
    inward at the stretch's ends; before and after differ only at the breaks. A stretch of
    fewer than five samples (two breaks a few periods apart: an lspb blend's position and
    orientation edges 2 ms apart) and both sides of its ends: the three-point centred
    difference, across the breaks (one-sided ones within it put 2,296 rad/s³ into a
    Panda line's pieces there, against 1,790)."""
    n = len(x)
    if n < 5:
        three = np.gradient(y, x, axis=0)
        return three, three.copy()
    cuts = np.unique(np.concatenate([[0, n - 1], [] if breaks is None else breaks]))
    cuts = np.unique(cuts.astype(int).clip(0, n - 1))
    i = np.arange(n)
    # the stretch (cuts[k], cuts[k + 1]) each sample's after side lies in, and at a cut the
    # one its before side does (the stretch ending there)
    ahead = np.clip(np.searchsorted(cuts, i, side="right") - 1, 0, len(cuts) - 2)
    behind = np.clip(np.searchsorted(cuts, i, side="left") - 1, 0, len(cuts) - 2)
    length = np.diff(cuts)  # samples in each stretch, less one
    short = (length[ahead] < 4) | (length[behind] < 4)
    dd = _divided_differences(y, x)
    after = _stencil_slopes(dd, x, i, _first(i, cuts, ahead, n))
    before = after.copy()
    at_cut = np.nonzero(behind != ahead)[0]
    before[at_cut] = _stencil_slopes(dd, x, at_cut, _first(at_cut, cuts, behind[at_cut], n))
    if np.any(short):
        three = np.gradient(y, x, axis=0)
        before[short] = after[short] = three[short]
    return before, after


def _first(i: np.ndarray, cuts: np.ndarray, stretch: np.ndarray, n: int) -> np.ndarray:
    """The first of five samples about each sample i within its stretch (cuts[k], cuts[k + 1]):
    centred where it can be, shifted inward at the ends (within the n samples where the
    stretch is too short: that answer is not used)."""
    a, b = cuts[stretch], cuts[stretch + 1]
    return np.clip(np.minimum(np.maximum(i - 2, a), b - 4), 0, n - 5)


def _divided_differences(y: np.ndarray, x: np.ndarray) -> list[np.ndarray]:
    """f[x_j … x_{j+k}] for k = 1 … 4, each (N − k, n)."""
    out, level = [], y
    for k in range(1, 5):
        level = (level[1:] - level[:-1]) / (x[k:] - x[:-k])[:, None]
        out.append(level)
    return out


def _stencil_slopes(
    dd: list[np.ndarray], x: np.ndarray, i: np.ndarray, first: np.ndarray
) -> np.ndarray:
    """The slope at x[i] of the quartic through the samples first … first + 4, in Newton's
    form: p′(x_i) = Σ_k f[x_j … x_{j+k}]·ω_k′(x_i), ω_k(x) = Π_{m<k}(x − x_{j+m}), j = first
    (`_divided_differences` dd)."""
    e0, e1, e2, e3 = (x[i] - x[first + m] for m in range(4))
    w2 = e0 + e1
    w3 = e0 * e1 + w2 * e2
    w4 = e0 * e1 * e2 + w3 * e3
    out = dd[0][first].copy()
    for w, level in ((w2, dd[1]), (w3, dd[2]), (w4, dd[3])):
        out += w[:, None] * level[first]
    return out


#: Time step (s) of the differences in time that give second-order IK the path's d/dt V
#: (at most a quarter of the knot spacing): truncation O(h²) and rounding ~1e-16/h, both far
#: below what the quintic pieces resolve.
ACCELERATION_STEP_S = 1e-6


def track_accelerations(
    solver: Solver,
    q: np.ndarray,
    qd: np.ndarray,
    times: np.ndarray,
    twists_at,
    constraint: str,
    length_scale: float,
    steps: np.ndarray,
    at_q: tuple[np.ndarray, np.ndarray] | None = None,
    twists: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Joint accelerations at the knots of a tracked path, just before and just after each
    ((N, n) twice), by second-order IK: differentiating J·q̇ = V along the motion gives
    J·q̈ = b with b = d/dt V − J̇·q̇, so

        q̈ = J⁺·b + (I − J⁺J)·q̈_fd

    the least-norm acceleration that keeps the TCP on its path, plus for redundant arms the
    null-space part of the finite-difference estimate q̈_fd of the rates' own change (as the
    rates take the samples' null-space motion). b is d/dt of (V_c(t) − J_c(q)·q̇) with q̇
    held, the constrained rows (trajc.ik.constrained_rows) included
    (`ik.constrained_twist_rate`): J̇·q̇ from the Jacobians at q (`Solver.jacobian_rate`),
    d/dt V by differences in time of the path's twists. `twists_at(t)` gives those (N, 6);
    `steps` (N,) marks the knots where the path's own acceleration steps (an lspb blend
    edge, a cubic via): there, and at the ends, one-sided differences give d/dt V on each
    side, and before ≠ after (J̇·q̇ depends on q and q̇ alone, the same on both sides).
    q̈_fd is zero at the ends. `at_q`: pk's TCP Jacobians and poses at q where already known
    (`Tracked`), else computed here; `twists`: the path's twists at `times` where already
    evaluated, else `twists_at(times)`."""
    n = len(times)
    h = np.full(n, ACCELERATION_STEP_S)
    if n > 1:
        quarter = 0.25 * np.diff(times)
        h[:-1] = np.minimum(h[:-1], quarter)
        h[1:] = np.minimum(h[1:], quarter)
    h = (times + h) - times  # the step the times can represent
    twists = twists_at(times) if twists is None else twists
    central = (twists_at(times + h) - twists_at(times - h)) / (2 * h[:, None])
    after, before = central.copy(), central.copy()
    everywhere = np.arange(n)
    k = np.nonzero(steps | (everywhere == 0) | (everywhere == n - 1))[0]
    if len(k):  # second order, from one side: (∓3·V(t) ± 4·V(t ± h) ∓ V(t ± 2h)) / 2h
        hk = h[k][:, None]
        at, t = twists[k], times[k]
        ahead1, ahead2 = twists_at(t + h[k]), twists_at(t + 2 * h[k])
        behind1, behind2 = twists_at(t - h[k]), twists_at(t - 2 * h[k])
        after[k] = (-3 * at + 4 * ahead1 - ahead2) / (2 * hk)
        before[k] = (3 * at - 4 * behind1 + behind2) / (2 * hk)
    before[0], after[-1] = after[0], before[-1]
    jac, pose = solver.jacobian(q) if at_q is None else at_q
    rows = constrained_rows(jac, pose, constraint)
    jac_rate = solver.jacobian_rate(q, qd, jac)
    rank = solver.rank(constraint)
    # the rates' own change, from five samples on the side of a step they lie on (three
    # straddling one took half the step into both sides' null-space part)
    if n > 2:
        null_before, null_fd = five_point_sides(qd, times, np.nonzero(steps)[0])
    else:
        null_before, null_fd = np.zeros_like(qd), np.zeros_like(qd)
    # none at the ends, as the rates there have none (a run meets its neighbours at rest on
    # its station, or carried with it by J⁺·V alone): both sides of a junction then agree
    null_fd[[0, -1]] = null_before[[0, -1]] = 0.0
    after_b = constrained_twist_rate(twists, after, jac, pose, qd, jac_rate, constraint)
    qdd_after = _rates_and_gram(rows, after_b, null_fd, rank, length_scale)[0]
    # before and after differ only where d/dt V was taken one-sided: the steps and the ends
    before_b = constrained_twist_rate(
        twists[k], before[k], jac[k], pose[k], qd[k], jac_rate[k], constraint
    )
    qdd_before = qdd_after.copy()
    qdd_before[k] = _rates_and_gram(rows[k], before_b, null_before[k], rank, length_scale)[0]
    return qdd_before, qdd_after


def joint_rates(
    solver: Solver, q: np.ndarray, twists: np.ndarray, fd: np.ndarray, constraint: str
) -> np.ndarray:
    """q̇ = J⁺·V + (I − J⁺J)·q̇_fd at configurations q (N, n) for TCP twists V (N, 6): the
    exact rate the path demands, plus for redundant arms the null-space part of the finite
    difference estimate q̇_fd (N, n)."""
    jac, pose = solver.jacobian(q)
    j = constrained_rows(jac, pose, constraint)
    twist = constrained_twist(twists, pose, constraint)
    return _rates_and_gram(j, twist, fd, solver.rank(constraint), solver.length_scale)[0]


def _rates(
    j: np.ndarray, twist: np.ndarray, fd: np.ndarray, rank: int, length_scale: float
) -> tuple[np.ndarray, np.ndarray]:
    """Joint rates J⁺·V + (I − J⁺J)·fd for constrained rows j (N, r, n) and twists (N, r)
    (`_rates_and_gram`), and the manipulability (N,), the product of the arm's `rank`
    singular values of J: from the Gram matrix's determinant where the rates were solved
    with it."""
    qd, gram = _rates_and_gram(j, twist, fd, rank, length_scale)
    if gram is None:
        return qd, np.prod(np.linalg.svd(j, compute_uv=False)[:, :rank], axis=1)
    return qd, np.sqrt(np.maximum(np.linalg.det(gram), 0.0))


def _rates_and_gram(
    j: np.ndarray, twist: np.ndarray, fd: np.ndarray, rank: int, length_scale: float
) -> tuple[np.ndarray, np.ndarray | None]:
    """Joint rates J⁺·V + (I − J⁺J)·fd, and the Gram matrix they were solved with (None for
    an arm of lower rank for these rows); no manipulability, which second-order IK and the
    continuation's rates do without (its determinant: 8 ms of 10,001 Panda rows).
    Full rank: through the Gram matrix J·Jᵀ (or JᵀJ for tall J), regular away from
    singularities (which are refused before this matters), by one solve each, not its
    inverse: for wide J, q̇ = fd + Jᵀ·(J·Jᵀ)⁻¹·(V − J·fd) (fd only where J is redundant);
    an arm of lower rank for these rows (a 5-DoF arm keeping a tool axis): the
    pseudo-inverse truncated to that rank, of the reach-scaled rows."""
    if rank < min(j.shape[1:]):
        return _truncated_rates(j, twist, fd, rank, length_scale), None
    jt = np.swapaxes(j, 1, 2)
    n = j.shape[2]
    wide = j.shape[1] <= n
    gram = j @ jt if wide else jt @ j
    if wide:
        redundant = j.shape[1] < n  # add the null-space motion the samples make
        owed = twist - np.einsum("nij,nj->ni", j, fd) if redundant else twist
        qd = np.einsum("nij,nj->ni", jt, np.linalg.solve(gram, owed[:, :, None])[:, :, 0])
        if redundant:
            qd += fd
    else:
        qd = np.linalg.solve(gram, np.einsum("nij,nj->ni", jt, twist)[:, :, None])[:, :, 0]
    return qd, gram


def _truncated_rates(j, twist, fd, rank: int, length_scale: float):
    scale = np.r_[np.full(3, 1 / length_scale), np.ones(j.shape[1] - 3)]
    u, sv, vt = np.linalg.svd(j * scale[None, :, None], full_matrices=False)
    u, sv, vt = u[:, :, :rank], sv[:, :rank], vt[:, :rank]
    # J_s⁺ = V·Σ⁻¹·Uᵀ on the kept directions; J_s q̇ = S·V is what the rows ask for
    qd = np.einsum("nki,nk->ni", vt, np.einsum("nik,ni->nk", u, twist * scale) / sv)
    qd += fd - np.einsum("nki,nk->ni", vt, np.einsum("nki,ni->nk", vt, fd))
    return qd


def interpolate(
    s: np.ndarray, xs: np.ndarray, ys: np.ndarray, slopes: np.ndarray | None = None
) -> np.ndarray:
    """Cubic Hermite interpolation of samples ys (k, n) at xs (k,) with the given slopes
    (default: finite differences): seeds orders of magnitude closer than linear ones, so
    Newton needs one step."""
    if slopes is None and len(xs) < 3:
        return np.stack([np.interp(s, xs, ys[:, j]) for j in range(ys.shape[1])], axis=1)
    if slopes is None:
        slopes = np.gradient(ys, xs, axis=0)
    i = np.clip(np.searchsorted(xs, s, side="right") - 1, 0, len(xs) - 2)
    h = (xs[i + 1] - xs[i])[:, None]
    u = ((s - xs[i])[:, None]) / h
    h00, h10 = 2 * u**3 - 3 * u**2 + 1, u**3 - 2 * u**2 + u
    h01, h11 = -2 * u**3 + 3 * u**2, u**3 - u**2
    return h00 * ys[i] + h10 * h * slopes[i] + h01 * ys[i + 1] + h11 * h * slopes[i + 1]


def smooth_seeds(
    m: np.ndarray,
    followed_m: np.ndarray,
    followed_q: np.ndarray,
    end_slopes: tuple[np.ndarray | None, np.ndarray | None] = (None, None),
) -> np.ndarray:
    """Seeds (N, n) at path measures m (N,) from the continuation's configurations at its
    measures: a C² cubic spline in the path measure (`cubic_spline`, not-a-knot). Newton from
    these keeps their null-space part, so a redundant arm's null-space motion is C² in
    time (a Hermite seed with estimated slopes made it C¹: 8,000 rad/s³ jerk spikes at the
    Panda's continuation knots) and stands still where the tool does. Samples of a hold
    (no progress) collapse to their first.

    end_slopes: dq/dm (n,) the spline must have at its first and last measure (None: free,
    not-a-knot). Where a run ends moving (a moving station), the joint rates there are the
    run's boundary rates and its neighbour's too; seeds with a free end slope put a
    null-space velocity there of their own (8 % of panda_joint1's rate at the turntable's
    hold → line junction), which the first Hermite piece then undid in 1 ms (34,000 rad/s³)."""
    keep = np.concatenate([[True], np.diff(followed_m) > 1e-12 * max(followed_m[-1], 1.0)])
    xs, ys = followed_m[keep], followed_q[keep]
    if len(xs) < 2:
        return np.repeat(ys[:1], len(m), axis=0)
    if len(xs) < 3:
        return interpolate(m, xs, ys)
    return cubic_spline.through(xs, ys, np.clip(m, xs[0], xs[-1]), *end_slopes)
