"""Which bag each recorded message goes to: one rosbag2 folder per trial (no ROS here).

A ``start`` event opens ``<output_dir>/<trial>_iter<k>/`` and writes the latest message of
every latched topic (the URDFs) first, so each bag stands alone — except a description whose
digest differs from the one the event names: that is another performer's, and the right one,
still in flight, is written when it arrives. Messages go into the open
bag; an ``end`` event is written, and the bag is closed once every JointState stream that
has a publisher in the graph (``streams``, given with the event) holds the trial's frames —
counted by header stamp within the trial, since frames downstream of the source arrive after
the end event, a slow stage's long after it (the stages pace their end-of-trial flushes at
the frame rate: ``puppet_graph.ros_io.StageNode``) — or once ``end_grace_s`` pass without a
message (a stream that lost frames).

The next trial's ``start`` can come before that (a source that plays trials back to back):
the next bag opens, and the ended trial's bag stays open beside it for its late frames — a
JointState frame stamped within an ended trial's stamps goes to that trial's bag, every
other message to the new one — until its streams hold the trial's frames or ``end_grace_s``
pass without a late frame. A trial that did not end (no ``end`` event) is closed at the next
``start``, as it was.

DDS orders messages per topic, not across topics: a trial's first frames can arrive before
its ``start`` event. So messages that arrive outside any trial are held for ``preroll_s``;
a ``start`` within that time takes them into its bag. Held longer, they go into a
``live_<time>`` bag (a live source that sends no events), which is closed after
``idle_timeout_s`` without messages. Nothing received is dropped — except a trial whose bag
name is taken already (a folder of that name in ``output_dir``: an earlier recording, or
another source playing the same trial): that is an error, reported and counted, and the
trial is not recorded (its messages are counted in ``dropped``); it never goes to a renamed
bag that nobody would look for.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal, Protocol

from .errors import GraphError
from .param_spec import check_ranges, ranged
from .topics import JOINT_STATE
from .trial import TrialEvent


class RecordOptionsError(GraphError):
    """A recorder parameter is out of range (the message names it)."""


@dataclass(frozen=True)
class RecordOptions:
    """Parameters of the ``record`` node.

    Attributes:
        output_dir: folder that receives one bag folder per trial.
        topics: topics to record, each ``name`` or ``name:pkg/msg/Type`` (a graph topic's type
            is known; others are found by discovery).
        end_grace_s: a trial's bag whose streams are not all complete closes after its end
            event once no message came for this long [s] (after the next trial's start:
            no frame of its own trial).
        idle_timeout_s: a bag outside trials is closed after this long without messages [s].
        flush_period_s: longest time a received message waits before it is on disk [s]; a
            SIGKILLed recorder loses at most this tail (see :mod:`puppet_graph.bag`).
        preroll_s: how long a message outside any trial waits for a ``start`` event [s].
        tf: write ``/tf`` and ``/tf_static`` into each bag, derived from the recorded
            descriptions and joint states of the robot and the performer
            (:mod:`puppet_graph.tf_frames`).
    """

    output_dir: str = 'bags'
    topics: tuple[str, ...] = ()
    end_grace_s: float = ranged(2.0, 0.0, low_open=True)
    idle_timeout_s: float = ranged(2.0, 0.0, low_open=True)
    flush_period_s: float = ranged(0.25, 0.0, low_open=True)
    preroll_s: float = ranged(1.0, 0.0, low_open=True)
    tf: bool = True

    def __post_init__(self) -> None:
        if not self.output_dir:
            raise RecordOptionsError("parameter 'output_dir' must not be empty")
        check_ranges(self, RecordOptionsError)
        for entry in self.topics:
            name, _, msgtype = entry.partition(':')
            if not name or (msgtype and msgtype.count('/') != 2):
                raise RecordOptionsError(
                    f"parameter 'topics': expected 'name' or 'name:pkg/msg/Type', got {entry!r}"
                )


class Writer(Protocol):
    def add_topic(self, name: str, msgtype: str, *, qos_profiles: Any = None) -> None: ...
    def write(self, topic: str, log_time_ns: int, cdr: bytes) -> None: ...
    def flush_if_due(self) -> bool: ...
    def close(self) -> None: ...


def header_stamp_ns(cdr: bytes) -> int | None:
    """The ``header.stamp`` [ns] of a serialized message that starts with a std_msgs/Header
    (CDR: 4-byte encapsulation, then int32 sec and uint32 nanosec), without deserializing it."""
    if len(cdr) < 12 or cdr[1] not in (0, 1):
        return None
    order: Literal['little', 'big'] = 'little' if cdr[1] == 1 else 'big'
    sec = int.from_bytes(cdr[4:8], order, signed=True)
    return sec * 1_000_000_000 + int.from_bytes(cdr[8:12], order)


class _Refused:
    """The writer of a trial whose bag name is taken: its messages are counted, not written."""

    def __init__(self) -> None:
        self.messages = 0

    def add_topic(self, name: str, msgtype: str, *, qos_profiles: Any = None) -> None:
        pass

    def write(self, topic: str, log_time_ns: int, cdr: bytes) -> None:
        self.messages += 1

    def flush_if_due(self) -> bool:
        return False

    def close(self) -> None:
        pass


@dataclass
class _OpenBag:
    """A bag being written, and what decides when it closes.

    Attributes:
        writer: its writer (a :class:`_Refused` one for a trial whose name is taken).
        live: a bag of messages outside trials (closed when idle).
        window: the trial's stamps [ns], from its start event.
        counts: JointState frames per topic stamped within ``window``.
        awaited: after the end event: the trial's frames and the streams that must hold them.
        close_at_ns: closed at this time [ns] unless more of its messages come.
    """

    writer: Writer
    live: bool = False
    window: tuple[int, int] | None = None
    counts: dict[str, int] = field(default_factory=dict)
    awaited: tuple[int, frozenset[str]] | None = None
    close_at_ns: int | None = None
    topics: set[str] = field(default_factory=set)

    def holds(self, stamp: int | None) -> bool:
        """Whether a frame of this ``stamp`` [ns] belongs to the bag's trial."""
        return (
            stamp is not None
            and self.window is not None
            and (self.window[0] <= stamp <= self.window[1])
        )

    def complete(self) -> bool:
        """The trial ended and every awaited stream holds its frames."""
        if self.awaited is None:
            return False
        frames, streams = self.awaited
        return all(self.counts.get(topic, 0) >= frames for topic in streams)


class TrialRecorder:
    """Routes messages to per-trial bags.

    Args:
        output_dir: where bag folders are created.
        open_writer: makes a writer for a new bag folder.
        latched: topics whose last message is repeated at the start of each bag.
        qos_of: the offered QoS of a topic, for the bag's metadata.
        report: takes the one-line message of an error that costs a recording (a trial
            whose bag name is taken); default: this module's logger (stderr).
        derive: the messages a recorded message adds to the same bag, each ``(topic, type,
            cdr, offered QoS)`` (the TF of :class:`puppet_graph.tf_frames.TfDeriver`).

    Attributes:
        bags: the bags written, in order.
        refused: the bag folders of trials not recorded because the name was taken.
        messages: messages written; ``dropped``: messages of refused trials.
    """

    def __init__(
        self,
        options: RecordOptions,
        open_writer: Callable[[Path], Writer],
        latched: frozenset[str],
        qos_of: Callable[[str], Any],
        report: Callable[[str], object] | None = None,
        derive: Callable[[str, bytes], Sequence[tuple[str, str, bytes, Any]]] | None = None,
    ) -> None:
        self.report = report or logging.getLogger(__name__).error
        self.derive = derive
        self.refused: list[Path] = []
        self.dropped = 0
        self.options = options
        self.grace_ns = round(options.end_grace_s * 1e9)
        self.output = Path(options.output_dir)
        self.open_writer = open_writer
        self.latched = latched
        self.qos_of = qos_of
        self.current: _OpenBag | None = None
        #: ended trials' bags still taking their late frames, beside the current one
        self.ended: list[_OpenBag] = []
        self.bags: list[Path] = []
        self.last_message_ns = 0
        self.latest: dict[str, tuple[str, bytes, str]] = {}
        self.held: list[tuple[str, str, bytes, int]] = []
        self.messages = 0

    def _open(self, name: str, *, trial: bool = True) -> _OpenBag:
        """Open the bag ``name``; a trial's whose name is taken is refused (its messages are
        dropped until it closes); a live bag's gets a ``_<n>`` suffix."""
        self._close_current()
        self.output.mkdir(parents=True, exist_ok=True)
        path = self.output / name
        n = 1
        while path.exists() and not trial:
            path = self.output / f'{name}_{n}'
            n += 1
        if path.exists():
            writer: Writer = _Refused()
            self.refused.append(path)
            self.report(
                f'{path}: a bag of this name exists already: trial {name} not recorded '
                f'({len(self.refused)} trials refused so far)'
            )
        else:
            writer = self.open_writer(path)
            self.bags.append(path)
        self.current = _OpenBag(writer, live=not trial)
        return self.current

    def _close_current(self) -> None:
        if self.current is not None:
            self.current.writer.close()
        self.current = None

    def _write(
        self, bag: _OpenBag, topic: str, msgtype: str, cdr: bytes, now_ns: int, qos: Any = None
    ) -> None:
        if topic not in bag.topics:
            offered = qos if qos is not None else self.qos_of(topic)
            bag.writer.add_topic(topic, msgtype, qos_profiles=offered)
            bag.topics.add(topic)
        bag.writer.write(topic, now_ns, cdr)
        if qos is None and self.derive is not None:  # (derived messages derive nothing)
            for derived in self.derive(topic, cdr):
                self._write(bag, *derived[:3], now_ns, derived[3])
        if bag.window is not None and msgtype == JOINT_STATE and bag.holds(header_stamp_ns(cdr)):
            bag.counts[topic] = bag.counts.get(topic, 0) + 1
        if isinstance(bag.writer, _Refused):
            self.dropped += 1
        else:
            self.messages += 1

    def on_event(
        self,
        event: TrialEvent,
        topic: str,
        msgtype: str,
        cdr: bytes,
        now_ns: int,
        streams: frozenset[str] = frozenset(),
    ) -> None:
        """A trial event arrived (its raw bytes are recorded too); ``streams``: the recorded
        JointState topics that have a publisher now (an end event's bag waits for them)."""
        if event.kind == 'start':
            previous = self.current
            if previous is not None and previous.awaited is not None:
                self.ended.append(previous)  # it ended: its late frames still go to it
                self.current = None
            bag = self._open(event.bag_name)
            period = 1e9 / event.rate_hz
            bag.window = (event.stamp_ns, event.stamp_ns + round((event.frames - 0.5) * period))
            for latched_topic, (latched_type, data, digest) in self.latest.items():
                if not (digest and event.description and digest != event.description):
                    self._write(bag, latched_topic, latched_type, data, now_ns)
            self._write(bag, topic, msgtype, cdr, now_ns)
            self._release_held()
        else:
            bag = self.current or self._open_live()
            self._write(bag, topic, msgtype, cdr, now_ns)
        if event.kind == 'end':
            bag.close_at_ns = now_ns + self.grace_ns
            bag.awaited = (event.frames, streams) if streams else None
        self.last_message_ns = now_ns
        self._close_if_complete()

    def _close_if_complete(self) -> None:
        if self.current is not None and self.current.complete():
            self._close_current()

    def _open_live(self) -> _OpenBag:
        bag = self._open('live_' + time.strftime('%Y%m%d-%H%M%S'), trial=False)
        first = self.held[0][3] if self.held else self.last_message_ns
        for latched_topic, (latched_type, data, _) in self.latest.items():
            self._write(bag, latched_topic, latched_type, data, first)
        self._release_held()
        return bag

    def _release_held(self) -> None:
        assert self.current is not None
        held, self.held = self.held, []
        for topic, msgtype, cdr, received_ns in held:
            self._write(self.current, topic, msgtype, cdr, received_ns)

    def _late_frame(self, topic: str, msgtype: str, cdr: bytes, now_ns: int) -> bool:
        """Write a frame of an ended trial whose bag still waits for it; whether it was one."""
        if msgtype != JOINT_STATE or not self.ended:
            return False
        stamp = header_stamp_ns(cdr)
        for bag in self.ended:
            if bag.holds(stamp):
                self._write(bag, topic, msgtype, cdr, now_ns)
                bag.close_at_ns = now_ns + self.grace_ns
                if bag.complete():
                    bag.writer.close()
                    self.ended.remove(bag)
                return True
        return False

    def on_message(
        self, topic: str, msgtype: str, cdr: bytes, now_ns: int, digest: str = ''
    ) -> None:
        """Any other recorded message arrived (``digest``: of a description's text)."""
        if topic in self.latched:
            self.latest[topic] = (msgtype, cdr, digest)
            if self.current is None:
                return  # written at the start of the next bag
        elif self._late_frame(topic, msgtype, cdr, now_ns):
            return
        elif self.current is None:
            self.held.append((topic, msgtype, cdr, now_ns))
            self.last_message_ns = now_ns
            return
        bag = self.current
        self._write(bag, topic, msgtype, cdr, now_ns)
        self.last_message_ns = now_ns
        if bag.close_at_ns is not None:  # the trial's frames are still coming
            bag.close_at_ns = max(bag.close_at_ns, now_ns + self.grace_ns)
            self._close_if_complete()

    def tick(self, now_ns: int) -> None:
        """Called periodically: closes bags whose grace or idle time is over, flushes."""
        for ended in list(self.ended):
            if ended.close_at_ns is not None and now_ns >= ended.close_at_ns:
                ended.writer.close()
                self.ended.remove(ended)
            else:
                ended.writer.flush_if_due()
        bag = self.current
        if bag is None:
            if self.held and now_ns - self.held[0][3] > self.options.preroll_s * 1e9:
                self._open_live()
            return
        if bag.close_at_ns is not None and now_ns >= bag.close_at_ns:
            self._close_current()
        elif bag.live and now_ns - self.last_message_ns > self.options.idle_timeout_s * 1e9:
            self._close_current()
        else:
            bag.writer.flush_if_due()

    def close(self) -> None:
        """Finalize the open bags (on SIGINT/SIGTERM); held messages go to a live bag."""
        for bag in self.ended:
            bag.writer.close()
        self.ended = []
        if self.held and self.current is None:
            self._open_live()
        self._close_current()
