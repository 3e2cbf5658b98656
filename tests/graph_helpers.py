"""Helpers shared by the cross-package graph tests."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from sensor_msgs.msg import JointState

from puppet_graph import ros_io


def joint_state(stamp: int, names: Sequence[str], q: Sequence[float]) -> JointState:
    """A JointState frame stamped ``stamp`` [ns]."""
    msg = JointState()
    msg.header.stamp = ros_io.stamp_msg(stamp)
    msg.name = list(names)
    msg.position = [float(v) for v in q]
    return msg


def one_line(err: str) -> str:
    """The one non-blank line of a refusal's stderr (asserting there is one, no traceback)."""
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1, err
    assert 'Traceback' not in err
    return lines[0]


def assert_same_stage_frames(reference: Path, recorded: Path) -> None:
    """Every stage topic of the ``recorded`` bag holds the ``reference`` bag's frames exactly:
    the same stamps, positions, velocities and efforts (lockstep mode is deterministic)."""
    import numpy as np

    from puppet_bringup.ros_orchestrator import STAGE_TOPICS, frames_of

    expected = frames_of(reference, STAGE_TOPICS)
    got = frames_of(recorded, STAGE_TOPICS)
    for topic in STAGE_TOPICS:
        a, b = expected[topic], got[topic]
        assert len(a) == len(b) > 0, topic
        stamps = [(m.header.stamp.sec, m.header.stamp.nanosec) for m in a]  # type: ignore[attr-defined]
        assert stamps == [(m.header.stamp.sec, m.header.stamp.nanosec) for m in b], topic  # type: ignore[attr-defined]
        for field in ('position', 'velocity', 'effort'):
            np.testing.assert_array_equal(
                np.array([getattr(m, field) for m in a]),
                np.array([getattr(m, field) for m in b]),
                err_msg=f'{recorded.name} {topic} {field}',
            )
