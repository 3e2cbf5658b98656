"""The crash-safe bag writer, :class:`BagWriter`.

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

Part of :mod:`puppet_graph.bag`: the definitions it embeds come from
:mod:`~puppet_graph.bag.definitions`, ``metadata.yaml`` and QoS from
:mod:`~puppet_graph.bag.metadata`, the MCAP writer settings from
:mod:`~puppet_graph.bag.mcap_file`; what a killed writer leaves is read by
:mod:`~puppet_graph.bag.reader` and finished by :mod:`~puppet_graph.bag.recovery`.
"""

from __future__ import annotations

import os
import struct
import threading
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from types import TracebackType
from typing import IO, Any, Literal, Self

from puppet_graph.errors import BagError

from .definitions import _canonical_type, message_definition, type_description_hash
from .mcap_file import _COMPRESSIONS, _MESSAGE_OVERHEAD, _open_mcap_writer
from .metadata import (
    _bag_metadata,
    _channel_metadata,
    _dump_yaml,
    _normalize_qos,
    _TopicState,
    _write_metadata_yaml,
)

Compression = Literal['zstd', 'lz4', 'none']


#: Default chunk size [bytes]: the MCAP C++ writer's default, which rosbag2 uses.
DEFAULT_CHUNK_SIZE = 768 * 1024
#: Default longest time a message waits in the chunk in progress [s].
DEFAULT_FLUSH_PERIOD_S = 0.25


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
