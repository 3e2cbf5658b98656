"""The checked reader: :func:`open_bag`, :func:`read_bag`, and :func:`bag_closed` for a poll.

Every read goes through :func:`~puppet_graph.bag.check.check_bag` first; a bag that does not
check out is an error unless ``salvage`` is set.

Part of :mod:`puppet_graph.bag`: the checks are in :mod:`~puppet_graph.bag.check`; a killed
writer's bag is described and finished by :mod:`~puppet_graph.bag.recovery`.
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Iterable, Iterator
from pathlib import Path

from puppet_graph.errors import BagWarning

from .check import BagMessage, CheckedBag, check_bag
from .mcap_file import _MAGIC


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
            :class:`puppet_graph.errors.BagWarning` with the findings and numbers.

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
