"""A bag path resolved into its MCAP files and ``metadata.yaml``, the file list checked.

:func:`_resolve_bag` takes a bag folder (or a bare ``.mcap`` file) and returns the readable
MCAP files, the metadata and the file-list findings (a file listed twice, missing, not a
regular file, or outside the bag folder: never opened); :func:`_bag_files` raises them instead.

Part of :mod:`puppet_graph.bag`: ``metadata.yaml`` is parsed in
:mod:`~puppet_graph.bag.metadata`; the files are read by :mod:`~puppet_graph.bag.check` and
:mod:`~puppet_graph.bag.recovery`.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path
from typing import Any

from puppet_graph.errors import BagCheckError, BagError

from .mcap_file import _file_kind
from .metadata import _load_metadata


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
        raise BagError(
            f'{meta_path}: storage_identifier {storage!r} not supported; expected mcap or sqlite3'
        )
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
