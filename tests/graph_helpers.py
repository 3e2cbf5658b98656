"""Helpers shared by the cross-package graph tests."""

from __future__ import annotations

from collections.abc import Sequence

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
