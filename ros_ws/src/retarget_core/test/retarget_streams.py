"""The retarget_core tests' streaming helper (a module name no other package's tests use)."""

from __future__ import annotations

import numpy as np

from retarget_core.poses import SegmentPoses
from retarget_core.retarget import Retargeter
from retarget_core.streaming import StreamingRetargeter


def release_matches_push(retargeter: Retargeter, poses: SegmentPoses, lookahead: int) -> int:
    """Stream ``poses`` twice, frame by frame — with ``push`` alone, and with ``release``
    before each ``push`` (as the ik_mapper does) — assert both give the same frames bitwise,
    and return how many frames ``release`` let out before their push."""
    plain = StreamingRetargeter(retargeter, lookahead=lookahead)
    eager = StreamingRetargeter(retargeter, lookahead=lookahead)
    a, b = [], []
    early = 0
    for i in range(poses.frames):
        frame = poses.frames_slice(i, i + 1)
        a += plain.push(frame, tag=i)
        released = eager.release()
        early += len(released)
        b += released + eager.push(frame, tag=i)
    a += plain.flush()
    b += eager.flush()
    assert [f.tag for f in b] == [f.tag for f in a] == list(range(poses.frames))
    assert np.array_equal(np.array([f.q for f in a]), np.array([f.q for f in b]))
    assert np.array_equal(np.array([f.singular for f in a]), np.array([f.singular for f in b]))
    return early
