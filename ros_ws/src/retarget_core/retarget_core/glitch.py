"""Source glitches of a joint group's input rotation: detected, counted and repaired.

Some captures flip a segment for a frame or two and back: in HDM05 ``throwBasketball`` takes
the hand turns 180° for one frame (the wrist's input rotation jumps by π and returns on the
next frame), which the Euler split would pass on as a π step of ``R_WAA``. No human segment
turns that fast (90° in one frame is 10,800°/s at 120 Hz, 2,700°/s at 30 Hz).

**Detection**: a group's input rotation ``R_k`` turns by more than ``angle`` (default 90°) from
frame ``k − 1`` to frame ``k``, and within ``frames`` frames it jumps back: the first frame
``n`` (``k < n <= k + frames``) that again turns more than ``angle`` from frame ``n − 1`` and
lands within ``angle / 2`` of ``R_{k−1}``. Frames ``k .. n − 1`` are the glitch. On the
carried data: 2 to 32 frames at 120 Hz (HDM05 ``throwBasketball``: 9 glitches in 4 takes). A
jump that does not come back so (HDM05 ``HDM_mm_throwBasketball_010``: the upper arm twists
155° in a frame and drifts back over half a second) is not one: it is left to
:mod:`retarget_core.steps`. The next jump looked for starts after the window
(``k + frames + 1``), as the streaming form (:class:`GlitchWatch`) does.

**Repair**: the glitch frames' rotations are replaced by the geodesic interpolation (slerp)
from ``R_{k−1}`` to ``R_n`` (:func:`bridge`), so the output moves as if the glitch had not
been captured. The repaired rows then go through the Euler split and the singular marks like
any other frame.

**Streaming** (:class:`retarget_core.streaming.StreamingRetargeter`): until a suspect's return
is in the lookahead buffer the stream holds the group at ``R_{k−1}``; the frames it had to
emit meanwhile are the glitch's ``held`` frames, the rest is bridged from ``R_{k−1}`` to
``R_n``. A suspect with no return within ``frames`` is followed from then on.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy.spatial.transform import Rotation, Slerp

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Glitch:
    """One glitch of one joint group's input.

    Attributes:
        group: Joint group name (robot map).
        start: First glitch frame (0-based, in the trial).
        stop: The frame it returns on (exclusive end of the glitch).
        angle: The jump into the glitch [rad].
        repaired: False when the stream had emitted the first frames before the return came
            into its lookahead (only then): it held those frames at the rotation before the
            jump and bridged the rest.
        held: How many frames the stream emitted held (0 when repaired).
    """

    group: str
    start: int
    stop: int
    angle: float
    repaired: bool = True
    held: int = 0

    def describe(self) -> str:
        """One log line."""
        what = (
            'repaired'
            if self.repaired
            else f'held for {self.held} frame(s) at the rotation before it (its return came '
            'after the lookahead), the rest bridged'
        )
        return (
            f'{self.group}: source glitch on frames {self.start}-{self.stop - 1} (the input '
            f'turned {math.degrees(self.angle):.0f} deg in one frame and back): {what}'
        )


def turn(a: FloatArray, b: FloatArray) -> FloatArray:
    """Rotation angle between matching rotation matrices ``a``, ``b`` ``(..., 3, 3)`` [rad].

    ``‖a − b‖_F = 2√2·sin(θ/2)``: accurate for small angles too (unlike ``arccos`` of the
    trace)."""
    diff = np.asarray(a - b)
    norm = np.sqrt(np.sum(diff * diff, axis=(-2, -1)))
    out: FloatArray = 2.0 * np.arcsin(np.minimum(norm / (2.0 * math.sqrt(2.0)), 1.0))
    return out


def bridge(before: FloatArray, after: FloatArray, count: int) -> FloatArray:
    """``(count, 3, 3)`` rotations evenly spaced on the geodesic from ``before`` to ``after``
    (both excluded)."""
    ends = Slerp([0.0, 1.0], Rotation.from_matrix(np.stack([before, after])))
    w = np.arange(1, count + 1, dtype=np.float64) / (count + 1)
    return np.asarray(ends(w).as_matrix(), dtype=np.float64)


def find_glitches(rot: FloatArray, angle: float, frames: int) -> list[tuple[int, int]]:
    """Glitches ``(start, stop)`` of one group's input rotations ``rot`` ``(N, 3, 3)``.

    Args:
        rot: The group's input rotation on every frame.
        angle: A jump larger than this between two frames starts a suspect [rad].
        frames: The longest glitch [frames]; 0 disables the detection.
    """
    n = rot.shape[0]
    out: list[tuple[int, int]] = []
    if frames < 1 or n < 3:
        return out
    jumps = np.flatnonzero(turn(rot[:-1], rot[1:]) > angle) + 1
    i = 0
    for k in jumps.tolist():
        if k < i:
            continue
        end = min(n, k + frames + 1)
        home = turn(rot[k + 1 : end], rot[k - 1]) < angle / 2
        leap = turn(rot[k : end - 1], rot[k + 1 : end]) > angle
        back = np.flatnonzero(home & leap)
        if back.size:
            stop = k + 1 + int(back[0])
            out.append((k, stop))
            i = stop + 1
        else:
            i = k + frames + 1
    return out


class GlitchWatch:
    """The detection of :func:`find_glitches`, one frame at a time (for the stream).

    Args:
        angle: As in :func:`find_glitches` [rad].
        frames: As in :func:`find_glitches` [frames].
    """

    def __init__(self, angle: float, frames: int) -> None:
        self.angle = angle
        self.frames = frames
        self.start = -1  # first frame of the suspect, -1: none
        self.ref: FloatArray | None = None  # the rotation before it
        self.jump = 0.0
        self._skip_to = 0  # after a suspect that did not return: first frame looked at

    @property
    def pending(self) -> bool:
        """Whether a suspect is open (its frames may still be repaired)."""
        return self.start >= 0

    def step(self, index: int, prev: FloatArray | None, rot: FloatArray) -> tuple[int, int] | None:
        """Look at frame ``index`` (rotation ``rot``, the previous frame's ``prev``).

        Returns:
            ``(start, stop)`` when this frame ends a glitch (``stop == index``), else None.
        """
        if self.start >= 0 and self.ref is not None:
            home = float(turn(rot, self.ref)) < self.angle / 2
            if home and prev is not None and float(turn(prev, rot)) > self.angle:
                found = (self.start, index)
                self.start, self.ref = -1, None
                self._skip_to = index + 1
                return found
            if index - self.start >= self.frames:
                self._skip_to = self.start + self.frames + 1
                self.start, self.ref = -1, None
            return None
        if self.frames < 1 or prev is None or index < self._skip_to:
            return None
        jump = float(turn(prev, rot))
        if jump > self.angle:
            self.start, self.ref, self.jump = index, prev.copy(), jump
        return None
