"""Damaged copies of a bag for tests: cut files, edited file lists, CRC-valid content damage.

Each helper copies a bag folder and changes one thing, as a hostile tester would; the copy's
MCAP file is re-written with valid CRCs where the damage is in the content, so only the
checked reader's own checks (counts, times, types, deserialization) can find it.
"""

from __future__ import annotations

import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any

import yaml
from mcap.reader import make_reader

from puppet_graph.bag import _open_mcap_writer

#: (topic, index on the topic, log time, CDR) -> (log time, CDR), or None to keep it as it is.
MessageEdit = Callable[[str, int, int, bytes], tuple[int, bytes] | None]


def the_mcap(bag: Path) -> Path:
    (file,) = bag.glob('*.mcap')
    return file


def copy_bag(source: Path, target: Path) -> Path:
    """A plain copy of a bag folder."""
    shutil.copytree(source, target)
    return target


def cut_bag(source: Path, target: Path, size: int) -> Path:
    """A copy whose MCAP file is cut after ``size`` bytes (metadata.yaml as it was)."""
    copy_bag(source, target)
    mcap = the_mcap(target)
    mcap.write_bytes(mcap.read_bytes()[:size])
    return target


def edit_metadata(bag: Path, edit: Callable[[dict[str, Any]], None]) -> Path:
    """Change ``metadata.yaml``'s ``rosbag2_bagfile_information`` in place."""
    path = bag / 'metadata.yaml'
    data = yaml.safe_load(path.read_text())
    edit(data['rosbag2_bagfile_information'])
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return bag


def rewrite_bag(
    source: Path,
    target: Path,
    *,
    schema_names: dict[str, str] | None = None,
    edit: MessageEdit | None = None,
) -> Path:
    """A copy whose MCAP file is written anew (valid CRCs, summary, footer) with changes.

    Args:
        source: the bag folder to copy.
        target: the new bag folder (metadata.yaml copied unchanged).
        schema_names: old schema name -> new name.
        edit: called per message; its result replaces the message's log time and data.
    """
    copy_bag(source, target)
    mcap = the_mcap(target)
    with the_mcap(source).open('rb') as stream:
        reader = make_reader(stream)
        summary = reader.get_summary()
        assert summary is not None
        records = [m for m in reader.iter_metadata() if m.name == 'rosbag2']
        stream.seek(0)
        messages = list(make_reader(stream).iter_messages(log_time_order=False))
    names = schema_names or {}
    with mcap.open('wb') as out:
        writer = _open_mcap_writer(out, 'zstd', str(mcap))
        schema_ids = {
            sid: writer.register_schema(names.get(s.name, s.name), s.encoding, s.data)
            for sid, s in summary.schemas.items()
        }
        channel_ids = {
            cid: writer.register_channel(
                c.topic, c.message_encoding, schema_ids[c.schema_id], dict(c.metadata)
            )
            for cid, c in summary.channels.items()
        }
        seen: dict[str, int] = {}
        for _, channel, message in messages:
            index = seen[channel.topic] = seen.get(channel.topic, -1) + 1
            log_time, data = message.log_time, bytes(message.data)
            changed = edit(channel.topic, index, log_time, data) if edit else None
            if changed is not None:
                log_time, data = changed
            writer.add_message(
                channel_id=channel_ids[channel.id],
                log_time=log_time,
                data=data,
                publish_time=message.publish_time,
                sequence=message.sequence,
            )
        for record in records[-1:]:
            writer.add_metadata('rosbag2', dict(record.metadata))
        writer.finish()  # type: ignore[no-untyped-call]
    return target


def on_topic(
    topic: str, index: int, change: Callable[[int, bytes], tuple[int, bytes]]
) -> MessageEdit:
    """An edit of message ``index`` of ``topic`` only."""

    def edit(name: str, i: int, log_time: int, data: bytes) -> tuple[int, bytes] | None:
        return change(log_time, data) if (name, i) == (topic, index) else None

    return edit


def joint_state_with_nan(data: bytes, joint: int = 0) -> bytes:
    """The CDR of a JointState with ``position[joint]`` set to NaN."""
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    msg = store.deserialize_cdr(data, 'sensor_msgs/msg/JointState')
    position = msg.position.copy()
    position[joint] = float('nan')
    msg.position = position
    return bytes(store.serialize_cdr(msg, 'sensor_msgs/msg/JointState'))
