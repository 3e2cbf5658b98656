"""One group's angles over a whole trial: step 2 of :mod:`retarget_core.retarget`.

Step 2, per group over time (:meth:`retarget_core.retarget.Retargeter.solve`,
:func:`solve_group`): each run of non-singular frames takes one solution track, the one
closest to mid-range over the run (the two solutions only swap where a motion crosses the
singularity, which happens inside a singular period, so within a run the tracks are A and B
made continuous), the first run's 2π offsets putting its first frame within π of mid-range;
each singular period gets the interpolated, constrained solution and fixes the next run's
offsets for continuity (:mod:`retarget_core.singular`). Joint limits are not applied.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from .euler import choose_track, continue_track, nearest, track_values
from .options import RetargetOptions
from .robot import GroupKinematics
from .singular import fill_period

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]


def segments_of(near: BoolArray, eps: FloatArray) -> list[tuple[int, int, bool, float]]:
    """Maximal stretches ``(start, stop, singular, ε)`` of frames with the same mark."""
    n = near.shape[0]
    key = np.where(near, eps, 0.0)
    cuts = np.flatnonzero(np.diff(key)) + 1
    bounds = [0, *cuts.tolist(), n]
    return [
        (s, e, bool(near[s]), float(eps[s]))
        for s, e in zip(bounds[:-1], bounds[1:], strict=True)
        if e > s
    ]


def _window(start: int, stop: int, options: RetargetOptions) -> int:
    """End of the frames a run starting at ``start`` (ending at ``stop``) is judged on."""
    w = options.track_window
    return stop if w is None else min(stop, start + w)


def solve_group(
    grp: GroupKinematics,
    a: FloatArray,
    near: BoolArray,
    eps: FloatArray,
    options: RetargetOptions,
) -> FloatArray:
    """One group's angles over a whole trial, in φ coordinates ``(N, k)`` [rad].

    Args:
        grp: The group.
        a: ``(N, k)`` raw angles (:meth:`RawFrames.group`).
        near: ``(N,)`` singular marks.
        eps: ``(N,)`` which singularity.
        options: Threshold and middle-angle rule.
    """
    n = a.shape[0]
    if grp.spec.is_hinge:
        return continue_track(nearest(a[0], grp.mid), a)
    out = np.empty((n, 3))
    pending: tuple[int, FloatArray] | None = None
    parts = segments_of(near, eps)
    for k, (s, e, singular, side) in enumerate(parts):
        if not singular:
            if pending is not None:
                track, start = pending
            else:
                track = choose_track(a[s : _window(s, e, options)], grp.mid, grp.half)
                start = nearest(track_values(a[s], track), grp.mid)
            out[s:e] = continue_track(start, track_values(a[s:e], track))
            pending = None
            continue
        prev = out[s - 1] if s > 0 else None
        nxt = None
        if k + 1 < len(parts) and not parts[k + 1][2]:
            stop = parts[k + 1][1]
            track = choose_track(a[e : _window(e, stop, options)], grp.mid, grp.half)
            nxt = track_values(a[e], track)
        out[s:e], start_next = fill_period(
            a[s:e],
            side,
            prev,
            nxt,
            grp.mid,
            grp.half,
            options.singular_threshold,
            options.singular_middle,
        )
        pending = (track, start_next) if nxt is not None and start_next is not None else None
    return out
