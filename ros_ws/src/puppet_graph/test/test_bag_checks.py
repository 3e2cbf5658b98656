"""The checked bag reader (issue 20): a bag is checked against itself before it is used.

Every case a hostile tester found to play, report or hang silently: cut files, file lists
that repeat or borrow another trial's file or point at a FIFO, CRC-valid content damage
(truncated CDR, a wrong schema name, an unknown type, a log time 11.6 days ahead) and a
``compression_mode`` that is not a string. Each is a one-line ``BagError`` naming the bag
folder, the file and the topic — or, with ``salvage=True``, a warning and the usable messages.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import threading
import time
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
import yaml
from bag_damage import (
    copy_bag,
    cut_bag,
    edit_metadata,
    joint_state_with_nan,
    on_topic,
    rewrite_bag,
    the_mcap,
)

from mocap_bridge.inspect_cli import main as inspect_main
from puppet_graph.bag import BagMessage, bag_info, check_bag, open_bag, read_bag, recover
from puppet_graph.errors import BagCheckError, BagError, BagWarning

ROOT = Path(__file__).resolve().parents[4]
REFERENCE = ROOT / 'bags' / 'reference'
A = REFERENCE / 'HDM_bd_rotateArmsBothBackward1Reps_001_120_iter0'  # 556 messages, 181 kB
B = REFERENCE / 'HDM_bk_rotateArmsBothBackward1Reps_006_120_iter0'  # another trial
DAYS_11_6 = round(11.6 * 86400e9)


def strict_error(bag: Path) -> str:
    """The one-line message of ``read_bag(bag)``'s BagError (which must come)."""
    with pytest.raises(BagError) as err:
        list(read_bag(bag))
    text = str(err.value)
    assert '\n' not in text and text.startswith(f'{bag}: '), text
    return text


def salvaged(bag: Path) -> tuple[list[BagMessage], str]:
    """``read_bag(bag, salvage=True)``: the messages and the warning's text."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter('always')
        messages = list(read_bag(bag, salvage=True))
    (warning,) = caught
    assert issubclass(warning.category, BagWarning)
    return messages, str(warning.message)


def counts(messages: list[BagMessage]) -> dict[str, int]:
    out: dict[str, int] = {}
    for message in messages:
        out[message.topic] = out.get(message.topic, 0) + 1
    return out


def finishes_quickly(call: Callable[[], object], seconds: float = 10.0) -> object:
    """Run ``call`` in a thread; fail (instead of hanging the suite) if it does not return."""
    result: dict[str, object] = {}

    def target() -> None:
        try:
            result['value'] = call()
        except BaseException as exc:  # handed to the test below
            result['error'] = exc

    thread = threading.Thread(target=target, daemon=True)
    thread.start()
    thread.join(seconds)
    assert not thread.is_alive(), f'still blocked after {seconds} s (a FIFO opened?)'
    if 'error' in result:
        raise result['error']  # type: ignore[misc]
    return result.get('value')


# --- sound bags --------------------------------------------------------------------------------


@pytest.mark.parametrize('bag', sorted(p.name for p in REFERENCE.iterdir() if p.is_dir()))
def test_the_reference_bags_check_out(bag: str) -> None:
    checked = check_bag(REFERENCE / bag)
    assert checked.ok and checked.finished and checked.dropped == 0, checked.findings
    assert checked.counts == checked.metadata_counts
    assert len(checked.messages) == len(checked.decoded) == checked.message_count
    assert checked.start_ns is not None and checked.end_ns is not None
    assert all(checked.start_ns <= m.log_time_ns <= checked.end_ns for m in checked.messages)
    assert [m.data for m in read_bag(REFERENCE / bag)] == [m.data for m in checked.messages]


def test_topics_are_filtered_but_every_topic_is_checked(tmp_path: Path) -> None:
    checked = open_bag(A, topics=['/db/joint_states'])
    assert {m.topic for m in checked.messages} == {'/db/joint_states'}
    assert len(checked.decoded) == 92 and checked.decoded[0].position.shape == (20,)
    bag = rewrite_bag(A, tmp_path / 'bag', edit=on_topic('/trial/events', 0, cut_cdr))
    with pytest.raises(BagError, match='/trial/events'):
        list(read_bag(bag, topics=['/db/joint_states']))


# --- cut files ---------------------------------------------------------------------------------


def chunk_layout(bag: Path) -> tuple[list[tuple[int, int]], int]:
    """``([(end offset, messages up to that chunk's end)] per chunk, summary start)`` of a
    bag's MCAP file, from the ``mcap`` library (independent of the checked reader)."""
    from mcap.reader import make_reader

    with open(the_mcap(bag), 'rb') as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary is not None
        times = sorted(m.log_time for _, _, m in reader.iter_messages())
        ends = [
            (c.chunk_start_offset + c.chunk_length, sum(t <= c.message_end_time for t in times))
            for c in summary.chunk_indexes
        ]
    data = the_mcap(bag).read_bytes()
    # the footer: opcode, length, summary_start (u64), summary_offset_start, crc; the magic
    return ends, int.from_bytes(data[-37 + 9 : -37 + 17], 'little')


@pytest.mark.parametrize('where', ['in the first chunk', 'in the middle chunk', 'in the summary'])
def test_a_cut_file_is_an_error_naming_file_and_counts(tmp_path: Path, where: str) -> None:
    """Issue 20: cuts like these played 120, 267 and 551 of 556 messages with exit 0 and no
    word: a cut inside a chunk loses that chunk and what follows, a cut after the last one
    only the summary."""
    ends, summary_start = chunk_layout(A)
    middle = len(ends) // 2
    size, readable = {
        'in the first chunk': (ends[0][0] + 100, ends[0][1]),  # into the second chunk
        'in the middle chunk': (ends[middle][0] - 100, ends[middle - 1][1]),
        'in the summary': (summary_start + 16, ends[-1][1]),
    }[where]
    assert 0 < readable <= 556
    bag = cut_bag(A, tmp_path / 'cut', size)
    text = strict_error(bag)
    assert the_mcap(bag).name in text and 'unfinished MCAP file' in text
    assert f'{readable} complete messages' in text
    if where == 'in the middle chunk':  # a topic falls short of the metadata's count
        assert re.search(r'topic /[\w/]+: \d+ messages? read, metadata.yaml says \d+', text)
    messages, warning = salvaged(bag)
    assert len(messages) == readable
    assert f'{readable} of {readable} messages usable' in warning and 'unfinished' in warning
    assert not check_bag(bag).finished


# --- file lists --------------------------------------------------------------------------------


def test_a_file_listed_twice_is_an_error_and_read_once(tmp_path: Path) -> None:
    """Issue 20: every message played twice, exit 0."""
    bag = copy_bag(A, tmp_path / 'twice')
    edit_metadata(bag, lambda info: info['relative_file_paths'].append(the_mcap(bag).name))
    text = strict_error(bag)
    assert 'metadata.yaml: relative_file_paths[1]' in text and 'again' in text
    messages, _ = salvaged(bag)
    assert len(messages) == 556
    with pytest.raises(BagError, match='again'):
        bag_info(bag)


def test_another_trials_file_in_the_list_is_an_error(tmp_path: Path) -> None:
    """Issue 20: listing another trial's file merged two takes into one trial."""
    bag = copy_bag(A, tmp_path / 'merged')
    other = the_mcap(B)
    shutil.copy(other, bag / other.name)
    edit_metadata(bag, lambda info: info['relative_file_paths'].append(other.name))
    text = strict_error(bag)
    assert 'topic /robot_description: 2 messages read, metadata.yaml says 1' in text
    findings = check_bag(bag).findings
    assert any('outside the recorded time range' in f and other.name not in f for f in findings)
    messages, _ = salvaged(bag)
    assert len(messages) == 556  # the other take's messages are outside this one's time range


def test_another_trials_file_in_place_is_an_error(tmp_path: Path) -> None:
    bag = copy_bag(A, tmp_path / 'swapped')
    shutil.copy(the_mcap(B), the_mcap(bag))
    text = strict_error(bag)
    assert 'own rosbag2 metadata (754 messages' in text and '(556 messages' in text


def test_paths_out_of_the_bag_folder_are_refused(tmp_path: Path) -> None:
    bag = copy_bag(A, tmp_path / 'escape')
    outside = f'../{B.name}/{the_mcap(B).name}'
    edit_metadata(bag, lambda info: info.__setitem__('relative_file_paths', [outside]))
    assert 'points outside the bag folder' in strict_error(bag)
    linked = copy_bag(A, tmp_path / 'linked')
    the_mcap(linked).unlink()
    (linked / the_mcap(A).name).symlink_to(the_mcap(B))
    assert 'outside the bag folder' in strict_error(linked)


def test_a_missing_file_is_named(tmp_path: Path) -> None:
    bag = copy_bag(A, tmp_path / 'missing')
    the_mcap(bag).unlink()
    text = strict_error(bag)
    assert f'{the_mcap(A).name}: missing' in text


@pytest.mark.parametrize('where', ['mcap', 'mcap without metadata.yaml', 'metadata.yaml'])
def test_a_fifo_is_never_opened(tmp_path: Path, where: str) -> None:
    """Issue 20: a FIFO for the .mcap hung bag_replay and report."""
    bag = copy_bag(A, tmp_path / 'fifo')
    if where.startswith('mcap'):
        the_mcap(bag).unlink()
        os.mkfifo(bag / the_mcap(A).name)
        if where != 'mcap':
            (bag / 'metadata.yaml').unlink()
    else:
        (bag / 'metadata.yaml').unlink()
        os.mkfifo(bag / 'metadata.yaml')
    for call in (lambda: list(read_bag(bag)), lambda: bag_info(bag), lambda: recover(bag)):
        with pytest.raises(BagError, match='is a FIFO, not a regular file'):
            finishes_quickly(call)
    if where.startswith('mcap'):  # the .mcap file named alone
        with pytest.raises(BagError, match='is a FIFO'):
            finishes_quickly(lambda: list(read_bag(bag / the_mcap(A).name)))


# --- CRC-valid content damage ------------------------------------------------------------------


def cut_cdr(log_time: int, data: bytes) -> tuple[int, bytes]:
    return log_time, data[:-9]


def test_truncated_cdr_is_an_error_naming_topic_and_message(tmp_path: Path) -> None:
    bag = rewrite_bag(A, tmp_path / 'cdr', edit=on_topic('/db/joint_states', 5, cut_cdr))
    text = strict_error(bag)
    assert (
        'topic /db/joint_states: 1 message not deserializable as sensor_msgs/msg/JointState'
        in text
    )
    assert 'first: message 5 at' in text
    messages, warning = salvaged(bag)
    assert counts(messages)['/db/joint_states'] == 91 and '1 dropped' in warning


def test_a_wrong_schema_name_is_an_error(tmp_path: Path) -> None:
    bag = rewrite_bag(
        A, tmp_path / 'schema', schema_names={'sensor_msgs/msg/JointState': 'std_msgs/msg/String'}
    )
    text = strict_error(bag)
    assert "the file's schema is std_msgs/msg/String, metadata.yaml says " in text
    messages, _ = salvaged(bag)
    assert set(counts(messages)) == {
        '/robot_description',
        '/human/robot_description',
        '/trial/events',
    }


def test_an_unknown_type_is_an_error(tmp_path: Path) -> None:
    bag = rewrite_bag(
        A, tmp_path / 'unknown', schema_names={'std_msgs/msg/String': 'nope_msgs/msg/Nothing'}
    )

    def rename(info: dict[str, Any]) -> None:
        for topic in info['topics_with_message_count']:
            if topic['topic_metadata']['type'] == 'std_msgs/msg/String':
                topic['topic_metadata']['type'] = 'nope_msgs/msg/Nothing'

    edit_metadata(bag, rename)
    text = strict_error(bag)
    assert 'type nope_msgs/msg/Nothing is not a ROS 2 Jazzy type' in text
    assert '/robot_description' in text


def test_a_log_time_outside_the_recording_is_an_error(tmp_path: Path) -> None:
    """Issue 20: one message 11.6 days ahead, and the replay waited for it."""
    late = on_topic('/db/joint_states', 40, lambda t, data: (t + DAYS_11_6, data))
    bag = rewrite_bag(A, tmp_path / 'late', edit=late)
    text = strict_error(bag)
    assert 'topic /db/joint_states: 1 message logged outside the recorded time range' in text
    assert 'message 40 at' in text and '11.6 days after the recorded end' in text
    messages, _ = salvaged(bag)
    checked = check_bag(bag)
    assert len(messages) == 555 and checked.end_ns is not None
    assert max(m.log_time_ns for m in messages) <= checked.end_ns


def test_nan_positions_are_an_error_naming_topic_message_and_joint(tmp_path: Path) -> None:
    """A NaN is valid CDR, but no stage of the graph sends one: it is damage."""
    nan = on_topic('/db/joint_states', 5, lambda t, data: (t, joint_state_with_nan(data, 3)))
    bag = rewrite_bag(A, tmp_path / 'nan', edit=nan)
    text = strict_error(bag)
    assert 'topic /db/joint_states: 1 message with a NaN or infinite joint value' in text
    assert 'message 5 at' in text and "position[3] of joint 'B_HN' is nan" in text
    messages, _ = salvaged(bag)
    assert counts(messages)['/db/joint_states'] == 91


# --- metadata.yaml -----------------------------------------------------------------------------


@pytest.mark.parametrize('value', [7, ['zstd'], 'file'])
def test_a_bad_compression_mode_is_a_bag_error(tmp_path: Path, value: object) -> None:
    """Issue 20: compression_mode: 7 gave an AttributeError in report and run_trials."""
    bag = edit_metadata(copy_bag(A, tmp_path / 'mode'), lambda i: i.update(compression_mode=value))
    for call in (lambda: list(read_bag(bag)), lambda: bag_info(bag), lambda: check_bag(bag)):
        with pytest.raises(BagError, match=r'metadata.yaml: compression_mode'):
            call()


def test_metadata_counts_that_disagree_are_named(tmp_path: Path) -> None:
    def undercount(info: dict[str, Any]) -> None:
        info['topics_with_message_count'][4]['message_count'] = 91

    bag = edit_metadata(copy_bag(A, tmp_path / 'count'), undercount)
    text = strict_error(bag)
    assert 'topic /human/joint_states: 92 messages read, metadata.yaml says 91' in text
    assert recover(bag)['recovered']  # a stale metadata.yaml: recover() rewrites it
    assert len(list(read_bag(bag))) == 556


def test_malformed_metadata_entries_are_located(tmp_path: Path) -> None:
    bag = edit_metadata(
        copy_bag(A, tmp_path / 'bad'),
        lambda i: i['topics_with_message_count'][2].update(message_count='lots'),
    )
    with pytest.raises(BagError, match=r'metadata.yaml: topics_with_message_count\[2\]'):
        check_bag(bag)


def test_the_error_is_a_bag_check_error_with_every_finding(tmp_path: Path) -> None:
    bag = cut_bag(A, tmp_path / 'cut', 30_000)
    with pytest.raises(BagCheckError) as err:
        open_bag(bag)
    assert err.value.bag == str(bag) and len(err.value.findings) == 9
    assert str(err.value).endswith('(+7 more)')


# --- inspect BAG -------------------------------------------------------------------------------


def test_inspect_describes_a_bag(capsys: pytest.CaptureFixture[str]) -> None:
    """bags/README.md: ``inspect`` reads a bag folder (it said "unknown motion file extension")."""
    assert inspect_main([str(A)]) == 0
    out = capsys.readouterr().out
    assert 'messages  556 (metadata.yaml: 556)' in out and 'checks out' in out
    assert '/db/joint_states' in out and 'sensor_msgs/msg/JointState' in out
    assert inspect_main([str(A), '--json']) == 0
    report = json.loads(capsys.readouterr().out)
    assert report['checks_out'] and report['message_count'] == 556
    assert report['topics']['/trial/events'] == {
        'type': 'std_msgs/msg/String',
        'message_count': 2,
        'metadata_message_count': 2,
    }
    metadata = yaml.safe_load((A / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert report['duration_s'] == pytest.approx(metadata['duration']['nanoseconds'] * 1e-9)
    assert inspect_main([str(the_mcap(A))]) == 0  # the .mcap file alone
    assert 'no metadata.yaml' in capsys.readouterr().out


def test_inspect_on_a_damaged_bag_describes_it_and_exits_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bag = cut_bag(A, tmp_path / 'cut', chunk_layout(A)[1] + 16)  # in the summary
    assert inspect_main([str(bag), '--json']) == 2
    captured = capsys.readouterr()
    report = json.loads(captured.out)
    assert not report['checks_out'] and report['message_count'] == 556
    assert report['topics']['/db/joint_states']['metadata_message_count'] == 92
    assert captured.err.count('\n') == 1 and captured.err.startswith(f'inspect: {bag}: ')
    assert inspect_main([str(bag)]) == 2
    assert 'does NOT check out' in capsys.readouterr().out
    fifo = tmp_path / 'fifo'
    fifo.mkdir()
    os.mkfifo(fifo / 'metadata.yaml')
    started = time.monotonic()
    assert inspect_main([str(fifo)]) == 2
    err = capsys.readouterr().err
    assert time.monotonic() - started < 10 and err.count('\n') == 1 and 'FIFO' in err


# --- what the fuzz suite found after the first pass ---------------------------------------------


def test_a_frame_whose_stamp_goes_back_is_damage(tmp_path: Path) -> None:
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)

    def stamp_back(log_time: int, data: bytes) -> tuple[int, bytes]:
        msg = store.deserialize_cdr(data, 'sensor_msgs/msg/JointState')
        msg.header.stamp.sec -= 1  # a second before the frame logged before it
        return log_time, bytes(store.serialize_cdr(msg, 'sensor_msgs/msg/JointState'))

    bag = rewrite_bag(A, tmp_path / 'bag', edit=on_topic('/retarget/joint_states', 41, stamp_back))
    text = strict_error(bag)
    assert 'topic /retarget/joint_states: 1 frame whose header stamp is not later' in text
    assert 'message 41' in text
    messages, warning = salvaged(bag)
    assert len(messages) == 556 and 'header stamp' in warning  # the frame is kept, said


def test_a_metadata_version_this_reader_does_not_know_is_refused(tmp_path: Path) -> None:
    bag = edit_metadata(copy_bag(A, tmp_path / 'bag'), lambda info: info.update(version=99))
    with pytest.raises(BagError, match=r'metadata.yaml: version 99; expected .* 1-9'):
        check_bag(bag)


def test_a_chunk_whose_stated_size_lies_is_damage(tmp_path: Path) -> None:
    bag = copy_bag(A, tmp_path / 'bag')
    mcap = the_mcap(bag)
    data = bytearray(mcap.read_bytes())
    offset = 8  # past the magic: records of opcode u8 + length u64
    while data[offset] != 0x06:  # the first chunk
        offset += 9 + int.from_bytes(data[offset + 1 : offset + 9], 'little')
    field = offset + 9 + 16  # after message_start_time and message_end_time
    size = int.from_bytes(data[field : field + 8], 'little')
    data[field : field + 8] = (size + 1).to_bytes(8, 'little')
    mcap.write_bytes(bytes(data))
    assert f'says {size + 1} bytes uncompressed, holds {size}' in strict_error(bag)
