"""The checks of a bag against itself: :func:`check_bag` and what it returns.

:func:`check_bag` reads a bag in full and lists, as one located sentence each, what does not
check out (file list, unfinished or damaged files, summary statistics, the file's own rosbag2
record, counts against ``metadata.yaml``, log times, types, deserialization, non-finite joint
values, header stamps going back); :class:`CheckedBag` holds the result and the usable
messages (:class:`BagMessage`).

Part of :mod:`puppet_graph.bag`: the readers built on it (:func:`~puppet_graph.bag.open_bag`,
:func:`~puppet_graph.bag.read_bag`, :func:`~puppet_graph.bag.bag_closed`) are in
:mod:`~puppet_graph.bag.reader`; the record reader in :mod:`~puppet_graph.bag.mcap_file`, the
file list in :mod:`~puppet_graph.bag.folder`, ``metadata.yaml`` in
:mod:`~puppet_graph.bag.metadata`.
"""

from __future__ import annotations

import itertools
import math
import os
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml
from mcap.records import Channel, Message

from puppet_graph.errors import BagCheckError, BagError
from puppet_graph.topics import JOINT_STATE

from .definitions import _typestore
from .folder import _resolve_bag
from .mcap_file import _iter_file_messages, _Scan
from .metadata import _load_metadata, _offered_qos, _parse_meta


@dataclass(frozen=True, slots=True)
class BagMessage:
    """One message read from a bag.

    Attributes:
        topic: topic name.
        msgtype: message type, e.g. ``'sensor_msgs/msg/JointState'``.
        log_time_ns: receive time [ns].
        publish_time_ns: send time [ns].
        data: the CDR-serialized message.
    """

    topic: str
    msgtype: str
    log_time_ns: int
    publish_time_ns: int
    data: bytes


@dataclass(frozen=True)
class CheckedBag:
    """A bag read in full and checked against itself (:func:`check_bag`, :func:`open_bag`).

    Attributes:
        path: the bag folder (for a bare ``.mcap`` file: its folder).
        files: the MCAP files read, in listing order.
        finished: every file read has its footer (none was cut or left by a killed writer).
        metadata: ``rosbag2_bagfile_information`` of ``metadata.yaml``; None without one.
        counts: topic → messages found in the files (damaged ones included).
        metadata_counts: topic → ``message_count`` in ``metadata.yaml``; None without one.
        types: topic → message type (the schema's, else metadata.yaml's).
        start_ns: the recorded start: ``starting_time`` of metadata.yaml, else the files'
            summary statistics, else the first usable log time [ns]; None without messages.
        end_ns: the recorded end: start + ``duration`` (or as for ``start_ns``) [ns].
        messages: the usable messages of the topics asked for, in file order (with findings:
            those that passed every per-message check).
        decoded: ``messages`` deserialized with the rosbags Jazzy typestore (same order).
        findings: what does not check out, one located sentence each; empty: the bag is sound.
        dropped: messages found but not usable (damaged, of an unknown or wrong type, or
            logged outside the recorded time range).
        qos: topic → the QoS profiles its publishers offered, as ``metadata.yaml`` lists
            them (normalized: :func:`~puppet_graph.bag.qos_profile`'s form); empty without
            one.
    """

    path: Path
    files: tuple[Path, ...]
    finished: bool
    metadata: dict[str, Any] | None = field(repr=False)
    counts: dict[str, int]
    metadata_counts: dict[str, int] | None
    types: dict[str, str]
    start_ns: int | None
    end_ns: int | None
    messages: tuple[BagMessage, ...] = field(repr=False)
    decoded: tuple[Any, ...] = field(repr=False)
    findings: tuple[str, ...]
    dropped: int
    qos: dict[str, list[dict[str, Any]]] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        """Whether the bag checks out (no findings)."""
        return not self.findings

    @property
    def message_count(self) -> int:
        """Messages found in the files, every topic."""
        return sum(self.counts.values())

    @property
    def duration_ns(self) -> int:
        """``end_ns - start_ns`` [ns]; 0 without messages."""
        if self.start_ns is None or self.end_ns is None:
            return 0
        return self.end_ns - self.start_ns

    def error(self) -> BagCheckError:
        """The findings as one exception (a one-line message)."""
        return BagCheckError(self.path, self.findings)

    def warning(self) -> str:
        """One line for a salvaged bag: what is used and why it does not check out."""
        shown = '; '.join(self.findings[:2])
        more = len(self.findings) - 2
        return (
            f'{self.path}: salvaged: {self.message_count - self.dropped} of '
            f'{self.message_count} messages usable, {self.dropped} dropped; {shown}'
            + (f' (+{more} more)' if more > 0 else '')
        )

    def as_dict(self) -> dict[str, Any]:
        """A JSON-ready description (what ``inspect BAG --json`` prints)."""
        topics = sorted(set(self.counts) | set(self.metadata_counts or {}) | set(self.types))
        return {
            'path': str(self.path),
            'files': [f.name for f in self.files],
            'finished': self.finished,
            'message_count': self.message_count,
            'metadata_message_count': (
                None if self.metadata_counts is None else sum(self.metadata_counts.values())
            ),
            'start_ns': self.start_ns,
            'end_ns': self.end_ns,
            'duration_s': self.duration_ns * 1e-9,
            'topics': {
                name: {
                    'type': self.types.get(name, ''),
                    'message_count': self.counts.get(name, 0),
                    'metadata_message_count': (
                        None if self.metadata_counts is None else self.metadata_counts.get(name)
                    ),
                }
                for name in topics
            },
            'checks_out': self.ok,
            'dropped': self.dropped,
            'findings': list(self.findings),
        }


def _local(path: Path, text: str) -> str:
    """A finding of one file: its name instead of its full path (the bag names the folder)."""
    prefix = f'{path}: '
    return f'{path.name}: {text[len(prefix) :]}' if text.startswith(prefix) else text


def _rosbag2_record(text: str) -> tuple[dict[str, int], int | None, int | None] | None:
    """Counts per topic, start and duration [ns] of a file's own rosbag2 metadata record."""
    try:
        loaded = yaml.safe_load(text)
    except yaml.YAMLError:
        return None
    if isinstance(loaded, dict) and isinstance(loaded.get('rosbag2_bagfile_information'), dict):
        loaded = loaded['rosbag2_bagfile_information']
    if not isinstance(loaded, dict):
        return None
    try:
        meta = _parse_meta('rosbag2 record', loaded)
    except BagError:
        return None
    return meta.counts, meta.start_ns, meta.duration_ns


def _type_problem(msgtype: str) -> str | None:
    """Why messages of ``msgtype`` cannot be checked (None: the Jazzy typestore knows it)."""
    try:
        _typestore().get_msgdef(msgtype)
    except Exception:  # rosbags raises several types for an unknown name
        return f'type {msgtype} is not a ROS 2 Jazzy type (rosbags typestore)'
    return None


@dataclass
class _TopicTally:
    """Per-topic faults of single messages: how many, and the first one."""

    count: int = 0
    first: str = ''

    def add(self, text: str) -> None:
        if not self.count:
            self.first = text
        self.count += 1


def _n(count: int, word: str) -> str:
    """``'1 message'``, ``'3 messages'``."""
    return f'{count} {word}' if count == 1 else f'{count} {word}s'


def _ns_text(ns: int) -> str:
    return f'{ns // 1_000_000_000}.{ns % 1_000_000_000:09d}'


def _offset_text(t: int, lo: int, hi: int) -> str:
    """How far a log time lies outside ``[lo, hi]``, in readable units."""
    delta = (lo - t) if t < lo else (t - hi)
    side = 'before the recorded start' if t < lo else 'after the recorded end'
    seconds = delta * 1e-9
    if seconds >= 86400:
        amount = f'{seconds / 86400:.1f} days'
    elif seconds >= 1:
        amount = f'{seconds:.3f} s'
    else:
        amount = f'{delta} ns'
    return f'{amount} {side}'


def _non_finite_joint(msg: Any) -> str | None:
    """The first NaN or infinite position, velocity or effort of a JointState, named."""
    names = list(getattr(msg, 'name', []))
    for field_name in ('position', 'velocity', 'effort'):
        for j, value in enumerate(getattr(msg, field_name, ())):
            if not math.isfinite(float(value)):
                joint = repr(names[j]) if j < len(names) else f'#{j}'
                return f'{field_name}[{j}] of joint {joint} is {float(value)}'
    return None


def check_bag(
    path: str | os.PathLike[str], *, topics: Iterable[str] | str | None = None
) -> CheckedBag:
    """Read a bag in full and check it against itself; never raise on what it finds.

    The checks: the file list (no duplicates; every file present, a regular file — a FIFO or a
    device is never opened — and inside the bag folder); every MCAP file finished (footer
    present: a cut file or a killed writer's is a finding; :func:`recover` finishes the
    latter), undamaged, its summary statistics equal to what it holds and, for a one-file bag,
    its own ``rosbag2`` metadata record equal to ``metadata.yaml`` (a file of another bag, or
    a stale ``metadata.yaml``); every channel's schema type equal to the topic's type in
    ``metadata.yaml`` and known to the rosbags Jazzy typestore; messages read per topic, per
    file and in total equal to ``metadata.yaml``'s counts; every log time inside
    ``starting_time`` .. ``starting_time + duration`` (without metadata.yaml: the file's
    summary statistics); every message deserializable as its type.

    Args:
        path: the bag folder, or a ``.mcap`` file.
        topics: keep only these topics' messages in ``messages`` (every topic is checked).

    Returns:
        The :class:`CheckedBag`; ``findings`` lists what does not check out.

    Raises:
        BagError: not a bag at all, or a ``metadata.yaml`` that is unreadable, malformed or of
            an unsupported storage or compression; the message names the path.
    """
    wanted = None if topics is None else frozenset([topics] if isinstance(topics, str) else topics)
    target = Path(path)
    sqlite_info = _load_metadata(target) if target.is_dir() else None
    if sqlite_info is not None and sqlite_info.get('storage_identifier') == 'sqlite3':
        from .sqlite_check import check_sqlite_bag

        qos, qos_findings = _offered_qos(sqlite_info, str(target / 'metadata.yaml'))
        return check_sqlite_bag(target, sqlite_info, wanted, qos, qos_findings)
    folder, files, info, findings = _resolve_bag(path)
    qos, qos_findings = _offered_qos(info or {}, str(folder / 'metadata.yaml'))
    findings.extend(qos_findings)
    meta = None if info is None else _parse_meta(folder / 'metadata.yaml', info)
    listed = len((info or {}).get('relative_file_paths') or files)
    scans: list[tuple[_Scan, list[tuple[Channel, Message]]]] = []
    for mcap_path in files:
        scan = _Scan(mcap_path, skip_damage=True)
        got: list[tuple[Channel, Message]] = []
        try:
            got.extend(_iter_file_messages(scan, None))
        except BagError as err:  # not an MCAP file, unreadable
            findings.append(_local(mcap_path, str(err)))
        scans.append((scan, got))

    counts: dict[str, int] = {}
    types: dict[str, str] = dict(meta.types) if meta is not None else {}
    bad_topics: set[tuple[Path, int]] = set()  # (file, channel id) whose messages are unusable
    ranges: dict[Path, tuple[int, int]] = {}
    range_source = "metadata.yaml's starting_time + duration"
    if meta is not None and meta.start_ns is not None and meta.duration_ns is not None:
        recorded = sum(meta.counts.values()) or meta.message_count or 0
        if recorded or any(got for _, got in scans):
            recorded_range = (meta.start_ns, meta.start_ns + meta.duration_ns)
            ranges = {scan.path: recorded_range for scan, _ in scans}
    for scan, got in scans:
        name = scan.path.name
        if not scan.finished and scan.size:
            findings.append(
                f'{name}: unfinished MCAP file (no footer: cut after byte {scan.complete_bytes} '
                f'of {scan.size}, or its writer was killed); '
                f'{_n(len(got), "complete message")} in it'
            )
        elif not scan.finished:
            findings.append(f'{name}: empty file (no MCAP header)')
        findings.extend(_local(scan.path, d) for d in scan.damage)
        for cid, channel in scan.channels.items():
            topic = channel.topic
            schema = scan.schemas.get(channel.schema_id)
            if schema is None:
                findings.append(f'{name}: topic {topic}: schema {channel.schema_id} missing')
                bad_topics.add((scan.path, cid))
                continue
            types.setdefault(topic, schema.name)
            expected = meta.types.get(topic) if meta is not None else None
            if meta is not None and expected is None:
                findings.append(f'{name}: topic {topic} ({schema.name}) is not in metadata.yaml')
            elif expected is not None and expected != schema.name:
                findings.append(
                    f"{name}: topic {topic}: the file's schema is {schema.name}, "
                    f'metadata.yaml says {expected}'
                )
                bad_topics.add((scan.path, cid))
            if channel.message_encoding != 'cdr':
                findings.append(
                    f'{name}: topic {topic}: message encoding {channel.message_encoding!r}; '
                    "expected 'cdr'"
                )
                bad_topics.add((scan.path, cid))
        for cid, n in scan.counts.items():
            topic = scan.channels[cid].topic
            counts[topic] = counts.get(topic, 0) + n
        stats = scan.statistics
        if scan.finished and stats is not None:
            for cid, channel in scan.channels.items():
                said, read = stats.channel_message_counts.get(cid, 0), scan.counts.get(cid, 0)
                if said != read:
                    findings.append(
                        f'{name}: topic {channel.topic}: {_n(read, "message")} read, '
                        f"the file's summary statistics say {said}"
                    )
            if stats.message_count and scan.start_ns is not None and scan.end_ns is not None:
                if (stats.message_start_time, stats.message_end_time) != (
                    scan.start_ns,
                    scan.end_ns,
                ):
                    findings.append(
                        f'{name}: log times {_ns_text(scan.start_ns)} .. {_ns_text(scan.end_ns)} '
                        f"read, the file's summary statistics say "
                        f'{_ns_text(stats.message_start_time)} .. '
                        f'{_ns_text(stats.message_end_time)}'
                    )
            if scan.path not in ranges and stats.message_count:
                ranges[scan.path] = (stats.message_start_time, stats.message_end_time)
                range_source = "the file's summary statistics"
        if (
            meta is not None
            and listed > 1
            and scan.finished
            and scan.rosbag2 is not None
            and (record := _rosbag2_record(scan.rosbag2)) is not None
            and record[1] != meta.start_ns
        ):
            findings.append(
                f"{name}: the file's own rosbag2 metadata starts at {_ns_text(record[1] or 0)}, "
                f'metadata.yaml at {_ns_text(meta.start_ns or 0)}: a file of another bag'
            )
        if (
            meta is not None
            and listed == 1
            and scan.finished
            and scan.rosbag2 is not None
            and (record := _rosbag2_record(scan.rosbag2)) is not None
        ):
            own_counts, own_start, own_duration = record
            if (own_counts, own_start, own_duration) != (
                meta.counts,
                meta.start_ns,
                meta.duration_ns,
            ):
                findings.append(
                    f"{name}: the file's own rosbag2 metadata ({sum(own_counts.values())} "
                    f'messages, {len(own_counts)} topics, from '
                    f'{_ns_text(own_start or 0)}) is not what metadata.yaml says '
                    f'({sum(meta.counts.values())} messages, {len(meta.counts)} topics, from '
                    f'{_ns_text(meta.start_ns or 0)}): a file of another bag, or a stale '
                    'metadata.yaml (recover() rewrites it)'
                )

    prefix = f'{files[0].name}: ' if len(files) == 1 else ''
    if meta is not None:
        for topic in [*meta.counts, *(t for t in counts if t not in meta.counts)]:
            read, said = counts.get(topic, 0), meta.counts.get(topic, 0)
            if read != said:
                findings.append(
                    f'{prefix}topic {topic}: {_n(read, "message")} read, metadata.yaml says {said}'
                )
        total = sum(counts.values())
        if meta.message_count is not None and meta.message_count != total:
            findings.append(
                f'{prefix}{_n(total, "message")} read, '
                f'metadata.yaml says {meta.message_count} in all'
            )
        for scan, _ in scans:
            said_file = meta.file_counts.get(scan.path.name)
            if said_file is not None and said_file != scan.message_count:
                findings.append(
                    f'{scan.path.name}: {_n(scan.message_count, "message")} read, metadata.yaml '
                    f'files[] says {said_file}'
                )

    store = _typestore()
    type_problems: dict[str, str | None] = {}
    outside: dict[str, _TopicTally] = {}
    broken: dict[str, _TopicTally] = {}
    non_finite: dict[str, _TopicTally] = {}
    unknown: dict[str, int] = {}
    messages: list[BagMessage] = []
    decoded: list[Any] = []
    dropped = 0
    seen: dict[str, int] = {}
    stamps: dict[str, list[tuple[int, int, int]]] = {}  # JointState topic -> (log, stamp, #)
    for scan, got in scans:
        bounds = ranges.get(scan.path)
        for channel, message in got:
            topic = channel.topic
            index = seen[topic] = seen.get(topic, -1) + 1
            if (scan.path, channel.id) in bad_topics:
                dropped += 1
                continue
            msgtype = scan.schemas[channel.schema_id].name
            t = message.log_time
            if bounds is not None and not bounds[0] <= t <= bounds[1]:
                outside.setdefault(topic, _TopicTally()).add(
                    f'message {index} at {_ns_text(t)}, {_offset_text(t, *bounds)}'
                )
                dropped += 1
                continue
            if msgtype not in type_problems:
                type_problems[msgtype] = _type_problem(msgtype)
            if type_problems[msgtype] is not None:
                unknown[topic] = unknown.get(topic, 0) + 1
                dropped += 1
                continue
            data = bytes(message.data)
            try:
                value = store.deserialize_cdr(data, msgtype)
            except Exception as err:  # rosbags' SerdeError, and anything a bad buffer raises
                detail = ' '.join(str(err).split())[:160]
                broken.setdefault(topic, _TopicTally()).add(
                    f'message {index} at {_ns_text(t)}: {detail}'
                )
                dropped += 1
                continue
            problem = None
            if msgtype == JOINT_STATE:
                problem = _non_finite_joint(value)
                stamp = value.header.stamp
                stamps.setdefault(topic, []).append(
                    (t, stamp.sec * 1_000_000_000 + stamp.nanosec, index)
                )
            if problem is not None:
                non_finite.setdefault(topic, _TopicTally()).add(
                    f'message {index} at {_ns_text(t)}: {problem}'
                )
                dropped += 1
                continue
            if wanted is None or topic in wanted:
                messages.append(BagMessage(topic, msgtype, t, message.publish_time, data))
                decoded.append(value)
    for topic, frames in stamps.items():
        # a stream's frames carry increasing header stamps in the order they were received
        # (what the recorder logs); a frame that goes back in time is one no stage would use
        frames.sort()
        back = [(a, b) for a, b in itertools.pairwise(frames) if b[1] <= a[1]]
        if back:
            (log_a, _, first), (log_b, _, second) = back[0]
            findings.append(
                f'{prefix}topic {topic}: {_n(len(back), "frame")} whose header stamp is not '
                f'later than the frame logged before it; first: message {second} (logged '
                f'{_ns_text(log_b)}) after message {first} (logged {_ns_text(log_a)})'
            )
    for topic, tally in outside.items():
        findings.append(
            f'{prefix}topic {topic}: {_n(tally.count, "message")} logged outside the '
            f'recorded time range ({range_source}); first: {tally.first}'
        )
    for topic, n in unknown.items():
        findings.append(
            f'{prefix}topic {topic}: {type_problems[types[topic]]}; {_n(n, "message")}'
        )
    for topic, tally in non_finite.items():
        findings.append(
            f'{prefix}topic {topic}: {_n(tally.count, "message")} with a NaN or infinite '
            f'joint value; first: {tally.first}'
        )
    for topic, tally in broken.items():
        findings.append(
            f'{prefix}topic {topic}: {_n(tally.count, "message")} not deserializable as '
            f'{types.get(topic, "?")}; first: {tally.first}'
        )

    if ranges and ranges.keys() == {scan.path for scan, _ in scans}:
        start_ns: int | None = min(lo for lo, _ in ranges.values())
        end_ns: int | None = max(hi for _, hi in ranges.values())
    else:
        times = [m.log_time_ns for m in messages]
        start_ns, end_ns = (min(times), max(times)) if times else (None, None)
    return CheckedBag(
        path=folder,
        files=tuple(files),
        finished=bool(scans) and all(scan.finished for scan, _ in scans),
        metadata=info,
        counts=counts,
        metadata_counts=None if meta is None else dict(meta.counts),
        types=types,
        start_ns=start_ns,
        end_ns=end_ns,
        messages=tuple(messages),
        decoded=tuple(decoded),
        findings=tuple(findings),
        dropped=dropped,
        qos=qos,
    )
