"""Crash-safe rosbag2 (MCAP) bags of serialized ROS 2 messages, without ROS.

This module writes and reads rosbag2 bag folders — ``metadata.yaml`` plus one ``.mcap`` file —
from CDR bytes and message type names such as ``sensor_msgs/msg/JointState``. It imports no
``rclpy``, so the same code runs in a recorder node (which subscribes with ``raw=True`` and
hands the bytes to :meth:`BagWriter.write`), in scripts and in tests.

The file follows what ``ros2 bag record -s mcap`` (Jazzy) writes: MCAP profile ``ros2``; one schema
per type with encoding ``ros2msg`` and the full definition text that rosbag2 embeds (the
``.msg`` file as installed, then every dependency once behind a
``================================================================================`` /
``MSG: pkg/Type`` line, dependencies in sorted order, depth first); channels with message
encoding ``cdr`` and the metadata keys ``offered_qos_profiles`` and ``topic_type_hash``;
a ``rosbag2`` metadata record (``serialized_metadata``) at open and again at close;
zstd-compressed chunks with message indexes; on close the summary (schemas, channels,
statistics, chunk and metadata indexes) and the footer. ``metadata.yaml`` is
rosbag2's version 9 layout with ``ros_distro: jazzy``.

Crash safety
------------
A recorder may be SIGKILLed. :class:`BagWriter` is built so that a killed writer still
leaves a bag whose every complete chunk is readable:

* ``metadata.yaml`` is written when the bag is opened and rewritten atomically (temporary
  file, then :func:`os.replace`) after every flush, so it is never half written and its counts
  are those of the data already handed to the operating system.
* The chunk in progress is finalized (compressed, written with its message index, and the
  file object flushed to the OS) when it reaches ``chunk_size`` bytes, on the first
  :meth:`BagWriter.write` at least ``flush_period_s`` after the chunk's first message, and on
  :meth:`BagWriter.flush` / :meth:`BagWriter.flush_if_due` (a node calls one from a timer).
  This uses only the public ``mcap.writer.Writer.flush()``; the MCAP writer's own size
  trigger is disabled so that every chunk boundary is also an OS flush.
* Only what sits in the chunk in progress is in process memory, so a kill loses exactly the
  messages written since the last flush, no others. The bound is stated in
  :class:`BagWriter`.

Process death is not power loss: data flushed to the OS survives a SIGKILL without
:func:`os.fsync`. Pass ``fsync=True`` to also survive a power cut, at the cost of one disk
sync per flush.

The unfinished file has no summary and no footer. :func:`read_bag` and :func:`bag_info` read
it sequentially and stop cleanly at the truncation; :func:`recover` rewrites it into a
finished file for the tools that need the summary (``rosbags``, ``mcap``'s seeking reader;
``ros2 bag info`` reads ``metadata.yaml``, which recover rewrites too).
"""

from __future__ import annotations

import io
import itertools
import json
import math
import os
import re
import stat
import struct
import sys
import threading
import time
import warnings
import zlib
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from types import TracebackType
from typing import IO, Any, Literal, Self, TypeGuard

import yaml
from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.reader import make_reader
from mcap.records import Channel, Chunk, Footer, Header, Message, Metadata, Schema, Statistics
from mcap.stream_reader import breakup_chunk, get_chunk_data_stream
from mcap.writer import CompressionType, IndexType
from mcap.writer import Writer as McapWriter

from mocap_bridge.errors import BagCheckError, BagError, BagWarning

__all__ = [
    'BagMessage',
    'BagWriter',
    'CheckedBag',
    'bag_info',
    'check_bag',
    'message_definition',
    'qos_profile',
    'open_bag',
    'read_bag',
    'recover',
    'type_description_hash',
]

Compression = Literal['zstd', 'lz4', 'none']

#: The ``ros_distro`` written into ``metadata.yaml``.
ROS_DISTRO = 'jazzy'
#: rosbag2 metadata version written (Jazzy).
METADATA_VERSION = 9
#: Default chunk size [bytes]: the MCAP C++ writer's default, which rosbag2 uses.
DEFAULT_CHUNK_SIZE = 768 * 1024
#: Default longest time a message waits in the chunk in progress [s].
DEFAULT_FLUSH_PERIOD_S = 0.25

_MAGIC = b'\x89MCAP0\r\n'
_MSG_SEPARATOR = '=' * 80 + '\n'
_MAX_DEFINITION_DEPTH = 50
#: ``starting_time`` rosbag2 and rosbags write for a bag without messages.
_NO_START = 2**63 - 1
#: Bytes a Message record takes in a chunk besides its data: opcode, length, channel id,
#: sequence, log time, publish time.
_MESSAGE_OVERHEAD = 1 + 8 + 2 + 4 + 8 + 8
#: The MCAP writer's own size trigger, set out of reach: this module decides chunk boundaries.
_NEVER = 2**62

#: rclpy's infinite duration as rosbag2 writes it in offered_qos_profiles.
_INFINITE = {'sec': 9223372036, 'nsec': 854775807}
#: Allowed values of the QoS policies, in the order of their rmw integer values.
_QOS_POLICIES: dict[str, tuple[str, ...]] = {
    'history': ('system_default', 'keep_last', 'keep_all', 'unknown'),
    'reliability': ('system_default', 'reliable', 'best_effort', 'unknown', 'best_available'),
    'durability': ('system_default', 'transient_local', 'volatile', 'unknown', 'best_available'),
    'liveliness': (
        'system_default',
        'automatic',
        'manual_by_node',
        'manual_by_topic',
        'unknown',
        'best_available',
    ),
}
_QOS_DEFAULTS = {
    'history': 'unknown',
    'reliability': 'reliable',
    'durability': 'volatile',
    'liveliness': 'automatic',
}
_QOS_DURATIONS = ('deadline', 'lifespan', 'liveliness_lease_duration')
_QOS_KEYS = (
    'history',
    'depth',
    'reliability',
    'durability',
    'deadline',
    'lifespan',
    'liveliness',
    'liveliness_lease_duration',
    'avoid_ros_namespace_conventions',
)

# ---------------------------------------------------------------------------------------------
# Message definitions and type hashes
# ---------------------------------------------------------------------------------------------

_TYPE_NAME = re.compile(r'^([A-Za-z][A-Za-z0-9_]*)/(?:([A-Za-z][A-Za-z0-9_]*)/)?([A-Za-z]\w*)$')
# The first token of every line of a .msg file (rosbag2's dependency scan: comments and
# constants start with '#' or a primitive type and are skipped).
_FIELD_TYPE = re.compile(r'(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+')
_PRIMITIVES = frozenset(
    (
        'bool',
        'byte',
        'char',
        'float32',
        'float64',
        'int8',
        'uint8',
        'int16',
        'uint16',
        'int32',
        'uint32',
        'int64',
        'uint64',
        'string',
    )
)


class _DefinitionNotFound(Exception):
    """No .msg file for a type name (internal; becomes a fallback or a BagError)."""


def _split_type(msgtype: str) -> tuple[str, str, str]:
    """Split ``pkg/msg/Type`` or ``pkg/Type`` into package, namespace and name.

    Raises:
        BagError: the name is not a ROS 2 interface type name.
    """
    match = _TYPE_NAME.match(msgtype)
    if match is None:
        raise BagError(f"message type '{msgtype}': expected 'pkg/msg/Type'")
    package, namespace, name = match.groups()
    return package, namespace or 'msg', name


def _canonical_type(msgtype: str) -> str:
    package, namespace, name = _split_type(msgtype)
    return f'{package}/{namespace}/{name}'


def _share_dirs() -> list[Path]:
    """Folders searched for ``<pkg>/msg/<Type>.msg``, in order of preference."""
    prefixes: list[str] = []
    prefixes.extend(p for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p)
    if venv := os.environ.get('VIRTUAL_ENV'):
        prefixes.append(venv)
    prefixes.append(sys.prefix)
    seen: set[Path] = set()
    out: list[Path] = []
    for prefix in prefixes:
        share = Path(prefix) / 'share'
        if share not in seen:
            seen.add(share)
            out.append(share)
    return out


def _interface_file(msgtype: str, suffix: str) -> Path | None:
    package, namespace, name = _split_type(msgtype)
    for share in _share_dirs():
        candidate = share / package / namespace / f'{name}{suffix}'
        if candidate.is_file():
            return candidate
    return None


def _msg_dependencies(text: str, package: str) -> list[str]:
    """Non-primitive field types named in a .msg text, as spelled, sorted (as rosbag2)."""
    deps: set[str] = set()
    for match in _FIELD_TYPE.finditer(text):
        token = match.group(1)
        if token in _PRIMITIVES:
            continue
        deps.add(token if '/' in token else f'{package}/{token}')
    return sorted(deps)


def _msg_full_text(root: str) -> str:
    """The definition text ``ros2 bag record`` embeds, built from the installed .msg files.

    Raises:
        _DefinitionNotFound: the root or a dependency has no .msg file.
    """
    seen: set[str] = set()

    def expand(msgtype: str, depth: int) -> str:
        if depth <= 0:
            raise BagError(
                f"message type '{root}': definition nests deeper than {_MAX_DEFINITION_DEPTH}"
            )
        path = _interface_file(msgtype, '.msg')
        if path is None:
            raise _DefinitionNotFound(msgtype)
        text = path.read_bytes().decode('utf-8')  # bytes as installed, no newline translation
        parts = [text]
        for dep in _msg_dependencies(text, _split_type(msgtype)[0]):
            if dep not in seen:
                seen.add(dep)
                parts.append(f'\n{_MSG_SEPARATOR}MSG: {dep}\n')
                parts.append(expand(dep, depth - 1))
        return ''.join(parts)

    return expand(root, _MAX_DEFINITION_DEPTH)


@lru_cache(maxsize=1)
def _typestore() -> Any:
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_JAZZY)


@lru_cache(maxsize=256)
def message_definition(msgtype: str) -> str:
    """Full ``ros2msg`` definition text of a message type, as ``ros2 bag record`` embeds it.

    The installed ``<prefix>/share/<pkg>/msg/<Type>.msg`` files are searched in
    ``AMENT_PREFIX_PATH``, ``$VIRTUAL_ENV`` and ``sys.prefix``. The text is the root file as
    installed, then each dependency not yet included, depth first in sorted order, each behind
    an 80-``=`` line and ``MSG: <type as spelled in the field>``. A type with no .msg file falls
    back to the rosbags Jazzy typestore's text (same layout, comments stripped).

    Args:
        msgtype: e.g. ``'sensor_msgs/msg/JointState'`` (``'sensor_msgs/JointState'`` also works).

    Returns:
        The definition text (empty for ``std_msgs/msg/Empty``).

    Raises:
        BagError: the type is unknown to both sources; the message names it.
    """
    canonical = _canonical_type(msgtype)
    try:
        return _msg_full_text(canonical)
    except _DefinitionNotFound:
        pass
    try:
        text, _ = _typestore().generate_msgdef(canonical, ros_version=2)
    except Exception as err:  # rosbags raises several types for an unknown name
        raise BagError(
            f"message type '{canonical}': no .msg file in {[str(p) for p in _share_dirs()]} "
            f'and not in the rosbags Jazzy typestore ({err})'
        ) from None
    return str(text)


@lru_cache(maxsize=256)
def type_description_hash(msgtype: str) -> str:
    """The ``RIHS01_...`` type description hash of a message type.

    Read from the ``.json`` type description installed beside the ``.msg`` file, else computed
    by the rosbags Jazzy typestore.

    Args:
        msgtype: e.g. ``'std_msgs/msg/String'``.

    Returns:
        The hash string, e.g. ``'RIHS01_df66...'``.

    Raises:
        BagError: the type is unknown; the message names it.
    """
    canonical = _canonical_type(msgtype)
    json_path = _interface_file(canonical, '.json')
    if json_path is not None:
        try:
            described = json.loads(json_path.read_text(encoding='utf-8'))
            for entry in described.get('type_hashes', []):
                if entry.get('type_name') == canonical:
                    return str(entry['hash_string'])
        except (OSError, ValueError, KeyError, AttributeError, TypeError):
            pass
    try:
        return str(_typestore().hash_rihs01(canonical))
    except Exception as err:
        raise BagError(f"message type '{canonical}': no type description hash ({err})") from None


# ---------------------------------------------------------------------------------------------
# QoS profiles and metadata.yaml
# ---------------------------------------------------------------------------------------------


def qos_profile(
    *,
    reliability: str = 'reliable',
    durability: str = 'volatile',
    history: str = 'unknown',
    depth: int = 0,
) -> dict[str, Any]:
    """One offered QoS profile in rosbag2's version-9 form.

    The defaults are what ``ros2 bag record`` stores for an ordinary publisher seen through
    discovery (history is not discoverable: ``unknown``, depth 0; infinite deadline, lifespan
    and lease; automatic liveliness).

    Args:
        reliability: ``'reliable'``, ``'best_effort'``, ...
        durability: ``'volatile'`` or ``'transient_local'``, ...
        history: ``'unknown'``, ``'keep_last'``, ``'keep_all'``, ...
        depth: history depth.

    Returns:
        A mapping with the nine keys rosbag2 writes, in its order.
    """
    return _normalize_profile(
        {'reliability': reliability, 'durability': durability, 'history': history, 'depth': depth},
        'qos_profile()',
    )


def _normalize_profile(raw: object, where: str) -> dict[str, Any]:
    if not isinstance(raw, Mapping):
        raise BagError(f'{where}: a QoS profile must be a mapping, got {raw!r}')
    unknown = set(raw) - set(_QOS_KEYS)
    if unknown:
        raise BagError(f'{where}: unknown QoS keys {sorted(unknown)}; expected {_QOS_KEYS}')
    out: dict[str, Any] = {}
    for key in _QOS_KEYS:
        value = raw.get(key)
        if key in _QOS_POLICIES:
            choices = _QOS_POLICIES[key]
            if value is None:
                value = _QOS_DEFAULTS[key]
            elif isinstance(value, int) and not isinstance(value, bool):
                if not 0 <= value < len(choices):
                    raise BagError(f'{where}: QoS {key} {value} out of range')
                value = choices[value]
            elif not isinstance(value, str) or value.lower() not in choices:
                raise BagError(f'{where}: QoS {key} {value!r}; expected one of {choices}')
            out[key] = value.lower()
        elif key == 'depth':
            if value is None:
                value = 0
            if not isinstance(value, int) or isinstance(value, bool) or value < 0:
                raise BagError(f'{where}: QoS depth {value!r}; expected an int >= 0')
            out[key] = value
        elif key in _QOS_DURATIONS:
            if value is None:
                value = _INFINITE
            if (
                not isinstance(value, Mapping)
                or set(value) != {'sec', 'nsec'}
                or not all(isinstance(value[k], int) for k in ('sec', 'nsec'))
            ):
                raise BagError(f'{where}: QoS {key} {value!r}; expected {{sec: int, nsec: int}}')
            out[key] = {'sec': int(value['sec']), 'nsec': int(value['nsec'])}
        else:
            out[key] = bool(value) if value is not None else False
    return out


def _normalize_qos(
    qos_profiles: str | Sequence[Mapping[str, Any]] | None, topic: str, where: str
) -> list[dict[str, Any]]:
    if qos_profiles is None:
        name = topic.rstrip('/').rsplit('/', 1)[-1]
        durability = 'transient_local' if name.endswith('description') else 'volatile'
        return [qos_profile(durability=durability)]
    if isinstance(qos_profiles, str):
        try:
            loaded = yaml.safe_load(qos_profiles) if qos_profiles.strip() else []
        except yaml.YAMLError as err:
            raise BagError(f"{where}: topic '{topic}': QoS YAML does not parse: {err}") from None
        if not isinstance(loaded, list):
            raise BagError(f"{where}: topic '{topic}': QoS YAML must be a list of profiles")
        qos_profiles = loaded
    return [_normalize_profile(p, f"{where}: topic '{topic}'") for p in qos_profiles]


class _MetadataDumper(yaml.SafeDumper):
    """Writes YAML as rosbag2's yaml-cpp does: indented sequences, ``~``, ``""``."""

    def increase_indent(self, flow: bool = False, indentless: bool = False) -> None:
        super().increase_indent(flow, False)


def _represent_none(dumper: yaml.SafeDumper, _: None) -> yaml.ScalarNode:
    return dumper.represent_scalar('tag:yaml.org,2002:null', '~')


def _represent_str(dumper: yaml.SafeDumper, value: str) -> yaml.ScalarNode:
    return dumper.represent_scalar(
        'tag:yaml.org,2002:str', value, style='"' if not value else None
    )


_MetadataDumper.add_representer(type(None), _represent_none)
_MetadataDumper.add_representer(str, _represent_str)


def _dump_yaml(data: object) -> str:
    return yaml.dump(data, Dumper=_MetadataDumper, sort_keys=False, default_flow_style=False)


@dataclass
class _TopicState:
    name: str
    msgtype: str
    type_hash: str
    qos: list[dict[str, Any]]
    channel_id: int
    count: int = 0


def _bag_metadata(
    file_name: str,
    topics: Iterable[_TopicState],
    start_ns: int | None,
    end_ns: int | None,
    custom_data: Mapping[str, str],
) -> dict[str, Any]:
    """The ``rosbag2_bagfile_information`` mapping, keys in rosbag2's order."""
    topics = list(topics)
    count = sum(t.count for t in topics)
    start = start_ns if start_ns is not None and count else _NO_START
    duration = (end_ns - start_ns) if start_ns is not None and end_ns is not None and count else 0
    return {
        'version': METADATA_VERSION,
        'storage_identifier': 'mcap',
        'duration': {'nanoseconds': duration},
        'starting_time': {'nanoseconds_since_epoch': start},
        'message_count': count,
        'topics_with_message_count': [
            {
                'topic_metadata': {
                    'name': t.name,
                    'type': t.msgtype,
                    'serialization_format': 'cdr',
                    'offered_qos_profiles': t.qos,
                    'type_description_hash': t.type_hash,
                },
                'message_count': t.count,
            }
            for t in topics
        ],
        # Chunk compression is the MCAP storage plugin's business: rosbag2 reports no
        # bag-level compression for it (as rosbags does for CompressionMode.STORAGE).
        'compression_format': '',
        'compression_mode': '',
        'relative_file_paths': [file_name],
        'files': [
            {
                'path': file_name,
                'starting_time': {'nanoseconds_since_epoch': start},
                'duration': {'nanoseconds': duration},
                'message_count': count,
            }
        ],
        'custom_data': dict(custom_data) or None,
        'ros_distro': ROS_DISTRO,
    }


@lru_cache(maxsize=1024)
def _topic_block(topic_metadata_json: str) -> str:
    """YAML lines of one ``topic_metadata`` entry at its place in metadata.yaml (cached)."""
    entry = {'topic_metadata': json.loads(topic_metadata_json)}
    return ''.join(f'    {line}\n' for line in _dump_yaml([entry]).splitlines())


def _metadata_text(info: Mapping[str, Any]) -> str:
    """``metadata.yaml`` text; the static per-topic blocks come from a cache.

    A recorder rewrites the file several times a second, and emitting every topic's QoS
    profiles each time costs ~1 ms per topic in pure-Python YAML, so only the counts are new.
    """
    topics = info['topics_with_message_count']
    if not topics:
        return _dump_yaml({'rosbag2_bagfile_information': dict(info)})
    head = _dump_yaml({'rosbag2_bagfile_information': {**info, 'topics_with_message_count': []}})
    blocks = ''.join(
        _topic_block(json.dumps(t['topic_metadata'], sort_keys=False))
        + f'      message_count: {int(t["message_count"])}\n'
        for t in topics
    )
    placeholder = '  topics_with_message_count: []\n'
    assert head.count(placeholder) == 1
    return head.replace(placeholder, f'  topics_with_message_count:\n{blocks}')


def _write_metadata_yaml(folder: Path, info: Mapping[str, Any], *, fsync: bool) -> None:
    """Atomically replace ``folder/metadata.yaml`` (temporary file, then os.replace)."""
    text = _metadata_text(info)
    target = folder / 'metadata.yaml'
    tmp = folder / 'metadata.yaml.tmp'
    with tmp.open('w', encoding='utf-8') as out:
        out.write(text)
        if fsync:
            out.flush()
            os.fsync(out.fileno())
    os.replace(tmp, target)
    if fsync:
        _fsync_dir(folder)


def _fsync_dir(folder: Path) -> None:
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _channel_metadata(qos: list[dict[str, Any]], type_hash: str) -> dict[str, str]:
    return {
        'offered_qos_profiles': _dump_yaml(qos).strip() if qos else '',
        'topic_type_hash': type_hash,
    }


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
    writer.start(profile='ros2', library='mocap_bridge.bag (mcap-python)')
    return writer


# ---------------------------------------------------------------------------------------------
# Writer
# ---------------------------------------------------------------------------------------------


class BagWriter:
    """Writes a rosbag2 bag folder (``metadata.yaml`` + ``<name>_0.mcap``) crash-safely.

    Usage::

        with BagWriter('trial_03') as bag:
            bag.add_topic('/joint_states', 'sensor_msgs/msg/JointState')
            bag.write('/joint_states', stamp_ns, cdr_bytes)

    A node calls :meth:`flush_if_due` (or :meth:`flush`) from a timer so that a quiet topic
    does not keep its last messages in memory; the writer is thread-safe.

    **Loss bound on SIGKILL.** Exactly the messages passed to :meth:`write` after the last
    completed flush are lost; every earlier message is readable. A flush completes on the
    first write at least ``flush_period_s`` after the first message of the chunk in progress
    (that write included), when the chunk reaches ``chunk_size`` bytes, and on
    :meth:`flush` / :meth:`flush_if_due`. Hence the lost messages were all handed to
    :meth:`write` within less than ``flush_period_s`` of each other (plus the one write whose
    flush the kill interrupted), and they hold less than ``chunk_size`` bytes of message
    records. For a recorder stamping ``log_time_ns`` with its receive time this is "at most the
    last ``flush_period_s`` of log time before the kill, plus one message". If writes stop, a
    timer calling :meth:`flush_if_due` every ``T`` seconds bounds how long the tail can stay
    unflushed to ``flush_period_s + T`` (``T`` with :meth:`flush`). ``metadata.yaml`` is
    rewritten after each flush, so after a kill it may undercount by the messages of one
    flush; :func:`recover` rewrites it from the file.

    Args:
        path: bag folder to create; must not exist. The MCAP file is
            ``<path>/<folder name>_0.mcap`` as rosbag2 names it.
        chunk_size: finalize the chunk in progress at this many bytes of records [bytes].
        flush_period_s: longest time the first message of a chunk waits before the chunk is
            finalized, checked on each write [s]; ``math.inf`` disables the time trigger.
        compression: chunk compression, ``'zstd'`` (default), ``'lz4'`` or ``'none'``.
        fsync: also ``os.fsync`` the file and metadata on each flush (survives power loss;
            not needed for process death).
        custom_data: ``custom_data`` key/value strings for ``metadata.yaml``.

    Raises:
        BagError: the folder exists or cannot be created, or an argument is invalid.
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        *,
        chunk_size: int = DEFAULT_CHUNK_SIZE,
        flush_period_s: float = DEFAULT_FLUSH_PERIOD_S,
        compression: Compression = 'zstd',
        fsync: bool = False,
        custom_data: Mapping[str, str] | None = None,
    ) -> None:
        self._folder = Path(path)
        if not isinstance(chunk_size, int) or chunk_size <= 0:
            raise BagError(f'{self._folder}: chunk_size {chunk_size!r}; expected an int > 0')
        if not (flush_period_s > 0):  # also rejects NaN
            raise BagError(f'{self._folder}: flush_period_s {flush_period_s!r}; expected > 0')
        custom = dict(custom_data or {})
        if not all(isinstance(k, str) and isinstance(v, str) for k, v in custom.items()):
            raise BagError(f'{self._folder}: custom_data must map str to str')
        if compression not in _COMPRESSIONS:
            raise BagError(
                f'{self._folder}: compression {compression!r}; expected one of '
                f'{tuple(_COMPRESSIONS)}'
            )
        self._chunk_size = chunk_size
        self._flush_period_s = float(flush_period_s)
        self._fsync = fsync
        self._custom_data = custom
        self._lock = threading.RLock()
        self._topics: dict[str, _TopicState] = {}
        self._schemas: dict[str, int] = {}
        self._start_ns: int | None = None
        self._end_ns: int | None = None
        self._pending_bytes = 0
        self._pending_messages = 0
        self._chunk_t0: float | None = None
        self._dirty = False
        self._closed = False
        self._file_name = f'{self._folder.name}_0.mcap'
        self._mcap_path = self._folder / self._file_name
        try:
            self._folder.mkdir(parents=True)
        except FileExistsError:
            raise BagError(f'{self._folder}: exists already; BagWriter creates new bags') from None
        except OSError as err:
            raise BagError(f'{self._folder}: cannot create bag folder: {err}') from None
        try:
            self._stream: IO[bytes] = self._mcap_path.open('xb')
            self._mcap = _open_mcap_writer(self._stream, compression, str(self._folder))
            # rosbag2 stores its metadata in the file at open (no messages yet) and at close.
            self._add_rosbag2_record()
            self._mcap.flush()  # type: ignore[no-untyped-call]
            self._write_metadata()
        except OSError as err:
            raise BagError(f'{self._folder}: cannot open bag for writing: {err}') from None

    # -- properties -------------------------------------------------------------------------

    @property
    def path(self) -> Path:
        """The bag folder."""
        return self._folder

    @property
    def mcap_path(self) -> Path:
        """The MCAP file inside the bag folder."""
        return self._mcap_path

    @property
    def message_count(self) -> int:
        """Messages written so far (flushed or not)."""
        return sum(t.count for t in self._topics.values())

    @property
    def pending_messages(self) -> int:
        """Messages in the chunk in progress: what a kill now would lose."""
        return self._pending_messages

    @property
    def closed(self) -> bool:
        """Whether :meth:`close` has run."""
        return self._closed

    # -- writing ----------------------------------------------------------------------------

    def add_topic(
        self,
        name: str,
        msgtype: str,
        *,
        qos_profiles: str | Sequence[Mapping[str, Any]] | None = None,
    ) -> None:
        """Register a topic (an MCAP channel; its schema once per type).

        Args:
            name: topic name, e.g. ``'/joint_states'``.
            msgtype: message type, e.g. ``'sensor_msgs/msg/JointState'``.
            qos_profiles: offered QoS profiles, as a list of mappings (see
                :func:`qos_profile`; missing keys take its defaults) or as YAML text of such a
                list. Default: one reliable/volatile profile, transient_local for a topic whose
                last name part ends in ``description`` (e.g. ``robot_description``).

        Raises:
            BagError: the bag is closed, the topic exists, the type is unknown or the QoS
                profiles are invalid.
        """
        with self._lock:
            self._check_open(name)
            if not isinstance(name, str) or not name:
                raise BagError(f'{self._folder}: topic name {name!r}; expected a non-empty str')
            if name in self._topics:
                raise BagError(f"{self._folder}: topic '{name}': added twice")
            qos = _normalize_qos(qos_profiles, name, str(self._folder))
            try:
                canonical = _canonical_type(msgtype)
                text = message_definition(canonical)
                type_hash = type_description_hash(canonical)
                schema_id = self._schemas.get(canonical)
                if schema_id is None:
                    schema_id = self._mcap.register_schema(
                        name=canonical, encoding='ros2msg', data=text.encode('utf-8')
                    )
                    self._schemas[canonical] = schema_id
                channel_id = self._mcap.register_channel(
                    topic=name,
                    message_encoding='cdr',
                    schema_id=schema_id,
                    metadata=_channel_metadata(qos, type_hash),
                )
            except BagError as err:
                raise BagError(f"{self._folder}: topic '{name}': {err}") from None
            self._topics[name] = _TopicState(name, canonical, type_hash, qos, channel_id)
            self._dirty = True

    def write(
        self,
        topic: str,
        log_time_ns: int,
        cdr: bytes | bytearray | memoryview,
        *,
        publish_time_ns: int | None = None,
    ) -> None:
        """Append one serialized message.

        Args:
            topic: a topic registered with :meth:`add_topic`.
            log_time_ns: receive time [ns since the epoch] (rosbag2's ``recv_timestamp``).
            cdr: the CDR-serialized message (e.g. from a ``raw=True`` subscription).
            publish_time_ns: send time [ns]; defaults to ``log_time_ns``.

        Raises:
            BagError: closed bag, unknown topic, a time outside ``[0, 2**64)`` or an OS error.
        """
        with self._lock:
            self._check_open(topic)
            state = self._topics.get(topic)
            if state is None:
                raise BagError(f"{self._folder}: topic '{topic}': not added (call add_topic)")
            publish = log_time_ns if publish_time_ns is None else publish_time_ns
            for label, value in (('log_time_ns', log_time_ns), ('publish_time_ns', publish)):
                if not isinstance(value, int) or not 0 <= value < 2**64:
                    raise BagError(
                        f"{self._folder}: topic '{topic}': {label} {value!r}; "
                        'expected an int in [0, 2**64)'
                    )
            now = time.monotonic()
            try:
                self._mcap.add_message(
                    channel_id=state.channel_id,
                    log_time=log_time_ns,
                    data=cdr,  # type: ignore[arg-type]  # the record builder takes buffers
                    publish_time=publish,
                    sequence=state.count & 0xFFFFFFFF,
                )
            except (OSError, struct.error, TypeError) as err:
                raise BagError(f"{self._folder}: topic '{topic}': write failed: {err}") from None
            state.count += 1
            self._start_ns = (
                log_time_ns if self._start_ns is None else min(self._start_ns, log_time_ns)
            )
            self._end_ns = log_time_ns if self._end_ns is None else max(self._end_ns, log_time_ns)
            self._pending_bytes += _MESSAGE_OVERHEAD + len(cdr)
            self._pending_messages += 1
            self._dirty = True
            if self._chunk_t0 is None:
                self._chunk_t0 = now
            if (
                self._pending_bytes >= self._chunk_size
                or now - self._chunk_t0 >= self._flush_period_s
            ):
                self._flush_locked()

    def flush(self) -> None:
        """Finalize the chunk in progress, hand it to the OS and rewrite ``metadata.yaml``.

        A no-op after :meth:`close`. Cheap when nothing changed.

        Raises:
            BagError: an OS error.
        """
        with self._lock:
            if not self._closed:
                self._flush_locked()

    def flush_if_due(self) -> bool:
        """Flush if the chunk in progress has waited ``flush_period_s`` (for a node's timer).

        Returns:
            Whether a flush happened.

        Raises:
            BagError: an OS error.
        """
        with self._lock:
            if self._closed or self._chunk_t0 is None:
                return False
            if time.monotonic() - self._chunk_t0 < self._flush_period_s:
                return False
            self._flush_locked()
            return True

    def close(self) -> None:
        """Finish the bag: last chunk, ``rosbag2`` metadata record, summary, footer, metadata.

        Idempotent.

        Raises:
            BagError: an OS error (the file is closed anyway).
        """
        with self._lock:
            if self._closed:
                return
            self._closed = True
            try:
                self._mcap.flush()  # type: ignore[no-untyped-call]
                info = self._add_rosbag2_record()
                self._mcap.finish()  # type: ignore[no-untyped-call]
                self._stream.flush()
                if self._fsync:
                    os.fsync(self._stream.fileno())
                self._stream.close()
                _write_metadata_yaml(self._folder, info, fsync=self._fsync)
            except OSError as err:
                raise BagError(f'{self._folder}: closing the bag failed: {err}') from None
            finally:
                if not self._stream.closed:
                    self._stream.close()
            self._pending_bytes = self._pending_messages = 0
            self._chunk_t0 = None

    def __enter__(self) -> Self:
        """Return the writer; the bag is open from construction."""
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        """Close the bag, also on an exception (what was written stays readable)."""
        self.close()

    # -- internals --------------------------------------------------------------------------

    def _check_open(self, topic: object) -> None:
        if self._closed:
            raise BagError(f"{self._folder}: topic '{topic}': bag is closed")

    def _metadata(self) -> dict[str, Any]:
        return _bag_metadata(
            self._file_name, self._topics.values(), self._start_ns, self._end_ns, self._custom_data
        )

    def _add_rosbag2_record(self) -> dict[str, Any]:
        info = self._metadata()
        self._mcap.add_metadata('rosbag2', {'serialized_metadata': _dump_yaml(info)})
        return info

    def _write_metadata(self) -> None:
        _write_metadata_yaml(self._folder, self._metadata(), fsync=self._fsync)
        self._dirty = False

    def _flush_locked(self) -> None:
        try:
            if self._pending_messages:
                self._mcap.flush()  # type: ignore[no-untyped-call]
                if self._fsync:
                    os.fsync(self._stream.fileno())
            self._pending_bytes = self._pending_messages = 0
            self._chunk_t0 = None
            if self._dirty:
                self._write_metadata()
        except OSError as err:
            raise BagError(f'{self._folder}: flush failed: {err}') from None


# ---------------------------------------------------------------------------------------------
# Reading
# ---------------------------------------------------------------------------------------------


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


def _load_metadata(folder: Path) -> dict[str, Any] | None:
    meta_path = folder / 'metadata.yaml'
    if not os.path.lexists(meta_path):
        return None
    try:
        with _open_regular(meta_path) as stream:
            text = stream.read().decode('utf-8')
        loaded = yaml.safe_load(text)
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as err:
        detail = ' '.join(str(err).split())
        raise BagError(f'{meta_path}: cannot read rosbag2 metadata: {detail}') from None
    if not isinstance(loaded, dict) or not isinstance(
        info := loaded.get('rosbag2_bagfile_information'), dict
    ):
        raise BagError(f'{meta_path}: no rosbag2_bagfile_information mapping')
    return info


def _is_int(value: object) -> TypeGuard[int]:
    return isinstance(value, int) and not isinstance(value, bool)


@dataclass(frozen=True)
class _Meta:
    """What ``metadata.yaml`` states, validated (see :func:`_parse_meta`)."""

    types: dict[str, str]  # topic -> type
    counts: dict[str, int]  # topic -> message_count
    message_count: int | None
    start_ns: int | None
    duration_ns: int | None
    file_counts: dict[str, int]  # files[].path -> message_count


def _nanoseconds(info: Mapping[str, Any], key: str, inner: str, where: str) -> int | None:
    if key not in info:
        return None
    value = info[key]
    ns = value.get(inner) if isinstance(value, Mapping) else None
    if not _is_int(ns) or ns < 0:
        raise BagError(f'{where}: {key}: expected {{{inner}: an int >= 0}}, got {value!r}')
    return int(ns)


def _parse_meta(meta_path: Path | str, info: Mapping[str, Any]) -> _Meta:
    """Validate the parts of ``rosbag2_bagfile_information`` the checks compare with.

    Raises:
        BagError: a malformed entry; the message names ``metadata.yaml`` and the key.
    """
    where = str(meta_path)
    version = info.get('version')
    if not (_is_int(version) and 1 <= version <= METADATA_VERSION):
        # a later rosbag2 may add what this reader would not check (or misread)
        raise BagError(
            f'{where}: version {version!r}; expected a rosbag2 metadata version 1-'
            f'{METADATA_VERSION} (Jazzy writes {METADATA_VERSION})'
        )
    items = info.get('topics_with_message_count')
    if items is None:
        items = []
    if not isinstance(items, list):
        raise BagError(f'{where}: topics_with_message_count: expected a list, got {items!r}')
    types: dict[str, str] = {}
    counts: dict[str, int] = {}
    for i, item in enumerate(items):
        meta = item.get('topic_metadata') if isinstance(item, Mapping) else None
        name = meta.get('name') if isinstance(meta, Mapping) else None
        msgtype = meta.get('type') if isinstance(meta, Mapping) else None
        count = item.get('message_count') if isinstance(item, Mapping) else None
        if not (isinstance(name, str) and isinstance(msgtype, str) and _is_int(count)):
            raise BagError(
                f'{where}: topics_with_message_count[{i}]: expected topic_metadata name and type '
                f'(strings) and message_count (an int), got {str(item)[:120]}'
            )
        if count < 0:
            raise BagError(f"{where}: topic '{name}': message_count {count}; expected >= 0")
        if name in types:
            raise BagError(f"{where}: topic '{name}' is listed twice")
        types[name], counts[name] = msgtype, int(count)
    total = info.get('message_count')
    if total is not None and not (_is_int(total) and total >= 0):
        raise BagError(f'{where}: message_count {total!r}; expected an int >= 0')
    file_counts: dict[str, int] = {}
    entries = info.get('files')
    if entries is not None:
        if not isinstance(entries, list):
            raise BagError(f'{where}: files: expected a list, got {entries!r}')
        for i, entry in enumerate(entries):
            path = entry.get('path') if isinstance(entry, Mapping) else None
            count = entry.get('message_count') if isinstance(entry, Mapping) else None
            if not isinstance(path, str) or not (count is None or _is_int(count)):
                raise BagError(
                    f'{where}: files[{i}]: expected path (a string) and message_count (an int), '
                    f'got {str(entry)[:120]}'
                )
            if count is not None:
                file_counts[path] = int(count)
    return _Meta(
        types=types,
        counts=counts,
        message_count=None if total is None else int(total),
        start_ns=_nanoseconds(info, 'starting_time', 'nanoseconds_since_epoch', where),
        duration_ns=_nanoseconds(info, 'duration', 'nanoseconds', where),
        file_counts=file_counts,
    )


def _resolve_bag(
    path: str | os.PathLike[str],
) -> tuple[Path, list[Path], dict[str, Any] | None, list[str]]:
    """A bag folder (or a bare .mcap file): its readable MCAP files, metadata and findings.

    The findings are file-list faults (a file listed twice, missing, not a regular file, or
    outside the bag folder); those files are not in the list returned, and never opened.

    Raises:
        BagError: not a bag; metadata.yaml unreadable or not supported (storage, compression).
    """
    target = Path(path)
    try:
        mode = os.stat(target).st_mode
    except FileNotFoundError:
        raise BagError(f'{target}: no such bag folder') from None
    except OSError as err:
        raise BagError(f'{target}: cannot read: {err.strerror or err}') from None
    if stat.S_ISREG(mode):
        if target.suffix != '.mcap':
            raise BagError(f'{target}: not a bag folder or .mcap file')
        return target.parent, [target], None, []
    if not stat.S_ISDIR(mode):
        raise BagError(f'{target}: is {_file_kind(mode)}; expected a bag folder or a .mcap file')
    info = _load_metadata(target)
    findings: list[str] = []
    files: list[Path] = []
    if info is None:
        candidates = sorted(target.glob('*.mcap'))
        if not candidates:
            raise BagError(f'{target}: not a rosbag2 bag (no metadata.yaml, no .mcap file)')
        for candidate in candidates:
            mode = os.stat(candidate).st_mode if candidate.exists() else 0
            if stat.S_ISREG(mode):
                files.append(candidate)
            else:
                kind = _file_kind(mode) if mode else 'a broken link'
                findings.append(f'{candidate.name}: is {kind}, not a regular file (not opened)')
        return target, files, None, findings
    meta_path = target / 'metadata.yaml'
    storage = info.get('storage_identifier')
    if storage != 'mcap':
        raise BagError(f'{meta_path}: storage_identifier {storage!r} not supported; expected mcap')
    mode_value = info.get('compression_mode')
    if mode_value is not None and not isinstance(mode_value, str):
        raise BagError(
            f"{meta_path}: compression_mode {mode_value!r}; expected '' or 'none' "
            "(MCAP chunk compression is the storage plugin's)"
        )
    if (mode_value or '').lower() not in ('', 'none'):
        raise BagError(
            f"{meta_path}: compression_mode {mode_value!r} not supported; expected '' or 'none'"
        )
    names = info.get('relative_file_paths')
    if not isinstance(names, list) or not names:
        raise BagError(f'{meta_path}: relative_file_paths missing or empty')
    root = target.resolve()
    seen_names: dict[str, str] = {}
    seen_inodes: dict[tuple[int, int], str] = {}
    for i, name in enumerate(names):
        label = f'relative_file_paths[{i}] {name!r}'
        if not isinstance(name, str) or not name:
            raise BagError(f'{meta_path}: {label}: expected a file name')
        rel = Path(name)
        if rel.is_absolute() or '..' in rel.parts:
            findings.append(f'metadata.yaml: {label} points outside the bag folder (not read)')
            continue
        key = os.path.normpath(name)
        if key in seen_names:
            findings.append(f'metadata.yaml: {label} lists {seen_names[key]!r} again (read once)')
            continue
        seen_names[key] = name
        candidate = target / rel
        if not os.path.lexists(candidate):
            findings.append(f'{name}: missing (listed in metadata.yaml)')
            continue
        if not candidate.resolve().is_relative_to(root):
            findings.append(
                f'{name}: a link to {candidate.resolve()}, outside the bag folder (not read)'
            )
            continue
        try:
            st = os.stat(candidate)
        except OSError as err:
            findings.append(f'{name}: cannot read: {err.strerror or err}')
            continue
        if not stat.S_ISREG(st.st_mode):
            findings.append(
                f'{name}: is {_file_kind(st.st_mode)}, not a regular file (not opened)'
            )
            continue
        inode = (st.st_dev, st.st_ino)
        if inode in seen_inodes:
            findings.append(f'{name}: the same file as {seen_inodes[inode]!r} (read once)')
            continue
        seen_inodes[inode] = name
        files.append(candidate)
    return target, files, info, findings


def _bag_files(path: str | os.PathLike[str]) -> tuple[Path, list[Path], dict[str, Any] | None]:
    """Resolve a bag folder (or a bare .mcap file) into its MCAP files and metadata.

    Raises:
        BagError: see :func:`_resolve_bag`; also any file-list finding.
    """
    folder, files, info, findings = _resolve_bag(path)
    if findings:
        raise BagCheckError(folder, findings)
    return folder, files, info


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


_JOINT_STATE = 'sensor_msgs/msg/JointState'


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
    folder, files, info, findings = _resolve_bag(path)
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
            if msgtype == _JOINT_STATE:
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
    )


def open_bag(
    path: str | os.PathLike[str],
    *,
    topics: Iterable[str] | str | None = None,
    salvage: bool = False,
) -> CheckedBag:
    """The checked reader: :func:`check_bag`, and an error if the bag does not check out.

    Args:
        path: the bag folder, or a ``.mcap`` file.
        topics: keep only these topics' messages (every topic is checked).
        salvage: a bag that does not check out is returned anyway, with its usable messages;
            its ``findings`` (and :meth:`CheckedBag.warning`) say what was wrong and what was
            dropped. The caller reports them.

    Returns:
        The :class:`CheckedBag`.

    Raises:
        BagCheckError: (without ``salvage``) the findings, as one line naming the bag folder,
            the file and the topic, with the counts.
        BagError: not a bag, or an unreadable or unsupported ``metadata.yaml``.
    """
    checked = check_bag(path, topics=topics)
    if checked.findings and not salvage:
        raise checked.error()
    return checked


def bag_closed(path: str | os.PathLike[str]) -> bool:
    """Whether a bag's writer has closed it, cheaply (no read): every ``.mcap`` file in the
    folder ends with the closing magic and ``metadata.yaml`` was written after them — the
    writer rewrites ``metadata.yaml`` as it goes, so its presence alone says nothing. For a
    poll while a recorder works; :func:`open_bag` then checks the bag in full."""
    folder = Path(path)
    files = list(folder.glob('*.mcap'))
    try:
        written = (folder / 'metadata.yaml').stat().st_mtime_ns
        for mcap in files:
            if not mcap.is_file() or mcap.stat().st_mtime_ns > written:
                return False
            with mcap.open('rb') as stream:
                stream.seek(-len(_MAGIC), os.SEEK_END)
                if stream.read() != _MAGIC:
                    return False
    except OSError:  # not there yet, or shorter than the magic
        return False
    return bool(files)


def read_bag(
    path: str | os.PathLike[str],
    *,
    topics: Iterable[str] | str | None = None,
    salvage: bool = False,
) -> Iterator[BagMessage]:
    """Yield the messages of a bag in file (write) order, once it checks out.

    The bag is read in full and checked first (:func:`open_bag`): counts, file list, finished
    files, log times, types and contents. An unfinished file (a killed writer or a cut copy)
    is an error unless ``salvage`` is set; :func:`recover` finishes a killed writer's bag.

    Args:
        path: the bag folder (``metadata.yaml`` + ``.mcap``), or a ``.mcap`` file.
        topics: only these topics; ``None`` for all.
        salvage: yield the usable messages of a bag that does not check out, after a
            :class:`mocap_bridge.errors.BagWarning` with the findings and numbers.

    Yields:
        :class:`BagMessage` per message.

    Raises:
        BagError: not a bag, an unsupported bag, or (without ``salvage``) one that does not
            check out; the message names the bag folder, the file and the topic.
    """
    checked = open_bag(path, topics=topics, salvage=salvage)
    if checked.findings:
        warnings.warn(checked.warning(), BagWarning, stacklevel=2)
    yield from checked.messages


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
