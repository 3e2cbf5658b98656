"""Tests of :mod:`puppet_graph.bag`: format, round trips, SIGKILL safety, truncation, recovery."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import tempfile
import textwrap
import threading
import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.interfaces import (
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)
from rosbags.rosbag2 import CompressionFormat, CompressionMode, Reader, StoragePlugin, Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from puppet_graph.bag import (
    BagWriter,
    bag_info,
    message_definition,
    qos_profile,
    read_bag,
    recover,
    type_description_hash,
)
from puppet_graph.errors import BagError, BagWarning

TS = get_typestore(Stores.ROS2_JAZZY)
JOINT_STATE = 'sensor_msgs/msg/JointState'
STRING = 'std_msgs/msg/String'
PACKAGE_DIR = Path(__file__).resolve().parents[1]
VENV_SHARE = Path(sys.prefix) / 'share'
NAMES = [f'joint_{j}' for j in range(20)]
FOREVER = QosTime(9223372036, 854775807)


def joint_state(i: int, names: list[str] = NAMES) -> bytes:
    """CDR of a JointState whose stamp and positions carry the counter ``i``."""
    n = len(names)
    msg = TS.types[JOINT_STATE](
        header=TS.types['std_msgs/msg/Header'](
            stamp=TS.types['builtin_interfaces/msg/Time'](sec=i, nanosec=1000 * i),
            frame_id='pelvis',
        ),
        name=names,
        position=np.arange(n, dtype=np.float64) * 0.01 + i,
        velocity=np.full(n, -float(i)),
        effort=np.zeros(0),
    )
    return bytes(TS.serialize_cdr(msg, JOINT_STATE))


def string(text: str) -> bytes:
    return bytes(TS.serialize_cdr(TS.types[STRING](data=text), STRING))


def ros_qos(durability: QosDurability = QosDurability.VOLATILE) -> Qos:
    """rosbags' form of :func:`puppet_graph.bag.qos_profile`'s defaults."""
    return Qos(
        QosHistory.UNKNOWN,
        0,
        QosReliability.RELIABLE,
        durability,
        FOREVER,
        FOREVER,
        QosLiveliness.AUTOMATIC,
        FOREVER,
        False,
    )


def write_sample(path: Path, n: int = 200, **kwargs: Any) -> list[tuple[str, int, bytes]]:
    """A bag with JointState at 1 kHz and a String every 10th step; returns what was written."""
    written: list[tuple[str, int, bytes]] = []
    t0 = 1_700_000_000_000_000_000
    with BagWriter(path, **kwargs) as bag:
        bag.add_topic('/human/joint_states', JOINT_STATE)
        bag.add_topic('/trial/events', STRING)
        for i in range(n):
            t = t0 + i * 1_000_000
            data = joint_state(i)
            bag.write('/human/joint_states', t, data)
            written.append(('/human/joint_states', t, data))
            if i % 10 == 0:
                data = string(f'event {i}')
                bag.write('/trial/events', t + 1, data, publish_time_ns=t)
                written.append(('/trial/events', t + 1, data))
    return written


def metadata(path: Path) -> dict[str, Any]:
    info = yaml.safe_load((path / 'metadata.yaml').read_text())
    assert isinstance(info, dict)
    return dict(info['rosbag2_bagfile_information'])


def the_mcap(path: Path) -> Path:
    (file,) = path.glob('*.mcap')
    return file


def salvaged(path: Path) -> list[Any]:
    """``read_bag(path, salvage=True)``: the messages, after a BagWarning if it is damaged."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter('always')
        got = list(read_bag(path, salvage=True))
    assert all(issubclass(w.category, BagWarning) for w in caught), caught
    return got


# --- message definitions -----------------------------------------------------------------------


def test_definition_is_the_installed_text_with_dependencies_in_rosbag2_layout() -> None:
    text = message_definition(JOINT_STATE)
    sep = '=' * 80 + '\n'
    own = (VENV_SHARE / 'sensor_msgs/msg/JointState.msg').read_text()
    header = (VENV_SHARE / 'std_msgs/msg/Header.msg').read_text()
    stamp = (VENV_SHARE / 'builtin_interfaces/msg/Time.msg').read_text()
    assert text == (
        f'{own}\n{sep}MSG: std_msgs/Header\n{header}\n{sep}MSG: builtin_interfaces/Time\n{stamp}'
    )
    assert message_definition('std_msgs/msg/Empty') == ''
    assert message_definition('sensor_msgs/JointState') == text
    # The same field structure as the typestore's own definition.
    parsed = get_types_from_msg(text.split(sep)[0], JOINT_STATE)
    assert parsed[JOINT_STATE] == TS.fielddefs[JOINT_STATE]


def test_type_hashes_match_the_typestore() -> None:
    for msgtype in (JOINT_STATE, STRING, 'std_msgs/msg/Empty', 'std_msgs/msg/Header'):
        assert type_description_hash(msgtype) == TS.hash_rihs01(msgtype)


def test_unknown_type_is_a_bag_error_naming_it(tmp_path: Path) -> None:
    with BagWriter(tmp_path / 'bag') as bag, pytest.raises(BagError) as err:
        bag.add_topic('/x', 'nope_msgs/msg/Nothing')
    assert 'nope_msgs/msg/Nothing' in str(err.value)
    assert "'/x'" in str(err.value) and str(tmp_path / 'bag') in str(err.value)
    with pytest.raises(BagError, match='not_a_type'):
        message_definition('not_a_type')


# --- round trip --------------------------------------------------------------------------------


def test_round_trip_through_our_reader_rosbags_and_mcap(tmp_path: Path) -> None:
    bag = tmp_path / 'trial_01'
    written = write_sample(bag)

    # (a) our reader: everything, in order, with types and publish times.
    got = list(read_bag(bag))
    assert [(m.topic, m.log_time_ns, m.data) for m in got] == written
    assert {m.msgtype for m in got} == {JOINT_STATE, STRING}
    events = [m for m in got if m.topic == '/trial/events']
    assert all(m.publish_time_ns == m.log_time_ns - 1 for m in events)
    assert [m.topic for m in read_bag(bag, topics=['/trial/events'])] == ['/trial/events'] * 20

    # (b) rosbags: deserialize and compare fields.
    with Reader(bag) as reader:
        assert reader.message_count == len(written)
        rows = [(c.topic, t, bytes(d)) for c, t, d in reader.messages()]
        assert rows == written
        for conn, _, data in reader.messages(
            [c for c in reader.connections if c.topic == '/human/joint_states']
        ):
            msg = TS.deserialize_cdr(data, conn.msgtype)
            i = msg.header.stamp.sec
            assert msg.name == NAMES
            assert msg.header.stamp.nanosec == 1000 * i
            np.testing.assert_array_equal(msg.position, np.arange(20) * 0.01 + i)

    # (c) mcap's seeking reader + mcap_ros2: decoded messages equal.
    with the_mcap(bag).open('rb') as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        assert reader.get_header().profile == 'ros2'
        summary = reader.get_summary()
        assert summary is not None and summary.statistics is not None
        assert summary.statistics.message_count == len(written)
        assert {s.encoding for s in summary.schemas.values()} == {'ros2msg'}
        assert {c.message_encoding for c in summary.channels.values()} == {'cdr'}
        assert {c.compression for c in summary.chunk_indexes} == {'zstd'}
        assert all(c.message_index_offsets for c in summary.chunk_indexes)
        decoded = list(reader.iter_decoded_messages(log_time_order=False))
    assert [(c.topic, m.log_time) for _, c, m, _ in decoded] == [(t, s) for t, s, _ in written]
    for _, channel, _, msg in decoded:
        if channel.topic == '/human/joint_states':
            i = msg.header.stamp.sec
            assert list(msg.name) == NAMES and msg.header.frame_id == 'pelvis'
            assert list(msg.position) == pytest.approx(list(np.arange(20) * 0.01 + i))
        else:
            assert msg.data.startswith('event ')


def test_metadata_matches_what_rosbags_writes(tmp_path: Path) -> None:
    ours, theirs = tmp_path / 'ours', tmp_path / 'theirs'
    written = write_sample(ours, n=50)
    with BagWriter(tmp_path / 'latched') as latched:
        latched.add_topic('/robot_description', STRING)

    writer = Writer(theirs, version=9, storage_plugin=StoragePlugin.MCAP)
    writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
    with writer:
        conns = {
            topic: writer.add_connection(
                topic, msgtype, typestore=TS, offered_qos_profiles=[ros_qos()]
            )
            for topic, msgtype in (('/human/joint_states', JOINT_STATE), ('/trial/events', STRING))
        }
        for topic, t, data in written:
            writer.write(conns[topic], t, data)

    a, b = metadata(ours), metadata(theirs)
    assert set(a) == set(b)
    for key in ('version', 'storage_identifier', 'duration', 'starting_time', 'message_count'):
        assert a[key] == b[key], key
    assert (a['compression_format'], a['compression_mode']) == ('', '')
    assert (a['compression_format'], a['compression_mode']) == (
        b['compression_format'],
        b['compression_mode'],
    )
    assert a['custom_data'] is None and b['custom_data'] is None
    assert a['ros_distro'] == 'jazzy' and b['ros_distro'] == 'rosbags'
    assert a['relative_file_paths'] == ['ours_0.mcap']  # rosbag2's name; rosbags: theirs.mcap
    assert len(a['files']) == len(b['files']) == 1
    assert set(a['files'][0]) == set(b['files'][0])
    assert {k: v for k, v in a['files'][0].items() if k != 'path'} == {
        k: v for k, v in b['files'][0].items() if k != 'path'
    }
    for ta, tb in zip(a['topics_with_message_count'], b['topics_with_message_count'], strict=True):
        assert set(ta) == set(tb) and set(ta['topic_metadata']) == set(tb['topic_metadata'])
        assert ta == tb  # name, type, cdr, QoS list, RIHS01 hash and count all equal

    # The QoS default of a description topic is transient_local (latched).
    (topic,) = metadata(tmp_path / 'latched')['topics_with_message_count']
    assert topic['topic_metadata']['offered_qos_profiles'] == [
        qos_profile(durability='transient_local')
    ]
    # Our file also reads with rosbags using the QoS stored in the channel records.
    with Reader(tmp_path / 'latched') as reader:
        assert reader.connections[0].ext.offered_qos_profiles == [
            ros_qos(QosDurability.TRANSIENT_LOCAL)
        ]


def test_qos_given_as_yaml_or_mappings_and_validated(tmp_path: Path) -> None:
    with BagWriter(tmp_path / 'bag') as bag:
        bag.add_topic('/a', STRING, qos_profiles='- reliability: best_effort\n  depth: 5\n')
        bag.add_topic('/b', STRING, qos_profiles=[{'durability': 'transient_local'}])
        with pytest.raises(BagError, match="'/c'.*reliability"):
            bag.add_topic('/c', STRING, qos_profiles=[{'reliability': 'sometimes'}])
        with pytest.raises(BagError, match='added twice'):
            bag.add_topic('/a', STRING)
        with pytest.raises(BagError, match="'/nope'.*not added"):
            bag.write('/nope', 1, b'')
    a, b = (t['topic_metadata'] for t in metadata(tmp_path / 'bag')['topics_with_message_count'])
    assert a['offered_qos_profiles'][0]['reliability'] == 'best_effort'
    assert a['offered_qos_profiles'][0]['depth'] == 5
    assert b['offered_qos_profiles'] == [qos_profile(durability='transient_local')]
    with pytest.raises(BagError, match='closed'):
        bag.write('/a', 1, b'')


# --- flushing while open -----------------------------------------------------------------------


def test_chunks_reach_the_file_by_period_size_and_flush(tmp_path: Path) -> None:
    path = tmp_path / 'open'
    bag = BagWriter(path, flush_period_s=0.05, chunk_size=4000)
    assert metadata(path)['message_count'] == 0  # metadata.yaml exists from the start
    bag.add_topic('/a', STRING)
    bag.write('/a', 1, string('one'))
    assert bag.pending_messages == 1
    assert salvaged(path) == []  # still in the chunk in progress
    with pytest.raises(BagError, match='unfinished'):
        list(read_bag(path))  # an open writer's file has no footer yet: salvage only
    time.sleep(0.06)
    bag.write('/a', 2, string('two'))  # the period has elapsed: this write flushes
    assert bag.pending_messages == 0
    assert [m.log_time_ns for m in salvaged(path)] == [1, 2]
    assert metadata(path)['message_count'] == 2
    bag.write('/a', 3, string('three'))
    assert not bag.flush_if_due()
    time.sleep(0.06)
    assert bag.flush_if_due()  # a node's timer
    assert len(salvaged(path)) == 3
    for i in range(4, 30):  # ~200 B each: the 4000 B chunk size triggers before the period
        bag.write('/a', i, string('x' * 190))
    assert 0 < bag.pending_messages < 26
    bag.flush()
    assert len(salvaged(path)) == 29
    info = bag_info(path)
    assert not info['finished'] and info['message_count'] == 29
    assert info['metadata_message_count'] == 29 and info['truncated_bytes'] == 0
    bag.close()
    bag.close()  # idempotent
    bag.flush()  # harmless after close
    info = bag_info(path)
    assert info['finished'] and info['message_counts'] == {'/a': 29}
    assert len(list(read_bag(path))) == 29  # finished: it checks out
    assert info['types'] == {'/a': STRING} and info['messages_recovered'] == 0


def rosbag2_records(mcap: Path) -> list[dict[str, Any]]:
    """The ``rosbag2`` metadata records (rosbag2's MCAP plugin reads them; the last wins)."""
    with mcap.open('rb') as stream:
        records = [m for m in make_reader(stream).iter_metadata() if m.name == 'rosbag2']
    return [yaml.safe_load(r.metadata['serialized_metadata']) for r in records]


def test_snapshot_of_an_open_writer_recovers_with_every_flushed_message(tmp_path: Path) -> None:
    """Copying the folder of a live writer is what a SIGKILL leaves on disk."""
    live, snapshot = tmp_path / 'live', tmp_path / 'snapshot'
    bag = BagWriter(live, flush_period_s=60.0)
    bag.add_topic('/human/joint_states', JOINT_STATE)
    for i in range(10):
        bag.write('/human/joint_states', 100 + i, joint_state(i))
    bag.flush()
    bag.add_topic('/robot_description', STRING)  # registered after the last chunk
    bag.flush()  # metadata.yaml lists it; the MCAP file does not have its channel yet
    bag.write('/human/joint_states', 200, joint_state(99))  # pending: lost in the snapshot
    shutil.copytree(live, snapshot)
    bag.close()

    result = recover(snapshot)
    assert result['recovered'] and result['message_count'] == 10
    assert result['message_counts'] == {'/human/joint_states': 10, '/robot_description': 0}
    assert [r['message_count'] for r in rosbag2_records(the_mcap(snapshot))] == [10]
    with Reader(snapshot) as reader:
        assert {c.topic for c in reader.connections} == {
            '/human/joint_states',
            '/robot_description',
        }
        assert [t for _, t, _ in reader.messages()] == list(range(100, 110))
    with the_mcap(snapshot).open('rb') as stream:
        summary = make_reader(stream).get_summary()
        assert summary is not None
        assert {c.topic for c in summary.channels.values()} == {
            '/human/joint_states',
            '/robot_description',
        }
    # The writer's own file: one record at open, one at close, as rosbag2 writes them.
    opened, closed = rosbag2_records(the_mcap(live))
    assert (opened['message_count'], closed['message_count']) == (0, 11)
    assert closed == metadata(live)


def test_recover_fixes_a_stale_metadata_yaml_of_a_finished_file(tmp_path: Path) -> None:
    path = tmp_path / 'stale'
    write_sample(path, n=30)
    fresh = (path / 'metadata.yaml').read_text()
    stale = metadata(path)
    stale['message_count'] = 0
    for topic in stale['topics_with_message_count']:
        topic['message_count'] = 0
    (path / 'metadata.yaml').write_text(yaml.safe_dump({'rosbag2_bagfile_information': stale}))
    assert recover(path)['recovered']
    assert (path / 'metadata.yaml').read_text() == fresh
    assert not recover(path)['recovered']


# --- SIGKILL -----------------------------------------------------------------------------------

CHILD = textwrap.dedent(
    """
    import sys, time
    import numpy as np
    sys.path.insert(0, {package!r})
    from rosbags.typesys import Stores, get_typestore
    from puppet_graph.bag import BagWriter

    ts = get_typestore(Stores.ROS2_JAZZY)
    JointState = ts.types['sensor_msgs/msg/JointState']
    Header = ts.types['std_msgs/msg/Header']
    Time = ts.types['builtin_interfaces/msg/Time']
    names = ['joint_%d' % j for j in range(20)]
    bag = BagWriter({bag!r}, flush_period_s={period!r})
    bag.add_topic('/human/joint_states', 'sensor_msgs/msg/JointState')
    print('ready', flush=True)
    i = 0
    next_t = time.monotonic()
    while True:
        msg = JointState(
            header=Header(stamp=Time(sec=i, nanosec=0), frame_id='pelvis'), name=names,
            position=np.full(20, float(i)), velocity=np.zeros(20), effort=np.zeros(0))
        t = time.time_ns()
        bag.write('/human/joint_states', t, ts.serialize_cdr(msg, 'sensor_msgs/msg/JointState'))
        sys.stdout.write('%d %d\\n' % (i, t))
        sys.stdout.flush()
        i += 1
        next_t += {interval!r}
        delay = next_t - time.monotonic()
        if delay > 0:
            time.sleep(delay)
    """
)


def test_sigkilled_writer_leaves_a_readable_prefix_and_recover_finishes_it(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    period, interval = 0.25, 0.002  # 500 Hz
    bag = tmp_path / 'killed'
    code = CHILD.format(package=str(PACKAGE_DIR), bag=str(bag), period=period, interval=interval)
    child = subprocess.Popen(
        [sys.executable, '-c', code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    lines: list[str] = []
    ready = threading.Event()

    def pump() -> None:
        assert child.stdout is not None
        for line in child.stdout:
            if line.strip() == 'ready':
                ready.set()
            else:
                lines.append(line)

    reader = threading.Thread(target=pump, daemon=True)
    reader.start()
    try:
        assert ready.wait(30), child.stderr.read() if child.poll() is not None else 'no ready'
        time.sleep(1.5)
    finally:
        os.kill(child.pid, signal.SIGKILL)
        child.wait(10)
        reader.join(10)
    printed = [tuple(map(int, line.split())) for line in lines if line.endswith('\n')]
    assert len(printed) > 300, 'the child wrote too few messages'
    log_time = dict(printed)
    last_printed = printed[-1][0]

    # Read the unfinished bag directly (salvage): a contiguous prefix 0..k.
    counters = [TS.deserialize_cdr(m.data, m.msgtype).header.stamp.sec for m in salvaged(bag)]
    with pytest.raises(BagError, match='unfinished'):
        list(read_bag(bag))
    k = counters[-1]
    assert counters == list(range(k + 1))
    lost = list(range(k + 1, last_printed + 1))
    span_s = (log_time[lost[-1]] - log_time[lost[0]]) / 1e9 if lost else 0.0
    with capsys.disabled():
        print(
            f'\n[SIGKILL] wrote >= {last_printed + 1}, bag holds {k + 1}, lost {len(lost)} '
            f'spanning {span_s * 1e3:.0f} ms of log time (bound {period * 1e3:.0f} ms + 1 msg)'
        )
    assert k <= last_printed + 1  # at most the message written but not yet printed
    assert span_s <= period + interval
    info = bag_info(bag)
    assert not info['finished'] and info['message_count'] == k + 1
    assert info['messages_recovered'] == k + 1
    assert metadata(bag)['message_count'] <= k + 1  # last rewrite: one flush behind at most

    # Recover in place; then rosbags and mcap's seeking reader read the same k+1 messages.
    result = recover(bag)
    assert result['recovered'] and result['finished'] and result['message_count'] == k + 1
    assert metadata(bag)['message_count'] == k + 1
    with Reader(bag) as ros_reader:
        assert ros_reader.message_count == k + 1
        secs = [
            TS.deserialize_cdr(d, c.msgtype).header.stamp.sec for c, _, d in ros_reader.messages()
        ]
    assert secs == list(range(k + 1))
    with the_mcap(bag).open('rb') as stream:
        mcap_reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        summary = mcap_reader.get_summary()
        assert summary is not None and summary.statistics is not None
        assert summary.statistics.message_count == k + 1
        assert [m.header.stamp.sec for *_, m in mcap_reader.iter_decoded_messages()] == secs
    assert not recover(bag)['recovered']  # a finished bag is left alone
    assert len(list(read_bag(bag))) == k + 1  # recovered: it checks out


# --- truncation and bad input ------------------------------------------------------------------


@pytest.fixture(scope='module')
def reference_bag(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, list[tuple[str, int]]]:
    path = tmp_path_factory.mktemp('reference') / 'ref'
    written = write_sample(path, n=150, chunk_size=3000)  # ~10 chunks
    return path, [(topic, t) for topic, t, _ in written]


def cut_copy(reference: Path, size: int, where: Path) -> Path:
    bag = where / 'cut'
    bag.mkdir()
    shutil.copy(reference / 'metadata.yaml', bag / 'metadata.yaml')
    source = the_mcap(reference)
    (bag / source.name).write_bytes(source.read_bytes()[:size])
    return bag


@settings(max_examples=40, derandomize=True, deadline=None, database=None)
@given(fraction=st.floats(0.0, 1.0))
def test_truncated_file_reads_as_a_prefix_and_recovers(
    reference_bag: tuple[Path, list[tuple[str, int]]], fraction: float
) -> None:
    reference, full = reference_bag
    size = round(fraction * the_mcap(reference).stat().st_size)
    with tempfile.TemporaryDirectory() as where:
        bag = cut_copy(reference, size, Path(where))
        # A cut file is damage: a BagError naming the file, unless salvaging, which reads
        # the complete prefix (BagError is the only error ever allowed).
        if size < the_mcap(reference).stat().st_size:
            with pytest.raises(BagError, match=the_mcap(reference).name):
                list(read_bag(bag))
        got = [(m.topic, m.log_time_ns) for m in salvaged(bag)]
        assert got == full[: len(got)]
        info = bag_info(bag)
        assert info['message_count'] == len(got)
        result = recover(bag)
        assert result['finished'] and result['message_count'] == len(got)
        assert [(m.topic, m.log_time_ns) for m in read_bag(bag)] == got  # recovered: sound
        with Reader(bag) as reader:
            assert reader.message_count == len(got)
            assert [(c.topic, t) for c, t, _ in reader.messages()] == got


def test_cut_before_the_closing_magic_keeps_everything(
    reference_bag: tuple[Path, list[tuple[str, int]]], tmp_path: Path
) -> None:
    reference, full = reference_bag
    bag = cut_copy(reference, the_mcap(reference).stat().st_size - 1, tmp_path)
    with pytest.raises(BagError, match='unfinished'):
        list(read_bag(bag))
    assert [(m.topic, m.log_time_ns) for m in salvaged(bag)] == full
    info = bag_info(bag)
    assert not info['finished'] and info['messages_recovered'] == len(full)
    assert recover(bag)['finished']


def test_not_a_bag_is_a_bag_error_with_the_path(tmp_path: Path) -> None:
    folder = tmp_path / 'holiday_photos'
    folder.mkdir()
    (folder / 'a.txt').write_text('hello')
    for call in (
        lambda: list(read_bag(folder)),
        lambda: bag_info(folder),
        lambda: recover(folder),
    ):
        with pytest.raises(BagError, match='holiday_photos'):
            call()
    with pytest.raises(BagError, match='no_such_bag'):
        list(read_bag(tmp_path / 'no_such_bag'))
    fake = tmp_path / 'fake'
    fake.mkdir()
    (fake / 'fake_0.mcap').write_bytes(b'PK\x03\x04 definitely a zip file')
    with pytest.raises(BagError, match='not an MCAP file'):
        list(read_bag(fake))
    with pytest.raises(BagError, match='exists already'):
        BagWriter(folder)


# --- throughput --------------------------------------------------------------------------------


def test_throughput(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    n = 20_000
    payloads = [joint_state(i) for i in range(n)]  # a stream: every stamp later than the last
    t0 = time.perf_counter()
    with BagWriter(tmp_path / 'fast') as bag:
        bag.add_topic('/human/joint_states', JOINT_STATE)
        for i in range(n):
            bag.write('/human/joint_states', 1_000_000 * i, payloads[i])
    written_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    count = sum(1 for _ in read_bag(tmp_path / 'fast'))
    read_s = time.perf_counter() - t0
    size = the_mcap(tmp_path / 'fast').stat().st_size
    with capsys.disabled():
        print(
            f'\n[throughput] write {n / written_s:,.0f} msg/s, read {n / read_s:,.0f} msg/s, '
            f'{len(payloads[0])} B CDR each, file {size / 1e3:.0f} kB '
            f'({n * len(payloads[0]) / size:.1f}x zstd)'
        )
    assert count == n


def test_a_recorded_topic_is_offered_back_with_the_qos_its_publishers_offered() -> None:
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, ReliabilityPolicy

    from puppet_graph import ros_io

    fallback = ros_io.STREAM_QOS
    assert ros_io.replay_qos([], fallback) is fallback
    stream = ros_io.replay_qos(ros_io.offered_qos('human/joint_states'), fallback)
    latched = ros_io.replay_qos(ros_io.offered_qos('robot_description'), fallback)
    assert (stream.history, stream.durability) == (
        HistoryPolicy.KEEP_ALL,
        DurabilityPolicy.VOLATILE,
    )
    assert (latched.history, latched.depth, latched.durability) == (
        HistoryPolicy.KEEP_LAST,
        1,
        DurabilityPolicy.TRANSIENT_LOCAL,
    )
    # one best-effort publisher among reliable ones: best effort; one volatile: volatile
    mixed = [qos_profile(durability='transient_local'), qos_profile(reliability='best_effort')]
    adapted = ros_io.replay_qos(mixed, fallback)
    assert adapted.reliability == ReliabilityPolicy.BEST_EFFORT
    assert adapted.durability == DurabilityPolicy.VOLATILE
