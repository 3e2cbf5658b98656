"""What both streaming filters share: the emitted frame, the buffer, the input checks, the
pending stamps and the lookahead (package docstring), and :func:`run_stream`."""

from __future__ import annotations

from collections import deque
from collections.abc import Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numba
import numpy as np
import numpy.typing as npt

from humanoid_description.limits import LimitArrays
from limit_filters.errors import LimitFiltersError
from limit_filters.joint_limit_scaling import as_trajectory

if TYPE_CHECKING:
    from .scaler import StreamingJointLimitScaler
    from .velocity import StreamingVelocityLimiter

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

# Argument types of the compiled steps (compiled at import, cached on disk).
_F1, _F2, _I1 = numba.float64[:], numba.float64[:, :], numba.int64[:]
_S1, _B1 = numba.int8[:], numba.boolean[:]
_F1_PAIR = numba.types.UniTuple(_F1, 2)  # type: ignore[no-untyped-call]
_F_PAIR = numba.types.UniTuple(numba.float64, 2)  # type: ignore[no-untyped-call]


@dataclass(frozen=True)
class StreamFrame:
    """One emitted frame.

    Attributes:
        stamp: The stamp of the input frame it came from [ns], unchanged.
        q: ``(J,)`` positions [rad], in the joint order of the filter's ``limits.names``.
        qd: ``(J,)`` velocities [rad/s] (velocity limiter: the backward difference to the
            previous emitted frame times f, 0 for the first frame ever emitted or after
            :meth:`StreamingVelocityLimiter.reset`); ``None`` from the joint-limit scaler.
    """

    stamp: int
    q: FloatArray
    qd: FloatArray | None = None


class _Buffer:
    """Rows appended at the end, dropped at the front; a contiguous view of what is held."""

    def __init__(self, width: int, capacity: int = 64) -> None:
        self._data = np.empty((max(capacity, 4), width))
        self._start = 0
        self._end = 0

    def __len__(self) -> int:
        return self._end - self._start

    def append(self, row: FloatArray) -> None:
        if self._end == self._data.shape[0]:
            held = self._end - self._start
            if held * 2 > self._data.shape[0]:
                grown = np.empty((self._data.shape[0] * 2, self._data.shape[1]))
                grown[:held] = self._data[self._start : self._end]
                self._data = grown
            else:
                self._data[:held] = self._data[self._start : self._end]
            self._start, self._end = 0, held
        self._data[self._end] = row
        self._end += 1

    def pop_front(self) -> None:
        self._start += 1
        if self._start == self._end:
            self._start = self._end = 0

    def clear(self) -> None:
        self._start = self._end = 0

    def view(self) -> FloatArray:
        return self._data[self._start : self._end]


class _StreamBase:
    """Input checks, the pending stamps and the lookahead shared by both filters."""

    def __init__(self, limits: LimitArrays, lookahead: int) -> None:
        self.limits = limits
        self.lookahead = lookahead
        # writable copies: the compiled steps are compiled for writable arrays
        self._lo = limits.min_position.copy()
        self._hi = limits.max_position.copy()
        self._stamps: deque[int] = deque()
        self._last_stamp: int | None = None
        self.frames_in = 0
        self.frames_out = 0

    @property
    def lookahead_frames(self) -> int:
        """The lookahead L [frames]: the latency this filter adds."""
        return self.lookahead

    @property
    def pending(self) -> int:
        """Frames pushed but not emitted yet."""
        return len(self._stamps)

    def _check(self, stamp: int, q: npt.ArrayLike) -> FloatArray:
        if isinstance(stamp, bool) or not isinstance(stamp, int | np.integer):
            raise LimitFiltersError(f'stamp: expected an integer [ns], got {stamp!r}')
        row = np.asarray(q, dtype=np.float64)
        if row.shape != (self.limits.size,):
            raise LimitFiltersError(
                f'frame {int(stamp)}: expected {self.limits.size} positions, got shape {row.shape}'
            )
        bad = ~np.isfinite(row)
        if bad.any():
            name = self.limits.names[int(np.flatnonzero(bad)[0])]
            raise LimitFiltersError(f'frame {int(stamp)}: joint {name!r} is not finite')
        if self._last_stamp is not None and stamp <= self._last_stamp:
            raise LimitFiltersError(
                f'frame {int(stamp)}: stamp not after the previous frame ({self._last_stamp})'
            )
        return row.copy()

    def _accept(self, stamp: int) -> None:
        self._stamps.append(int(stamp))
        self._last_stamp = int(stamp)
        self.frames_in += 1


def run_stream(
    stream: StreamingJointLimitScaler | StreamingVelocityLimiter,
    stamps: Iterable[int],
    q: npt.ArrayLike,
) -> tuple[IntArray, FloatArray, FloatArray | None]:
    """Push a whole trial through a stream and flush it.

    Args:
        stream: A streaming filter.
        stamps: ``(N,)`` stamps [ns], increasing.
        q: ``(N, J)`` positions [rad], columns ``stream.limits.names``.

    Returns:
        ``(stamps, q, qd)`` of the emitted frames: ``(N,)``, ``(N, J)`` [rad] and ``(N, J)``
        [rad/s] (``None`` from the joint-limit scaler).
    """
    theta = as_trajectory(q, stream.limits.size)
    frames: list[StreamFrame] = []
    for stamp, row in zip(stamps, theta, strict=True):
        frames.extend(stream.push(int(stamp), row))
    frames.extend(stream.flush())
    out_stamps = np.array([f.stamp for f in frames], dtype=np.int64)
    out_q = np.array([f.q for f in frames], dtype=np.float64).reshape(len(frames), theta.shape[1])
    if frames and frames[0].qd is not None:
        out_qd = np.array([f.qd for f in frames], dtype=np.float64)
        return out_stamps, out_q, out_qd
    return out_stamps, out_q, None
