"""Message definitions and type hashes, as ``ros2 bag record`` stores them in a bag.

:func:`message_definition` builds the ``ros2msg`` schema text of a type from the installed
``.msg`` files (rosbag2's layout: the root file, then each dependency once behind an
80-``=`` line and ``MSG: pkg/Type``, depth first in sorted order), falling back to the rosbags
Jazzy typestore; :func:`type_description_hash` gives its ``RIHS01_...`` hash.

Part of :mod:`puppet_graph.bag`: QoS profiles and ``metadata.yaml`` are in
:mod:`~puppet_graph.bag.metadata`, MCAP records in :mod:`~puppet_graph.bag.mcap_file`, the
writer in :mod:`~puppet_graph.bag.writer`, the checked reader in :mod:`~puppet_graph.bag.check`
and :mod:`~puppet_graph.bag.reader`, ``bag_info`` and ``recover`` in
:mod:`~puppet_graph.bag.recovery`.
"""

from __future__ import annotations

import json
import os
import re
import sys
from functools import lru_cache
from pathlib import Path
from typing import Any

from puppet_graph.errors import BagError

_MSG_SEPARATOR = '=' * 80 + '\n'
_MAX_DEFINITION_DEPTH = 50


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


class _DefinitionNotFound(BagError):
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
