"""Damaged copies of a reference bag (a rosbag2 folder: ``metadata.yaml`` + a zstd MCAP).

Four families, each a list of :class:`Mutation` (``id``, whether it damages the bag, and a
function that damages a copy in place):

- ``truncate-*``: the MCAP cut inside each record class (magic, header, the rosbag2 metadata
  record, a chunk's header, a chunk's compressed payload, between chunks, a message index,
  the data end, each summary record class, the footer, the closing magic) and at three
  seeded arbitrary offsets.
- ``flip-*``: one byte XORed in a chunk's compressed payload, a chunk header field, record
  opcodes and lengths, the summary (schema, channel, statistics, chunk index, summary
  offset) and the footer.
- ``meta-*``: ``metadata.yaml`` mutations: counts, topics, types, compression, storage,
  the file list (duplicate, missing, a directory, a FIFO, a ``../`` escape, another trial's
  file, empty, not a list), unparsable YAML, not a mapping, start time and duration.
- ``content-*``: MCAPs re-written with :class:`mcap.writer.Writer` (valid records and CRCs)
  whose messages are damaged: a truncated CDR payload, a wrong schema name, an unknown
  type, NaN positions, one log time 11.6 days ahead, stamps out of order.

Offsets are found by walking the records (8-byte magic, then opcode u8 + length u64 LE +
body), so the cuts follow the reference file whatever its size.
"""

from __future__ import annotations

import os
import random
import shutil
import struct
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from .outcome import ROOT

REFERENCE = ROOT / 'bags' / 'reference'
TRIAL = 'HDM_bd_rotateArmsBothBackward1Reps_001_120'
BAG = REFERENCE / f'{TRIAL}_iter0'  # 556 messages, 92 frames per stream
OTHER_BAG = REFERENCE / f'{TRIAL}_iter1'  # the next trial of the same take
HUMAN = '/human/joint_states'
SEED = 20  # issue 20

MAGIC = b'\x89MCAP0\r\n'
OPCODES = {
    0x01: 'header',
    0x02: 'footer',
    0x03: 'schema',
    0x04: 'channel',
    0x05: 'message',
    0x06: 'chunk',
    0x07: 'message_index',
    0x08: 'chunk_index',
    0x09: 'attachment',
    0x0A: 'attachment_index',
    0x0B: 'statistics',
    0x0C: 'metadata',
    0x0D: 'metadata_index',
    0x0E: 'summary_offset',
    0x0F: 'data_end',
}


@dataclass(frozen=True)
class Record:
    """One top-level MCAP record.

    Attributes:
        offset: byte offset of its opcode in the file.
        name: record class (``OPCODES``).
        length: body length [bytes].
        summary: whether it lies in the summary section (after the data end).
    """

    offset: int
    name: str
    length: int
    summary: bool

    @property
    def body(self) -> int:
        """Offset of the body (after opcode and length)."""
        return self.offset + 9

    @property
    def end(self) -> int:
        """Offset just past the record."""
        return self.body + self.length


def records(data: bytes) -> list[Record]:
    """The top-level records of an MCAP file, in file order."""
    assert data[:8] == MAGIC and data[-8:] == MAGIC, 'not a complete MCAP file'
    out: list[Record] = []
    offset, summary = 8, False
    while offset < len(data) - 8:
        opcode = data[offset]
        (length,) = struct.unpack_from('<Q', data, offset + 1)
        name = OPCODES.get(opcode, f'0x{opcode:02x}')
        out.append(Record(offset, name, length, summary))
        if name == 'data_end':
            summary = True
        offset += 9 + length
    assert offset == len(data) - 8, 'records do not end at the closing magic'
    return out


def chunk_payload(data: bytes, rec: Record) -> tuple[int, int]:
    """(offset, length) of a chunk record's compressed records."""
    pos = rec.body + 8 + 8 + 8 + 4  # start time, end time, uncompressed size, CRC
    (name_len,) = struct.unpack_from('<I', data, pos)
    pos += 4 + name_len
    (size,) = struct.unpack_from('<Q', data, pos)
    return pos + 8, size


def first(recs: list[Record], name: str, summary: bool | None = None) -> Record:
    """The first record of class ``name`` (in the summary, the data section or either)."""
    return next(r for r in recs if r.name == name and summary in (None, r.summary))


def mcap_of(bag: Path) -> Path:
    """The bag's (only) MCAP file."""
    (path,) = sorted(bag.glob('*.mcap'))
    return path


# -- mutations --------------------------------------------------------------------------


@dataclass(frozen=True)
class Mutation:
    """One way to damage a bag folder in place.

    Attributes:
        id: readable id (``truncate-footer``).
        expect: ``damaged`` (must be refused) or ``benign`` (changes nothing read).
        apply: damages the copy ``bag`` (a folder) in place.
        why: for benign mutations, why nothing read changes.
    """

    id: str
    expect: str
    apply: Callable[[Path], None]
    why: str = ''


def _cut(where: Callable[[bytes, list[Record]], int]) -> Callable[[Path], None]:
    def apply(bag: Path) -> None:
        path = mcap_of(bag)
        data = path.read_bytes()
        at = where(data, records(data))
        assert 0 < at < len(data)
        path.write_bytes(data[:at])

    return apply


def _flip(where: Callable[[bytes, list[Record]], int], mask: int = 0xFF) -> Callable[[Path], None]:
    def apply(bag: Path) -> None:
        path = mcap_of(bag)
        data = bytearray(path.read_bytes())
        at = where(bytes(data), records(bytes(data)))
        data[at] ^= mask
        path.write_bytes(bytes(data))

    return apply


def _inside(name: str, summary: bool | None = None, frac: float = 0.5) -> Callable[..., int]:
    def where(data: bytes, recs: list[Record]) -> int:
        rec = first(recs, name, summary)
        return rec.body + max(1, int(rec.length * frac))

    return where


def _mid_payload(index: int, frac: float = 0.5) -> Callable[..., int]:
    def where(data: bytes, recs: list[Record]) -> int:
        chunk = [r for r in recs if r.name == 'chunk'][index]
        start, size = chunk_payload(data, chunk)
        return start + int(size * frac)

    return where


def _between_chunks(data: bytes, recs: list[Record]) -> int:
    return [r for r in recs if r.name == 'chunk'][1].offset


def _arbitrary(k: int) -> Callable[..., int]:
    def where(data: bytes, recs: list[Record]) -> int:
        rng = random.Random(SEED * 100 + k)
        return rng.randrange(16, len(data) - 1)

    return where


def truncations() -> list[Mutation]:
    """Cuts inside every record-boundary class, and three seeded arbitrary ones."""
    cuts: list[tuple[str, Callable[..., int]]] = [
        ('magic', lambda data, recs: 4),
        ('header', _inside('header')),
        ('metadata-record', _inside('metadata', summary=False)),
        ('chunk-header', lambda data, recs: first(recs, 'chunk').body + 12),
        ('chunk-payload', _mid_payload(0)),
        ('last-chunk-payload', _mid_payload(-1, 0.9)),
        ('between-chunks', _between_chunks),
        ('message-index', _inside('message_index')),
        ('data-end', _inside('data_end', frac=0.5)),
        ('before-summary', lambda data, recs: first(recs, 'data_end').end),
        ('summary-schema', _inside('schema', summary=True)),
        ('summary-channel', _inside('channel', summary=True)),
        ('statistics', _inside('statistics')),
        ('chunk-index', _inside('chunk_index')),
        ('metadata-index', _inside('metadata_index')),
        ('summary-offset', _inside('summary_offset')),
        ('footer', _inside('footer')),
        ('closing-magic', lambda data, recs: len(data) - 4),
    ]
    cuts += [(f'offset-{k}', _arbitrary(k)) for k in range(3)]
    return [Mutation(f'truncate-{name}', 'damaged', _cut(where)) for name, where in cuts]


def _field(name: str, delta: int, summary: bool | None = None) -> Callable[..., int]:
    def where(data: bytes, recs: list[Record]) -> int:
        return first(recs, name, summary).offset + delta

    return where


def flips() -> list[Mutation]:
    """One byte XORed: chunk payloads, record headers and lengths, summary, footer."""
    rng = random.Random(SEED)
    spots: list[tuple[str, Callable[..., int], int]] = [
        ('chunk-payload', _mid_payload(0), 0xFF),
        ('chunk-payload-start', _mid_payload(1, 0.0), 0x01),  # the zstd frame magic
        ('chunk-payload-end', _mid_payload(2, 0.999), 0x10),  # the zstd frame's checksum
        ('chunk-payload-random', _mid_payload(3, rng.random()), 1 << rng.randrange(8)),
        # chunk header: message_start_time high byte, uncompressed size, compression name
        ('chunk-uncompressed-size', _field('chunk', 9 + 16 + 1), 0x01),
        ('chunk-compression-name', _field('chunk', 9 + 28 + 4), 0x01),
        ('chunk-opcode', _field('chunk', 0), 0x10),
        ('chunk-length', _field('chunk', 1 + 2), 0x01),
        ('message-index-length', _field('message_index', 1 + 5), 0x40),
        ('header-length', _field('header', 1), 0x01),
        ('magic', lambda data, recs: 1, 0x01),
        # summary
        ('summary-schema-name', _field('schema', 9 + 2 + 4 + 3, summary=True), 0x01),
        ('summary-channel-topic', _field('channel', 9 + 2 + 2 + 4 + 2, summary=True), 0x01),
        ('statistics-message-count', _field('statistics', 9 + 0), 0x01),
        ('chunk-index-offset', _field('chunk_index', 9 + 16 + 1), 0x01),
        ('summary-offset-start', _field('summary_offset', 9 + 1 + 1), 0x01),
        # footer: summary_start, summary_offset_start, summary CRC
        ('footer-summary-start', _field('footer', 9 + 0), 0x01),
        ('footer-summary-offset-start', _field('footer', 9 + 8), 0x01),
        ('footer-crc', _field('footer', 9 + 16), 0x01),
        ('closing-magic', lambda data, recs: len(data) - 2, 0x01),
    ]
    out = [Mutation(f'flip-{name}', 'damaged', _flip(where, mask)) for name, where, mask in spots]
    out.append(
        Mutation(
            'flip-chunk-start-time',
            'benign',
            _flip(_field('chunk', 9 + 7), 0x7F),
            why="a chunk record's own message_start_time is an index hint no CRC covers: the "
            "messages carry their times, and the summary's chunk index has its own copy",
        )
    )
    out.append(
        Mutation(
            'flip-metadata-record-opcode-private',
            'benign',
            _flip(lambda data, recs: first(recs, 'metadata', summary=False).offset, 0x8C),
            why='the rosbag2 metadata record becomes private opcode 0x80, which the MCAP '
            'specification says readers skip; no reader here uses the record (metadata.yaml '
            'holds the same) and the metadata index points at it only by offset',
        )
    )
    return out


# -- metadata.yaml ------------------------------------------------------------------------


def load_meta(bag: Path) -> dict[str, Any]:
    """``metadata.yaml`` of a bag folder."""
    meta: dict[str, Any] = yaml.safe_load((bag / 'metadata.yaml').read_text())
    return meta


def save_meta(bag: Path, meta: object) -> None:
    """Write ``metadata.yaml``."""
    (bag / 'metadata.yaml').write_text(yaml.safe_dump(meta, sort_keys=False))


def _meta(edit: Callable[[dict[str, Any], Path], None]) -> Callable[[Path], None]:
    def apply(bag: Path) -> None:
        meta = load_meta(bag)
        edit(meta['rosbag2_bagfile_information'], bag)
        save_meta(bag, meta)

    return apply


def _topic(info: dict[str, Any], name: str) -> dict[str, Any]:
    return next(
        t for t in info['topics_with_message_count'] if t['topic_metadata']['name'] == name
    )


def _count_topic(info: dict[str, Any], _: Path) -> None:
    # both counts consistent with each other: only reading the messages finds it
    _topic(info, HUMAN)['message_count'] -= 1
    info['message_count'] -= 1
    info['files'][0]['message_count'] -= 1


def _count_total(info: dict[str, Any], _: Path) -> None:
    info['message_count'] += 1


def _topic_missing(info: dict[str, Any], _: Path) -> None:
    gone = _topic(info, '/db/joint_states')
    info['topics_with_message_count'].remove(gone)
    info['message_count'] -= gone['message_count']
    info['files'][0]['message_count'] -= gone['message_count']


def _topic_added(info: dict[str, Any], _: Path) -> None:
    ghost = yaml.safe_load(yaml.safe_dump(_topic(info, HUMAN)))
    ghost['topic_metadata']['name'] = '/ghost/joint_states'
    info['topics_with_message_count'].append(ghost)
    info['message_count'] += ghost['message_count']
    info['files'][0]['message_count'] += ghost['message_count']


def _type_changed(info: dict[str, Any], _: Path) -> None:
    _topic(info, HUMAN)['topic_metadata']['type'] = 'geometry_msgs/msg/PoseStamped'


def _set(key: str, value: object) -> Callable[[dict[str, Any], Path], None]:
    def edit(info: dict[str, Any], _: Path) -> None:
        info[key] = value

    return edit


def _files(make: Callable[[dict[str, Any], Path], list[Any]]) -> Callable[..., None]:
    def edit(info: dict[str, Any], bag: Path) -> None:
        info['relative_file_paths'] = make(info, bag)

    return edit


def _dup_file(info: dict[str, Any], bag: Path) -> list[Any]:
    return list(info['relative_file_paths']) * 2


def _missing_file(info: dict[str, Any], bag: Path) -> list[Any]:
    name = mcap_of(bag).name
    mcap_of(bag).unlink()
    return [name]


def _named_missing(info: dict[str, Any], bag: Path) -> list[Any]:
    return [*info['relative_file_paths'], f'{TRIAL}_iter0_1.mcap']


def _directory(info: dict[str, Any], bag: Path) -> list[Any]:
    (bag / 'extra_1.mcap').mkdir()
    return [*info['relative_file_paths'], 'extra_1.mcap']


def _fifo(info: dict[str, Any], bag: Path) -> list[Any]:
    path = mcap_of(bag)
    path.unlink()
    os.mkfifo(path)
    return [path.name]


def _escape(info: dict[str, Any], bag: Path) -> list[Any]:
    # the bag's own file moved out of its folder, listed as ../
    outside = bag.parent.parent / 'outside'
    outside.mkdir(exist_ok=True)
    path = mcap_of(bag)
    path.rename(outside / path.name)
    return [f'../../outside/{path.name}']


def _other_trial(info: dict[str, Any], bag: Path) -> list[Any]:
    # the next trial's file copied in and listed, every count summed: two takes in one bag
    other = mcap_of(OTHER_BAG)
    shutil.copyfile(other, bag / other.name)
    other_info = load_meta(OTHER_BAG)['rosbag2_bagfile_information']
    for topic in info['topics_with_message_count']:
        name = topic['topic_metadata']['name']
        topic['message_count'] += _topic(other_info, name)['message_count']
    info['message_count'] += other_info['message_count']
    info['files'] = [*info['files'], *other_info['files']]
    end = other_info['starting_time']['nanoseconds_since_epoch']
    end += other_info['duration']['nanoseconds']
    info['duration']['nanoseconds'] = end - info['starting_time']['nanoseconds_since_epoch']
    return [*info['relative_file_paths'], other.name]


def _file_compression(info: dict[str, Any], _: Path) -> None:
    # claims whole-file compression the file does not have (and a format rosbag2 lacks)
    info['compression_mode'] = 'FILE'
    info['compression_format'] = 'lz77'


def _start_late(info: dict[str, Any], _: Path) -> None:
    info['starting_time']['nanoseconds_since_epoch'] += 3_600 * 10**9


def _duration_short(info: dict[str, Any], _: Path) -> None:
    info['duration']['nanoseconds'] = 10**6


def _raw(text: str) -> Callable[[Path], None]:
    def apply(bag: Path) -> None:
        (bag / 'metadata.yaml').write_text(text)

    return apply


def _not_a_mapping(bag: Path) -> None:
    save_meta(bag, [load_meta(bag)])


def _missing_info(bag: Path) -> None:
    save_meta(bag, {'rosbag2_bagfile': load_meta(bag)['rosbag2_bagfile_information']})


def meta_mutations() -> list[Mutation]:
    """``metadata.yaml`` damage, the file list's tricks included."""
    edits: list[tuple[str, Callable[[Path], None]]] = [
        ('count-topic', _meta(_count_topic)),
        ('count-total', _meta(_count_total)),
        ('topic-missing', _meta(_topic_missing)),
        ('topic-added', _meta(_topic_added)),
        ('type-changed', _meta(_type_changed)),
        ('compression-mode-7', _meta(_set('compression_mode', 7))),
        ('compression-file-lz77', _meta(_file_compression)),
        ('storage-sqlite3', _meta(_set('storage_identifier', 'sqlite3'))),
        ('version-99', _meta(_set('version', 99))),
        ('dup-file', _meta(_files(_dup_file))),
        ('missing-file', _meta(_files(_missing_file))),
        ('listed-file-absent', _meta(_files(_named_missing))),
        ('file-is-directory', _meta(_files(_directory))),
        ('file-is-fifo', _meta(_files(_fifo))),
        ('file-escapes', _meta(_files(_escape))),
        ('other-trial-file', _meta(_files(_other_trial))),
        ('files-empty', _meta(_files(lambda info, bag: []))),
        ('files-not-a-list', _meta(_set('relative_file_paths', f'{TRIAL}_iter0_0.mcap'))),
        ('unparsable', _raw('rosbag2_bagfile_information: {version: 9, [unclosed\n')),
        ('empty', _raw('')),
        ('not-a-mapping', _not_a_mapping),
        ('no-bagfile-information', _missing_info),
        ('starting-time-late', _meta(_start_late)),
        ('duration-short', _meta(_duration_short)),
    ]
    return [Mutation(f'meta-{name}', 'damaged', apply) for name, apply in edits]


# -- content: valid records and CRCs, damaged messages ------------------------------------


def _messages(path: Path) -> Iterator[tuple[Any, Any, Any]]:
    from mcap.reader import make_reader

    with path.open('rb') as stream:
        yield from make_reader(stream).iter_messages(log_time_order=False)


def rewrite(
    bag: Path,
    edit: Callable[[list[list[Any]], dict[int, list[Any]]], None] | None = None,
) -> None:
    """Re-write the bag's MCAP with ``mcap``'s writer (zstd chunks, CRCs), after ``edit``.

    Args:
        bag: the bag folder (its MCAP is replaced).
        edit: changes, in place, the messages — ``[topic, log_time, publish_time, sequence,
            data]`` in file order — and the schemas ``{id: [name, encoding, data]}``.
    """
    from mcap.writer import CompressionType, Writer

    path = mcap_of(bag)
    schemas: dict[int, list[Any]] = {}
    channels: dict[str, tuple[int, str, dict[str, str]]] = {}
    msgs: list[list[Any]] = []
    for schema, channel, message in _messages(path):
        if schema is not None and schema.id not in schemas:
            schemas[schema.id] = [schema.name, schema.encoding, schema.data]
        channels.setdefault(
            channel.topic,
            (channel.schema_id, channel.message_encoding, dict(channel.metadata)),
        )
        msgs.append(
            [channel.topic, message.log_time, message.publish_time, message.sequence, message.data]
        )
    if edit is not None:
        edit(msgs, schemas)
    with path.open('wb') as stream:
        writer = Writer(stream, chunk_size=32 * 1024, compression=CompressionType.ZSTD)
        writer.start(profile='ros2', library='puppeteer fuzz suite')
        schema_ids = {
            sid: writer.register_schema(name, encoding, data)
            for sid, (name, encoding, data) in schemas.items()
        }
        channel_ids = {
            topic: writer.register_channel(topic, encoding, schema_ids.get(sid, 0), metadata)
            for topic, (sid, encoding, metadata) in channels.items()
        }
        for topic, log_time, publish_time, sequence, data in msgs:
            writer.add_message(channel_ids[topic], log_time, data, publish_time, sequence)
        writer.finish()  # type: ignore[no-untyped-call]


def _human(msgs: list[list[Any]]) -> list[list[Any]]:
    return [m for m in msgs if m[0] == HUMAN]


def _typestore() -> Any:
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_JAZZY)


def _truncated_cdr(msgs: list[list[Any]], schemas: dict[int, list[Any]]) -> None:
    victim = _human(msgs)[40]
    victim[4] = victim[4][: len(victim[4]) // 2]


def _schema_named(name: str) -> Callable[..., None]:
    def edit(msgs: list[list[Any]], schemas: dict[int, list[Any]]) -> None:
        for schema in schemas.values():
            if schema[0] == 'sensor_msgs/msg/JointState':
                schema[0] = name

    return edit


def _unknown_type(bag: Path) -> None:
    rewrite(bag, _schema_named('puppet_msgs/msg/Mystery'))

    def edit(info: dict[str, Any], _: Path) -> None:
        for topic in info['topics_with_message_count']:
            if topic['topic_metadata']['type'] == 'sensor_msgs/msg/JointState':
                topic['topic_metadata']['type'] = 'puppet_msgs/msg/Mystery'

    _meta(edit)(bag)


def _nan_positions(msgs: list[list[Any]], schemas: dict[int, list[Any]]) -> None:
    store = _typestore()
    victim = _human(msgs)[40]
    msg = store.deserialize_cdr(victim[4], 'sensor_msgs/msg/JointState')
    msg.position = np.full(len(msg.position), np.nan)
    victim[4] = bytes(store.serialize_cdr(msg, 'sensor_msgs/msg/JointState'))


def _time_jump(msgs: list[list[Any]], schemas: dict[int, list[Any]]) -> None:
    victim = _human(msgs)[40]
    victim[1] += 10**15  # 11.57 days
    victim[2] += 10**15


def _stamps_swapped(msgs: list[list[Any]], schemas: dict[int, list[Any]]) -> None:
    # two frames of the human stream trade places in time (log and publish time): played in
    # log-time order, frame 41 comes before frame 40
    a, b = _human(msgs)[40:42]
    a[1], b[1] = b[1], a[1]
    a[2], b[2] = b[2], a[2]


def _file_order_swapped(msgs: list[list[Any]], schemas: dict[int, list[Any]]) -> None:
    # two human frames written in the wrong file order, log times kept
    human = _human(msgs)
    i, j = msgs.index(human[40]), msgs.index(human[41])
    msgs[i], msgs[j] = msgs[j], msgs[i]


def content_mutations() -> list[Mutation]:
    """Re-written MCAPs (valid records and CRCs) with damaged messages."""
    return [
        Mutation(
            'content-rewritten',
            'intact',
            lambda bag: rewrite(bag),
            why='control: the same messages re-written by mcap.writer',
        ),
        Mutation('content-truncated-cdr', 'damaged', lambda bag: rewrite(bag, _truncated_cdr)),
        Mutation(
            'content-wrong-schema-name',
            'damaged',
            lambda bag: rewrite(bag, _schema_named('sensor_msgs/msg/Imu')),
        ),
        Mutation('content-unknown-type', 'damaged', _unknown_type),
        Mutation('content-nan-positions', 'damaged', lambda bag: rewrite(bag, _nan_positions)),
        Mutation('content-time-jump', 'damaged', lambda bag: rewrite(bag, _time_jump)),
        Mutation(
            'content-stamps-out-of-order', 'damaged', lambda bag: rewrite(bag, _stamps_swapped)
        ),
        Mutation(
            'content-file-order-swapped',
            'benign',
            lambda bag: rewrite(bag, _file_order_swapped),
            why='MCAP allows messages out of log-time order in the file; read in log-time '
            'order (as a player must) the messages are the same',
        ),
    ]


def all_mutations() -> list[Mutation]:
    """Every bag mutation, the intact control first."""
    intact = Mutation('intact', 'intact', lambda bag: None, why='control: the reference bag')
    return [intact, *truncations(), *flips(), *meta_mutations(), *content_mutations()]


def damaged_copy(mutation: Mutation, tmp: Path) -> Path:
    """A copy of the reference bag in ``tmp/run/bags/`` with ``mutation`` applied.

    Returns:
        The bag folder (``tmp/run/bags/<trial>_iter0``).
    """
    bag = tmp / 'run' / 'bags' / BAG.name
    bag.parent.mkdir(parents=True)
    shutil.copytree(BAG, bag)
    for path in bag.iterdir():
        path.chmod(0o644)
    mutation.apply(bag)
    return bag
