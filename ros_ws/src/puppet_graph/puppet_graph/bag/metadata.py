"""QoS profiles and rosbag2's ``metadata.yaml``: written as rosbag2 writes it, read and checked.

Writing: :func:`qos_profile` and the QoS validation; the ``rosbag2_bagfile_information``
mapping (version 9, ``ros_distro: jazzy``), dumped as rosbag2's yaml-cpp does and replaced
atomically (temporary file, then :func:`os.replace`); the MCAP channel metadata
(``offered_qos_profiles``, ``topic_type_hash``). Reading: :func:`_load_metadata` and
:func:`_parse_meta`, which validates the parts the checked reader compares with.

Part of :mod:`puppet_graph.bag`: message definitions are in
:mod:`~puppet_graph.bag.definitions`, MCAP records in :mod:`~puppet_graph.bag.mcap_file`, the
writer in :mod:`~puppet_graph.bag.writer`, the bag folder's file list in
:mod:`~puppet_graph.bag.folder`, the checks in :mod:`~puppet_graph.bag.check`.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any, TypeGuard

import yaml

from puppet_graph.errors import BagError

from .mcap_file import _open_regular

#: The ``ros_distro`` written into ``metadata.yaml``.
ROS_DISTRO = 'jazzy'
#: rosbag2 metadata version written (Jazzy).
METADATA_VERSION = 9


#: ``starting_time`` rosbag2 and rosbags write for a bag without messages.
_NO_START = 2**63 - 1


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


def _offered_qos(
    info: Mapping[str, Any], where: str
) -> tuple[dict[str, list[dict[str, Any]]], list[str]]:
    """Topic → the offered QoS profiles ``metadata.yaml`` lists for it (rosbag2's string form
    of versions 4-8 or the list of version 9, normalized), and a finding per topic whose
    profiles do not parse (that topic is left out)."""
    out: dict[str, list[dict[str, Any]]] = {}
    findings: list[str] = []
    for item in info.get('topics_with_message_count') or []:
        meta = item.get('topic_metadata') if isinstance(item, Mapping) else None
        if not isinstance(meta, Mapping) or not isinstance(meta.get('name'), str):
            continue  # _parse_meta names it
        name = meta['name']
        try:
            out[name] = _normalize_qos(meta.get('offered_qos_profiles'), name, where)
        except BagError as err:
            findings.append(f'metadata.yaml: topic {name}: offered_qos_profiles: {err}')
    return out, findings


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
