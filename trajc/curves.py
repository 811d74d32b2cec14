"""Cartesian runs as functions of time, pure numpy: the curves that move the tool along
`trajc.cartesian`'s paths and through its way-points.

- `LineSegment`: one segment, a `CartesianPath` and its timing law s(t).
- `BlendedLines`: an lspb run through via points, straight lines joined by blend windows.
- `ViaCurve`: a cubic, spline or quintic run passing every via at its time.
- `OnStation`: any of them written in a (moving) station frame, seen from the base.

`CartesianRunSpec` says what defines a run and builds its curve for given way-point times.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from trajc import station as stations
from trajc.cartesian import CartesianPath, timing
from trajc.modes import Constraint, Orientation
from trajc.piecewise import Piecewise
from trajc.rotations import exp, log, matrix_rpy, rpy_matrices, rpy_rate_matrix
from trajc.schemes import RunInput, Scheme, jerk_blends, lower, rules, spline
from trajc.schemes.cubic import coefficients as cubic_coefficients
from trajc.schemes.lspb import LspbInfeasible
from trajc.schemes.quintic import coefficients as quintic_coefficients


class BlendInfeasible(ValueError):
    """Blend windows of an lspb run do not fit: `segment` (0-based in the run) is too short
    for the blend acceleration."""

    def __init__(self, segment: int, message: str, hint: str = "") -> None:
        super().__init__(message)
        self.segment = segment
        self.hint = hint or "raise 'blend: {acceleration: ...}' or lengthen the segment"


def _law_infeasible(
    path: CartesianPath, exc: LspbInfeasible, scale: float, duration: float
) -> BlendInfeasible:
    """An lspb law that does not fit its duration, in the tool's units: the least blend
    acceleration, or where the law's jerk bound leaves too little time, the least duration."""
    unit = (path.length, "m/s^2") if path.length > 1e-12 else (path.angle, "rad/s^2")
    least = exc.acceleration * unit[0] * scale**2
    if math.isfinite(least):
        return BlendInfeasible(
            0, f"needs a blend acceleration ≥ {least:.6g} {unit[1]} for this duration"
        )
    longer = duration * (exc.stretch or math.inf)
    return BlendInfeasible(
        0,
        "leaves its jerk-limited blends too little time (the joints' jerk limits bound the "
        f"blends' jerk): it needs ≥ {longer:.6g} s",
        "lengthen the segment",
    )


@dataclass(frozen=True)
class LineSegment:
    """One Cartesian segment as a function of time: a path and its timing law s(t)."""

    path: CartesianPath
    law: Piecewise

    @property
    def t0(self) -> float:
        return self.law.start

    @property
    def t1(self) -> float:
        return self.law.end

    @property
    def breaks(self) -> np.ndarray:
        return self.law.breaks

    @property
    def free_orientation(self) -> bool:
        return self.path.free_orientation

    def fractions(self, t: np.ndarray) -> np.ndarray:
        s = np.clip(self.law.sample(t)[:, 0], 0.0, 1.0)
        s[np.asarray(t) >= self.t1] = 1.0
        return s

    def poses(self, t: np.ndarray) -> np.ndarray:
        return self.path.poses(self.fractions(t))

    def twist(self, t: np.ndarray) -> np.ndarray:
        return self.path.twist(self.fractions(t), self.law.sample(t, 1)[:, 0])

    def via_passing(self) -> list[tuple[float, float]]:
        return []

    def acceleration_steps(self) -> np.ndarray:
        """The inner breaks where the path's acceleration steps: its law's (the edges of
        parabolic lspb blends; none of jerk-limited ones or of a C² law)."""
        inner = self.law.breaks[1:-1]
        left, right = self.law.at_ends(2)[:-1, 0], self.law.sample(inner, 2)[:, 0]
        return inner[np.abs(right - left) > 1e-9 * (1 + np.maximum(np.abs(left), np.abs(right)))]


class _OverTimes:
    """A run over way-point times `times` (m+1,): it spans [t0, t1]."""

    times: np.ndarray

    @property
    def t0(self) -> float:
        return float(self.times[0])

    @property
    def t1(self) -> float:
        return float(self.times[-1])


def _via_tau(dv: float, acceleration: float, ratio: float) -> float:
    """Half-width of a via window that changes the velocity by dv (norm) at `acceleration`
    with jerk ≤ ratio·acceleration (parabolic, dv/(2a), without a ratio)."""
    if math.isinf(ratio):
        return dv / (2 * acceleration)
    return jerk_blends.ramp(dv, acceleration, acceleration * ratio).duration / 2


def _radius_jerk_time(width: float, ratio: float) -> float:
    """The jerk phase of a window a radius narrows to `width` s: 1/ratio, at most width/2."""
    return 0.0 if math.isinf(ratio) else min(width / 2, 1.0 / ratio)


def _jerk_limited_end_tau(delta: float, duration: float, acc: float, ratio: float, share: float):
    """Half-width of a run's end window (from rest) before a line covering `delta` in the
    segment's `duration` (share 1: a run through vias, 2: a single line with a window at
    each end); NaN where no jerk-limited window fits."""
    v = jerk_blends.end_velocity(delta, duration, acc, acc * ratio, share / 2)
    return jerk_blends.ramp(v, acc, acc * ratio).duration / 2


def _no_end_window(
    delta: float, duration: float, acc: float, ratio: float, share: float, unit: str
) -> str:
    """Why a run's jerk-limited end window does not fit: the least blend acceleration that
    fits (`unit`: m/s² or rad/s², as `acc`; the jerk bound grows with it), else the least
    duration (bisections; both only widen the room the window has)."""

    def tau(t: float, a: float) -> float:
        return _jerk_limited_end_tau(delta, t, a, ratio, share)

    least = _least(lambda a: not math.isnan(tau(duration, a)), acc, 1e9 * acc)
    if math.isfinite(least):
        return f"needs a blend acceleration ≥ {least:.6g} {unit} for this duration"
    longer = _least(lambda t: not math.isnan(tau(t, acc)), duration, 1e9 * duration)
    return (
        "leaves no room for its jerk-limited end blend (the joints' jerk limits bound its "
        f"jerk): it needs a duration ≥ {longer:.6g} s"
    )


def _least(fits, start: float, ceiling: float) -> float:
    """The least x ≥ start with fits(x), fits monotone (doubling, then 60 bisections); inf
    beyond `ceiling`."""
    lo = hi = start
    while not fits(hi):
        lo, hi = hi, 2 * hi
        if hi > ceiling:
            return math.inf
    for _ in range(60):
        mid = (lo + hi) / 2
        lo, hi = (lo, mid) if fits(mid) else (mid, hi)
    return hi


@dataclass(frozen=True)
class BlendedLines(_OverTimes):
    """An lspb run of Cartesian segments through via points: straight lines with slerp
    orientation at constant linear and angular velocity, joined by blend windows.

    In the window of half-width τ about a via (P, R) at time c, with u = t − c,
    f = (u + τ)²/(4τ) and g = u − f:

        p(t) = P + g·v_in + f·v_out,      R(t) = exp(f·ω_out)·exp(g·ω_in)·R

    so velocity and angular velocity change continuously from the incoming to the outgoing
    line (ω = ḟ·ω_out + ġ·exp(f·ω_out)·ω_in, ḟ + ġ = 1), with linear acceleration
    (v_out − v_in)/2τ and bounded angular acceleration; the via itself is approached, not
    passed (`via_passing`). The run starts and ends at rest with windows of the same form
    (v_in = 0, v_out = 0) centred τ after the start and before the end, as in single-segment
    LSPB. τ at each via is the larger of |Δv|/(2·a) and |Δω|/(2·α).

    The window passes the via at u = 0, |Δv|·τ/4 from it (f = τ/4, g = −τ/4), the nearest
    it comes on a symmetric blend and never nearer than the true closest approach on any.
    A blend radius R at a via (`radii`, inf: none) bounds that distance: τ is then at most
    4R/|Δv|, and the blend's linear acceleration |Δv|/(2τ) rises above `acceleration` (its
    angular one with it), up to `acceleration_limit` (m/s², inf: unbounded).

    With a finite `jerk_ratio` (1/s, trajc.limits.jerk_ratio) the windows are jerk-limited:
    f is the position of a unit velocity ramp over the window whose acceleration is
    trapezoidal (`jerk_blends.unit_ramp`, jerk phases T_j), point-symmetric, so f(τ) = τ as
    before and every line stays where it was; the tool's jerk is at most jerk_ratio times
    its acceleration, and each window as wide as that needs (`jerk_blends.ramp`). Such a
    window passes nearer its via than |Δv|·τ/4 (f(0) ≤ τ/4), so a radius still bounds it."""

    points: np.ndarray  # (m+1, 3) m
    rotations: np.ndarray  # (m+1, 3, 3)
    times: np.ndarray  # (m+1,) s
    acceleration: float  # m/s², the tool's blend acceleration
    angular_acceleration: float = math.inf  # rad/s² (inf: the linear one sets τ alone)
    free_orientation: bool = False
    radii: np.ndarray | None = None  # (m+1,) m, the blend radius at each via, inf: none
    acceleration_limit: float = math.inf  # m/s², the most a radius may raise a blend to
    jerk_ratio: float = math.inf  # 1/s, the tool's jerk per unit of its blend acceleration
    # derived in __post_init__: via times with the end windows, blend half-widths τ (s),
    # linear blend accelerations (m/s²), line velocities (m+2, 3) with rest at both ends,
    # m/s and rad/s, jerk phases of the windows (s, 0: parabolic)
    _via_t: np.ndarray = field(init=False, repr=False, compare=False)
    _taus: np.ndarray = field(init=False, repr=False, compare=False)
    _jerk_times: np.ndarray = field(init=False, repr=False, compare=False)
    _accelerations: np.ndarray = field(init=False, repr=False, compare=False)
    _v: np.ndarray = field(init=False, repr=False, compare=False)
    _w: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        p, r, t = self.points, self.rotations, np.asarray(self.times, dtype=np.float64)
        m = len(t) - 1
        a, alpha = self.acceleration, self.angular_acceleration
        dp = np.diff(p, axis=0)
        dr = np.zeros((m, 3)) if self.free_orientation else log(r[1:] @ np.swapaxes(r[:-1], 1, 2))
        durations = np.diff(t)

        def end_tau(k: int, share: float) -> float:
            """τ of an end window from τ·(T − share·τ) = |Δ|/(2a), the larger over p and R."""
            best = 0.0
            for delta, acc, unit in (
                (np.linalg.norm(dp[k]), a, "m/s^2"),
                (np.linalg.norm(dr[k]), alpha, "rad/s^2"),
            ):
                if delta == 0 or math.isinf(acc):
                    continue
                if math.isfinite(self.jerk_ratio):
                    tau = _jerk_limited_end_tau(
                        float(delta), durations[k], acc, self.jerk_ratio, share
                    )
                    if math.isnan(tau):
                        raise BlendInfeasible(
                            k,
                            _no_end_window(
                                float(delta), durations[k], acc, self.jerk_ratio, share, unit
                            ),
                        )
                    best = max(best, tau)
                    continue
                disc = durations[k] ** 2 - 4 * share * delta / (2 * acc)
                if disc < 0:
                    least = 4 * share * delta / (2 * durations[k] ** 2)
                    raise BlendInfeasible(
                        k, f"needs a blend acceleration ≥ {least:.6g} {unit} for this duration"
                    )
                best = max(best, (durations[k] - math.sqrt(disc)) / (2 * share))
            return best

        if m == 1:
            tau_s = tau_e = end_tau(0, 2.0)
        else:
            tau_s, tau_e = end_tau(0, 1.0), end_tau(m - 1, 1.0)
        via_t = t.copy()
        via_t[0], via_t[-1] = t[0] + tau_s, t[-1] - tau_e
        line_t = np.diff(via_t)
        v, w = dp / line_t[:, None], dr / line_t[:, None]
        radii = np.full(m + 1, math.inf) if self.radii is None else np.asarray(self.radii)
        taus: list[float] = [tau_s]
        accelerations = [a]
        bounded = np.zeros(m + 1, dtype=bool)  # the windows a radius narrows
        for k in range(1, m):
            dv = float(np.linalg.norm(v[k] - v[k - 1]))
            tau = _via_tau(dv, a, self.jerk_ratio)
            if not math.isinf(alpha):
                dw = float(np.linalg.norm(w[k] - w[k - 1]))
                tau = max(tau, _via_tau(dw, alpha, self.jerk_ratio))
            elif np.linalg.norm(w[k] - w[k - 1]) > 1e-12 and tau == 0:
                raise BlendInfeasible(
                    k, "the angular velocity changes at a via the line does not turn at"
                )
            if dv > 0 and dv * tau / 4 > radii[k]:  # passing |Δv|·τ/4 within the radius
                tau = 4 * radii[k] / dv
                bounded[k] = True
                raised = dv / (2 * tau - _radius_jerk_time(2 * tau, self.jerk_ratio))
                if raised > self.acceleration_limit:
                    raise BlendInfeasible(
                        k - 1,
                        f"blends within {radii[k]:.6g} m only at a tool acceleration of "
                        f"{raised:.6g} m/s^2 > max_acceleration "
                        f"{self.acceleration_limit:.6g} m/s^2",
                        "raise 'blend: {radius: ...}' or 'max_acceleration', slow the "
                        "segments about this via, or stop here ('stop: on')",
                    )
            taus.append(float(tau))
            accelerations.append(dv / (2 * tau) if tau > 0 else 0.0)
        taus.append(tau_e)
        accelerations.append(a)
        half = np.array(taus)
        v_all, w_all = (
            np.vstack([np.zeros(3), v, np.zeros(3)]),
            np.vstack([np.zeros(3), w, np.zeros(3)]),
        )
        jerk_times = self._window_jerk_times(half, v_all, w_all, bounded)
        if math.isfinite(self.jerk_ratio):  # the held peaks, within a (or the raised one)
            dv_all = np.linalg.norm(np.diff(v_all, axis=0), axis=1)
            widths = 2 * half - jerk_times
            accelerations = list(
                np.where(widths > 0, dv_all / np.where(widths > 0, widths, 1), 0.0)
            )
        # windows: [t0, t0 + 2τs], [t_k − τ_k, t_k + τ_k], [t_m − 2τe, t_m]
        lo = via_t - half
        hi = via_t + half
        for k in range(m):
            if hi[k] > lo[k + 1] + 1e-12:
                raise BlendInfeasible(
                    k, "its blend windows overlap; raise the blend acceleration or lengthen it"
                )
        object.__setattr__(self, "_via_t", via_t)
        object.__setattr__(self, "_taus", half)
        object.__setattr__(self, "_jerk_times", jerk_times)
        object.__setattr__(self, "_accelerations", np.array(accelerations))
        object.__setattr__(self, "_v", v_all)
        object.__setattr__(self, "_w", w_all)

    def _window_jerk_times(self, half, v_all, w_all, bounded) -> np.ndarray:
        """T_j of every window (m+1,): as wide as its parabolic blends of the run's
        accelerations allow (`jerk_blends.window`), or in a window a radius narrows, the
        jerk phase 1/jerk_ratio (at most half the window)."""
        ratio = self.jerk_ratio
        dv = np.linalg.norm(np.diff(v_all, axis=0), axis=1)
        dw = np.linalg.norm(np.diff(w_all, axis=0), axis=1)
        parabolic = dv / self.acceleration
        if math.isfinite(self.angular_acceleration):
            parabolic = np.maximum(parabolic, dw / self.angular_acceleration)
        out = jerk_blends.window(2 * half, parabolic, ratio)
        for k in np.nonzero(bounded)[0]:
            out[k] = _radius_jerk_time(2 * half[k], ratio)
        return out

    @property
    def blend_jerk_times(self) -> np.ndarray | None:
        """(m+1,) the jerk phase at each end of each window, s; None: parabolic windows."""
        return None if math.isinf(self.jerk_ratio) else self._jerk_times

    def acceleration_steps(self) -> np.ndarray:
        """The inner breaks where the path's acceleration steps: every window edge of
        parabolic windows, none of jerk-limited ones."""
        if math.isfinite(self.jerk_ratio):
            return np.zeros(0)
        return self.breaks[1:-1]

    @property
    def blend_half_widths(self) -> np.ndarray:
        return self._taus

    @property
    def blend_accelerations(self) -> np.ndarray:
        """(m+1,) the tool's linear acceleration in each blend, m/s²: |Δv|/(2τ) at the vias
        (above the run's blend acceleration where a radius shortens the blend), the run's
        blend acceleration at its ends."""
        return self._accelerations

    @property
    def breaks(self) -> np.ndarray:
        """Where the curve's pieces change: the window edges and, in jerk-limited windows,
        the ends of their jerk phases (T_j inside each edge; the centre, T_j = τ)."""
        lo, hi = self._via_t - self._taus, self._via_t + self._taus
        limited = self._jerk_times > 0
        phases = [lo[limited] + self._jerk_times[limited], hi[limited] - self._jerk_times[limited]]
        edges = np.concatenate([lo, hi, *phases])
        return np.unique(np.clip(edges, self.t0, self.t1))

    def _evaluate(self, t: np.ndarray, velocity: bool) -> np.ndarray:
        t = np.clip(np.asarray(t, dtype=np.float64), self.t0, self.t1)
        via_t, taus, v, w = self._via_t, self._taus, self._v, self._w
        p, r = self.points, self.rotations
        out = np.zeros((len(t), 6)) if velocity else np.zeros((len(t), 4, 4))
        if not velocity:
            out[:, 3, 3] = 1.0
        # which via window each time falls in (windows do not overlap, but one may reach
        # past the midpoint between its via and the next: the run's end windows are 2τ
        # wide), else which line. Times beyond the first or last via lie in the run's end
        # windows whatever the rounding of t − t_via says (at t = t1, t1 − (t1 − τ) may
        # exceed τ by an ulp, and the line there would overshoot the run's end by τ·|v|)
        last = len(via_t) - 1
        k = np.clip(np.searchsorted(via_t, t, side="right") - 1, 0, last)
        after = np.minimum(k + 1, last)
        in_before = (np.abs(t - via_t[k]) <= taus[k]) | (t <= via_t[0]) | (t >= via_t[-1])
        in_after = np.abs(t - via_t[after]) <= taus[after]
        near = np.where(in_before, k, after)
        in_window = in_before | in_after
        u = t - via_t[near]
        # lines: segment i (1-based in v) from via i−1
        seg = np.clip(np.searchsorted(via_t, t, side="right"), 1, len(via_t) - 1)
        line = ~in_window
        if np.any(line):
            i = seg[line]
            dt = t[line] - via_t[i - 1]
            if velocity:
                out[line, :3], out[line, 3:] = v[i], w[i]
            else:
                out[line, :3, 3] = p[i - 1] + dt[:, None] * v[i]
                out[line, :3, :3] = exp(dt[:, None] * w[i]) @ r[i - 1]
        if np.any(in_window):
            j, uu = near[in_window], u[in_window]
            f, f_rate = self._window(uu, j)
            g = uu - f
            v_in, v_out, w_in, w_out = v[j], v[j + 1], w[j], w[j + 1]
            if velocity:
                fd = f_rate[:, None]
                out[in_window, :3] = (1 - fd) * v_in + fd * v_out
                turned = np.einsum("nij,nj->ni", exp(f[:, None] * w_out), w_in)
                out[in_window, 3:] = fd * w_out + (1 - fd) * turned
            else:
                out[in_window, :3, 3] = p[j] + g[:, None] * v_in + f[:, None] * v_out
                out[in_window, :3, :3] = exp(f[:, None] * w_out) @ exp(g[:, None] * w_in) @ r[j]
        if self.free_orientation and velocity:
            out[:, 3:] = 0.0
        return out

    def _window(self, uu: np.ndarray, j: np.ndarray):
        """f and ḟ at times uu from the centres of windows j: the parabolic blend's, or the
        jerk-limited unit ramp where the window has jerk phases."""
        tau = self._taus[j]
        safe = np.where(tau > 0, tau, 1.0)
        f = np.where(tau > 0, (uu + tau) ** 2 / (4 * safe), np.maximum(uu, 0))
        fd = np.where(tau > 0, (uu + tau) / (2 * safe), 1.0)
        tj = self._jerk_times[j]
        limited = tj > 0
        if np.any(limited):
            ramp_f, ramp_fd = jerk_blends.unit_ramp(
                uu[limited] + tau[limited], 2 * tau[limited], tj[limited]
            )
            f[limited], fd[limited] = ramp_f, ramp_fd
        return f, fd

    def poses(self, t: np.ndarray) -> np.ndarray:
        return self._evaluate(t, velocity=False)

    def twist(self, t: np.ndarray) -> np.ndarray:
        return self._evaluate(t, velocity=True)

    def via_passing(self) -> list[tuple[float, float]]:
        """Per interior via: the closest the blended path comes to its position (m) and to its
        orientation (rad), from 201 samples of its window."""
        out = []
        for k in range(1, len(self.times) - 1):
            tau = self._taus[k]
            t = self._via_t[k] + np.linspace(-tau, tau, 201)
            poses = self.poses(t)
            dist = np.linalg.norm(poses[:, :3, 3] - self.points[k], axis=1)
            turn = np.linalg.norm(log(poses[:, :3, :3] @ self.rotations[k].T), axis=1)
            out.append((float(dist.min()), 0.0 if self.free_orientation else float(turn.min())))
        return out


@dataclass(frozen=True)
class ViaCurve(_OverTimes):
    """A cubic, spline or quintic run of Cartesian segments through via points, passing each
    via at its time. Position: the scheme's curve as a vector (per axis, as in joint space,
    from rest to rest). Orientation: the notes' cubic in roll-pitch-yaw angles about each
    segment's start, R(t) = R(η(t))·R_k with η(t_k) = 0 and R(η_{k+1}) = R_{k+1}·R_kᵀ, its
    boundary rates from the angular velocities Ω_k at the vias through the Euler-rate
    Jacobian, η̇ = E(η)⁻¹·Ω; Ω_k is the mean of the adjacent segments' average angular
    velocities (zero at the ends), so the angular velocity is continuous at every via; for
    the C² schemes (spline, quintic) a quintic in η with the angular accelerations α_k
    given too (central differences of the Ω_k, zero at the ends), so it is continuous."""

    points: np.ndarray  # (m+1, 3)
    rotations: np.ndarray  # (m+1, 3, 3)
    times: np.ndarray  # (m+1,)
    scheme: Scheme
    free_orientation: bool = False
    # the joints' jerk limits are known: a spline leaves and reaches rest at zero
    # acceleration too (as in joint space, `spline.end_accelerations`), not the clamped
    # spline's own, which a controller sees as a step in its first and last period
    rest_accelerations: bool = False
    # derived in __post_init__: the scheme's position curve, and the Euler angles η(t)
    # about each segment's start orientation (None: orientation free)
    _position: Piecewise = field(init=False, repr=False, compare=False)
    _eta: Piecewise | None = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        t = np.asarray(self.times, dtype=np.float64)
        m = len(t) - 1
        nan = np.full((m + 1, 3), np.nan)
        if self.rest_accelerations and self.scheme is Scheme.SPLINE:
            rest = np.zeros((2, 3))
            knots, points = spline.with_end_accelerations(t, self.points, rest[0], rest[1], rest)
            position = spline.clamped(knots, points, rest[0], rest[1])
        else:
            run = RunInput(t, self.points, nan.copy(), nan.copy(), nan.copy())
            position = lower(self.scheme, run)
        object.__setattr__(self, "_position", position)
        if self.free_orientation:
            object.__setattr__(self, "_eta", None)
            return
        r = self.rotations
        etas = [matrix_rpy(r[k + 1] @ r[k].T) for k in range(m)]
        mean = log(r[1:] @ np.swapaxes(r[:-1], 1, 2)) / np.diff(t)[:, None]  # world frame
        omega = np.zeros((m + 1, 3))
        omega[1:-1] = 0.5 * (mean[:-1] + mean[1:])
        c2 = rules(self.scheme).continuity >= 2
        # C² schemes: the angular acceleration continuous too, α_k the central difference of
        # the via angular velocities (zero at the ends), each segment a quintic in η (a cubic
        # stepped the angular acceleration at every via: 2,700 rad/s³ on a UR5e wrist)
        alpha = np.zeros((m + 1, 3))
        alpha[1:-1] = (omega[2:] - omega[:-2]) / (t[2:] - t[:-2])[:, None]
        coeffs = []
        for k in range(m):
            zero, duration = np.zeros(3), t[k + 1] - t[k]
            e0 = np.linalg.solve(rpy_rate_matrix(zero), omega[k])
            e1 = np.linalg.solve(rpy_rate_matrix(etas[k]), omega[k + 1])
            if not c2:
                coeffs.append(cubic_coefficients(zero, etas[k], duration, e0, e1))
                continue
            a0 = _euler_accelerations(zero, e0, alpha[k])
            a1 = _euler_accelerations(etas[k], e1, alpha[k + 1])
            coeffs.append(quintic_coefficients(zero, etas[k], duration, e0, e1, a0, a1))
        object.__setattr__(self, "_eta", Piecewise(t, np.array(coeffs)))

    @property
    def breaks(self) -> np.ndarray:
        return self._position.breaks

    def _segment(self, t: np.ndarray) -> np.ndarray:
        return np.clip(np.searchsorted(self.times, t, side="right") - 1, 0, len(self.times) - 2)

    def poses(self, t: np.ndarray) -> np.ndarray:
        t = np.clip(np.asarray(t, dtype=np.float64), self.t0, self.t1)
        out = np.zeros((len(t), 4, 4))
        out[:, 3, 3] = 1.0
        out[:, :3, 3] = self._position.sample(t)
        k = self._segment(t)
        if self._eta is None:
            out[:, :3, :3] = self.rotations[0]
        else:
            out[:, :3, :3] = rpy_matrices(self._eta.sample(t)) @ self.rotations[k]
        return out

    def twist(self, t: np.ndarray) -> np.ndarray:
        t = np.clip(np.asarray(t, dtype=np.float64), self.t0, self.t1)
        out = np.zeros((len(t), 6))
        out[:, :3] = self._position.sample(t, 1)
        if self._eta is not None:
            out[:, 3:] = np.einsum(
                "nij,nj->ni", rpy_rate_matrix(self._eta.sample(t)), self._eta.sample(t, 1)
            )
        return out

    def via_passing(self) -> list[tuple[float, float]]:
        return [(0.0, 0.0)] * (len(self.times) - 2)  # every via is passed exactly


def _euler_accelerations(eta: np.ndarray, eta_dot: np.ndarray, alpha: np.ndarray) -> np.ndarray:
    """η̈ that gives the angular acceleration α (world frame) at angles η moving at η̇:
    ω = E(η)·η̇, so α = E·η̈ + Ė·η̇, Ė by a central difference along η̇ (E is smooth away
    from the roll-pitch-yaw singularity, which `matrix_rpy` refuses)."""
    h = 1e-6
    e_dot = (rpy_rate_matrix(eta + h * eta_dot) - rpy_rate_matrix(eta - h * eta_dot)) / (2 * h)
    return np.linalg.solve(rpy_rate_matrix(eta), alpha - e_dot @ eta_dot)


@dataclass(frozen=True)
class OnStation:
    """A Cartesian curve written in the station frame, seen from the base: poses S(t)·P(t),
    twists composed with the station's own motion (trajc.station). Everything else (its
    breaks, timing law, blends, via passing) is the relative curve's."""

    relative: LineSegment | BlendedLines | ViaCurve
    station: stations.Station

    def __getattr__(self, name: str):
        return getattr(self.relative, name)

    def poses(self, t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, dtype=np.float64)
        return self.station.poses(t) @ self.relative.poses(t)

    def twist(self, t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, dtype=np.float64)
        # the path's positions count only on a moving station (ω_S × R_S·p): on a still one
        # its poses are not evaluated
        positions = self.relative.poses(t)[:, :3, 3] if self.station.moving else None
        twists = stations.compose_twists(self.station, t, positions, self.relative.twist(t))
        if self.relative.free_orientation:
            twists[:, 3:] = 0.0  # orientation left to IK: only the position is prescribed
        return twists


@dataclass(frozen=True)
class CartesianRunSpec:
    """What defines a run of Cartesian segments, independent of its timing: the TCP poses of
    its way-points (m+1, 4, 4) in the base frame, the scheme and orientation interpolation,
    and for lspb the tool's blend accelerations (m/s², rad/s²; NaN and inf when not given)."""

    points: np.ndarray
    scheme: Scheme
    orientation: Orientation = Orientation.SLERP
    constraint: Constraint = Constraint.FULL  # what IK holds
    blend: float = math.nan
    angular_blend: float = math.inf
    station: stations.Station = field(default_factory=lambda: stations.Fixed(np.eye(4)))
    radii: np.ndarray | None = None  # lspb: (m+1,) blend radius at each point, m; inf: none
    acceleration_limit: float = math.inf  # lspb: the most a radius may raise a blend to
    # lspb: the law's s⃛ per unit of its blend s̈ (1/s, trajc.limits.jerk_ratio; inf:
    # parabolic blends)
    jerk_ratio: float = math.inf

    @property
    def free_orientation(self) -> bool:
        return self.constraint is Constraint.POSITION

    def curve(self, times: np.ndarray, scale: float = 1.0) -> OnStation:
        """The run as a function of time over `times` (m+1,) s, in the base frame; `scale`:
        its retiming stretch (blend accelerations scale by 1/scale², so the path stays the
        same)."""
        return OnStation(self.relative_curve(times, scale), self.station)

    def relative_curve(self, times: np.ndarray, scale: float = 1.0):
        """The run in the station frame, where its points are written."""
        times = np.asarray(times, dtype=np.float64)
        if len(self.points) == 2:
            path = CartesianPath(
                self.points[0], self.points[1], self.free_orientation, self.orientation
            )
            blend = jerk = math.nan
            if rules(self.scheme).blends:
                blend = path.path_acceleration(self.blend, self.angular_blend) / scale**2
                jerk = blend * self.jerk_ratio / scale  # s⃛ ∝ s̈: stretched by 1/scale³
            try:
                return LineSegment(path, timing(self.scheme, times[0], times[1], blend, jerk))
            except LspbInfeasible as exc:  # s̈ too low for the duration, in the tool's units
                raise _law_infeasible(path, exc, scale, float(times[1] - times[0])) from None
        if not rules(self.scheme).blends:
            return ViaCurve(
                self.points[:, :3, 3],
                self.points[:, :3, :3],
                times,
                self.scheme,
                self.free_orientation,
                math.isfinite(self.jerk_ratio),
            )
        return BlendedLines(
            self.points[:, :3, 3],
            self.points[:, :3, :3],
            times,
            self.blend / scale**2,
            self.angular_blend / scale**2,
            self.free_orientation,
            self.radii,
            self.acceleration_limit,  # a physical bound: retiming only lowers the blends
            self.jerk_ratio / scale,  # jerk ∝ acceleration/scale: stretched by 1/scale³
        )
