"""Marker gaps: runs of missing frames, the short ones filled by a cubic spline."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
from scipy.interpolate import CubicSpline

from mocap_bridge.motion import FloatArray, Gap

BoolArray = npt.NDArray[np.bool_]


def _runs(mask: BoolArray) -> list[tuple[int, int]]:
    """Inclusive ``(first, last)`` of each run of True in ``mask``."""
    edges = np.diff(np.concatenate(([0], mask.astype(np.int8), [0])))
    starts = np.flatnonzero(edges == 1)
    stops = np.flatnonzero(edges == -1) - 1
    return [(int(a), int(b)) for a, b in zip(starts, stops, strict=True)]


def _fill_gaps(
    name: str, xyz: FloatArray, missing: BoolArray, max_frames: int
) -> tuple[FloatArray, list[Gap]]:
    """Fill short interior gaps of one marker by a cubic spline; NaN the rest.

    The spline (scipy ``CubicSpline``, not-a-knot) runs through the valid samples within
    ``max(8, gap length)`` frames either side of the gap.

    Args:
        name: marker name (for the gap records).
        xyz: ``(N, 3)`` trajectory [m].
        missing: ``(N,)`` True where the marker is missing.
        max_frames: longest gap filled [frames].

    Returns:
        The filled ``(N, 3)`` trajectory (NaN on unfilled gaps) and the gaps found.
    """
    out = np.where(missing[:, None], np.nan, xyz)
    frames = len(out)
    gaps: list[Gap] = []
    for first, last in _runs(missing):
        length = last - first + 1
        fill = first > 0 and last < frames - 1 and length <= max_frames
        if fill:
            span = max(8, length)
            lo, hi = max(0, first - span), min(frames, last + 1 + span)
            near = np.flatnonzero(~missing[lo:hi]) + lo
            spline = CubicSpline(near.astype(np.float64), xyz[near], axis=0)
            out[first : last + 1] = spline(np.arange(first, last + 1, dtype=np.float64))
        gaps.append(Gap(marker=name, first=first, last=last, filled=fill))
    return out, gaps
