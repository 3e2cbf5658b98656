"""The skeleton fitted to the segment frames and the channel values (continuous Euler
angles)."""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping

import numpy as np
import numpy.typing as npt
from scipy.spatial.transform import Rotation

from mocap_bridge.motion import FloatArray, Skeleton

from .frames import _Frames
from .markers import EULER_SEQUENCE, JOINT_CHANNELS, PARENTS, ROOT_CHANNELS, SEGMENTS

BoolArray = npt.NDArray[np.bool_]


def _continuous_euler(rotation: Rotation) -> FloatArray:
    """``(M, 3)`` Z-Y-X intrinsic angles [rad] of consecutive rotations, continuous in time.

    Each frame takes whichever of the two equivalent triples ``(a, b, c)`` and
    ``(a + pi, pi - b, c + pi)``, shifted by whole turns, is nearest the previous frame's.
    """
    with warnings.catch_warnings():
        warnings.simplefilter('ignore', UserWarning)  # gimbal lock: angles still exact
        principal = rotation.as_euler(EULER_SEQUENCE)
    if len(principal) == 0:
        return np.zeros((0, 3))
    out: FloatArray = np.empty((len(principal), 3))
    prev = [float(v) for v in principal[0]]
    out[0] = prev
    tau = 2.0 * math.pi
    for k in range(1, len(principal)):
        a, b, c = (float(v) for v in principal[k])
        best: list[float] = []
        best_cost = math.inf
        for cand in ((a, b, c), (a + math.pi, math.pi - b, c + math.pi)):
            shifted = [v + tau * round((p - v) / tau) for v, p in zip(cand, prev, strict=True)]
            cost = sum((v - p) ** 2 for v, p in zip(shifted, prev, strict=True))
            if cost < best_cost:
                best, best_cost = shifted, cost
        out[k] = best
        prev = best
    return out


def _fit_skeleton(
    frames: Mapping[str, _Frames],
) -> tuple[Skeleton, FloatArray, FloatArray, FloatArray]:
    """Skeleton, values ``(N, D)``, positions ``(N, J, 3)`` and quaternions ``(N, J, 4)``."""
    segs = [frames[name] for name in SEGMENTS]
    n = len(segs[0].valid)
    count = len(SEGMENTS)
    positions = np.stack([s.origin for s in segs], axis=1)
    quats = np.full((n, count, 4), np.nan)
    rots: list[Rotation | None] = []
    for j, seg in enumerate(segs):
        if seg.valid.any():
            rot = Rotation.from_matrix(seg.axes[seg.valid])
            quats[seg.valid, j] = rot.as_quat()
            rots.append(rot)
        else:
            rots.append(None)
    offsets = np.zeros((count, 3))
    ends = np.zeros((count, 3))
    channels: list[tuple[str, ...]] = []
    columns: list[FloatArray] = []
    for j, seg in enumerate(segs):
        parent = PARENTS[j]
        ends[j] = _median_local(seg, seg.tip)
        if parent < 0:
            channels.append(ROOT_CHANNELS)
            vals = np.full((n, 6), np.nan)
            vals[seg.valid, :3] = seg.origin[seg.valid]
            if seg.valid.any():
                vals[seg.valid, 3:] = _continuous_euler(Rotation.from_quat(quats[seg.valid, j]))
            columns.append(vals)
            continue
        channels.append(JOINT_CHANNELS)
        both = seg.valid & segs[parent].valid
        offsets[j] = _median_local(segs[parent], np.where(both[:, None], seg.origin, np.nan))
        vals = np.full((n, 3), np.nan)
        if both.any():
            rel = Rotation.from_quat(quats[both, parent]).inv() * Rotation.from_quat(
                quats[both, j]
            )
            vals[both] = _continuous_euler(rel)
        columns.append(vals)
    offsets[0] = 0.0
    skeleton = Skeleton(
        names=SEGMENTS,
        parents=PARENTS,
        offsets=offsets,
        rest_rotations=np.tile([0.0, 0.0, 0.0, 1.0], (count, 1)),
        channels=tuple(channels),
        ends=ends,
    )
    return skeleton, np.concatenate(columns, axis=1), positions, quats


def _median_local(frame: _Frames, point: FloatArray) -> FloatArray:
    """Median over frames of ``point`` ``(N, 3)`` expressed in ``frame`` [m]; zeros if never."""
    use = frame.valid & np.all(np.isfinite(point), axis=1)
    if not use.any():
        return np.zeros(3)
    local = np.einsum('nji,nj->ni', frame.axes[use], point[use] - frame.origin[use])
    return np.asarray(np.median(local, axis=0), dtype=np.float64)
