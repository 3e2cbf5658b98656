"""Per-trial bag splitting, trial events and node options, without ROS."""

from __future__ import annotations

from pathlib import Path

import pytest

from puppet_graph.errors import GraphError
from puppet_graph.recording import RecordOptions, TrialRecorder, header_stamp_ns
from puppet_graph.topics import JOINT_STATE
from puppet_graph.trial import TrialEvent, TrialEventError, TrialRequest


class FakeWriter:
    def __init__(self, path: Path) -> None:
        self.path = path
        self.topics: list[str] = []
        self.messages: list[tuple[str, int, bytes]] = []
        self.closed = False

    def add_topic(self, name: str, msgtype: str, *, qos_profiles: object = None) -> None:
        assert name not in self.topics
        self.topics.append(name)

    def write(self, topic: str, log_time_ns: int, cdr: bytes) -> None:
        assert not self.closed and topic in self.topics
        self.messages.append((topic, log_time_ns, cdr))

    def flush_if_due(self) -> bool:
        return False

    def close(self) -> None:
        self.closed = True


def make_recorder(tmp_path: Path) -> tuple[TrialRecorder, list[FakeWriter]]:
    writers: list[FakeWriter] = []

    def open_writer(path: Path) -> FakeWriter:
        writers.append(FakeWriter(path))
        return writers[-1]

    options = RecordOptions(output_dir=str(tmp_path), end_grace_s=0.5, idle_timeout_s=2.0)
    recorder = TrialRecorder(options, open_writer, frozenset({'desc'}), lambda _: None)
    return recorder, writers


def event(kind: str, iteration: int = 0) -> TrialEvent:
    return TrialEvent(kind, 'take 1', iteration, 0, 10, 120.0)


def test_one_bag_per_trial_with_latched_topics_repeated(tmp_path: Path) -> None:
    recorder, writers = make_recorder(tmp_path)
    recorder.on_message('desc', 'std_msgs/msg/String', b'urdf', 1)
    assert writers == []  # a description alone opens no bag
    for iteration in range(2):
        t = 10 + iteration * 100
        recorder.on_event(event('start', iteration), 'ev', 'std_msgs/msg/String', b's', t)
        recorder.on_message('js', 'sensor_msgs/msg/JointState', b'f', t + 1)
        recorder.on_event(event('end', iteration), 'ev', 'std_msgs/msg/String', b'e', t + 2)
        recorder.on_message('js', 'sensor_msgs/msg/JointState', b'late', t + 3)  # in flight
    recorder.tick(10**12)
    assert [w.path.name for w in writers] == ['take_1_iter0', 'take_1_iter1']
    for w in writers:
        assert w.closed
        assert [m[2] for m in w.messages] == [b'urdf', b's', b'f', b'e', b'late']


def test_end_grace_and_live_idle_timeout(tmp_path: Path) -> None:
    recorder, writers = make_recorder(tmp_path)
    recorder.on_event(event('start'), 'ev', 'std_msgs/msg/String', b's', 0)
    recorder.on_event(event('end'), 'ev', 'std_msgs/msg/String', b'e', 1_000)
    recorder.tick(1_000 + 400_000_000)
    assert not writers[0].closed
    recorder.tick(1_000 + 500_000_000)
    assert writers[0].closed
    recorder.on_message('js', 'sensor_msgs/msg/JointState', b'x', 3_000_000_000)  # no trial
    recorder.tick(3_900_000_000)
    assert len(writers) == 1  # held: a start event may still claim it
    recorder.tick(4_000_000_001)
    assert writers[1].path.name.startswith('live_')
    assert [m[2] for m in writers[1].messages] == [b'x']
    recorder.tick(5_000_000_000)
    assert not writers[1].closed
    recorder.tick(6_000_000_001)
    assert writers[1].closed


def test_frames_that_overtake_their_start_event_join_its_bag(tmp_path: Path) -> None:
    recorder, writers = make_recorder(tmp_path)
    recorder.on_message('js', 'sensor_msgs/msg/JointState', b'f0', 10)
    recorder.on_message('js', 'sensor_msgs/msg/JointState', b'f1', 20)
    recorder.tick(30)
    recorder.on_event(event('start'), 'ev', 'std_msgs/msg/String', b's', 40)
    recorder.close()
    assert len(writers) == 1
    assert [m[2] for m in writers[0].messages] == [b's', b'f0', b'f1']
    assert [m[1] for m in writers[0].messages] == [40, 10, 20]  # receive times kept


def test_another_performers_description_is_not_carried_into_a_trial(tmp_path: Path) -> None:
    recorder, writers = make_recorder(tmp_path)
    recorder.on_message('desc', 'std_msgs/msg/String', b'old urdf', 1, digest='aaaa')
    start = TrialEvent('start', 'take 2', 0, 0, 10, 120.0, description='bbbb')
    recorder.on_event(start, 'ev', 'std_msgs/msg/String', b's', 2)
    recorder.on_message('desc', 'std_msgs/msg/String', b'new urdf', 3, digest='bbbb')
    recorder.close()
    assert [m[2] for m in writers[0].messages] == [b's', b'new urdf']


def test_a_trial_whose_bag_exists_is_refused_never_renamed(tmp_path: Path) -> None:
    (tmp_path / 'take_1_iter0').mkdir()
    recorder, writers = make_recorder(tmp_path)
    said: list[str] = []
    recorder.report = said.append
    recorder.on_event(event('start'), 'ev', 'std_msgs/msg/String', b's', 0)
    assert writers == []  # no take_1_iter0_1 that nobody would look for
    assert recorder.refused == [tmp_path / 'take_1_iter0']
    assert len(said) == 1 and 'take_1_iter0: a bag of this name exists already' in said[0]
    assert recorder.dropped == 1 and recorder.messages == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ['take_1_iter0']


def test_trial_event_round_trip_and_refusals() -> None:
    original = TrialEvent('end', 'a', 2, 123, 92, 120.0, 'x.amc', 'c0ffee')
    assert TrialEvent.from_json(original.to_json()) == original
    for text in [
        'nope',
        '[]',
        '{"kind": "start"}',
        original.to_json().replace('"end"', '"middle"'),
        original.to_json().replace('92', '"92"'),
    ]:
        with pytest.raises(TrialEventError):
            TrialEvent.from_json(text)


def test_record_options_name_the_bad_parameter() -> None:
    with pytest.raises(GraphError, match='flush_period_s'):
        RecordOptions(flush_period_s=0.0)
    with pytest.raises(GraphError, match='topics'):
        RecordOptions(topics=('a:notatype',))


def frame_cdr(stamp_ns: int) -> bytes:
    """A little-endian CDR message that starts with a Header stamp (what header_stamp_ns reads)."""
    sec, nanosec = divmod(stamp_ns, 1_000_000_000)
    return b'\x00\x01\x00\x00' + sec.to_bytes(4, 'little') + nanosec.to_bytes(4, 'little') + b'x'


def test_header_stamp_is_read_from_cdr() -> None:
    from rclpy.serialization import serialize_message
    from sensor_msgs.msg import JointState

    msg = JointState()
    msg.header.stamp.sec, msg.header.stamp.nanosec = 1_797_000_000, 123_456_789
    assert header_stamp_ns(serialize_message(msg)) == 1_797_000_000_123_456_789
    assert header_stamp_ns(b'\x00') is None


def test_a_bag_closes_once_every_stream_holds_the_trial(tmp_path: Path) -> None:
    recorder, writers = make_recorder(tmp_path)
    start = TrialEvent('start', 'take', 0, 10**9, 3, 100.0)  # stamps 1.00, 1.01, 1.02 s
    end = TrialEvent('end', 'take', 0, 10**9 + 20_000_000, 3, 100.0)
    recorder.on_event(start, 'ev', 'std_msgs/msg/String', b's', 0)
    streams = frozenset({'/a', '/b'})
    for i in range(3):
        recorder.on_message('/a', JOINT_STATE, frame_cdr(10**9 + i * 10_000_000), 1 + i)
    recorder.on_event(end, 'ev', 'std_msgs/msg/String', b'e', 10, streams)
    recorder.on_message('/b', JOINT_STATE, frame_cdr(5 * 10**9), 11)  # outside the trial
    for i in range(2):
        recorder.on_message('/b', JOINT_STATE, frame_cdr(10**9 + i * 10_000_000), 12 + i)
        assert not writers[0].closed  # /b still short of the trial's frames
    recorder.on_message('/b', JOINT_STATE, frame_cdr(10**9 + 20_000_000), 20)
    assert writers[0].closed  # no grace period waited for
    assert len(writers[0].messages) == 1 + 3 + 1 + 1 + 3


def test_trial_requests_round_trip_and_are_checked() -> None:
    request = TrialRequest('/data/take.amc', iteration=2)
    assert TrialRequest.from_json(request.to_json()) == request
    answer = TrialRequest.from_json(request.answer('no such file').to_json())
    assert (answer.ok, answer.error, answer.iteration) == (False, 'no such file', 2)
    assert request.answer().ok
    for text, message in (
        ('not json', 'not JSON'),
        ('[1]', 'JSON object'),
        ('{"iteration": 1}', "'file' is required"),
        ('{"file": "a.amc", "iteration": true}', "'iteration' must be int"),
        ('{"file": "a.amc", "iteration": -1}', '>= 0'),
    ):
        with pytest.raises(TrialEventError, match=message):
            TrialRequest.from_json(text)
