"""The retargeter frame by frame, with a lookahead buffer (for the ``ik_mapper`` node).

:class:`StreamingRetargeter` computes each pushed frame's per-frame quantities at once
(:meth:`Retargeter.raw`) and emits frame ``i`` when frame ``i + L`` has been pushed (``L`` the
lookahead), or at :meth:`~StreamingRetargeter.flush`. The decisions are the batch's
(:func:`retarget_core.tracks.solve_group`), taken on what the buffer shows
(:mod:`retarget_core.lookahead`).

:meth:`~StreamingRetargeter.release` lets a caller emit frame ``i`` as frame ``i + L``
arrives but *before* computing it, whenever frame ``i``'s output cannot depend on it (every
group continuing a run, inside a planned period, or a hinge): the same frames with the same
values, released sooner by the time one frame's per-frame quantities take.

Source glitches (:mod:`retarget_core.glitch`) are watched for as frames are pushed; one whose
return arrives while its first frame is still buffered is bridged in the buffer, as the
batch does (so a glitch up to L frames long). While a suspect (a jump of more than
``glitch_angle``) waits for its return, its group's buffered rows hold the rotation before
the jump: frames that must go out before the return can be seen are emitted *held* (the
robot does not copy a 180° hand flip it cannot yet tell from a motion), and when the return
comes the rows still buffered are bridged from the held rotation to it (the glitch is then
counted as not repaired, with how many frames were held); the output comes back to the
batch's branch instead of winding by 2π. A suspect with no return within ``glitch_frames``
is a real motion: its rows still buffered get their values back, and the group's track
continues from the frames it emitted held as the batch's does (same 2π offsets), the step
bound taking the output there. Glitches are in :attr:`~StreamingRetargeter.glitches` and
logged (``logging``, warning).

The step bound (:mod:`retarget_core.steps`) runs its forward pass as frames are emitted and
its backward pass over the frames of the buffer that the push before brought (not the
newest, so :meth:`~StreamingRetargeter.release` stays exact): the solver's outputs for them,
the raw track continued where they hold no singular frame, else emitted ahead on a copy of
the solver's state; the mean is clipped to the bound from the last output, so the bound holds
whatever the lookahead. Where nothing binds it costs two small checks per frame.

With a lookahead of at least the trial's length nothing is emitted before :meth:`flush` and
the result equals the batch (tested to 1e-12; to 1e-9 where the step bound binds). With a
shorter lookahead L and ``track_window <= L + 1`` in both, it equals the batch as long as no
singular period is longer than L and the step bound does not bind (the causal rule and the
bound's shorter backward pass are the only other differences; tested).
"""

from __future__ import annotations

import copy
import logging
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from .errors import RetargetConfigError
from .euler import split_xyz, track_values, wrap
from .glitch import Glitch, GlitchWatch, bridge, turn
from .lookahead import _Buffer, _GroupState
from .poses import SegmentPoses
from .retarget import Retargeter
from .steps import backward, step_bounds

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]

_LOG = logging.getLogger(__name__)


@dataclass(frozen=True)
class RetargetFrame:
    """One output frame.

    Attributes:
        index: Frame number since the trial started (0-based, in push order).
        tag: Whatever was pushed with the frame (e.g. its header stamp).
        q: ``(J,)`` joint angles [rad] in :attr:`Retargeter.names` order, limits not applied.
        singular: ``(G,)`` whether each group is in a singular period on this frame.
        bone_dirs: ``(A, B, 3)`` the human's arm bone directions (robot root frame).
        limited: ``(G,)`` whether the step bound changed each group on this frame.
    """

    index: int
    tag: object
    q: FloatArray
    singular: BoolArray
    bone_dirs: FloatArray
    limited: BoolArray | None = None


class StreamingRetargeter:
    """One frame in, frames out, with a lookahead buffer of ``lookahead`` frames.

    Args:
        retargeter: The (batch) retargeter whose maps, calibration and options are used. With
            a ``first_frame`` skeleton map it is calibrated on each trial's first frame.
        lookahead: L >= 0 [frames]: frame i is emitted once frame i + L has been pushed.

    Raises:
        RetargetConfigError: A negative lookahead.
    """

    def __init__(self, retargeter: Retargeter, lookahead: int) -> None:
        if isinstance(lookahead, bool) or not isinstance(lookahead, int) or lookahead < 0:
            raise RetargetConfigError(f'lookahead: expected an integer >= 0, got {lookahead!r}')
        self.lookahead = lookahead
        self._template = retargeter
        #: Source glitches found so far (all trials), repaired unless their return came too
        #: late for the lookahead (:mod:`retarget_core.glitch`).
        self.glitches: list[Glitch] = []
        #: Frames emitted so far (all trials) on which the step bound changed a group.
        self.limited_frames = 0
        self._emitted_hinge: FloatArray = np.empty(0)
        self.reset()

    @property
    def names(self) -> tuple[str, ...]:
        """Robot joint names, the order of :attr:`RetargetFrame.q`."""
        return self._template.names

    @property
    def buffered(self) -> int:
        """Frames pushed but not emitted yet."""
        return len(self._buf)

    def reset(self) -> None:
        """Drop buffered frames and start a new trial (no output for them).

        :attr:`glitches` and :attr:`limited_frames` keep counting across trials."""
        self._rt: Retargeter | None = (
            self._template if self._template.calibration is not None else None
        )
        self._buf = _Buffer()
        opts = self._template.options
        slots = self._template.slots
        self._states = [
            _GroupState(g, slot, opts)
            for g, slot in zip(self._template.groups, slots, strict=True)
        ]
        self._steps = [_StepState() for _ in self._states]
        self._euler_names = self._template.euler_names()
        self._watches = [
            GlitchWatch(opts.glitch_angle, opts.glitch_frames) for _ in self._euler_names
        ]
        self._last_rot: FloatArray | None = None  # the last pushed frame's buffered rows
        self._raw_prev: FloatArray | None = None  # its input rotations as pushed (G3, 3, 3)
        #: Per 3-DOF group: the rows of an open suspect held in the buffer, as pushed
        #: ``(frame, rot, euler, near, eps)``, and the held values ``(rot, euler, near, eps)``.
        self._saved: list[list[tuple[int, FloatArray, FloatArray, bool, float]]] = [
            [] for _ in self._euler_names
        ]
        self._hold_values: list[tuple[FloatArray, FloatArray, bool, float] | None] = [
            None for _ in self._euler_names
        ]
        self._last_euler: FloatArray | None = None
        self._last_hinge: FloatArray | None = None
        self._emitted: tuple[FloatArray, FloatArray] | None = None  # last emitted (rot, euler)

    def push(self, poses: SegmentPoses, tag: object = None) -> list[RetargetFrame]:
        """Add frames (usually one) of the current trial.

        Args:
            poses: Segment world poses, one or more frames.
            tag: Carried to the output frame(s) unchanged.

        Returns:
            The frames that became ready (0 or more), oldest first.

        Raises:
            RetargetInputError: Missing segment or non-finite pose (nothing is buffered then).
        """
        if self._rt is None:
            self._rt = self._template.calibrated(poses)
        raw = self._rt.raw(poses)
        buf = self._buf
        buf.append(raw, tag)
        for r in range(len(buf) - raw.frames, len(buf)):
            self._arrived(r)
        out = []
        while len(buf) > self.lookahead:
            out.append(self._emit(ended=False))
        return out

    # --- per pushed frame: step bounds, glitches ---
    def _arrived(self, r: int) -> None:
        """Bounds and raw-step checks of buffered row ``r`` (just pushed), and the glitch
        watch: a glitch that ends on this frame is repaired in the buffer."""
        buf = self._buf
        rows = buf.rows(r, r + 1)
        rot = buf._rot[rows][0]
        euler = buf._euler[rows][0]
        hinge = buf._hinge[rows][0]
        raw_rot = rot.copy()  # as pushed: a hold below overwrites the buffered row
        if (
            self._last_rot is None
            or self._last_euler is None
            or self._last_hinge is None
            or self._raw_prev is None
        ):
            buf._bound3[rows] = np.inf
            buf._boundh[rows] = np.inf
            buf._hot3[rows] = False
            buf._hoth[rows] = False
        else:
            t3 = self._bounds(r, self._last_rot, self._last_euler, self._last_hinge)
            opts = self._template.options
            index = buf.base + r
            for k in range(len(self._watches)):
                watch = self._watches[k]
                if watch.pending or t3[k] > opts.glitch_angle:
                    was = watch.pending
                    found = watch.step(index, self._raw_prev[k], raw_rot[k])
                    if found is not None:
                        self._repair(k, found[0], index, watch)
                    elif watch.pending:
                        self._hold(k, r, watch)
                    elif was:  # no return within glitch_frames: a real motion
                        self._unhold(k, watch)
        self._last_rot, self._last_euler, self._last_hinge = rot, euler, hinge
        self._raw_prev = raw_rot

    def _bounds(
        self, r: int, prev_rot: FloatArray, prev_euler: FloatArray, prev_hinge: FloatArray
    ) -> FloatArray:
        """Set row ``r``'s step bounds and raw-step flags from the frame before it; returns
        the 3-DOF groups' input rotations into the row [rad]."""
        buf = self._buf
        opts = self._template.options
        rows = buf.rows(r, r + 1)
        t3 = turn(prev_rot, buf._rot[rows][0])
        th = np.abs(wrap(buf._hinge[rows][0] - prev_hinge))
        b3 = step_bounds(t3, opts.step_gain, opts.step_floor, opts.max_step)
        bh = step_bounds(th, opts.step_gain, opts.step_floor, opts.max_step)
        buf._bound3[rows] = b3
        buf._boundh[rows] = bh
        step = np.abs(wrap(buf._euler[rows][0] - prev_euler))
        buf._hot3[rows] = (step > b3[:, None]).any(axis=1)
        buf._hoth[rows] = th > bh
        return np.asarray(t3, dtype=np.float64)

    def _repair(self, k: int, start: int, stop: int, watch: GlitchWatch) -> None:
        """Bridge group column ``k``'s frames ``start:stop`` (trial numbers) in the buffer."""
        buf = self._buf
        rt = self._rt
        name = self._euler_names[k]
        self._saved[k] = []
        self._hold_values[k] = None
        held = max(0, buf.base - start)  # frames already emitted, held
        j0, j1 = max(0, start - buf.base), stop - buf.base
        if j1 > j0 and rt is not None:
            # from the frame before the glitch, or the last emitted (held) frame
            before = buf._rot[buf.rows(j0 - 1, j0)][0, k] if j0 > 0 else self._emitted_rot(k)
            after = buf._rot[buf.rows(j1, j1 + 1)][0, k]
            rows = buf.rows(j0, j1)
            buf._rot[rows, k] = bridge(before, after, j1 - j0)
            split = split_xyz(buf._rot[rows].reshape(-1, 3, 3)).reshape(j1 - j0, -1, 3)
            buf._euler[rows] = split
            buf._near[rows], buf._eps[rows] = rt.marks(split)
            self._rebound(j0, j1)
        self.glitches.append(Glitch(name, start, stop, watch.jump, repaired=held == 0, held=held))
        _LOG.warning('%s', self.glitches[-1].describe())

    def _rebound(self, j0: int, j1: int) -> None:
        """Recompute the step bounds of buffered rows ``j0 .. j1`` (inclusive, as far as
        buffered) from the rows before them, after rows ``j0 .. j1 − 1`` changed."""
        buf = self._buf
        for r in range(j0, min(j1 + 1, len(buf))):
            if r > 0:
                prev = buf.rows(r - 1, r)
                self._bounds(r, buf._rot[prev][0], buf._euler[prev][0], buf._hinge[prev][0])
            elif self._emitted is not None:
                last = self._emitted
                self._bounds(r, last[0], last[1], self._emitted_hinge)

    def _hold(self, k: int, r: int, watch: GlitchWatch) -> None:
        """Group column ``k`` of buffered row ``r`` (inside an open suspect) set to the rotation
        before the suspect's jump, what it was kept for :meth:`_unhold`.

        Until the suspect's return comes (then :meth:`_repair` bridges what is still
        buffered) or its window passes without one (:meth:`_unhold`), the stream emits the
        group as it was before the jump: a hand that flips by 180° in one frame is not a
        motion to copy before it is known to be one."""
        buf = self._buf
        rt = self._rt
        if rt is None or watch.ref is None:
            return
        rows = buf.rows(r, r + 1)
        values = self._hold_values[k]
        if values is None:
            row = np.array(buf._euler[rows])
            row[0, k] = split_xyz(watch.ref[None])[0]
            near, eps = rt.marks(row)
            values = (watch.ref.copy(), row[0, k].copy(), bool(near[0, k]), float(eps[0, k]))
            self._hold_values[k] = values
        index = buf.base + r
        self._saved[k].append(
            (
                index,
                buf._rot[rows][0, k].copy(),
                buf._euler[rows][0, k].copy(),
                bool(buf._near[rows][0, k]),
                float(buf._eps[rows][0, k]),
            )
        )
        buf._rot[rows, k] = values[0]
        buf._euler[rows, k] = values[1]
        buf._near[rows, k] = values[2]
        buf._eps[rows, k] = values[3]
        self._rebound(r, r + 1)

    def _unhold(self, k: int, watch: GlitchWatch | None = None) -> None:
        """The held rows of group column ``k`` still buffered back to what was pushed (the
        suspect did not return in time, or the trial ended)."""
        buf = self._buf
        saved = [item for item in self._saved[k] if item[0] >= buf.base]
        if self._saved[k]:
            first = self._saved[k][0][0]
            _LOG.info(
                '%s: the jump on frame %d did not come back within %d frames: followed '
                '(%d frame(s) emitted held)',
                self._euler_names[k],
                first,
                self._template.options.glitch_frames,
                len(self._saved[k]) - len(saved),
            )
        emitted = [item[2] for item in self._saved[k] if item[0] < buf.base]
        if emitted:
            self._follow(k, emitted)
        self._saved[k] = []
        self._hold_values[k] = None
        if not saved:
            return
        for index, rot, euler, near, eps in saved:
            rows = buf.rows(index - buf.base, index - buf.base + 1)
            buf._rot[rows, k] = rot
            buf._euler[rows, k] = euler
            buf._near[rows, k] = near
            buf._eps[rows, k] = eps
        self._rebound(saved[0][0] - buf.base, saved[-1][0] - buf.base + 1)

    def _follow(self, k: int, emitted: list[FloatArray]) -> None:
        """After a hold that turned out a real motion: group column ``k``'s solver continues
        its track as if it had followed the frames it emitted held (``emitted``: their raw
        solutions A, oldest first), so its 2π offsets are the batch's (the step bound takes
        the output there from the held value)."""
        state = next(st for st in self._states if not st.is_hinge and st.k == k)
        if state.mode != 'run' or state.last is None or state.last_raw is None:
            return
        vals = track_values(np.array(emitted), state.track)
        steps = wrap(np.diff(np.concatenate([state.last_raw[None], vals]), axis=0))
        state.last = state.last + np.sum(steps, axis=0)
        state.last_raw = vals[-1]

    def _emitted_rot(self, k: int) -> FloatArray:
        if self._emitted is None:
            raise AssertionError('a glitch starts on the first frame')
        row: FloatArray = self._emitted[0][k]
        return row

    def release(self) -> list[RetargetFrame]:
        """The frame the next :meth:`push` would emit, now, if its output cannot depend on
        the frame that push brings (see the module docstring); else nothing.

        Call it as a frame arrives, before computing and pushing it: the frame released is
        the one due at this arrival (the buffer holds ``lookahead`` frames), with the value
        :meth:`push` would give it.
        """
        buf = self._buf
        if self.lookahead == 0 or len(buf) != self.lookahead:
            return []
        if any(w.pending for w in self._watches):  # the next frame may repair buffered ones
            return []
        near0 = buf.near(0, 1)[0]
        base = buf.base
        for state in self._states:
            if not state.reads_only_oldest(base, not state.is_hinge and bool(near0[state.k])):
                return []
        return [self._emit(ended=False)]

    def flush(self) -> list[RetargetFrame]:
        """End the trial: emit every buffered frame, then start a new trial."""
        for k in range(len(self._saved)):
            if self._saved[k]:  # an open suspect at the end: no return, as in the batch
                self._unhold(k)
        out = []
        while len(self._buf):
            out.append(self._emit(ended=True))
        self.reset()
        return out

    def _emit(self, ended: bool) -> RetargetFrame:
        rt = self._template
        buf = self._buf
        q = rt.robot.hold_q.copy()
        singular = np.empty(len(self._states), dtype=bool)
        limited = np.zeros(len(self._states), dtype=bool)
        near0 = buf.near(0, 1)[0]
        # the step bound looks at the frames the push before this one brought (not at the
        # newest), so a release before the push gives the same output
        horizon = len(buf) if ended else max(1, min(len(buf), self.lookahead))
        checks = self._checks(horizon) if rt.options.limit_steps else None
        for g, state in enumerate(self._states):
            singular[g] = not state.is_hinge and bool(near0[state.k])
            phi = state.emit(buf, ended, singular[g])
            if checks is not None:
                b0, quiet, runs = checks[0 if state.is_hinge else 1]
                phi, limited[g] = self._limit(
                    g,
                    state,
                    phi,
                    (horizon, ended),
                    float(b0[state.k]),
                    (bool(quiet[state.k]), bool(runs[state.k])),
                )
            q[state.grp.q_index] = state.grp.to_q(phi)
        self.limited_frames += int(limited.any())
        frame = RetargetFrame(buf.base, buf.tags[0], q, singular, buf.bones[0], limited)
        row = buf.rows(0, 1)
        self._emitted = (buf._rot[row][0].copy(), buf._euler[row][0].copy())
        self._emitted_hinge = buf._hinge[row][0].copy()
        buf.pop()
        return frame

    # --- the step bound (retarget_core.steps), frame by frame ---
    def _bound_rows(self, state: _GroupState, stop: int) -> FloatArray:
        buf = self._buf
        rows = buf.rows(0, stop)
        out = buf._boundh[rows, state.k] if state.is_hinge else buf._bound3[rows, state.k]
        return np.asarray(out, dtype=np.float64)

    def _checks(self, horizon: int) -> tuple[tuple[FloatArray, BoolArray, BoolArray], ...]:
        """Per kind (hinges, 3-DOF groups), by column: the bound into the oldest frame [rad];
        whether the solver's next ``horizon − 1`` outputs continue the raw track within
        their bounds (so the backward pass would return them unchanged); whether they
        continue the raw track at all (no singular frame in the horizon)."""
        buf = self._buf
        rows = buf.rows(1, horizon)
        row0 = buf._start
        quiet_h: BoolArray = np.asarray(~buf._hoth[rows].any(axis=0))
        runs_h: BoolArray = np.ones_like(quiet_h)
        runs: BoolArray = np.asarray(~buf._near[buf.rows(0, horizon)].any(axis=0))
        quiet: BoolArray = np.asarray(runs & ~buf._hot3[rows].any(axis=0))
        b_h: FloatArray = buf._boundh[row0]
        b_3: FloatArray = buf._bound3[row0]
        return (b_h, quiet_h, runs_h), (b_3, quiet, runs)

    def _limit(
        self,
        g: int,
        state: _GroupState,
        y0: FloatArray,
        look: tuple[int, bool],
        b0: float,
        flags: tuple[bool, bool],
    ) -> tuple[FloatArray, bool]:
        """The bounded output of the frame being emitted (solved: ``y0``), and whether the
        bound changed it: forward pass from the last one, backward pass over the solver's
        outputs of the frames in the horizon (``look``: its length, and whether the trial
        has ended) — the raw track continued where the horizon holds no singular frame
        (``flags``: quiet, runs; see :meth:`_checks`), else emitted ahead on a copy of the
        solver's state."""
        horizon, ended = look
        quiet, runs = flags
        st = self._steps[g]
        if st.out is None or st.f is None or st.y is None:
            st.f = st.out = st.y = y0
            return y0, False
        if quiet and st.clean and bool((np.abs(y0 - st.y) <= b0).all()):
            st.f = st.out = st.y = y0
            return y0, False
        step = y0 - st.f
        f0 = y0 if bool((np.abs(step) <= b0).all()) else st.f + np.clip(step, -b0, b0)
        buf = self._buf
        bounds = self._bound_rows(state, horizon)
        if runs:
            rows = buf.rows(0, horizon)
            if state.is_hinge:
                vals = buf._hinge[rows, state.k : state.k + 1]
            else:
                vals = track_values(buf._euler[rows, state.k], state.track)
            steps = wrap(np.diff(vals, axis=0))
            ys = np.cumsum(np.concatenate([y0[None], steps]), axis=0)
        else:
            ahead = copy.copy(state)
            whole = ended and horizon == len(buf)
            rows_out = [y0]
            for j in range(1, horizon):
                near_j = not state.is_hinge and bool(buf.near(j, j + 1)[0, state.k])
                rows_out.append(ahead.emit(buf.view(j, horizon), whole, near_j))
            ys = np.array(rows_out)
        if bool((np.abs(np.diff(ys, axis=0)) <= bounds[1:, None]).all()):
            bw = y0
        else:
            bw = backward(ys, bounds)[0]
        out = np.where(f0 == bw, f0, 0.5 * (f0 + bw))
        move = out - st.out
        if bool((np.abs(move) > b0).any()):
            out = st.out + np.clip(move, -b0, b0)
        changed = not np.array_equal(out, y0)
        st.f, st.out, st.y = f0, out, y0
        st.clean = not changed and bool(np.array_equal(f0, y0))
        return np.asarray(out, dtype=np.float64), changed


class _StepState:
    """The step bound's memory of one group: forward pass, last output, last solved value."""

    def __init__(self) -> None:
        self.f: FloatArray | None = None
        self.out: FloatArray | None = None
        self.y: FloatArray | None = None
        self.clean = True  # out == y == f
