"""Graph tests: replay → record in separate processes on their own DDS domain.

launch_testing style without launch: start the real executables, poll readiness (the replay
waits until the recorder's subscription matches), check what was recorded and the exit codes.
"""

from __future__ import annotations

import signal
import time
from pathlib import Path

import numpy as np
import pytest
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore

from mocap_bridge.readers import read_motion
from mocap_bridge.urdf import skeleton_to_urdf
from puppet_graph.bag import read_bag
from puppet_graph.errors import BagCheckError, BagWarning
from puppet_graph.processes import NodeProcess, child_env, wait_until
from puppet_graph.trial import TrialEvent, description_digest

PROJECT_ROOT = Path(__file__).resolve().parents[4]
DATA = PROJECT_ROOT / 'data' / 'mocap'
SHARED_MOCAP = PROJECT_ROOT.parent / 'shared' / 'mocap'

AMC = DATA / 'hdm05/amc/rotateArmsBothBackward1Reps/HDM_bd_rotateArmsBothBackward1Reps_001_120.amc'
LONG_AMC = DATA / 'hdm05/amc/throwBasketball/HDM_bk_throwBasketball_004_120.amc'
TYPESTORE = get_typestore(Stores.ROS2_JAZZY)


def start_graph(
    tmp_path: Path, domain: int, motion_file: Path, rate_scale: float, **record_params: object
) -> tuple[NodeProcess, NodeProcess]:
    env = child_env(domain, {'ROS_LOG_DIR': str(tmp_path / 'ros_log')})
    record = NodeProcess(
        'puppet_graph',
        'record',
        log_dir=tmp_path / 'logs',
        env=env,
        params={'output_dir': str(tmp_path / 'bags'), **record_params},
    ).start()
    replay = NodeProcess(
        'mocap_bridge',
        'replay',
        log_dir=tmp_path / 'logs',
        env=env,
        params={
            'file': str(motion_file),
            'rate_scale': rate_scale,
            'wait_for_subscribers': 1,
            'wait_timeout': 20.0,
        },
    ).start()
    return record, replay


def joint_messages(bag: Path, *, salvage: bool = False) -> list[tuple[int, object]]:
    """The human frames of a bag; ``salvage`` for a killed recorder's unfinished bag, which the
    checked read refuses."""
    out = []
    for message in read_bag(bag, salvage=salvage):
        if message.topic == '/human/joint_states':
            msg = TYPESTORE.deserialize_cdr(message.data, message.msgtype)
            out.append((message.log_time_ns, msg))
    return out


def stamp_ns(msg: object) -> int:
    stamp = msg.header.stamp  # type: ignore[attr-defined]
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def test_replay_4x_into_record_keeps_every_frame(tmp_path: Path, ros_domain: int) -> None:
    motion = read_motion(AMC)
    record, replay = start_graph(tmp_path, ros_domain, AMC, 4.0)
    try:
        assert replay.wait(60) == 0, replay.log_tail()
        bag_dir = tmp_path / 'bags' / f'{AMC.stem}_iter0'
        wait_until(lambda: (bag_dir / 'metadata.yaml').exists(), 10, 'the trial bag')
        time.sleep(1.5)  # the recorder closes the bag end_grace_s (0.5 s) after the end event
    finally:
        code = record.stop()
    assert code == 0, record.log_tail()

    frames = joint_messages(bag_dir)
    assert len(frames) == motion.frames == 92
    stamps = np.array([stamp_ns(m) for _, m in frames])
    expected = stamps[0] + np.round(np.arange(92) * 1e9 / 120.0).astype(np.int64)
    np.testing.assert_array_equal(stamps, expected)
    names = motion.skeleton.channel_names
    for i, (_, msg) in enumerate(frames):
        assert list(msg.name) == names  # type: ignore[attr-defined]
        np.testing.assert_allclose(msg.position, motion.values[i], rtol=0, atol=0)  # type: ignore[attr-defined]
    # received 4x faster than the trial's own timing
    log_times = np.array([t for t, _ in frames])
    assert (log_times[-1] - log_times[0]) * 1e-9 < 0.6 * motion.duration_s

    # trial events bracket the frames, the URDF is in the bag
    topics = [m.topic for m in read_bag(bag_dir)]
    assert '/human/robot_description' in topics
    events = [
        TrialEvent.from_json(TYPESTORE.deserialize_cdr(m.data, m.msgtype).data)
        for m in read_bag(bag_dir)
        if m.topic == '/trial/events'
    ]
    assert [e.kind for e in events] == ['start', 'end']
    urdfs = [
        TYPESTORE.deserialize_cdr(m.data, m.msgtype).data
        for m in read_bag(bag_dir)
        if m.topic == '/human/robot_description'
    ]
    assert [description_digest(u) for u in urdfs] == [events[0].description]
    assert urdfs[0] == skeleton_to_urdf(motion.skeleton)
    assert events[1].frames == 92 and events[1].stamp_ns == stamps[-1]

    # the same bag through rosbags' own reader and through mcap's
    with Reader(bag_dir) as reader:
        connections = [c for c in reader.connections if c.topic == '/human/joint_states']
        rosbags_stamps = [
            stamp_ns(TYPESTORE.deserialize_cdr(raw, c.msgtype))
            for c, _, raw in reader.messages(connections=connections)
        ]
    assert rosbags_stamps == stamps.tolist()
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    mcap_files = sorted(bag_dir.glob('*.mcap'))
    with open(mcap_files[0], 'rb') as stream:
        decoded = [
            stamp_ns(msg)
            for _, channel, _, msg in make_reader(
                stream, decoder_factories=[DecoderFactory()]
            ).iter_decoded_messages(topics=['/human/joint_states'])
        ]
    assert decoded == stamps.tolist()


def test_sigkilled_recorder_leaves_a_readable_bag(tmp_path: Path, ros_domain: int) -> None:
    flush_period = 0.25
    record, replay = start_graph(tmp_path, ros_domain, LONG_AMC, 1.0, flush_period_s=flush_period)
    bag_dir = tmp_path / 'bags' / f'{LONG_AMC.stem}_iter0'
    try:
        wait_until(lambda: (bag_dir / 'metadata.yaml').exists(), 30, 'the trial bag')
        time.sleep(2.0)  # well inside the 4 s trial
        killed_at = time.time_ns()
        assert record.kill() == -signal.SIGKILL
        assert replay.wait(30) == 0, replay.log_tail()
    finally:
        record.stop()
        replay.stop()
    with pytest.raises(BagCheckError, match='unfinished'):
        joint_messages(bag_dir)  # a killed recorder's bag is damage to a checked read
    with pytest.warns(BagWarning):
        frames = joint_messages(bag_dir, salvage=True)
    assert len(frames) > 100, 'about 2 s at 120 Hz were recorded before the kill'
    stamps = np.array([stamp_ns(m) for _, m in frames])
    assert np.all(np.diff(stamps) > 0)
    # a contiguous prefix of the trial: no frame missing before the lost tail
    steps = np.round(np.diff(stamps) * 120e-9)
    np.testing.assert_array_equal(steps, 1)
    lost_s = (killed_at - frames[-1][0]) * 1e-9
    assert lost_s <= flush_period + 0.1, f'lost {lost_s:.3f} s > bound {flush_period} s'
    print(f'SIGKILL: {len(frames)} frames kept, tail lost {lost_s * 1000:.0f} ms')


def test_bag_replay_reproduces_a_recorded_trial(tmp_path: Path, ros_domain: int) -> None:
    record, replay = start_graph(tmp_path / 'first', ros_domain, AMC, 4.0)
    bag_dir = tmp_path / 'first' / 'bags' / f'{AMC.stem}_iter0'
    try:
        assert replay.wait(60) == 0, replay.log_tail()
        wait_until(lambda: (bag_dir / 'metadata.yaml').exists(), 10, 'the trial bag')
        time.sleep(1.5)
    finally:
        assert record.stop() == 0, record.log_tail()

    env = child_env(ros_domain, {'ROS_LOG_DIR': str(tmp_path / 'ros_log')})
    second = tmp_path / 'second'
    record = NodeProcess(
        'puppet_graph',
        'record',
        log_dir=second / 'logs',
        env=env,
        params={'output_dir': str(second / 'bags')},
    ).start()
    player = NodeProcess(
        'mocap_bridge',
        'bag_replay',
        log_dir=second / 'logs',
        env=env,
        params={'bag': str(bag_dir), 'rate_scale': 2.0, 'wait_for_subscribers': 1},
    ).start()
    try:
        assert player.wait(60) == 0, player.log_tail()
        replayed = second / 'bags' / bag_dir.name
        wait_until(lambda: (replayed / 'metadata.yaml').exists(), 10, 'the replayed bag')
        time.sleep(1.5)
    finally:
        assert record.stop() == 0, record.log_tail()

    def frames(bag: Path) -> list[bytes]:
        return [m.data for m in read_bag(bag) if m.topic == '/human/joint_states']

    original = frames(bag_dir)
    assert len(original) == 92
    assert frames(replayed) == original  # byte for byte, header stamps included
    gaps = np.diff([t for t, _ in joint_messages(replayed)]) * 1e-9
    recorded = np.diff([t for t, _ in joint_messages(bag_dir)]) * 1e-9
    # recorded timing scaled by 2: the replayed trial lasts half as long (within 50 ms)
    assert abs(gaps.sum() - recorded.sum() / 2.0) < 0.05
