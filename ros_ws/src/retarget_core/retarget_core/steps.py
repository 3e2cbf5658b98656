"""Joint steps bounded by the segment's own motion: the retargeter's last stage.

The Euler split is exact but ill-conditioned near a group's singularity: at a distance ``d``
from it the outer two angles move up to ``(1 + cot d)`` times as fast as the rotation they
split, and a fast arm that passes the singularity *between* two frames (Bandai
``wave-both-hands_active_002`` frame 4: the upper arm turns 19° and ``R_SFE`` 101°) makes a
step no band of marked frames catches. Some sources also turn a segment faster than any arm
(HDM05 upper-arm twists of 60° per frame at 120 Hz). Neither is a motion to copy.

Every joint ``j`` of a group is held to a per-frame bound on its step from frame ``k − 1`` to
``k``::

    |q_j[k] − q_j[k−1]| <= b[k] = min(max_step, gain · Δθ[k] + floor)

with ``Δθ[k]`` the rotation of the group's input between the two frames (a hinge's: the
change of its angle) [rad], ``gain`` (default 5) the stated multiple, ``floor`` a small
allowance [rad/frame] so a planned singular period may still move while the segment rests,
and ``max_step`` [rad/frame] an absolute bound. Farther than 14° from the singularity the
exact split never exceeds ``5·Δθ`` (``1 + cot 14° = 5``), so there only the absolute part can
act; a bound of ``2·Δθ`` would hold up to 45° but, on the Bandai takes, spreads each pass of
the pole so far that the arm points up to 48° off where the human's does (20° with 5).

It is the paper's velocity filter (§2.3) without its stiffness: a forward pass that follows
the solved angles ``y`` as fast as the bound lets it, a backward pass the same from the end,
and their mean (:func:`limit_steps`). Each pass's steps are within the bound, so the mean's
are; where the bound never binds the output is ``y`` itself, bit for bit. The stream
(:class:`retarget_core.streaming.StreamingRetargeter`) runs the forward pass as it goes and
the backward pass over its lookahead buffer (the solved values the buffer determines), and
clips the mean to the bound from its last output.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from .euler import wrap

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]


def step_bounds(dtheta: FloatArray, gain: float, floor: float, max_step: float) -> FloatArray:
    """``b = min(max_step, gain·Δθ + floor)`` [rad/frame], same shape as ``dtheta`` [rad]."""
    out: FloatArray = np.minimum(max_step, gain * np.asarray(dtheta) + floor)
    return out


def hot_pairs(values: FloatArray, bound: FloatArray) -> BoolArray:
    """``(N,)`` whether the raw step into each frame exceeds its bound (row 0: False).

    Args:
        values: ``(N, k)`` raw angles of one group on one solution [rad] (either: the two
            solutions' steps have the same size).
        bound: ``(N,)`` per-frame bound [rad] (row ``k``: the step from ``k − 1`` to ``k``).
    """
    out = np.zeros(values.shape[0], dtype=bool)
    if values.shape[0] > 1:
        step = np.abs(wrap(np.diff(values, axis=0)))
        out[1:] = (step > bound[1:, None]).any(axis=1)
    return out


def forward(y: FloatArray, bound: FloatArray, start: FloatArray) -> FloatArray:
    """The forward pass from ``start`` (the value before ``y[0]``): ``(N, k)`` [rad]."""
    out = np.empty_like(y)
    last = start
    for i in range(y.shape[0]):
        step = y[i] - last
        b = bound[i]
        last = y[i] if (np.abs(step) <= b).all() else last + np.clip(step, -b, b)
        out[i] = last
    return out


def backward(y: FloatArray, bound: FloatArray) -> FloatArray:
    """The backward pass from ``y[-1]``: ``(N, k)`` [rad] (``bound[i]`` limits ``i−1 → i``)."""
    out = np.empty_like(y)
    last = y[-1]
    out[-1] = last
    for i in range(y.shape[0] - 2, -1, -1):
        step = y[i] - last
        b = bound[i + 1]
        last = y[i] if (np.abs(step) <= b).all() else last + np.clip(step, -b, b)
        out[i] = last
    return out


def limit_steps(y: FloatArray, bound: FloatArray) -> tuple[FloatArray, BoolArray]:
    """One group's angles over a whole trial with every step within its bound.

    Args:
        y: ``(N, k)`` solved angles [rad].
        bound: ``(N,)`` per-frame bound [rad] (``bound[0]`` unused).

    Returns:
        ``(out, changed)``: ``(N, k)`` angles [rad] and ``(N,)`` the frames where they differ
        from ``y``. Without a binding step, ``out`` is ``y`` (a copy).
    """
    n = y.shape[0]
    if n < 2:
        return y.copy(), np.zeros(n, dtype=bool)
    step = np.abs(np.diff(y, axis=0))
    if not (step > bound[1:, None]).any():
        return y.copy(), np.zeros(n, dtype=bool)
    f = forward(y, bound, y[0])
    b = backward(y, bound)
    out = np.where(f == b, f, 0.5 * (f + b))
    return out, np.asarray((out != y).any(axis=1))
