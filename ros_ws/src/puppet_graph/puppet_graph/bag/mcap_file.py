"""One MCAP file, record by record: the writer's settings and the sequential reader.

:func:`_open_mcap_writer` opens an ``mcap`` writer with the settings every bag here uses
(profile ``ros2``, chunks with message indexes, statistics, summary offsets, CRCs; the size
trigger off, so the caller decides chunk boundaries). :func:`_iter_file_messages` reads a file
from the start, record by record, each only once its full length is in the file, so a file
cut anywhere (a killed writer) ends cleanly after its last complete record; the checked reader
sets ``skip_damage`` to record damage as findings and read on. :func:`_open_regular` never
opens a FIFO or a device.

Part of :mod:`puppet_graph.bag`: ``metadata.yaml`` is in :mod:`~puppet_graph.bag.metadata`, the
bag folder's file list in :mod:`~puppet_graph.bag.folder`, the writer in
:mod:`~puppet_graph.bag.writer`, the checks in :mod:`~puppet_graph.bag.check`, recovery in
:mod:`~puppet_graph.bag.recovery`.
"""

from __future__ import annotations

import io
import os
import stat
import struct
import zlib
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO

from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.records import Channel, Chunk, Footer, Header, Message, Metadata, Schema, Statistics
from mcap.stream_reader import breakup_chunk, get_chunk_data_stream
from mcap.writer import CompressionType, IndexType
from mcap.writer import Writer as McapWriter

from puppet_graph.errors import BagError

_MAGIC = b'\x89MCAP0\r\n'


#: Bytes a Message record takes in a chunk besides its data: opcode, length, channel id,
#: sequence, log time, publish time.
_MESSAGE_OVERHEAD = 1 + 8 + 2 + 4 + 8 + 8
#: The MCAP writer's own size trigger, set out of reach: the caller decides chunk boundaries.
_NEVER = 2**62


_COMPRESSIONS: dict[str, CompressionType] = {
    'zstd': CompressionType.ZSTD,
    'lz4': CompressionType.LZ4,
    'none': CompressionType.NONE,
}


def _open_mcap_writer(stream: IO[bytes], compression: str, where: str) -> McapWriter:
    if compression not in _COMPRESSIONS:
        raise BagError(f'{where}: compression {compression!r}; expected one of {_COMPRESSIONS}')
    try:
        writer = McapWriter(
            stream,
            chunk_size=_NEVER,
            compression=_COMPRESSIONS[compression],
            index_types=IndexType.ALL,
            repeat_channels=True,
            repeat_schemas=True,
            use_chunking=True,
            use_statistics=True,
            use_summary_offsets=True,
            enable_crcs=True,
        )
    except McapError as err:
        raise BagError(f'{where}: {err}') from None
    writer.start(profile='ros2', library='puppet_graph.bag (mcap-python)')
    return writer


@dataclass
class _Scan:
    """What a sequential read of one MCAP file found."""

    path: Path
    size: int = 0
    complete_bytes: int = 0  # offset just past the last complete record
    finished: bool = False  # footer and closing magic present
    header: Header | None = None
    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    counts: dict[int, int] = field(default_factory=dict)
    start_ns: int | None = None
    end_ns: int | None = None
    #: record damage as a finding and read on (the checked reader), instead of raising
    skip_damage: bool = False
    damage: list[str] = field(default_factory=list)
    #: the last ``rosbag2`` metadata record's ``serialized_metadata`` (None: no record)
    rosbag2: str | None = None
    statistics: Statistics | None = None

    @property
    def message_count(self) -> int:
        return sum(self.counts.values())


def _parse_record(opcode: int, body: bytes, path: Path, offset: int) -> object:
    stream = ReadDataStream(io.BytesIO(body))
    try:
        if opcode == Opcode.HEADER:
            return Header.read(stream)
        if opcode == Opcode.SCHEMA:
            return Schema.read(stream)
        if opcode == Opcode.CHANNEL:
            return Channel.read(stream)
        if opcode == Opcode.MESSAGE:
            return Message.read(stream, len(body))
        if opcode == Opcode.CHUNK:
            return Chunk.read(stream)
        if opcode == Opcode.FOOTER:
            return Footer.read(stream)
        if opcode == Opcode.METADATA:
            return Metadata.read(stream)
        if opcode == Opcode.STATISTICS:
            return Statistics.read(stream)
    except (McapError, struct.error, UnicodeDecodeError, ValueError) as err:
        raise BagError(
            f'{path}: corrupt MCAP record (opcode {opcode}) at byte {offset}: {err}'
        ) from None
    return None


def _file_kind(mode: int) -> str:
    """What a non-regular file is, for a message (``'a FIFO'``, ``'a folder'``, ...)."""
    for test, kind in (
        (stat.S_ISFIFO, 'a FIFO'),
        (stat.S_ISCHR, 'a character device'),
        (stat.S_ISBLK, 'a block device'),
        (stat.S_ISSOCK, 'a socket'),
        (stat.S_ISDIR, 'a folder'),
    ):
        if test(mode):
            return kind
    return 'a special file'


def _open_regular(path: Path) -> IO[bytes]:
    """Open a regular file for reading; never wait on a FIFO or a device.

    The file is opened non-blocking (a FIFO without a writer would block a plain open) and
    checked again after opening, so a file swapped in between is refused too.

    Raises:
        BagError: not a regular file, or an OS error; the message names the path.
    """
    try:
        mode = os.stat(path).st_mode
    except OSError as err:
        raise BagError(f'{path}: cannot read: {err.strerror or err}') from None
    if not stat.S_ISREG(mode):
        raise BagError(f'{path}: is {_file_kind(mode)}, not a regular file (not opened)')
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_CLOEXEC)
    except OSError as err:
        raise BagError(f'{path}: cannot read: {err.strerror or err}') from None
    try:
        mode = os.fstat(fd).st_mode
        if not stat.S_ISREG(mode):
            raise BagError(f'{path}: is {_file_kind(mode)}, not a regular file (not read)')
        os.set_blocking(fd, True)
        return os.fdopen(fd, 'rb')
    except BaseException:
        os.close(fd)
        raise


def _iter_records(scan: _Scan) -> Iterator[Schema | Channel | Message]:
    """Yield the data section's schemas, channels and messages in file order.

    Reads top-level records one by one, each only once its full length is in the file, so a
    file cut anywhere (a killed writer) ends the iteration cleanly after the last complete
    record. Records of the summary section are skipped except the statistics;
    ``scan.finished`` tells whether the footer and the closing magic were found. The last
    ``rosbag2`` metadata record is kept in ``scan.rosbag2``.
    """
    path = scan.path
    stream = _open_regular(path)
    try:
        with stream:
            yield from _read_records(stream, scan)
    except OSError as err:
        raise BagError(f'{path}: cannot read MCAP file: {err}') from None


#: A file with more damaged records than this is not read further (its framing is lost).
_MAX_DAMAGED_RECORDS = 20


def _read_records(stream: IO[bytes], scan: _Scan) -> Iterator[Schema | Channel | Message]:
    path = scan.path
    scan.size = os.fstat(stream.fileno()).st_size
    magic = stream.read(len(_MAGIC))
    if magic != _MAGIC:
        if _MAGIC.startswith(magic):
            return  # cut inside the opening magic: an empty, unfinished file
        raise BagError(f'{path}: not an MCAP file (starts with {magic!r})')
    scan.complete_bytes = offset = len(_MAGIC)
    in_data = True
    # CRC32 of the data section (magic .. before Data End) and of the summary section (after
    # Data End .. the footer's offsets), checked against what the file states when it is
    # read by the checked reader (skip_damage): a flipped byte outside the chunks
    running_crc = zlib.crc32(magic)
    while True:
        head = stream.read(9)
        if len(head) < 9:
            return
        opcode, length = struct.unpack('<BQ', head)
        if length > scan.size - offset - 9:
            return  # record cut by the end of the file
        body = stream.read(length)
        if len(body) < length:
            return
        if scan.skip_damage:
            if opcode == Opcode.DATA_END and in_data:
                stated = struct.unpack('<I', body[:4])[0] if len(body) >= 4 else 0
                if stated and stated != running_crc:
                    scan.damage.append(
                        f'{path}: data section CRC mismatch (the Data End record at byte '
                        f'{offset} says {stated:#010x}, the bytes give {running_crc:#010x})'
                    )
                running_crc = 0
            elif opcode == Opcode.FOOTER and len(body) >= 20:
                summary_start, stated = struct.unpack('<Q8xI', body[:20])
                computed = zlib.crc32(head + body[:16], running_crc)
                if summary_start and stated and stated != computed:
                    scan.damage.append(
                        f'{path}: summary section CRC mismatch (the footer says '
                        f'{stated:#010x}, the bytes give {computed:#010x})'
                    )
            else:
                running_crc = zlib.crc32(body, zlib.crc32(head, running_crc))
        wanted = in_data or opcode in (Opcode.FOOTER, Opcode.STATISTICS)
        inner: Sequence[object] = ()
        try:
            record = _parse_record(opcode, body, path, offset) if wanted else None
            if isinstance(record, Chunk):
                try:
                    _, size = get_chunk_data_stream(record, validate_crc=True)
                    inner = breakup_chunk(record)
                except Exception as err:  # zstd/lz4/crc/struct errors of a damaged chunk
                    raise BagError(f'{path}: corrupt chunk at byte {offset}: {err}') from None
                if size != record.uncompressed_size:
                    raise BagError(
                        f'{path}: corrupt chunk at byte {offset}: it says '
                        f'{record.uncompressed_size} bytes uncompressed, holds {size}'
                    )
        except BagError as err:
            if not scan.skip_damage:
                raise
            scan.damage.append(str(err))
            if len(scan.damage) > _MAX_DAMAGED_RECORDS:
                scan.damage.append(
                    f'{path}: more than {_MAX_DAMAGED_RECORDS} damaged records; '
                    f'not read after byte {offset}'
                )
                return
            record = None
        offset += 9 + length
        scan.complete_bytes = offset
        if opcode == Opcode.DATA_END:
            in_data = False
        elif isinstance(record, Footer):
            scan.finished = stream.read(len(_MAGIC)) == _MAGIC
            return
        elif isinstance(record, Header):
            scan.header = record
        elif isinstance(record, Chunk):
            for item in inner:
                if isinstance(item, (Schema, Channel, Message)):
                    yield item
        elif isinstance(record, (Schema, Channel, Message)):
            yield record
        elif isinstance(record, Metadata):
            if record.name == 'rosbag2':
                scan.rosbag2 = record.metadata.get('serialized_metadata', '')
        elif isinstance(record, Statistics):
            scan.statistics = record


def _iter_file_messages(
    scan: _Scan, topics: frozenset[str] | None
) -> Iterator[tuple[Channel, Message]]:
    orphans: set[int] = set()
    for record in _iter_records(scan):
        if isinstance(record, Schema):
            scan.schemas[record.id] = record
        elif isinstance(record, Channel):
            scan.channels[record.id] = record
        else:
            channel = scan.channels.get(record.channel_id)
            if channel is None:
                where = f'{scan.path}: message on channel {record.channel_id} before its channel'
                if not scan.skip_damage:
                    raise BagError(f'{where} record')
                if record.channel_id not in orphans:
                    orphans.add(record.channel_id)
                    scan.damage.append(f'{where} record (not read)')
                continue
            scan.counts[record.channel_id] = scan.counts.get(record.channel_id, 0) + 1
            t = record.log_time
            scan.start_ns = t if scan.start_ns is None else min(scan.start_ns, t)
            scan.end_ns = t if scan.end_ns is None else max(scan.end_ns, t)
            if topics is None or channel.topic in topics:
                yield channel, record


def _schema_name(scan: _Scan, channel: Channel) -> str:
    schema = scan.schemas.get(channel.schema_id)
    if schema is None:
        raise BagError(f"{scan.path}: topic '{channel.topic}': schema {channel.schema_id} missing")
    return schema.name
