"""The streaming retargeter's lookahead buffer (:class:`_Buffer`: the pushed frames not yet
emitted) and what each group remembers between emitted frames (:class:`_GroupState`), for
:class:`retarget_core.streaming.StreamingRetargeter`.

The decisions are the batch's (:func:`retarget_core.tracks.solve_group`), taken on what the
buffer shows:

* a run's solution track is chosen on its frames in the buffer when its first frame is
  emitted (at most ``options.track_window`` of them), and its 2π offsets as in the batch;
  later frames continue it;
* a singular period is planned when its first frame is emitted if the frame after it is
  in the buffer (or the trial has ended): the batch's interpolation, constraint and the next
  run's start;
* otherwise (a period longer than the buffer) its frames follow the causal rule
  (:func:`retarget_core.singular.causal_frame`: σ exact, φ2 measured on the side it was, τ
  following its measurement with a gain that vanishes at the singularity) until its end
  comes into view; the frames left are then planned from the last output
  frame to the next run, so the output stays continuous.
"""

from __future__ import annotations

import copy
from typing import Any

import numpy as np
import numpy.typing as npt

from .euler import choose_track, nearest, sum_or_difference, track_values, wrap
from .options import RetargetOptions
from .results import RawFrames
from .robot import GroupKinematics
from .singular import causal_frame, causal_start, fill_period, next_start

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]


class _Buffer:
    """Pushed frames not yet emitted: the rows of :class:`RawFrames` in growable arrays
    (index 0 = the oldest frame, number ``base`` of the trial), tags and bones."""

    def __init__(self) -> None:
        self.base = 0
        self.count = 0
        self._start = 0
        self._euler: FloatArray = np.empty((0, 0, 3))
        self._hinge: FloatArray = np.empty((0, 0))
        self._near: BoolArray = np.empty((0, 0), dtype=bool)
        self._eps: FloatArray = np.empty((0, 0))
        self._rot: FloatArray = np.empty((0, 0, 3, 3))
        self._bound3: FloatArray = np.empty((0, 0))  # step bound into each row, 3-DOF groups
        self._boundh: FloatArray = np.empty((0, 0))  # and hinges [rad]
        self._hot3: BoolArray = np.empty((0, 0), dtype=bool)  # raw step beyond the bound
        self._hoth: BoolArray = np.empty((0, 0), dtype=bool)
        self.tags: list[object] = []
        self.bones: list[FloatArray] = []

    def __len__(self) -> int:
        return self.count

    def append(self, raw: RawFrames, tag: object) -> None:
        n = raw.frames
        end = self._start + self.count
        if end + n > self._euler.shape[0] or self._euler.shape[1:] != raw.euler.shape[1:]:
            cap = max(64, 2 * (self.count + n))
            self._euler = self._grow(self._euler, raw.euler, cap)
            self._hinge = self._grow(self._hinge, raw.hinge, cap)
            self._near = self._grow(self._near, raw.near, cap)
            self._eps = self._grow(self._eps, raw.eps, cap)
            self._rot = self._grow(self._rot, raw.rot, cap)
            self._bound3 = self._grow(self._bound3, raw.eps, cap)
            self._boundh = self._grow(self._boundh, raw.hinge, cap)
            self._hot3 = self._grow(self._hot3, raw.near, cap)
            self._hoth = self._grow(self._hoth, raw.hinge.astype(bool), cap)
            self._start, end = 0, self.count
        self._euler[end : end + n] = raw.euler
        self._hinge[end : end + n] = raw.hinge
        self._near[end : end + n] = raw.near
        self._eps[end : end + n] = raw.eps
        self._rot[end : end + n] = raw.rot
        self.count += n
        self.tags.extend([tag] * n)
        self.bones.extend(raw.bones)

    def _grow(self, old: npt.NDArray[Any], new: npt.NDArray[Any], cap: int) -> npt.NDArray[Any]:
        out = np.empty((cap,) + new.shape[1:], dtype=new.dtype)
        if self.count:
            out[: self.count] = old[self._start : self._start + self.count]
        return out

    def pop(self) -> None:
        self._start += 1
        self.count -= 1
        self.base += 1
        del self.tags[0]
        del self.bones[0]

    def euler(self, start: int, stop: int) -> FloatArray:
        """``(stop − start, G3, 3)`` view of the buffered frames ``start:stop``."""
        return self._euler[self._start + start : self._start + stop]

    def hinge(self, j: int) -> FloatArray:
        row: FloatArray = self._hinge[self._start + j]
        return row

    def near(self, start: int, stop: int) -> BoolArray:
        return self._near[self._start + start : self._start + stop]

    def eps(self, j: int) -> FloatArray:
        row: FloatArray = self._eps[self._start + j]
        return row

    def rows(self, start: int, stop: int) -> slice:
        """The storage rows of the buffered frames ``start:stop``."""
        return slice(self._start + start, self._start + stop)

    def view(self, offset: int, count: int) -> _Buffer:
        """The buffered frames ``offset:count`` as a buffer of their own (sharing the arrays;
        for reading only: the step bound's look at what the solver will emit)."""
        out = copy.copy(self)
        out._start += offset
        out.base += offset
        out.count = count - offset
        return out


class _GroupState:
    """What one group remembers between emitted frames.

    Args:
        grp: The group.
        slot: ``(is_hinge, column)`` of the group in the buffered rows.
        options: Threshold and middle-angle rule.
    """

    def __init__(
        self, grp: GroupKinematics, slot: tuple[bool, int], options: RetargetOptions
    ) -> None:
        self.grp = grp
        self.is_hinge, self.k = slot
        self.threshold = options.singular_threshold
        self.middle = options.singular_middle
        self.track_window = options.track_window
        self.last: FloatArray | None = None  # last output (φ)
        self.last_raw: FloatArray | None = None  # raw values on the run's track at last frame
        self.track = 0
        self.mode = 'none'  # 'run' | 'plan' | 'causal' | 'none'
        self.plan: FloatArray | None = None
        self.plan_start = 0
        self.plan_end = 0
        self.pending: tuple[int, FloatArray] | None = None
        self.eps_last = 1.0
        self.sig_last = 0.0

    # --- this group's buffered values ---
    def _a(self, buf: _Buffer, j: int) -> FloatArray:
        row: FloatArray = buf.euler(j, j + 1)[0, self.k]
        return row

    def _near(self, buf: _Buffer, j: int) -> bool:
        return bool(buf.near(j, j + 1)[0, self.k])

    def _eps(self, buf: _Buffer, j: int) -> float:
        return float(buf.eps(j)[self.k])

    def _stack(self, buf: _Buffer, start: int, stop: int) -> FloatArray:
        return np.array(buf.euler(start, stop)[:, self.k])

    # --- emission ---
    def reads_only_oldest(self, base: int, near0: bool) -> bool:
        """Whether :meth:`emit` of the oldest buffered frame (number ``base``, ``near0`` this
        group's singularity) reads nothing of the frames after it: the branches of
        :meth:`emit` and :meth:`_run_frame` that use frame 0 alone (or a plan made before)."""
        if self.is_hinge:
            return True
        if self.mode == 'plan' and self.plan is not None and base < self.plan_end:
            return True
        if near0:
            return False
        continuing = self.mode == 'run' and self.last is not None and self.last_raw is not None
        return continuing or self.pending is not None

    def emit(self, buf: _Buffer, ended: bool, near0: bool) -> FloatArray:
        """The output (φ coordinates) of the oldest buffered frame ``buf.base``, which is
        ``near0`` this group's singularity."""
        grp = self.grp
        if self.is_hinge:
            h = buf.hinge(0)[self.k : self.k + 1]
            if self.last is None or self.last_raw is None:
                out = nearest(h, grp.mid)
            else:
                out = self.last + wrap(h - self.last_raw)
            self.last, self.last_raw = out, h
            return out
        a = self._a(buf, 0)
        if self.mode == 'plan' and self.plan is not None and buf.base < self.plan_end:
            out = self.plan[buf.base - self.plan_start]
        elif not near0:
            out = self._run_frame(buf, a)
        else:
            eps0 = self._eps(buf, 0)
            stop = 1
            near, n = buf.near(0, len(buf))[:, self.k], len(buf)
            while stop < n and near[stop] and self._eps(buf, stop) == eps0:
                stop += 1
            if stop < len(buf) or ended:
                out = self._plan(buf, stop)
            else:
                out = self._causal(a, eps0)
        self.last = out
        if near0:
            self.eps_last = self._eps(buf, 0)
            self.sig_last = float(sum_or_difference(a, self.eps_last))
        return out

    def _judged(self, start: int, stop: int) -> int:
        """End of the buffered frames a run starting at ``start`` is judged on."""
        return stop if self.track_window is None else min(stop, start + self.track_window)

    def _run_stop(self, buf: _Buffer, start: int) -> int:
        """End (exclusive) of the non-singular run starting at ``start``, within the buffer."""
        later = np.flatnonzero(buf.near(start + 1, len(buf))[:, self.k])
        return start + 1 + int(later[0]) if later.size else len(buf)

    def _run_frame(self, buf: _Buffer, a: FloatArray) -> FloatArray:
        grp = self.grp
        if self.mode == 'run' and self.last is not None and self.last_raw is not None:
            vals = track_values(a, self.track)
            out = self.last + wrap(vals - self.last_raw)
        else:
            if self.pending is not None:
                self.track, out = self.pending
                self.pending = None
            else:
                stop = self._judged(0, self._run_stop(buf, 0))
                self.track = choose_track(self._stack(buf, 0, stop), grp.mid, grp.half)
                first = track_values(a, self.track)
                if self.last is None:
                    out = nearest(first, grp.mid)
                else:  # after a period emitted by the causal rule
                    sigma_last = float(self.last[0] + self.eps_last * self.last[2])
                    out = next_start(self.last, sigma_last, self.sig_last, first, self.eps_last)
            vals = track_values(a, self.track)
            self.mode = 'run'
        self.last_raw = vals
        return out

    def _plan(self, buf: _Buffer, stop: int) -> FloatArray:
        grp = self.grp
        nxt = None
        track = 0
        if stop < len(buf) and not self._near(buf, stop):
            end = self._judged(stop, self._run_stop(buf, stop))
            track = choose_track(self._stack(buf, stop, end), grp.mid, grp.half)
            nxt = track_values(self._a(buf, stop), track)
        plan, start = fill_period(
            self._stack(buf, 0, stop),
            self._eps(buf, 0),
            self.last,
            nxt,
            grp.mid,
            grp.half,
            self.threshold,
            self.middle,
        )
        self.pending = (track, start) if nxt is not None and start is not None else None
        self.plan, self.plan_start, self.plan_end = plan, buf.base, buf.base + stop
        self.mode = 'plan'
        return np.asarray(plan[0], dtype=np.float64)

    def _causal(self, a: FloatArray, eps: float) -> FloatArray:
        self.mode = 'causal'
        if self.last is None:
            return causal_start(a, self.grp.mid, self.grp.half)
        return causal_frame(a, eps, self.last, self.threshold)
