"""Frames are matched by joint name; bad ones are dropped and counted, never used."""

from __future__ import annotations

import numpy as np
import pytest

from puppet_graph.joint_stream import Dropped, JointFrameChecker

NAMES = ['a', 'b', 'c']


def test_reordered_names_are_matched_by_name() -> None:
    checker = JointFrameChecker(NAMES)
    q = checker.check(1, ['c', 'a', 'b'], [3.0, 1.0, 2.0])
    np.testing.assert_array_equal(q, [1.0, 2.0, 3.0])
    q = checker.check(2, ['b', 'c', 'a'], [2.0, 3.0, 1.0])
    np.testing.assert_array_equal(q, [1.0, 2.0, 3.0])


@pytest.mark.parametrize(
    ('names', 'positions', 'reason'),
    [
        (['a', 'b', 'c'], [1.0, float('nan'), 3.0], 'non_finite'),
        (['a', 'b', 'c'], [1.0, float('inf'), 3.0], 'non_finite'),
        (['a', 'b'], [1.0, 2.0], 'missing_joints'),
        (['a', 'b', 'c', 'x'], [1.0, 2.0, 3.0, 4.0], 'unknown_joints'),
        (['a', 'b', 'c', 'c'], [1.0, 2.0, 3.0, 3.0], 'duplicate_joints'),
        (['a', 'b', 'c'], [1.0, 2.0], 'length_mismatch'),
    ],
)
def test_bad_frames_are_dropped_by_reason(
    names: list[str], positions: list[float], reason: str
) -> None:
    checker = JointFrameChecker(NAMES)
    result = checker.check(1, names, positions)
    assert isinstance(result, Dropped) and result.reason == reason
    assert checker.drops[reason] == 1 and checker.accepted == 0


def test_stamps_must_increase_until_reset() -> None:
    checker = JointFrameChecker(NAMES)
    assert not isinstance(checker.check(10, NAMES, [0.0, 0.0, 0.0]), Dropped)
    duplicate = checker.check(10, NAMES, [0.0, 0.0, 0.0])
    earlier = checker.check(5, NAMES, [0.0, 0.0, 0.0])
    assert isinstance(duplicate, Dropped) and duplicate.reason == 'duplicate_stamp'
    assert isinstance(earlier, Dropped) and earlier.reason == 'stamp_out_of_order'
    checker.reset()
    assert not isinstance(checker.check(5, NAMES, [0.0, 0.0, 0.0]), Dropped)
    assert checker.accepted == 2 and sum(checker.drops.values()) == 2


def test_extra_joints_allowed_when_asked() -> None:
    checker = JointFrameChecker(NAMES, allow_extra=True)
    q = checker.check(1, ['x', 'c', 'b', 'a'], [9.0, 3.0, 2.0, 1.0])
    np.testing.assert_array_equal(q, [1.0, 2.0, 3.0])
