"""Streaming velocity limiter (:class:`StreamingVelocityLimiter`, SPEC §2.3).

The forward pass is causal: its state is advanced by one step per pushed frame, with the same
arithmetic as the offline pass. When frame ``i + L`` arrives, the backward pass runs over the
buffer down to frame ``i``, and frame ``i`` is ``½ (θ_F,i + θ_B,i)``. It starts at rest ``P``
frames beyond the newest frame (``P = options.predict_frames``, ``predict_s`` at most ``L``),
the frames between continuing the newest frame's step ``θ_{i+L} + k (θ_{i+L} − θ_{i+L−1})``,
clipped into the position limits: a pass that started at rest on the newest frame itself (``P =
0``, the paper's streaming form) assumes the motion stops there, which on the HDM05 trials puts
the live profile 7 % further from offline (``bench/bench_live.py``). The flush runs one
backward pass from the true last frame over all buffered frames. Because the backward part is
recomputed from a different newest frame for every emitted frame, consecutive emitted frames
come from different backward passes and their step can exceed the speed limit. **Safety rule:**
every emitted frame is rate-limited against the previous emitted frame (``y_i ∈ [y_{i−1} − v,
y_{i−1} + v]``, ``v = max_velocity / f``) and, with an acceleration limit, against its step
(``y_i − y_{i−1} ∈ [s − a, s + a]``, ``s = y_{i−1} − y_{i−2}``, ``a = max_acceleration / f²``;
after a fresh start ``s = 0``: the robot at rest before the first frame, as offline, where
every backward pass brakes to rest by the trial's first frame) and the braking bound of the
passes (it can still stop inside the position limits), then clipped to the position limits
(which keeps both: the window always meets them). The rule's activations (corrections > 1e-12
rad) are counted per joint. The reference survives :meth:`flush`, so the output stays within
the speed limit across trials; :meth:`reset` forgets it;
:meth:`StreamingVelocityLimiter.continue_from` hands it to a new limiter.
"""

from __future__ import annotations

import numba
import numpy as np
import numpy.typing as npt

from humanoid_description.limits import LimitArrays
from limit_filters.errors import LimitFiltersError
from limit_filters.limits import VelocityOptions
from limit_filters.velocity_limiting import (
    check_stiffness,
    pass_step,
    per_frame_acceleration,
    per_frame_speed,
    stop_reach,
    tracking_pass,
)

from .base import _F1, _F1_PAIR, _I1, FloatArray, IntArray, StreamFrame, _Buffer, _StreamBase

#: Corrections of the streaming rate limiter below this are rounding, not counted [rad].
RATE_SLACK = 1e-12


# Its per-frame arithmetic is compiled (numba) like tracking_pass, in numpy's order of
# operations (np.clip: max with the lower bound, then min with the upper), so the results are
# bitwise those of the numpy form it replaced.
@numba.njit(
    numba.void(_F1, _F1, _F1, _F1, _F1, _F1, _F1, _F1, _F1, _F1, _F1),
    cache=True,
    nogil=True,
)
def _forward_step(
    theta: FloatArray,
    previous: FloatArray,
    position: FloatArray,
    velocity: FloatArray,
    desired: FloatArray,
    k: FloatArray,
    damping: FloatArray,
    vmax: FloatArray,
    amax: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
) -> None:
    """One step of tracking_pass's forward pass, in place (so ``L >= N`` equals offline)."""
    for j in range(theta.size):
        velocity[j] = pass_step(
            desired[j], previous[j], position[j], velocity[j], k[j], damping[j], vmax[j],
            amax[j], lo[j], hi[j],
        )  # fmt: skip
        position[j] = position[j] + velocity[j]
        desired[j] = theta[j] - previous[j]


@numba.njit(
    _F1_PAIR(_F1, _F1, _F1, _F1, _F1, _F1, _F1, _F1, numba.float64, _I1, _I1),
    cache=True,
    nogil=True,
)
def _rate_limit(
    forward: FloatArray,
    backward: FloatArray,
    last: FloatArray,
    last_step: FloatArray,
    vmax: FloatArray,
    amax: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
    rate: float,
    rate_limited: IntArray,
    clamped: IntArray,
) -> tuple[FloatArray, FloatArray]:
    """``½ (θ_F + θ_B)`` within ``v`` of the last emitted frame and within ``a`` of its step
    (braking for the position limits, as the passes do), then the position limits; the frame
    and its velocity; counts the corrections."""
    final = np.empty_like(forward)
    qd = np.empty_like(forward)
    for j in range(forward.size):
        value = 0.5 * (forward[j] + backward[j])
        low, high = last[j] - vmax[j], last[j] + vmax[j]
        if amax[j] < np.inf:
            low = max(
                low, last[j] + max(last_step[j] - amax[j], -stop_reach(last[j] - lo[j], amax[j]))
            )
            high = min(
                high, last[j] + min(last_step[j] + amax[j], stop_reach(hi[j] - last[j], amax[j]))
            )
        limited = value if value > low else low
        limited = limited if limited < high else high
        if abs(limited - value) > RATE_SLACK:
            rate_limited[j] += 1
        bounded = limited if limited > lo[j] else lo[j]
        final[j] = bounded if bounded < hi[j] else hi[j]
        if final[j] != limited:
            clamped[j] += 1
        qd[j] = (final[j] - last[j]) * rate
    return final, qd


class StreamingVelocityLimiter(_StreamBase):
    """SPEC §2.3 with a lookahead of L frames (module docstring).

    Args:
        limits: Position and velocity limits; ``q`` columns are ``limits.names``.
        options: Stiffness per joint, frame rate and lookahead (default
            :class:`~limit_filters.limits.VelocityOptions`).

    Attributes:
        rate_limited: ``(J,)`` frames the safety rate limiter corrected.
        clamped: ``(J,)`` frames the position clamp changed.
    """

    def __init__(self, limits: LimitArrays, options: VelocityOptions | None = None) -> None:
        options = options if options is not None else VelocityOptions()
        super().__init__(limits, options.lookahead_frames)
        self.options = options
        joints = limits.size
        check_stiffness(options.k_s_vector(limits.names), joints)
        self._k, self._damping = options.gains(limits.names)
        self._vmax = per_frame_speed(limits.max_velocity, options.rate_hz, joints)
        self._amax = per_frame_acceleration(limits.acceleration, options.rate_hz, joints)
        self._rate = options.rate_hz
        self._predict_steps = np.arange(1.0, options.predict_frames + 1.0)[:, None]
        self._theta = _Buffer(joints)
        self._forward = _Buffer(joints)
        self._last_out: FloatArray | None = None
        # the last emitted step [rad/frame]; zero after a first frame (at rest before it)
        self._last_step = np.zeros(joints)
        self.rate_limited = np.zeros(joints, dtype=np.int64)
        self.clamped = np.zeros(joints, dtype=np.int64)
        self._start_trial()

    def _start_trial(self) -> None:
        self._theta.clear()
        self._forward.clear()
        self._stamps.clear()
        self._last_stamp = None
        self._emitted = 0
        self._position: FloatArray | None = None
        self._velocity = np.zeros(self.limits.size)
        self._previous: FloatArray | None = None
        self._desired = np.zeros(self.limits.size)

    def reset(self) -> None:
        """Drop the buffer and forget the last emitted frame (the next push starts afresh)."""
        self._start_trial()
        self._last_out = None
        self._last_step = np.zeros(self.limits.size)

    @property
    def last_output(self) -> FloatArray | None:
        """``(J,)`` the last emitted positions [rad] (the rate limiter's reference), or None."""
        return None if self._last_out is None else self._last_out.copy()

    def continue_from(self, q: npt.ArrayLike) -> None:
        """Take ``q`` as the last emitted frame: the next frames are rate-limited from it.

        For a new limiter that replaces one (e.g. at a new frame rate) while the robot is
        still where the old one left it (``old.last_output``).

        Args:
            q: ``(J,)`` positions [rad], finite.

        Raises:
            LimitFiltersError: Wrong shape or a non-finite value.
        """
        row = np.asarray(q, dtype=np.float64)
        if row.shape != (self.limits.size,) or not np.isfinite(row).all():
            raise LimitFiltersError(
                f'continue_from: expected {self.limits.size} finite positions, got {row!r}'
            )
        self._last_out = np.clip(row, self._lo, self._hi)
        self._last_step = np.zeros(self.limits.size)  # the robot at rest there

    def push(self, stamp: int, q: npt.ArrayLike) -> list[StreamFrame]:
        """Add one frame; return the frames that became final (one once ``L`` are buffered).

        Args:
            stamp: The frame's stamp [ns], after the previous frame's in this trial.
            q: ``(J,)`` positions [rad], columns ``limits.names``, finite.

        Returns:
            The emitted frames, oldest first: ``[]`` while the buffer fills, then exactly
            the frame pushed ``L`` pushes ago.

        Raises:
            LimitFiltersError: Bad stamp, shape or a non-finite value; nothing is changed.
        """
        theta = self._check(stamp, q)
        self._accept(stamp)
        if self._position is None or self._previous is None:
            self._position = theta.copy()
        else:
            _forward_step(
                theta, self._previous, self._position, self._velocity, self._desired,
                self._k, self._damping, self._vmax, self._amax, self._lo, self._hi,
            )  # fmt: skip
        self._previous = theta
        self._theta.append(theta)
        self._forward.append(self._position)
        if len(self._theta) <= self.lookahead:
            return []
        backward = self._backward(self._extended(self._theta.view()), self._emitted)[-1]
        frame = self._emit(self._forward.view()[0], backward)
        self._theta.pop_front()
        self._forward.pop_front()
        return [frame]

    def flush(self) -> list[StreamFrame]:
        """Emit every buffered frame (trial end or idle timeout) and end the trial.

        Returns:
            The buffered frames, oldest first (the backward pass starts at rest on the last
            pushed frame, as offline at a trial end). The last emitted frame stays the rate
            limiter's reference for the next trial.
        """
        out: list[StreamFrame] = []
        if len(self._theta):
            backward = self._backward(self._theta.view(), self._emitted)[::-1]
            for forward, back in zip(self._forward.view(), backward, strict=True):
                out.append(self._emit(forward, back))
        self._start_trial()
        return out

    def _extended(self, held: FloatArray) -> FloatArray:
        """``held`` and ``P = options.predict_frames`` frames beyond it that continue its
        newest step, clipped into the position limits (``held`` itself with P = 0 or fewer
        than two frames)."""
        steps = self._predict_steps
        if steps.size == 0 or len(held) < 2:
            return held
        ahead = held[-1] + steps * (held[-1] - held[-2])
        return np.vstack((held, np.clip(ahead, self._lo, self._hi)))

    def _backward(self, held: FloatArray, oldest: int) -> FloatArray:
        """The backward pass over ``held`` (oldest first, the trial's frame ``oldest``), in
        reversed time, at rest by the trial's first frame."""
        rest = np.full(self.limits.size, float(oldest))
        return tracking_pass(
            held[::-1], self._k, self._damping, self._vmax, self._amax, self._lo, self._hi, rest
        )

    def _emit(self, forward: FloatArray, backward: FloatArray) -> StreamFrame:
        if self._last_out is None:  # the first frame: nothing to rate-limit against
            value = 0.5 * (forward + backward)
            final = np.clip(value, self._lo, self._hi)
            self.clamped += final != value
            qd = np.zeros_like(final)
            self._last_step = np.zeros_like(final)
        else:
            final, qd = _rate_limit(
                forward, backward, self._last_out, self._last_step, self._vmax, self._amax,
                self._lo, self._hi, self._rate, self.rate_limited, self.clamped,
            )  # fmt: skip
            self._last_step = final - self._last_out
        self._last_out = final
        self._emitted += 1
        self.frames_out += 1
        return StreamFrame(self._stamps.popleft(), final, qd)
