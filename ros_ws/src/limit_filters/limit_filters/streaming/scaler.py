"""Streaming joint-limit scaler (:class:`StreamingJointLimitScaler`, SPEC §2.2).

Per scaling domain (a ``local`` joint, or a ``coupled`` group), when frame ``i`` is emitted
with frames ``i..j`` (``j = i + L``) visible:

* *idle*: if no visible excursion's expanded segment reaches frame ``i − 1`` and frame ``i``
  is inside the limits, frame ``i`` is unchanged. Otherwise a segment starts at anchor
  ``a = i − 1`` (the last emitted frame, pivot = its emitted value; ``a = 0`` with the pivot
  clipped into the limits at a trial start). If the merged segment's end ``b`` is visible
  (every excursion in it has ended and ``b <= j``), the segment is *planned* exactly as
  offline (same extremes, pivots, factors and blend) and frames ``a+1..b`` are emitted from
  the plan. This equals the offline result when every merged segment ``[a, b]`` fits the
  buffer by the time frame ``a + 1`` is emitted, ``b − a <= L + 1`` (for a lone excursion of
  ``ℓ + 1`` frames: ``ℓ + 2·ceil(m·ℓ) <= L + 1``). Planned frames are offline's arithmetic,
  with its few steps faster than below and outputs off the side band (a merged segment that
  swings from one limit to the other).
* **fallback** (*open*), when the segment's end is not visible — an excursion longer than the
  buffer: scale toward the limit about a pivot that starts at the last emitted frame,
  ``y_i = c_i + S_i (θ_i − c_i)``, with the pivot and the factor moved only at bounded rates
  (``v = max_velocity / f`` per joint, ``ρ = 1 / (recovery_s · f)``):

  - *pivot*: ``c_i`` = ``c_{i−1}`` clipped into the input's **side band**
    ``[min(m, θ_i − h), max(m, θ_i + h)]`` (``m``, ``h`` the middle and half-width of the
    range): it follows the input only as far as needed to stay within half the range of it,
    and on its half of the range while it is beyond a limit (moves at most ``|Δθ_i|``);
  - *held factors* per side: ``H↑_i = min(H↑_{i−1} + ρ', min over visible frames above the
    upper limit of the factor each needs about c_i)`` with ``ρ' = 0`` while ``θ_i`` itself
    is above it, else ``ρ`` (likewise ``H↓`` below): the factor an excursion needed is held
    until it ends, as offline holds one factor over a segment, and then recovers;
  - *factor*: ``S_i = min(H↑_i, H↓_i)`` moved from ``S_{i−1}`` by at most ``δ_i`` (and up by
    at most ``ρ``), ``δ_i = min over members of (v + (1 − S_{i−1}) (|Δθ_i| − |Δc_i|)) /
    (|θ_{i−1} − c_{i−1}| + |Δθ_i| − |Δc_i|)``, clipped to [0, 1].

  Guarantees (tested on every fallback frame, for every L): ``|y_i − y_{i−1}| <= |θ_i −
  θ_{i−1}| + v`` (``S Δθ + (1 − S) Δc + ΔS (θ_{i−1} − c_{i−1})``: each term bounded above,
  and the final clip never lengthens a step); ``y_i`` in the side band of ``θ_i`` (a convex
  combination of ``θ_i`` and ``c_i``, both in it) — an input beyond a limit gives an output
  in that half of the range; inside the limits (the final clip, which holds a frame at the
  limit while ``S`` is still falling towards what a new extreme needs). At the opening ``S``
  is 1 if the last emitted frame was its input unchanged (the factor is then free to drop at
  once: the output does not move), else 0 (the output starts at that frame). When ``S`` is
  back at 1 the domain is idle again. A coupled group shares one ``S`` (least held factor,
  least ``δ`` over its members), each member about its own pivot.
* ``global`` joints use the affine map of the range seen so far (buffer included), which
  jumps when a new extreme arrives; ``clamp`` joints are clipped.

Every emitted frame is finally clipped to the position limits (counted).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np
import numpy.typing as npt

from humanoid_description.limits import LimitArrays
from limit_filters.joint_limit_scaling import (
    domains,
    excursions,
    global_map,
    margin_frames,
    scale_joint_limits,
    segment_plan,
)
from limit_filters.limits import ScalerOptions
from limit_filters.velocity_limiting import per_frame_speed

from .base import (
    _B1,
    _F1,
    _F2,
    _F_PAIR,
    _I1,
    _S1,
    FloatArray,
    IntArray,
    StreamFrame,
    _Buffer,
    _StreamBase,
)

#: Segment states of a scaling domain (plain ints: compared per domain and frame).
_IDLE, _PLANNED, _OPEN = 0, 1, 2


# The scaler's per-frame step is compiled (numba), as the velocity limiter's pass is: in numpy
# it was ~20 small array calls and a Python loop over the domains per frame, the largest
# share of a stage's work in the live graph. The arithmetic is the offline building blocks'
# (pivot_scale, blend_factor, blend_apply, np.clip), operation for operation, so results are
# bitwise those of the numpy form. Domain d holds the columns cols[members[d]:members[d+1]].
@numba.njit(
    _I1(_F2, _F1, _F1, _S1, _I1, _I1),
    cache=True,
    nogil=True,
)
def _idle_near(
    head: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
    state: npt.NDArray[np.int8],
    members: IntArray,
    cols: IntArray,
) -> IntArray:
    """The idle domains with a joint outside the limits in one of the frames ``head``."""
    found = np.empty(members.size - 1, dtype=np.int64)
    count = 0
    for d in range(members.size - 1):
        if state[cols[members[d]]] != _IDLE:
            continue
        near = False
        for k in range(members[d], members[d + 1]):
            j = cols[k]
            for i in range(head.shape[0]):
                if head[i, j] > hi[j] or head[i, j] < lo[j]:
                    near = True
                    break
            if near:
                break
        if near:
            found[count] = d
            count += 1
    return found[:count]


@numba.njit(_F_PAIR(numba.float64, numba.float64, numba.float64), cache=True, nogil=True)
def _side_band(theta: float, lo: float, hi: float) -> tuple[float, float]:
    """The side band of an input ``θ``: ``[min(m, θ − h), max(m, θ + h)]`` with the range's
    middle ``m`` and half-width ``h`` (the whole line for a joint without two limits)."""
    if not (np.isfinite(lo) and np.isfinite(hi)):
        return -np.inf, np.inf
    middle, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
    return min(middle, theta - half), max(middle, theta + half)


@numba.njit(
    numba.float64(numba.float64, numba.float64, numba.float64, numba.float64),
    cache=True,
    nogil=True,
)
def _need(theta: float, pivot: float, lo: float, hi: float) -> float:
    """The largest factor in [0, 1] that brings ``θ`` inside ``[lo, hi]`` about ``pivot``."""
    if theta > hi:
        need = (hi - pivot) / (theta - pivot) if theta > pivot else 0.0
    elif theta < lo:
        need = (pivot - lo) / (pivot - theta) if theta < pivot else 0.0
    else:
        return 1.0
    return min(max(need, 0.0), 1.0)


@numba.njit(
    _F1(
        _F2,
        numba.int64,
        _F1,
        _F1,
        _F1,
        _S1,
        _I1,
        _I1,
        _F1,
        _F1,
        _F1,
        _F1,
        _F1,
        _I1,
        _I1,
        _B1,
        _F1,
        _F2,
        numba.float64,
        _F1,
        _F1,
        _I1,
        _I1,
    ),
    cache=True,
    nogil=True,
)
def _scale_frame(
    window: FloatArray,
    index: int,
    value: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
    state: npt.NDArray[np.int8],
    start: IntArray,
    end: IntArray,
    c0: FloatArray,
    c1: FloatArray,
    s0: FloatArray,
    s1: FloatArray,
    pivot: FloatArray,
    members: IntArray,
    cols: IntArray,
    coupled: npt.NDArray[np.bool_],
    scale: FloatArray,
    held: FloatArray,
    recovery: float,
    previous: FloatArray,
    speed: FloatArray,
    fallback: IntArray,
    clamped: IntArray,
) -> FloatArray:
    """Frame ``index`` (``window[0]``) of the planned and open domains into ``value``, then the
    final clip; advances the states, fallback pivots and factors, counts fallback and clamped
    frames. ``previous`` is the input frame before it, ``speed`` the speed limits [rad/frame].
    """
    theta = window[0]
    for d in range(members.size - 1):
        first, stop = members[d], members[d + 1]
        mode = state[cols[first]]
        if mode == _PLANNED:  # the offline blend: S = (1 − w) S0 + w S1, least of a group
            a, b = start[cols[first]], end[cols[first]]  # a domain's segment is shared
            w = (index - a) / (b - a) if b > a else 0.0
            least = np.inf
            if coupled[d]:
                for k in range(first, stop):
                    least = min(least, (1.0 - w) * s0[cols[k]] + w * s1[cols[k]])
            for k in range(first, stop):
                j = cols[k]
                factor = least if coupled[d] else (1.0 - w) * s0[j] + w * s1[j]
                offset = (1.0 - w) * c0[j] + w * c1[j]
                value[j] = factor * (theta[j] - offset) + offset
                if b <= index:
                    state[j] = _IDLE
        elif mode == _OPEN:  # the fallback: y = c + S (θ − c), c and S moved at bounded rates
            # Each pivot is kept in the side band of its input (it moves at most |Δθ|); δ is
            # how far S may move so that no member's output moves more than |Δθ| + v.
            rate = np.inf
            for k in range(first, stop):
                j = cols[k]
                low, high = _side_band(theta[j], lo[j], hi[j])
                moved = min(max(pivot[j], low), high)
                shift = abs(moved - pivot[j])
                step = abs(theta[j] - previous[j])
                room = max(speed[j] + (1.0 - scale[d]) * (step - shift), 0.0)
                span = abs(previous[j] - pivot[j]) + step - shift
                if span * rate > room:
                    rate = room / span
                pivot[j] = moved
            # The held factors of the upper and the lower side: the least factor any visible
            # frame beyond that limit needs about its pivot, held while this frame is beyond
            # it, else rising at most ρ per frame. S follows the lesser within ±δ, rising at
            # most ρ.
            for side in range(2):
                beyond = False
                least = 1.0
                for k in range(first, stop):
                    j = cols[k]
                    for i in range(window.shape[0]):
                        x = window[i, j]
                        if (x > hi[j]) if side == 0 else (x < lo[j]):
                            beyond = beyond or i == 0
                            least = min(least, _need(x, pivot[j], lo[j], hi[j]))
                held[d, side] = min(least, held[d, side] + (0.0 if beyond else recovery))
            target = min(held[d, 0], held[d, 1])
            factor = min(max(target, scale[d] - rate), scale[d] + min(rate, recovery))
            factor = min(max(factor, 0.0), 1.0)
            scale[d] = factor
            for k in range(first, stop):
                j = cols[k]
                fallback[j] += 1
                if factor >= 1.0:
                    state[j] = _IDLE  # recovered: unchanged from now on
                else:
                    value[j] = pivot[j] + factor * (theta[j] - pivot[j])
    result = np.empty_like(value)
    for j in range(value.size):  # np.clip's order: max with lo, then min with hi
        bounded = value[j] if value[j] > lo[j] else lo[j]
        result[j] = bounded if bounded < hi[j] else hi[j]
        if result[j] != value[j]:
            clamped[j] += 1
    return result


@dataclass(frozen=True)
class _Domain:
    """One scaling domain (a local joint, or a coupled group): its number and columns."""

    number: int
    columns: npt.NDArray[np.intp]


class StreamingJointLimitScaler(_StreamBase):
    """SPEC §2.2 with a lookahead of L frames and the fallback of the module docstring.

    Args:
        limits: Position limits; ``q`` columns are ``limits.names``.
        options: Margin, modes, coupled groups, lookahead, rate and the fallback's recovery
            time (default :class:`~limit_filters.limits.ScalerOptions`).

    Attributes:
        clamped: ``(J,)`` frames the final clamp changed.
        fallback: ``(J,)`` frames emitted by the fallback rule.
        planned: ``(J,)`` segments planned from a fully visible segment.
        late: ``(J,)`` of those, how many started after their offline anchor (seen late).
    """

    def __init__(self, limits: LimitArrays, options: ScalerOptions | None = None) -> None:
        options = options if options is not None else ScalerOptions()
        super().__init__(limits, options.lookahead_frames)
        self.options = options
        joints = limits.size
        self._modes, self._groups = options.resolve(limits.names)
        self._margin = options.margin
        self._recovery = 1.0 / (options.recovery_s * options.rate_hz)
        self._speed = per_frame_speed(limits.max_velocity, options.rate_hz, joints)
        self._globals = np.array(
            [j for j, mode in enumerate(self._modes) if mode == 'global'], dtype=np.intp
        )
        found = domains(self._modes, self._groups)
        self._domains = [
            _Domain(d, np.array(cols, dtype=np.intp)) for d, (cols, _) in enumerate(found)
        ]
        # The domains for the compiled frame step: domain d holds the columns
        # member_cols[members[d]:members[d + 1]]; its fallback factor is scale[d].
        self._members = np.cumsum([0] + [len(cols) for cols, _ in found]).astype(np.int64)
        self._member_cols = np.array([j for cols, _ in found for j in cols], dtype=np.int64)
        self._is_coupled = np.array([coupled for _, coupled in found], dtype=np.bool_)
        self._scale = np.ones(len(found))
        self._held = np.ones((len(found), 2))  # the held factors of the upper, lower side
        self._reaches: dict[int, int] = {}
        self._theta = _Buffer(joints)
        # Per column: the state of its domain, and the plan or fallback pivot it uses.
        self._state = np.zeros(joints, dtype=np.int8)
        self._start = np.zeros(joints, dtype=np.int64)
        self._end = np.zeros(joints, dtype=np.int64)
        self._c0 = np.zeros(joints)
        self._c1 = np.zeros(joints)
        self._s0 = np.ones(joints)
        self._s1 = np.ones(joints)
        self._pivot = np.zeros(joints)
        self.clamped = np.zeros(joints, dtype=np.int64)
        self.fallback = np.zeros(joints, dtype=np.int64)
        self.planned = np.zeros(joints, dtype=np.int64)
        self.late = np.zeros(joints, dtype=np.int64)
        self._start_trial()

    def _start_trial(self) -> None:
        self._theta.clear()
        self._stamps.clear()
        self._last_stamp = None
        self._emitted = 0
        self._prev_in: FloatArray | None = None
        self._prev_out: FloatArray | None = None
        self._peak = np.full(self.limits.size, -math.inf)
        self._trough = np.full(self.limits.size, math.inf)
        self._state[:] = _IDLE

    def reset(self) -> None:
        """Drop the buffer and every segment state (the next push starts a new trial)."""
        self._start_trial()

    def push(self, stamp: int, q: npt.ArrayLike) -> list[StreamFrame]:
        """Add one frame; return the frames that became final (one once ``L`` are buffered).

        Args:
            stamp: The frame's stamp [ns], after the previous frame's in this trial.
            q: ``(J,)`` positions [rad], columns ``limits.names``, finite.

        Returns:
            The emitted frames (``qd`` is ``None``), oldest first: ``[]`` while the buffer
            fills, then exactly the frame pushed ``L`` pushes ago.

        Raises:
            LimitFiltersError: Bad stamp, shape or a non-finite value; nothing is changed.
        """
        theta = self._check(stamp, q)
        self._accept(stamp)
        self._theta.append(theta)
        np.maximum(self._peak, theta, out=self._peak)
        np.minimum(self._trough, theta, out=self._trough)
        if len(self._theta) <= self.lookahead:
            return []
        return [self._emit(final=False)]

    def flush(self) -> list[StreamFrame]:
        """Emit every buffered frame (trial end or idle timeout) and end the trial.

        Returns:
            The buffered frames, oldest first. If none of the trial was emitted yet (the
            trial fits in the lookahead), they are the offline result of the whole trial.
        """
        out: list[StreamFrame] = []
        if len(self._theta) and self._emitted == 0:
            scaled, report = scale_joint_limits(
                self._theta.view(),
                self._lo,
                self._hi,
                margin=self._margin,
                modes=self._modes,
                groups=self._groups,
            )
            self.clamped += report.clamped
            for row in scaled:
                out.append(StreamFrame(self._stamps.popleft(), row.copy()))
                self.frames_out += 1
        else:
            while len(self._theta):
                out.append(self._emit(final=True))
        self._start_trial()
        return out

    # - emission -
    def _emit(self, final: bool) -> StreamFrame:
        window = self._theta.view()
        theta = window[0]
        index = self._emitted
        lo, hi = self._lo, self._hi
        value = theta.copy()
        if self._globals.size:
            g = self._globals
            g = g[(self._peak[g] > hi[g]) | (self._trough[g] < lo[g])]
            scale, centre, target = global_map(self._peak[g], self._trough[g], lo[g], hi[g])
            value[g] = scale * (theta[g] - centre) + target
        # An idle domain can start a segment at this frame only if one of its joints leaves
        # the limits within the largest margin a visible excursion can have.
        head = window[: self._reach(window.shape[0])]
        for d in _idle_near(head, lo, hi, self._state, self._members, self._member_cols):
            self._idle(self._domains[d], window, index, final)
        result = _scale_frame(
            window, index, value, lo, hi, self._state, self._start, self._end, self._c0,
            self._c1, self._s0, self._s1, self._pivot, self._members, self._member_cols,
            self._is_coupled, self._scale, self._held, self._recovery,
            theta if self._prev_in is None else self._prev_in, self._speed,
            self.fallback, self.clamped,
        )  # fmt: skip
        self._prev_in = theta.copy()
        self._prev_out = result
        self._emitted += 1
        self._theta.pop_front()
        self.frames_out += 1
        return StreamFrame(self._stamps.popleft(), result)

    def _reach(self, frames: int) -> int:
        """The largest margin an excursion visible in ``frames`` frames can have [frames]."""
        reach = self._reaches.get(frames)
        if reach is None:
            reach = self._reaches[frames] = int(margin_frames(frames - 1, self._margin))
        return reach

    def _idle(self, domain: _Domain, window: FloatArray, index: int, final: bool) -> None:
        """Decide, at an idle domain, whether frame ``index`` starts a segment, and which."""
        cols = domain.columns
        lo, hi = self._lo[cols], self._hi[cols]
        block = window[:, cols]
        last = block.shape[0] - 1
        _, i0, i1 = excursions(block, lo, hi)
        pad = margin_frames(i1 - i0, self._margin)
        starts: list[int] = []
        ends: list[float] = []
        for r0, r1, m in zip(i0.tolist(), i1.tolist(), pad.tolist(), strict=True):
            starts.append(r0 - m)
            if r1 == last and not final:
                ends.append(math.inf)  # still outside at the newest frame: end unknown
            else:
                ends.append(min(r1 + m, last) if final else r1 + m)
        if not starts:
            return
        order = sorted(range(len(starts)), key=starts.__getitem__)
        first = starts[order[0]]
        if first > -1 and not bool(((block[0] > hi) | (block[0] < lo)).any()):
            return  # frame index is in no visible expanded segment (or is its anchor)
        reach = ends[order[0]]
        for k in order[1:]:
            if starts[k] < reach:
                reach = max(reach, ends[k])
        if index == 0 or self._prev_out is None or self._prev_in is None:
            anchor, pivot0 = index, np.clip(block[0], lo, hi)
            head = block
        else:
            anchor, pivot0 = index - 1, self._prev_out[cols].copy()
            head = np.vstack((self._prev_in[cols][None, :], block))
        if reach <= last:
            end = int(reach)
            pivots = (pivot0, np.clip(block[end], lo, hi))
            s0, s1 = segment_plan(head[: end + 1 + index - anchor], lo, hi, pivots)
            self._state[cols] = _PLANNED
            self._start[cols], self._end[cols] = anchor, index + end
            self._c0[cols], self._c1[cols] = pivots
            self._s0[cols], self._s1[cols] = s0, s1
            self.planned[cols] += 1
            self.late[cols] += int(index > 0 and first < -1)  # offline it started before a
        else:
            self._state[cols] = _OPEN
            self._pivot[cols] = pivot0
            # The map reproduces the last emitted frame: with any S if it was its input
            # unchanged (S = 1, free to drop at once), else only with S = 0 (rising from there).
            before = block[0] if self._prev_in is None else self._prev_in[cols]
            self._scale[domain.number] = 1.0 if bool(np.all(before == pivot0)) else 0.0
            self._held[domain.number] = 1.0
