"""Publishing without loss and the buffering stage node that every filter of the graph is."""

from __future__ import annotations

import array
import math
import threading
import time
from collections import Counter, deque
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from rclpy._rclpy_pybind11 import RCLError
from rclpy.duration import Duration
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from puppet_graph import topics
from puppet_graph.errors import GraphError
from puppet_graph.joint_stream import (
    Dropped,
    JointFrameChecker,
    out_of_range,
)
from puppet_graph.trial import TrialEvent

from .process import stamp_ns
from .qos import EVENT_QOS, STREAM_QOS

#: How long a node keeps offering a frame its readers have no room for, before it counts the
#: frame as dropped [s]. A reliable keep-all writer refuses a sample while its queue is full
#: (a reader that far behind); each refused attempt has already waited the writer's blocking
#: time (100 ms). While a stage waits it takes no input, so the queue of its own upstream
#: writer fills in turn: the pressure reaches the source, which slows down (``replay`` sends
#: a refused frame again), and no frame is lost. A reader full for this long is stuck; a
#: killed one is unmatched after the DDS lease (10 s, config/fastdds_profiles.xml).
PUBLISH_PATIENCE_S = 5.0


def publish_or_count(
    node: Node,
    publisher: Any,
    msg: Any,
    drops: Counter[str],
    patience_s: float = PUBLISH_PATIENCE_S,
) -> bool:
    """Publish, waiting up to ``patience_s`` while the middleware refuses the frame (its
    readers are behind: backpressure). Still refused after that, it is counted and logged as
    the drop ``publish_failed``, never raised: a node does not crash because its readers are
    slow. Returns whether the frame went out."""
    deadline = time.monotonic() + patience_s
    while True:
        try:
            publisher.publish(msg)
            return True
        except RCLError as exc:
            if time.monotonic() >= deadline:
                count_drop(node, drops, 'publish_failed', f'{publisher.topic_name}: {exc}')
                return False


#: How long a source waits, before it exits, for its readers to acknowledge every frame [s].
DELIVER_TIMEOUT_S = 120.0


class SourcePublisher:
    """A source's frames: never lost to a full graph, never lost at exit.

    A reliable keep-all writer refuses a frame while its readers are too far behind; the frame
    is then sent again (every 10 ms) until it is taken — the source slows down, it does not
    lose frames. Frames not yet acknowledged when a source exits are gone with its writer, so
    :meth:`deliver_all` waits for them first.
    """

    def __init__(self, node: Node, stop: threading.Event) -> None:
        self.node = node
        self.stop = stop
        self.pushed_back = 0  # publishes refused while the graph's queues were full

    def publish(self, publisher: Any, msg: Any) -> bool:
        """Publish ``msg``, again until it is taken; False if stopped meanwhile."""
        while True:
            try:
                publisher.publish(msg)
                return True
            except RCLError:
                self.pushed_back += 1
                if self.pushed_back == 1 or self.pushed_back % 100 == 0:
                    self.node.get_logger().warning(
                        f'{publisher.topic_name}: the graph cannot keep up, frame sent again '
                        f'({self.pushed_back} so far)'
                    )
                if self.stop.wait(0.01):
                    return False

    def deliver_all(self, publishers: Sequence[Any], timeout_s: float = DELIVER_TIMEOUT_S) -> bool:
        """Wait until every reader has acknowledged every frame (a backlog drains first);
        False, after a warning naming the topic, if that takes longer than ``timeout_s``."""
        deadline = time.monotonic() + timeout_s
        for publisher in publishers:
            left = max(0.0, deadline - time.monotonic())
            if not publisher.wait_for_all_acked(timeout=Duration(seconds=left)):
                self.node.get_logger().warning(
                    f'{publisher.topic_name}: frames not acknowledged after {timeout_s:g} s '
                    '(readers still behind); they are lost if this source exits now'
                )
                return False
        return True


def checked_frame(
    checker: JointFrameChecker,
    stamp: int,
    names: Sequence[str],
    values: Sequence[float],
    bound: float,
    what: str = 'position',
    unit: str = 'rad',
) -> np.ndarray | Dropped:
    """``checker.check`` (joints, NaN, stamps), then the sanity range ``bound``: a frame
    beyond it is dropped as ``out_of_range`` and does not count as the last one used."""
    previous = checker.last_stamp_ns
    q = checker.check(stamp, names, values)
    if isinstance(q, Dropped):
        return q
    bad = out_of_range(q, checker.names, bound, what, unit)
    if bad is None:
        return q
    checker.last_stamp_ns = previous
    checker.accepted -= 1
    checker.drops[bad.reason] += 1
    return bad


#: A flush's frames go out at the input's frame interval (see :class:`StageNode`): the mean of
#: this many of the last input intervals, at most the trial's frame period.
PACING_INTERVALS = 32
#: A pacing interval shorter than this [s] (faster than 1 kHz: a stream replayed faster than
#: real time) sends the frames at once.
MIN_PACING_S = 0.001
#: Frames other than a flush's (a backlog after a stall, frames held for their performer's
#: URDF) go out no faster than this many times the input's frame rate, after a burst of at
#: most CATCH_UP_BURST frames (a token bucket: a stall of a few frames costs no latency, a
#: backlog of dozens does not flood a depth-10 reader).
CATCH_UP_RATE = 3.0
CATCH_UP_BURST = 4.0


def count_drop(node: Node, drops: Counter[str], reason: str, detail: str) -> None:
    """Count a frame (or event) a node does not use, and log the first of each reason and
    then every 100th — a bad stream is reported, never raised, and does not flood the log."""
    drops[reason] += 1
    count = drops[reason]
    if count == 1 or count % 100 == 0:
        node.get_logger().warning(f'dropped ({reason}, {count} so far): {detail}')


class GrowingCountWarning:
    """Logs a count that grows (frames a node skipped) as a warning, at most once per
    ``period_s`` — a bad stream is reported without flooding the log."""

    def __init__(self, node: Node, period_s: float = 1.0) -> None:
        self.node = node
        self.period_s = period_s
        self._last = (-math.inf, 0)  # when, and the count then

    def update(self, count: int, text: Callable[[], str]) -> None:
        """Log ``text()`` if ``count`` grew since the last warning and the period is over."""
        now = time.monotonic()
        if count > self._last[1] and now - self._last[0] > self.period_s:
            self._last = (now, count)
            self.node.get_logger().warning(text())


class StageNode(Node):
    """A stage of the graph: JointState frames in, JointState frames out, stamps preserved.

    Subclasses implement :meth:`on_frame` and :meth:`flush` (emit what a lookahead buffer
    holds), optionally :meth:`on_trial_start` and :meth:`catch_up` (finish work deferred from
    the last frame), and call :meth:`publish_frame`; after each frame they use they call
    :meth:`frame_used`. Frames that cannot be used are reported with
    :meth:`drop`: counted by reason and logged (the first of each reason, then every 100th),
    never raised.

    When a buffer is flushed: at a trial's start (what is left of the last trial); at its end
    event once the frames the event announces have arrived (an end event can overtake the
    trial's last frames: DDS orders per topic, not across topics); and ``idle_timeout_s``
    after the last input frame (a live source that stopped, or frames dropped upstream),
    logged. Down the chain each stage's idle timeout is longer than the one before it: when a
    source stops, a stage's idle flush then reaches the next stage before that one's own
    timeout, which would otherwise flush its buffer before the last frames came (equal
    timeouts made the output after a stop depend on which timer fired first).

    The output is paced, so that a reader with ROS's default QoS (keep last 10, reliable)
    loses no frame of it, as it loses none of the source's stream: a flush's frames go into
    an outbox that a timer sends at the input's frame interval (the mean of the last
    :data:`PACING_INTERVALS` input intervals, at most the trial's frame period; at once above
    1 kHz, :data:`MIN_PACING_S`) — a flush of 90 frames was a burst that such a reader lost
    most of. Other frames (a backlog the stage works off after a stall, frames that waited
    for their performer's URDF) go out at once up to a burst of :data:`CATCH_UP_BURST`, then
    at :data:`CATCH_UP_RATE` times the input's rate (a token bucket): a stall of a few frames
    adds no latency (spacing every frame so cost the live graph 20-30 ms of p99), a backlog
    of dozens is spread out. The outbox keeps the order; it is sent at once when the next
    trial starts, and when the node closes.

    A trial's start that comes before the last trial's frames (its end event came, not yet
    all the frames it announced: a stage upstream still sends its flush) waits for them, with
    :attr:`defers_start`: it is taken once they are in, or when a frame of the new trial or
    another event arrives, or after ``idle_timeout_s`` without input — the last trial's late
    frames go through the stage as that trial's, not as the new one's first frames. Only
    frames stamped from the current trial's start on count as its frames.
    """

    #: a start event waits for the last trial's frames (see above); a stage without a
    #: lookahead buffer may take it at once
    defers_start = True

    def __init__(self, name: str, input_topic: str, output_topic: str) -> None:
        super().__init__(name)
        self.drops: Counter[str] = Counter()
        self.idle_timeout_s = 0.5
        self.frames_in = 0
        self.frames_out = 0
        self._last_input = 0.0
        self._idle_reported = True
        self.trial_frames = 0
        self._recent: deque[int] = deque(maxlen=1000)  # stamps of the last frames used
        self._end_after: int | None = None
        self._trial_start_ns: int | None = None  # the current trial's first stamp
        self._pending_start: TrialEvent | None = None  # a start waiting for the last trial
        self._pending_since = 0.0
        # pacing (see the class docstring): input arrival times, the trial's frame period
        self._arrivals: deque[float] = deque(maxlen=PACING_INTERVALS + 1)
        self._period_s = math.inf
        # (a flush's frame, the frame's fields for _send)
        self._outbox: deque[tuple[bool, tuple[int, tuple[str, ...], Any, Any, Any]]] = deque()
        self._flushing = False  # publish_frame puts a flush's frames into the outbox
        self._last_sent = 0.0
        self._tokens, self._tokens_at = CATCH_UP_BURST, 0.0  # the catch-up token bucket
        self._pace_timer = self.create_timer(1.0, self._pace)
        self._pace_timer.cancel()
        self.output = self.create_publisher(JointState, output_topic, STREAM_QOS)
        self._out = JointState()
        self._out_names: tuple[str, ...] = ()
        self.create_subscription(JointState, input_topic, self._frame_received, STREAM_QOS)
        self.create_subscription(String, topics.TRIAL_EVENTS, self._event_received, EVENT_QOS)
        # checks for idle input when the idle timeout would run out (re-armed each check),
        # so a steady stream wakes it twice a second, not at a polling rate
        self._idle_timer = self.create_timer(self.idle_timeout_s, self._check_idle)

    def _frame_received(self, msg: Any) -> None:
        self.frames_in += 1
        self._last_input = time.monotonic()
        self._arrivals.append(self._last_input)
        self._idle_reported = False
        stamp = stamp_ns(msg.header.stamp)
        pending = self._pending_start
        if pending is not None and stamp >= pending.stamp_ns:
            self._start_trial(pending, 0)  # the new trial's first frame: the last one is over
        self.on_frame(stamp, msg)

    def _event_received(self, msg: Any) -> None:
        self.catch_up()  # every frame that arrived before the event is in the buffer
        try:
            event = TrialEvent.from_json(msg.data)
        except GraphError as exc:
            self.drop('bad_trial_event', str(exc))
            return
        if self._pending_start is not None:
            self._start_trial(self._pending_start, 0)
        if event.kind == 'start':
            self._drain()
            # frames stamped within the new trial may have overtaken its start event: they
            # belong to it and stay in the buffer
            last = event.stamp_ns + round((event.frames + 1) / event.rate_hz * 1e9)
            early = sum(1 for stamp in self._recent if event.stamp_ns <= stamp <= last)
            if not early and self._end_after is not None and self.defers_start:
                # the last trial's end came before all its frames: they are still coming
                self.get_logger().debug(
                    f"trial {event.trial} starts: waiting for the last trial's "
                    f'{self._end_after - self.trial_frames} frames'
                )
                self._pending_start = event
                self._pending_since = time.monotonic()
                self._rearm_idle(self.idle_timeout_s)
                return
            self._start_trial(event, early)
        elif self.trial_frames >= event.frames:
            self.get_logger().debug(f'trial {event.trial} ends ({self.trial_frames} frames)')
            self._flush()
        else:
            self.get_logger().debug(
                f'trial {event.trial} ends: {self.trial_frames} of {event.frames} frames here'
            )
            self._end_after = event.frames

    def _start_trial(self, event: TrialEvent, early: int) -> None:
        """Take a trial's start: flush what is left of the last trial (unless ``early``
        frames of the new one are in the buffer already), then :meth:`on_trial_start`."""
        self._pending_start = None
        if not early:
            self._flush()
            self._drain()
        self._end_after = None
        self.trial_frames = early
        self._trial_start_ns = event.stamp_ns
        self._period_s = 1.0 / event.rate_hz
        self.get_logger().debug(f'trial {event.trial} starts ({early} frames early)')
        self.on_trial_start(event, early)

    def frame_used(self, stamp: int) -> None:
        """Count a frame of the current trial; flush once its end event's count is reached."""
        self._recent.append(stamp)
        if self._trial_start_ns is None or stamp >= self._trial_start_ns:
            self.trial_frames += 1
        if self._end_after is not None and self.trial_frames >= self._end_after:
            self._flush()
            if self._pending_start is not None:
                self._start_trial(self._pending_start, 0)

    def _flush(self) -> None:
        """Flush the buffer into the outbox; it goes out paced (see the class docstring)."""
        self._end_after = None
        self.catch_up()
        self._flushing = True
        try:
            self.flush()
        finally:
            self._flushing = False
        self._pace()

    def pacing_interval_s(self) -> float:
        """The interval [s] the outbox is sent at: the mean of the last input intervals, at
        most the trial's frame period; 0 (at once) below :data:`MIN_PACING_S`."""
        arrivals = self._arrivals
        mean = (
            (arrivals[-1] - arrivals[0]) / (len(arrivals) - 1) if len(arrivals) > 1 else math.inf
        )
        interval = min(mean, self._period_s)
        return interval if MIN_PACING_S <= interval < math.inf else 0.0

    def _pace(self) -> None:
        """Send the outbox's frames that are due: a flush's one interval after the last frame
        sent, any other's when the catch-up bucket has a token."""
        self._pace_timer.cancel()
        interval = self.pacing_interval_s()
        while self._outbox:
            flushed, frame = self._outbox[0]
            now = time.monotonic()
            wait = self._last_sent + interval - now if flushed else self._token_wait(now)
            if wait > 0:
                self._pace_timer.timer_period_ns = max(100_000, round(wait * 1e9))
                self._pace_timer.reset()
                return
            self._outbox.popleft()
            if not flushed:
                self._tokens -= 1.0
            self._send(*frame)

    def _token_wait(self, now: float) -> float:
        """Refill the catch-up bucket; how long until it holds a token [s] (0: it does)."""
        gap = self.pacing_interval_s() / CATCH_UP_RATE
        if gap < MIN_PACING_S:
            self._tokens = CATCH_UP_BURST
            return 0.0
        self._tokens = min(CATCH_UP_BURST, self._tokens + (now - self._tokens_at) / gap)
        self._tokens_at = now
        return 0.0 if self._tokens >= 1.0 else (1.0 - self._tokens) * gap

    def _drain(self) -> None:
        """Send the whole outbox now, in order."""
        self._pace_timer.cancel()
        while self._outbox:
            self._send(*self._outbox.popleft()[1])

    def _check_idle(self) -> None:
        idle = time.monotonic() - self._last_input
        wait = self.idle_timeout_s
        if self._pending_start is not None:
            waited = time.monotonic() - max(self._last_input, self._pending_since)
            if waited >= self.idle_timeout_s:
                self._idle_reported = True
                self._start_trial(self._pending_start, 0)  # the last trial's frames are lost
            else:
                wait = self.idle_timeout_s - waited
        elif not self._idle_reported:
            if idle >= self.idle_timeout_s:
                self._idle_reported = True
                before = self.frames_out + len(self._outbox)
                self._flush()
                flushed = self.frames_out + len(self._outbox) - before
                if flushed:
                    self.get_logger().info(f'no input for {idle:.2f} s: flushed {flushed} frames')
            else:
                wait = self.idle_timeout_s - idle  # when it runs out if no frame comes
        self._rearm_idle(wait)

    def _rearm_idle(self, wait: float) -> None:
        self._idle_timer.timer_period_ns = max(1_000_000, round(wait * 1e9))
        self._idle_timer.reset()

    def drop(self, reason: str, detail: str) -> None:
        """Count and log a frame (or event) that is not used."""
        count_drop(self, self.drops, reason, detail)

    def publish_frame(
        self,
        stamp: int,
        names: Sequence[str],
        position: Sequence[float],
        velocity: Sequence[float] | None = None,
        effort: Sequence[float] | None = None,
    ) -> None:
        """Publish one frame with the stamp of the input frame it came from [ns] — during a
        flush, or while the outbox holds frames, into the outbox (sent paced, in order).

        One message is reused (``publish`` serialises it before it returns) and its names
        are set only when they change: building a JointState, whose generated setters check
        every element in Python, took more time than a relay spends on a frame.
        """
        frame = (
            int(stamp),
            tuple(names),
            _doubles(position),
            None if velocity is None else _doubles(velocity),
            None if effort is None else _doubles(effort),
        )
        if self._flushing:
            self._outbox.append((True, frame))
            return
        if self._outbox or self._token_wait(time.monotonic()) > 0:
            self._outbox.append((False, frame))
            self._pace()
            return
        self._tokens -= 1.0
        self._send(*frame)

    def _send(
        self,
        stamp: int,
        names: tuple[str, ...],
        position: array.array[float],
        velocity: array.array[float] | None,
        effort: array.array[float] | None,
    ) -> None:
        msg = self._out
        if names != self._out_names:
            self._out_names = names
            msg.name = list(names)
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp, 1_000_000_000)
        msg.position = position
        if velocity is not None or msg.velocity:
            msg.velocity = _doubles(()) if velocity is None else velocity
        if effort is not None or msg.effort:
            msg.effort = _doubles(()) if effort is None else effort
        self._last_sent = time.monotonic()
        if publish_or_count(self, self.output, msg, self.drops):
            self.frames_out += 1

    def on_frame(self, stamp: int, msg: Any) -> None:
        raise NotImplementedError

    def flush(self) -> None:
        """Emit every buffered frame (default: nothing is buffered)."""

    def catch_up(self) -> None:
        """Finish the work a subclass deferred from the frames received so far (default:
        none); called before a trial event is handled and before a flush."""

    def on_trial_start(self, event: TrialEvent, early: int) -> None:
        """A trial starts, after the last one's frames are flushed (default: nothing).

        ``early`` frames of the new trial arrived before its start event and are already in
        the stage's buffer: a stage must then keep its state instead of resetting it.
        """

    def close(self) -> None:
        self._drain()  # nothing a flush put in the outbox is lost at exit
        total = sum(self.drops.values())
        self.get_logger().info(
            f'{self.frames_in} frames in, {self.frames_out} out, {total} dropped'
            + (f' {dict(self.drops)}' if total else '')
        )


def _doubles(values: Sequence[float]) -> array.array[float]:
    """A message's float64[] field (an ``array('d')`` skips the setter's per-element checks)."""
    if isinstance(values, np.ndarray):
        return array.array('d', np.ascontiguousarray(values, dtype=np.float64).tobytes())
    return array.array('d', (float(v) for v in values))
