"""sqlite3 bags (the default storage of Humble and Iron), read and checked.

rosbag2 bags of ``storage_identifier: sqlite3`` (metadata versions 4 to 9): each ``.db3`` file
is queried with Python's ``sqlite3`` (read-only), its ``topics`` and ``messages`` tables, which
every rosbag2 version has. Not ``rosbags.rosbag2.Reader``: it matches a file's topics to
``metadata.yaml``'s by their order, and on rosbag2's own ``talker`` test bag (whose file lists
the topics in another order) it yields none of the 20 messages. The project does not write
sqlite3 bags. What is checked is what the storage allows: every topic's serialization format
is ``cdr`` (the only one rosbag2 plays; another is refused naming the topic), every type known
to the rosbags Jazzy typestore, every message deserializable, counts per topic equal to
``metadata.yaml``'s, log times inside its recorded range. The checks of the MCAP files
themselves (footers, summary statistics, the file's own record) have no sqlite3 counterpart.

Part of :mod:`puppet_graph.bag`, called by :func:`~puppet_graph.bag.check.check_bag`.
"""

from __future__ import annotations

import sqlite3
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from .check import BagMessage, CheckedBag, _n, _ns_text, _TopicTally, _type_problem
from .definitions import _typestore
from .metadata import _parse_meta

_QUERY = (
    'SELECT topics.name, topics.type, messages.timestamp, messages.data '
    'FROM messages JOIN topics ON messages.topic_id = topics.id ORDER BY messages.timestamp'
)


def _rows(path: Path) -> Iterator[tuple[str, str, int, bytes]]:
    """``(topic, type, log time [ns], data)`` of one ``.db3`` file, in log-time order."""
    db = sqlite3.connect(f'{path.resolve().as_uri()}?mode=ro&immutable=1', uri=True)
    try:
        yield from db.execute(_QUERY)
    finally:
        db.close()


def check_sqlite_bag(
    folder: Path,
    info: dict[str, Any],
    wanted: frozenset[str] | None,
    qos: dict[str, list[dict[str, Any]]],
    findings: list[str],
) -> CheckedBag:
    """Check a sqlite3 bag folder (see the module docstring); never raise on what it finds.

    Args:
        folder: the bag folder.
        info: its ``rosbag2_bagfile_information``.
        wanted: keep only these topics' messages (None: all).
        qos: topic → offered QoS profiles (already read from ``info``).
        findings: what was found already (appended to).

    Raises:
        BagError: a malformed ``metadata.yaml`` (names the key).
    """
    meta = _parse_meta(folder / 'metadata.yaml', info)
    formats = {
        item['topic_metadata']['name']: item['topic_metadata'].get('serialization_format', 'cdr')
        for item in info.get('topics_with_message_count') or []
    }
    for topic, fmt in formats.items():
        if fmt != 'cdr':
            findings.append(
                f"topic {topic}: serialization format {fmt!r}; expected 'cdr' (the only one "
                'rosbag2 plays)'
            )
    files = [folder / name for name in info.get('relative_file_paths') or []]
    counts: dict[str, int] = {}
    messages: list[BagMessage] = []
    decoded: list[Any] = []
    dropped = 0
    if not any(fmt != 'cdr' for fmt in formats.values()):
        store = _typestore()
        problems: dict[str, str | None] = {}
        bad: dict[str, _TopicTally] = {}
        low = meta.start_ns
        high = None if low is None or meta.duration_ns is None else low + meta.duration_ns
        for path in files:
            try:
                rows = list(_rows(path))
            except sqlite3.Error as err:
                findings.append(f'{path.name}: not a readable rosbag2 sqlite3 file ({err})')
                continue
            for topic, msgtype, t, raw in rows:
                index = counts[topic] = counts.get(topic, 0) + 1
                if msgtype not in problems:
                    problems[msgtype] = _type_problem(msgtype)
                problem = problems[msgtype]
                if problem is None and low is not None and high is not None:
                    if not low <= t <= high:
                        problem = f'logged at {_ns_text(t)}, outside the recorded time range'
                if problem is None:
                    try:
                        value = store.deserialize_cdr(bytes(raw), msgtype)
                    except Exception as err:  # rosbags' SerdeError, and a bad buffer's
                        problem = (
                            f'not deserializable as {msgtype}: {" ".join(str(err).split())[:120]}'
                        )
                if problem is not None:
                    bad.setdefault(topic, _TopicTally()).add(f'message {index - 1}: {problem}')
                    dropped += 1
                    continue
                if wanted is None or topic in wanted:
                    messages.append(BagMessage(topic, msgtype, t, t, bytes(raw)))
                    decoded.append(value)
        for topic, tally in bad.items():
            findings.append(
                f'topic {topic}: {_n(tally.count, "message")} unusable; first: {tally.first}'
            )
        for topic in [*meta.counts, *(t for t in counts if t not in meta.counts)]:
            read, said = counts.get(topic, 0), meta.counts.get(topic, 0)
            if read != said:
                findings.append(
                    f'topic {topic}: {_n(read, "message")} read, metadata.yaml says {said}'
                )
    times = [m.log_time_ns for m in messages]
    start = meta.start_ns if meta.start_ns is not None else (min(times) if times else None)
    end = (
        start + meta.duration_ns
        if start is not None and meta.duration_ns is not None
        else (max(times) if times else None)
    )
    return CheckedBag(
        path=folder,
        files=tuple(files),
        finished=True,
        metadata=info,
        counts=counts,
        metadata_counts=dict(meta.counts),
        types=dict(meta.types),
        start_ns=start,
        end_ns=end,
        messages=tuple(messages),
        decoded=tuple(decoded),
        findings=tuple(findings),
        dropped=dropped,
        qos=qos,
    )
