"""Velocity and acceleration limits (SPEC §2.3, §2.6): the forward/backward tracking
controller, bounded in velocity and acceleration, over a whole trial.

Per joint, with per-frame speed limits ``v_L = −max_velocity / f``, ``v_U = +max_velocity / f``
[rad/frame] and stiffness ``k_s`` [1/frame²] (critically damped: damping ``2√k_s``), the
forward pass runs over frames ``i = 0..N-2``::

    θ̇_i       = θ_i − θ_{i−1}                         (desired velocity; θ̇_0 = 0)
    θ̈_F,i+1   = 2√k_s (θ̇_i − θ̇_F,i) + k_s (θ_i − θ_F,i)
    θ̇_F,i+1   = max(v_L, min(v_U, θ̇_F,i + θ̈_F,i+1))
    θ_F,i+1   = θ_F,i + θ̇_F,i+1

starting at rest on the first frame (``θ_F,0 = θ_0``, ``θ̇_F,0 = 0``; the out-of-range
``θ_{−1}`` reads as zero velocity). The backward pass is the same pass run over the reversed
trial (``θ̇_i = θ_i − θ_{i+1}``, at rest on the last frame). The result is
``θ_V = ½ (θ_F + θ_B)``, then clipped to the position limits.

Why the output is inside both limits: every step of ``θ_F`` is a saturated velocity, so
within ``[v_L, v_U]``; every step of ``θ_B`` (read forward in time) is within
``[−v_U, −v_L]``, the same interval because the limits are symmetric; the average of two
sequences whose steps lie in an interval has its steps in that interval; and clipping to the
position limits never lengthens a step (clipping is 1-Lipschitz). Floating point adds at most
a few ulps.

Stability: the unsaturated pass is linear with poles ``z² − (2 − k_s − 2√k_s) z + (1 − 2√k_s)``,
inside the unit circle for ``0 < k_s < (2√2 − 2)² ≈ 0.686``. At k_s = 0.2 the slow pole is
0.768 per frame: a disturbance decays by e every 3.8 frames.

**Acceleration limits** (SPEC §2.6). Each pass also clips its acceleration ``θ̈_F`` to
``±a = max_acceleration / f²`` [rad/frame²] and, with a finite ``a``, its velocity to what
still stops inside the position limits by braking at ``a`` (:func:`stop_reach`): clipping a
trajectory to a position limit would turn a step of up to ``v`` into 0 in one frame, far
beyond ``a``, so the passes must not reach beyond a limit in the first place. Both passes then
keep all three bounds; the bounds are convex, so their average keeps them too, and the final
clamp changes nothing but rounding. With ``a = inf`` every added clip is the identity and the
output is the paper's, bit for bit; where the passes' acceleration stays below ``a`` and they
keep off the limits, the output is the paper's as well.

**At rest before the first frame.** The robot holds still before a trial starts, so the
command's first step is an acceleration from rest too. The forward pass starts at rest; the
backward pass would reach the first frame at the performer's speed, and the average's first
step would be up to half the speed limit in one frame (7 rad/s from rest on the G1's arm
circles, a torque its shoulders do not have). With a finite ``a`` the backward pass's step out
of frame ``f`` (towards ``f − 1``) is therefore also capped at ``a · f``, which braking at
``a`` still stops from by the first frame (the cap shrinks by ``a`` per frame, so it always
meets the other bounds). Both passes' first steps are then within ``a`` of rest, and so is
their average's. The trial's end is not treated so: the forward pass cannot know it when
streaming, and the robot holds the last command.

**Rate.** ``k_s`` is quoted at the paper's 120 Hz; at another rate the gains come from
:func:`~limit_filters.limits.filter_gains` (the same poles in seconds).

The frame loop is the one part that cannot be vectorised over time (the saturation is
nonlinear), so it is compiled with numba (no library offers this filter): about 0.1 µs per
frame for 20 joints, 40x faster than the same loop in numpy ufuncs. That matters in the
streaming limiter, which reruns the backward pass over its whole lookahead at every frame
(250 frames at 1 kHz). The compiled loop does numpy's operations in numpy's order (no fast
math, no fused multiply-add), so its results are bitwise those of the numpy loop.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np
import numpy.typing as npt

from humanoid_description.limits import LimitArrays

from .errors import LimitFiltersError
from .joint_limit_scaling import as_trajectory
from .limits import MAX_K_S, REFERENCE_RATE_HZ, VelocityOptions, filter_gains

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

#: Relative slack under which a pass's step counts as at its speed limit (for the report).
SATURATION_SLACK = 1e-9


@numba.njit('float64(float64, float64)', cache=True, nogil=True)
def stop_reach(room: float, a_max: float) -> float:
    """The largest step [rad/frame] from which a pass can still stop within ``room`` [rad].

    Braking by ``a_max`` [rad/frame²] each frame after a step ``s`` covers
    ``b(s) = Σ_k max(s − k·a_max, 0)``; the result is the largest ``s`` with ``s + b(s) <=
    room`` (``s + b(s)`` is ``a n(n+1)/2 + (n+1)(s − n a)`` for ``n = ⌊s/a⌋``: increasing and
    piecewise linear). A negative ``room`` (already beyond the limit) is returned as it is.
    """
    if room <= 0.0 or room == np.inf:
        return room
    n = int((np.sqrt(1.0 + 8.0 * room / a_max) - 1.0) * 0.5)
    while a_max * (n + 1) * (n + 2) * 0.5 <= room:
        n += 1
    while n > 0 and a_max * n * (n + 1) * 0.5 > room:
        n -= 1
    return (room + a_max * n * (n + 1) * 0.5) / (n + 1)


@numba.njit(
    'float64(float64, float64, float64, float64, float64, float64, float64, float64, float64, '
    'float64)',
    cache=True,
    nogil=True,
)
def pass_step(
    theta_dot: float,
    theta: float,
    position: float,
    velocity: float,
    stiffness: float,
    damping: float,
    v_max: float,
    a_max: float,
    lo: float,
    hi: float,
) -> float:
    """The next velocity of a pass [rad/frame]: SPEC §2.3's step bounded in acceleration too.

    ``θ̈ = d (θ̇ − θ̇_F) + k (θ − θ_F)`` is clipped to ``±a_max``, then the velocity
    ``θ̇_F + θ̈`` to ``±v_max`` and — with a finite ``a_max`` — to what still stops inside
    ``[lo, hi]`` by braking at ``a_max`` (:func:`stop_reach`). The three bounds always meet
    when the pass was inside them a frame before (the braking bound allows ``θ̇_F − a_max``
    whenever the last step allowed ``θ̇_F``), so the result keeps all of them. With
    ``a_max = inf`` every added clip is the identity: the paper's step, bit for bit.
    """
    t = (theta_dot - velocity) * damping
    t = t + (theta - position) * stiffness
    t = min(t, a_max)
    t = max(t, -a_max)
    upper, lower = v_max, -v_max
    if a_max < np.inf:
        upper = min(upper, stop_reach(hi - position, a_max))
        lower = max(lower, -stop_reach(position - lo, a_max))
    t = min(t + velocity, upper)
    return max(t, lower)


@numba.njit(
    'float64[:, :](float64[:, :], float64[:], float64[:], float64[:], float64[:], float64[:], '
    'float64[:], float64[:])',
    cache=True,
    nogil=True,
)
def tracking_pass(
    x: FloatArray,
    stiffness: FloatArray,
    damping: FloatArray,
    v_max: FloatArray,
    a_max: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
    rest_beyond: FloatArray,
) -> FloatArray:
    """One pass of the velocity- and acceleration-bounded, critically damped tracker.

    Runs over the rows of ``x`` in order, starting at rest on ``x[0]``; the backward pass is
    this function applied to the reversed trajectory.

    Args:
        x: ``(M, K)`` reference trajectory θ [rad], rows in the order of the pass.
        stiffness: ``(K,)`` k per frame [1/frame²] (the paper's k_s at its rate).
        damping: ``(K,)`` d per frame [1/frame] (the paper's 2√k_s at its rate).
        v_max: ``(K,)`` speed limit per frame [rad/frame] (inf: none).
        a_max: ``(K,)`` acceleration limit per frame [rad/frame²] (inf: none, and then
            ``lo``/``hi`` are not looked at: the paper's pass).
        lo: ``(K,)`` lower position limits [rad] a pass with a finite ``a_max`` brakes for.
        hi: ``(K,)`` upper position limits [rad].
        rest_beyond: ``(K,)`` how many frames beyond the last row the pass must be at rest
            [frames] (inf: nowhere): with a finite ``a_max`` the step out of row ``i`` is
            capped at ``a_max · (M − 1 − i + rest_beyond)``, what braking at ``a_max`` still
            stops from by then (the backward pass: at rest before the trial's first frame).

    Returns:
        ``(M, K)`` tracked positions θ_F [rad]; row 0 is ``x[0]``.
    """
    frames, width = x.shape
    out = np.empty((frames, width))
    if frames == 0:
        return out
    velocity = np.zeros(width)
    out[0] = x[0]
    for i in range(frames - 1):
        for j in range(width):
            theta_dot = x[i, j] - x[i - 1, j] if i > 0 else 0.0
            speed = min(v_max[j], a_max[j] * (frames - 1 - i + rest_beyond[j]))
            velocity[j] = pass_step(
                theta_dot, x[i, j], out[i, j], velocity[j], stiffness[j], damping[j],
                speed, a_max[j], lo[j], hi[j],
            )  # fmt: skip
            out[i + 1, j] = out[i, j] + velocity[j]
    return out


def check_stiffness(k_s: npt.ArrayLike, joints: int) -> FloatArray:
    """``(J,)`` stiffness [1/frame²], each in ``(0, MAX_K_S)``.

    Raises:
        LimitFiltersError: Wrong shape, or a value out of the stable range (names the index).
    """
    k = np.broadcast_to(np.asarray(k_s, dtype=np.float64), (joints,)).copy()
    bad = ~((k > 0) & (k < MAX_K_S))
    if bad.any():
        j = int(np.flatnonzero(bad)[0])
        raise LimitFiltersError(
            f'k_s[{j}]: {k[j]} makes the filter unstable, expected 0 < k_s < {MAX_K_S:.4f}'
        )
    return k


def per_frame_speed(max_velocity: npt.ArrayLike, rate_hz: float, joints: int) -> FloatArray:
    """``(J,)`` speed limits per frame [rad/frame] = max_velocity [rad/s] / rate [Hz].

    Raises:
        LimitFiltersError: A rate that is not > 0, or a speed limit that is not > 0.
    """
    if not (np.isfinite(rate_hz) and rate_hz > 0):
        raise LimitFiltersError(f'rate_hz: expected a finite number > 0, got {rate_hz!r}')
    vmax = np.broadcast_to(np.asarray(max_velocity, dtype=np.float64), (joints,)).copy()
    if not (vmax > 0).all():
        j = int(np.flatnonzero(~(vmax > 0))[0])
        raise LimitFiltersError(f'max_velocity[{j}]: expected > 0, got {vmax[j]}')
    result: FloatArray = vmax / rate_hz
    return result


def per_frame_acceleration(
    max_acceleration: npt.ArrayLike | None, rate_hz: float, joints: int
) -> FloatArray:
    """``(J,)`` acceleration limits per frame [rad/frame²] = max_acceleration [rad/s²] / f².

    Raises:
        LimitFiltersError: An acceleration limit that is not > 0.
    """
    if max_acceleration is None:
        return np.full(joints, np.inf)
    amax = np.broadcast_to(np.asarray(max_acceleration, dtype=np.float64), (joints,)).copy()
    if not (amax > 0).all():
        j = int(np.flatnonzero(~(amax > 0))[0])
        raise LimitFiltersError(f'max_acceleration[{j}]: expected > 0, got {amax[j]}')
    result: FloatArray = amax / (rate_hz * rate_hz)
    return result


@dataclass(frozen=True)
class VelocityReport:
    """What the velocity limiter did, per joint.

    Attributes:
        saturated: ``(J,)`` frames at which the forward or the backward pass moved at its
            speed limit.
        clamped: ``(J,)`` frames the final position clamp changed (the tracker overshooting a
            position limit; with an acceleration limit the passes brake for the limits and
            the clamp only takes rounding).
        clamp_excess: ``(J,)`` the largest change the final clamp made [rad].
        accelerated: ``(J,)`` frames at which the forward or the backward pass changed its
            velocity by its acceleration limit (0 without one).
    """

    saturated: IntArray
    clamped: IntArray
    clamp_excess: FloatArray
    accelerated: IntArray


def limit_velocity(
    q: npt.ArrayLike,
    q_min: npt.ArrayLike,
    q_max: npt.ArrayLike,
    max_velocity: npt.ArrayLike,
    rate_hz: float,
    k_s: npt.ArrayLike,
    max_acceleration: npt.ArrayLike | None = None,
    k_s_rate_hz: float = REFERENCE_RATE_HZ,
) -> tuple[FloatArray, VelocityReport]:
    """Bring a whole trial inside its velocity (and acceleration) limits, then its position
    limits (SPEC §2.3, §2.6).

    Args:
        q: ``(N, J)`` joint trajectories [rad], finite (normally the joint-limit scaler's
            output, inside the position limits).
        q_min: ``(J,)`` lower position limits [rad] (−inf: none).
        q_max: ``(J,)`` upper position limits [rad] (+inf: none).
        max_velocity: ``(J,)`` speed limits [rad/s] (inf: none).
        rate_hz: Frame rate f [Hz].
        k_s: ``(J,)`` (or scalar) stiffness [1/frame²] quoted at ``k_s_rate_hz``,
            0 < k_s < :data:`MAX_K_S` (<= 0.25 when ``rate_hz`` differs).
        max_acceleration: ``(J,)`` acceleration limits [rad/s²] (None or inf: none).
        k_s_rate_hz: The rate at which ``k_s`` is quoted [Hz] (the paper's 120): the filter
            responds the same in seconds at any ``rate_hz`` (:func:`~limit_filters.limits.
            filter_gains`).

    Returns:
        ``(q_v, report)``: ``(N, J)`` trajectories [rad] whose every frame-to-frame step is
        within ``max_velocity / rate_hz``, every change of step between frames within
        ``max_acceleration / rate_hz²`` and every frame inside the position limits (for an
        input inside them).

    Raises:
        LimitFiltersError: Bad shapes, non-finite values, bad limits, rate or stiffness.
    """
    theta = as_trajectory(q)
    frames, joints = theta.shape
    lo = np.broadcast_to(np.asarray(q_min, dtype=np.float64), (joints,))
    hi = np.broadcast_to(np.asarray(q_max, dtype=np.float64), (joints,))
    if np.isnan(lo).any() or np.isnan(hi).any() or (lo > hi).any():
        raise LimitFiltersError('q_min, q_max: expected q_min <= q_max, no NaN')
    vmax = per_frame_speed(max_velocity, rate_hz, joints)
    amax = per_frame_acceleration(max_acceleration, rate_hz, joints)
    stiffness, damping = filter_gains(check_stiffness(k_s, joints), rate_hz, k_s_rate_hz)
    both = np.concatenate((theta, theta[::-1]), axis=1)
    stiffness2, damping2, vmax2, amax2, lo2, hi2 = (
        np.tile(v, 2) for v in (stiffness, damping, vmax, amax, lo, hi)
    )
    # the backward pass (the second half) brakes to rest by the first frame
    rest_beyond = np.concatenate((np.full(joints, np.inf), np.zeros(joints)))
    passes = tracking_pass(both, stiffness2, damping2, vmax2, amax2, lo2, hi2, rest_beyond)
    forward, backward = passes[:, :joints], passes[::-1, joints:]
    average = 0.5 * (forward + backward)
    final = np.clip(average, lo, hi)
    steps = np.diff(passes, axis=0)
    at_limit = np.abs(steps) >= np.tile(vmax, 2) * (1.0 - SATURATION_SLACK)
    saturated = at_limit[:, :joints] | at_limit[::-1, joints:]
    changes = np.diff(np.concatenate((np.zeros((1, 2 * joints)), steps)), axis=0)
    at_accel = np.abs(changes) >= np.tile(amax, 2) * (1.0 - SATURATION_SLACK)
    accelerated = at_accel[:, :joints] | at_accel[::-1, joints:]
    change = np.abs(final - average)
    report = VelocityReport(
        saturated=np.count_nonzero(saturated, axis=0).astype(np.int64),
        clamped=np.count_nonzero(change, axis=0).astype(np.int64),
        clamp_excess=change.max(axis=0) if frames else np.zeros(joints),
        accelerated=np.count_nonzero(accelerated, axis=0).astype(np.int64),
    )
    return final, report


def limit_trajectory_velocity(
    q: npt.ArrayLike, limits: LimitArrays, options: VelocityOptions | None = None
) -> tuple[FloatArray, VelocityReport]:
    """:func:`limit_velocity` for a trajectory whose columns are ``limits.names``.

    Args:
        q: ``(N, J)`` joint trajectories [rad], columns in the order ``limits.names``.
        limits: The joints' limits (acceleration limits included).
        options: Stiffness per joint, frame rate and the rate k_s is quoted at (default
            :class:`VelocityOptions`).

    Returns:
        ``(q_v, report)`` as :func:`limit_velocity`.
    """
    options = options if options is not None else VelocityOptions()
    theta = as_trajectory(q, limits.size)
    return limit_velocity(
        theta,
        limits.min_position,
        limits.max_position,
        limits.max_velocity,
        options.rate_hz,
        options.k_s_vector(limits.names),
        limits.acceleration,
        options.k_s_rate_hz,
    )


def frame_velocity(q: npt.ArrayLike, rate_hz: float) -> FloatArray:
    """Velocity of a limited trajectory as the stream reports it: the backward difference.

    ``qd_i = (q_i − q_{i−1}) · f``, 0 on the first frame; within ``max_velocity`` wherever
    the steps are within the per-frame limit.

    Args:
        q: ``(N, J)`` trajectories [rad].
        rate_hz: Frame rate f [Hz].

    Returns:
        ``(N, J)`` velocities [rad/s].
    """
    theta = np.asarray(q, dtype=np.float64)
    qd = np.zeros_like(theta)
    qd[1:] = np.diff(theta, axis=0) * rate_hz
    return qd
