"""Unfinished bags: :func:`bag_info` describes a bag, finished or not; :func:`recover` finishes it.

The unfinished file has no summary and no footer. :func:`~puppet_graph.bag.read_bag` and
:func:`bag_info` read it sequentially and stop cleanly at the truncation; :func:`recover`
rewrites it into a finished file for the tools that need the summary (``rosbags``, ``mcap``'s
seeking reader; ``ros2 bag info`` reads ``metadata.yaml``, which recover rewrites too).

Part of :mod:`puppet_graph.bag`: the writer whose kill leaves such a bag is in
:mod:`~puppet_graph.bag.writer`; the record reader in :mod:`~puppet_graph.bag.mcap_file`,
``metadata.yaml`` in :mod:`~puppet_graph.bag.metadata`.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import yaml
from mcap.reader import make_reader
from mcap.records import Channel
from mcap.writer import Writer as McapWriter

from puppet_graph.errors import BagError

from .definitions import message_definition
from .folder import _bag_files
from .mcap_file import (
    _MAGIC,
    _MESSAGE_OVERHEAD,
    _iter_file_messages,
    _open_mcap_writer,
    _open_regular,
    _Scan,
    _schema_name,
)
from .metadata import (
    _bag_metadata,
    _channel_metadata,
    _dump_yaml,
    _fsync_dir,
    _normalize_qos,
    _TopicState,
    _write_metadata_yaml,
)
from .writer import DEFAULT_CHUNK_SIZE


def _summary_scan(mcap_path: Path) -> _Scan | None:
    """A scan filled from the summary of a finished file; None if it has no usable summary."""
    try:
        with _open_regular(mcap_path) as stream:
            size = os.fstat(stream.fileno()).st_size
            if size < 2 * len(_MAGIC):
                return None
            stream.seek(size - len(_MAGIC))
            if stream.read(len(_MAGIC)) != _MAGIC:
                return None
            stream.seek(0)
            reader = make_reader(stream)
            header = reader.get_header()
            summary = reader.get_summary()
    except Exception:  # any failure: fall back to the sequential scan, which names the error
        return None
    if summary is None or summary.statistics is None:
        return None
    stats = summary.statistics
    scan = _Scan(mcap_path, size=size, complete_bytes=size, finished=True, header=header)
    scan.schemas = dict(summary.schemas)
    scan.channels = dict(summary.channels)
    scan.counts = {cid: stats.channel_message_counts.get(cid, 0) for cid in summary.channels}
    if stats.message_count:
        scan.start_ns, scan.end_ns = stats.message_start_time, stats.message_end_time
    return scan


def _full_scan(mcap_path: Path) -> _Scan:
    scan = _Scan(mcap_path)
    for _ in _iter_file_messages(scan, frozenset()):
        pass
    return scan


def _info_from_scans(
    folder: Path, scans: list[_Scan], info: dict[str, Any] | None
) -> dict[str, Any]:
    topics: dict[str, dict[str, Any]] = {}
    meta_topics = _metadata_topics(info)
    for name, meta in meta_topics.items():
        topics[name] = {
            'type': meta['type'],
            'message_count': 0,
            'type_description_hash': meta['type_description_hash'],
            'offered_qos_profiles': meta['offered_qos_profiles'],
        }
    for scan in scans:
        for cid, channel in scan.channels.items():
            entry = topics.setdefault(
                channel.topic,
                {
                    'type': _schema_name(scan, channel),
                    'message_count': 0,
                    'type_description_hash': channel.metadata.get('topic_type_hash', ''),
                    'offered_qos_profiles': _qos_from_channel(channel),
                },
            )
            entry['message_count'] += scan.counts.get(cid, 0)
    starts = [s.start_ns for s in scans if s.start_ns is not None]
    ends = [s.end_ns for s in scans if s.end_ns is not None]
    start = min(starts) if starts else None
    end = max(ends) if ends else None
    count = sum(s.message_count for s in scans)
    finished = all(s.finished for s in scans)
    meta_count = info.get('message_count') if info is not None else None
    return {
        'path': str(folder),
        'files': [str(s.path.name) for s in scans],
        'finished': finished,
        'message_count': count,
        'start_ns': start,
        'end_ns': end,
        'duration_ns': (end - start) if start is not None and end is not None else 0,
        'topics': topics,
        'message_counts': {name: entry['message_count'] for name, entry in topics.items()},
        'types': {name: entry['type'] for name, entry in topics.items()},
        'metadata_message_count': meta_count if isinstance(meta_count, int) else None,
        'messages_recovered': sum(s.message_count for s in scans if not s.finished),
        'truncated_bytes': sum(s.size - s.complete_bytes for s in scans if not s.finished),
    }


def _metadata_topics(info: dict[str, Any] | None) -> dict[str, dict[str, Any]]:
    out: dict[str, dict[str, Any]] = {}
    if info is None:
        return out
    for item in info.get('topics_with_message_count') or []:
        meta = item.get('topic_metadata', {}) if isinstance(item, dict) else {}
        name, msgtype = meta.get('name'), meta.get('type')
        if not isinstance(name, str) or not isinstance(msgtype, str):
            continue
        out[name] = {
            'type': msgtype,
            'type_description_hash': str(meta.get('type_description_hash', '')),
            'offered_qos_profiles': _lenient_qos(meta.get('offered_qos_profiles', []), name),
        }
    return out


def _lenient_qos(qos: object, topic: str) -> list[Any]:
    """QoS profiles read from a bag, normalized when valid, else kept as they are."""
    if not isinstance(qos, (str, list)):
        return []
    try:
        return _normalize_qos(qos, topic, '')
    except BagError:
        if isinstance(qos, list):
            return qos
        try:
            loaded = yaml.safe_load(qos)
        except yaml.YAMLError:
            return []
        return loaded if isinstance(loaded, list) else []


def _qos_from_channel(channel: Channel) -> list[Any]:
    return _lenient_qos(channel.metadata.get('offered_qos_profiles', ''), channel.topic)


def bag_info(path: str | os.PathLike[str]) -> dict[str, Any]:
    """Describe a bag, finished or not.

    A finished file is described from its summary; an unfinished one by a sequential scan.

    Args:
        path: the bag folder, or a ``.mcap`` file.

    Returns:
        A dict with ``path``, ``files``, ``finished`` (every file has its summary and footer),
        ``message_count`` (complete messages in the files), ``start_ns``, ``end_ns``,
        ``duration_ns`` (log times [ns]; start/end ``None`` without messages), ``topics``
        (name → ``type``, ``message_count``, ``type_description_hash``,
        ``offered_qos_profiles``), ``message_counts`` (name → count), ``types`` (name → type),
        ``metadata_message_count`` (what ``metadata.yaml`` says;
        ``None`` without it), ``messages_recovered`` (messages found by scanning unfinished
        files: what :func:`recover` keeps) and ``truncated_bytes`` (cut bytes after the last
        complete record, which recover drops).

    Raises:
        BagError: not a bag, or a damaged record.
    """
    folder, files, info = _bag_files(path)
    scans = [_summary_scan(f) or _full_scan(f) for f in files]
    return _info_from_scans(folder, scans, info)


def recover(path: str | os.PathLike[str]) -> dict[str, Any]:
    """Turn an unfinished bag (killed writer) into a finished one, in place.

    An unfinished MCAP file is rewritten — every complete message, in order, into a new file
    with chunks, message indexes, summary and footer — next to the old one, synced, then moved
    over it with :func:`os.replace`, so a crash during recovery leaves the original.
    ``metadata.yaml`` is then rewritten (atomically) with the counts and times of the recovered
    messages; topic QoS and hashes are kept from the old ``metadata.yaml`` or the channel
    records. Topics listed in ``metadata.yaml`` but absent from the file get a channel (without
    messages) when their definition is known. A finished bag whose ``metadata.yaml`` agrees
    with its summary is left untouched; one whose ``metadata.yaml`` is stale (a kill between
    the footer and the last metadata rewrite) gets a new ``metadata.yaml``. Handles one-file
    bags, which is what :class:`BagWriter` writes.

    Args:
        path: the bag folder.

    Returns:
        :func:`bag_info` of the result plus ``recovered`` (whether anything was rewritten) and
        ``dropped_bytes`` (cut bytes discarded).

    Raises:
        BagError: not a bag folder, a damaged record, or an OS error.
    """
    if Path(path).is_file():
        raise BagError(f'{path}: recover() needs the bag folder, not the .mcap file')
    folder, files, info = _bag_files(path)
    if len(files) != 1:
        raise BagError(f'{folder}: recover() handles one-file bags; this has {len(files)} files')
    (mcap_path,) = files
    scan = _summary_scan(mcap_path)
    if scan is None:
        scan, dropped, new_info = _rewrite_file(folder, mcap_path, info)
        result = _info_from_scans(folder, [scan], info)
        result['messages_recovered'] = scan.message_count
    else:
        dropped = 0
        result = _info_from_scans(folder, [scan], info)
        if _metadata_counts(info) == result['message_counts']:
            return {**result, 'recovered': False, 'dropped_bytes': 0}
        # A finished file whose metadata.yaml is stale (a kill inside close()).
        new_info = _metadata_from_info(mcap_path.name, result, info)
    try:
        _write_metadata_yaml(folder, new_info, fsync=True)
    except OSError as err:
        raise BagError(f'{folder}: cannot write metadata.yaml: {err}') from None
    result['metadata_message_count'] = new_info['message_count']
    return {**result, 'recovered': True, 'dropped_bytes': dropped}


def _metadata_from_info(
    file_name: str, result: dict[str, Any], info: dict[str, Any] | None
) -> dict[str, Any]:
    """New ``rosbag2_bagfile_information`` from :func:`_info_from_scans` output."""
    states = [
        _TopicState(
            name=name,
            msgtype=entry['type'],
            type_hash=entry['type_description_hash'],
            qos=entry['offered_qos_profiles'],
            channel_id=0,
            count=entry['message_count'],
        )
        for name, entry in result['topics'].items()
    ]
    custom = (info or {}).get('custom_data') or {}
    return _bag_metadata(file_name, states, result['start_ns'], result['end_ns'], custom)


def _metadata_counts(info: dict[str, Any] | None) -> dict[str, int] | None:
    """Per-topic message counts that ``metadata.yaml`` states (None if absent or malformed)."""
    if info is None:
        return None
    counts: dict[str, int] = {}
    for item in info.get('topics_with_message_count') or []:
        try:
            counts[str(item['topic_metadata']['name'])] = int(item['message_count'])
        except (KeyError, TypeError, ValueError):
            return None
    return counts


def _rewrite_file(
    folder: Path, mcap_path: Path, info: dict[str, Any] | None
) -> tuple[_Scan, int, dict[str, Any]]:
    """Copy the complete records of an unfinished file into a finished one, then replace it.

    Returns:
        The scan of the old file (marked finished), the cut bytes dropped, and the new
        ``rosbag2_bagfile_information`` (also stored in the file's ``rosbag2`` metadata record).
    """
    tmp = mcap_path.with_name(mcap_path.name + '.recover')
    scan = _Scan(mcap_path)
    schema_ids: dict[int, int] = {}  # old id -> new id
    channel_ids: dict[int, int] = {}
    type_schemas: dict[str, int] = {}  # type name -> new schema id
    topics_done: set[str] = set()

    def new_channel(writer: McapWriter, channel: Channel) -> int:
        schema = scan.schemas.get(channel.schema_id)
        if schema is None:
            raise BagError(
                f"{mcap_path}: topic '{channel.topic}': schema {channel.schema_id} missing"
            )
        if schema.id not in schema_ids:
            schema_ids[schema.id] = writer.register_schema(
                schema.name, schema.encoding, schema.data
            )
            type_schemas.setdefault(schema.name, schema_ids[schema.id])
        topics_done.add(channel.topic)
        return writer.register_channel(
            channel.topic, channel.message_encoding, schema_ids[schema.id], dict(channel.metadata)
        )

    try:
        with tmp.open('wb') as stream:
            writer = _open_mcap_writer(stream, 'zstd', str(mcap_path))
            pending = 0
            for channel, message in _iter_file_messages(scan, None):
                if channel.id not in channel_ids:
                    channel_ids[channel.id] = new_channel(writer, channel)
                writer.add_message(
                    channel_id=channel_ids[channel.id],
                    log_time=message.log_time,
                    data=message.data,
                    publish_time=message.publish_time,
                    sequence=message.sequence,
                )
                pending += _MESSAGE_OVERHEAD + len(message.data)
                if pending >= DEFAULT_CHUNK_SIZE:
                    writer.flush()  # type: ignore[no-untyped-call]
                    pending = 0
            # Channels found without messages, then topics that only metadata.yaml knows.
            for channel in scan.channels.values():
                if channel.topic not in topics_done:
                    new_channel(writer, channel)
            for name, meta in _metadata_topics(info).items():
                if name in topics_done:
                    continue
                try:
                    text = message_definition(meta['type'])
                    qos = _normalize_qos(meta['offered_qos_profiles'], name, str(mcap_path))
                except BagError:
                    continue  # listed in metadata.yaml only, as before
                schema_id = type_schemas.get(meta['type'])
                if schema_id is None:
                    schema_id = writer.register_schema(meta['type'], 'ros2msg', text.encode())
                    type_schemas[meta['type']] = schema_id
                writer.register_channel(
                    name, 'cdr', schema_id, _channel_metadata(qos, meta['type_description_hash'])
                )
                topics_done.add(name)
            writer.flush()  # type: ignore[no-untyped-call]
            new_info = _metadata_from_info(
                mcap_path.name, _info_from_scans(folder, [scan], info), info
            )
            writer.add_metadata('rosbag2', {'serialized_metadata': _dump_yaml(new_info)})
            writer.finish()  # type: ignore[no-untyped-call]
            stream.flush()
            os.fsync(stream.fileno())
        os.replace(tmp, mcap_path)
        _fsync_dir(mcap_path.parent)
    except OSError as err:
        tmp.unlink(missing_ok=True)
        raise BagError(f'{mcap_path}: recovery failed: {err}') from None
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    cut = scan.size - scan.complete_bytes
    scan.finished = True
    scan.size = scan.complete_bytes = mcap_path.stat().st_size
    return scan, cut, new_info
