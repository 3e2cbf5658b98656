"""Trials back to back: an ended trial's late frames still go to its own bag (no ROS).

The stages pace their end-of-trial flushes, so a trial's last frames can reach the recorder
after the next trial's start event; they are routed by header stamp to the ended trial's bag,
which stays open beside the new one until its streams are complete or ``end_grace_s`` passes
without a late frame.
"""

from __future__ import annotations

from pathlib import Path

from test_recording import frame_cdr, make_recorder

from puppet_graph.topics import JOINT_STATE
from puppet_graph.trial import TrialEvent

S = 1_000_000_000  # ns
STRING = 'std_msgs/msg/String'
STREAMS = frozenset({'/a', '/b'})


def trial(kind: str, iteration: int, t0: int, frames: int = 3) -> TrialEvent:
    """An event of a trial of ``frames`` frames at 100 Hz whose first stamp is ``t0`` [ns]."""
    stamp = t0 if kind == 'start' else t0 + (frames - 1) * 10_000_000
    return TrialEvent(kind, 'take', iteration, stamp, frames, 100.0)


def frame(t0: int, i: int) -> bytes:
    return frame_cdr(t0 + i * 10_000_000)


def test_late_frames_after_the_next_start_go_to_their_trials_bag(tmp_path: Path) -> None:
    recorder, writers = make_recorder(tmp_path)
    first, second = 1 * S, 2 * S
    recorder.on_event(trial('start', 0, first), 'ev', STRING, b's0', 0)
    for i in range(3):
        recorder.on_message('/a', JOINT_STATE, frame(first, i), 1 + i)
    recorder.on_message('/b', JOINT_STATE, frame(first, 0), 4)
    recorder.on_event(trial('end', 0, first), 'ev', STRING, b'e0', 5, STREAMS)
    # the next trial starts while /b still sends the first one's flush
    recorder.on_event(trial('start', 1, second), 'ev', STRING, b's1', 6, STREAMS)
    assert [w.path.name for w in writers] == ['take_iter0', 'take_iter1']
    assert not writers[0].closed
    recorder.on_message('/a', JOINT_STATE, frame(second, 0), 7)  # the new trial's
    recorder.on_message('/b', JOINT_STATE, frame(first, 1), 8)  # the ended trial's
    assert not writers[0].closed
    recorder.on_message('/b', JOINT_STATE, frame(first, 2), 9)
    assert writers[0].closed  # complete: closed at once, no grace waited for
    recorder.on_message('/b', JOINT_STATE, frame(second, 0), 10)
    recorder.close()
    old, new = ([m[2] for m in w.messages] for w in writers)
    assert old == [b's0', *(frame(first, i) for i in range(3)), frame(first, 0), b'e0'] + [
        frame(first, 1),
        frame(first, 2),
    ]
    assert new == [b's1', frame(second, 0), frame(second, 0)]
    assert [m[1] for m in writers[0].messages] == sorted(m[1] for m in writers[0].messages)


def test_an_ended_trials_bag_closes_after_the_grace_without_its_frames(tmp_path: Path) -> None:
    recorder, writers = make_recorder(tmp_path)  # end_grace_s 0.5
    first, second = 1 * S, 2 * S
    recorder.on_event(trial('start', 0, first), 'ev', STRING, b's0', 0)
    recorder.on_event(trial('end', 0, first), 'ev', STRING, b'e0', 1, STREAMS)
    recorder.on_event(trial('start', 1, second), 'ev', STRING, b's1', 2, STREAMS)
    recorder.on_message('/a', JOINT_STATE, frame(first, 0), S // 10)  # a late frame
    for n in range(1, 10):  # the new trial's frames do not keep the old bag open
        recorder.on_message('/a', JOINT_STATE, frame(second, n), S // 10 + n * S // 10)
        recorder.tick(S // 10 + n * S // 10)
    assert writers[0].closed and not writers[1].closed
    assert writers[0].messages[-1][2] == frame(first, 0)
    recorder.close()
    assert writers[1].closed


def test_a_trial_without_an_end_event_closes_at_the_next_start(tmp_path: Path) -> None:
    recorder, writers = make_recorder(tmp_path)
    first, second = 1 * S, 2 * S
    recorder.on_event(trial('start', 0, first), 'ev', STRING, b's0', 0)
    recorder.on_message('/a', JOINT_STATE, frame(first, 0), 1)
    recorder.on_event(trial('start', 1, second), 'ev', STRING, b's1', 2, STREAMS)
    assert writers[0].closed
    recorder.on_message('/a', JOINT_STATE, frame(first, 1), 3)  # nowhere else to go
    recorder.close()
    assert [m[2] for m in writers[1].messages] == [b's1', frame(first, 1)]
