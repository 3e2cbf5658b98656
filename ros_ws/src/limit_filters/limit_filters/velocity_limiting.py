"""Velocity limits (SPEC §2.3): the forward/backward velocity-saturated tracking controller,
over a whole trial.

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

from .errors import LimitFiltersError
from .joint_limit_scaling import as_trajectory
from .limits import MAX_K_S, LimitArrays, VelocityOptions

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

#: Relative slack under which a pass's step counts as at its speed limit (for the report).
SATURATION_SLACK = 1e-9


@numba.njit('float64[:, :](float64[:, :], float64[:], float64[:])', cache=True, nogil=True)
def tracking_pass(x: FloatArray, k_s: FloatArray, v_max: FloatArray) -> FloatArray:
    """One pass of the velocity-saturated, critically damped tracking controller.

    Runs over the rows of ``x`` in order, starting at rest on ``x[0]``; the backward pass is
    this function applied to the reversed trajectory.

    Args:
        x: ``(M, K)`` reference trajectory θ [rad], rows in the order of the pass.
        k_s: ``(K,)`` stiffness [1/frame²].
        v_max: ``(K,)`` speed limit per frame [rad/frame] (inf: none); the velocity is
            clipped to ``[−v_max, v_max]``.

    Returns:
        ``(M, K)`` tracked positions θ_F [rad]; row 0 is ``x[0]``.
    """
    frames, width = x.shape
    out = np.empty((frames, width))
    if frames == 0:
        return out
    damping = 2.0 * np.sqrt(k_s)
    velocity = np.zeros(width)
    out[0] = x[0]
    # θ̇_F,i+1 = clip(θ̇_F,i + 2√k (θ̇_i − θ̇_F,i) + k (θ_i − θ_F,i)); θ_F,i+1 = θ_F,i + θ̇_F,i+1
    for i in range(frames - 1):
        for j in range(width):
            theta_dot = x[i, j] - x[i - 1, j] if i > 0 else 0.0
            t = (theta_dot - velocity[j]) * damping[j]
            t = t + (x[i, j] - out[i, j]) * k_s[j]
            t = min(t + velocity[j], v_max[j])
            velocity[j] = max(t, -v_max[j])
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


@dataclass(frozen=True)
class VelocityReport:
    """What the velocity limiter did, per joint.

    Attributes:
        saturated: ``(J,)`` frames at which the forward or the backward pass moved at its
            speed limit.
        clamped: ``(J,)`` frames the final position clamp changed (the tracker overshooting a
            position limit).
        clamp_excess: ``(J,)`` the largest change the final clamp made [rad].
    """

    saturated: IntArray
    clamped: IntArray
    clamp_excess: FloatArray


def limit_velocity(
    q: npt.ArrayLike,
    q_min: npt.ArrayLike,
    q_max: npt.ArrayLike,
    max_velocity: npt.ArrayLike,
    rate_hz: float,
    k_s: npt.ArrayLike,
) -> tuple[FloatArray, VelocityReport]:
    """Bring a whole trial inside its velocity limits, then its position limits (SPEC §2.3).

    Args:
        q: ``(N, J)`` joint trajectories [rad], finite (normally the joint-limit scaler's
            output).
        q_min: ``(J,)`` lower position limits [rad] (−inf: none).
        q_max: ``(J,)`` upper position limits [rad] (+inf: none).
        max_velocity: ``(J,)`` speed limits [rad/s] (inf: none).
        rate_hz: Frame rate f [Hz].
        k_s: ``(J,)`` (or scalar) stiffness [1/frame²], 0 < k_s < :data:`MAX_K_S`.

    Returns:
        ``(q_v, report)``: ``(N, J)`` trajectories [rad] whose every frame-to-frame step is
        within ``max_velocity / rate_hz`` and every frame inside the position limits.

    Raises:
        LimitFiltersError: Bad shapes, non-finite values, bad limits, rate or stiffness.
    """
    theta = as_trajectory(q)
    frames, joints = theta.shape
    lo = np.broadcast_to(np.asarray(q_min, dtype=np.float64), (joints,))
    hi = np.broadcast_to(np.asarray(q_max, dtype=np.float64), (joints,))
    if np.isnan(lo).any() or np.isnan(hi).any() or (lo > hi).any():
        raise LimitFiltersError('q_min, q_max: expected q_min <= q_max, no NaN')
    k = check_stiffness(k_s, joints)
    vmax = per_frame_speed(max_velocity, rate_hz, joints)
    both = np.concatenate((theta, theta[::-1]), axis=1)
    passes = tracking_pass(both, np.tile(k, 2), np.tile(vmax, 2))
    forward, backward = passes[:, :joints], passes[::-1, joints:]
    average = 0.5 * (forward + backward)
    final = np.clip(average, lo, hi)
    at_limit = np.abs(np.diff(passes, axis=0)) >= np.tile(vmax, 2) * (1.0 - SATURATION_SLACK)
    saturated = at_limit[:, :joints] | at_limit[::-1, joints:]
    change = np.abs(final - average)
    report = VelocityReport(
        saturated=np.count_nonzero(saturated, axis=0).astype(np.int64),
        clamped=np.count_nonzero(change, axis=0).astype(np.int64),
        clamp_excess=change.max(axis=0) if frames else np.zeros(joints),
    )
    return final, report


def limit_trajectory_velocity(
    q: npt.ArrayLike, limits: LimitArrays, options: VelocityOptions | None = None
) -> tuple[FloatArray, VelocityReport]:
    """:func:`limit_velocity` for a trajectory whose columns are ``limits.names``.

    Args:
        q: ``(N, J)`` joint trajectories [rad], columns in the order ``limits.names``.
        limits: The joints' limits.
        options: Stiffness per joint and frame rate (default :class:`VelocityOptions`).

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
