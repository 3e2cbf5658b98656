"""``bag_replay``: a recorded bag → its topics, at recorded timing (or scaled), as ``ros2 bag
play`` plays it.

Messages are re-published as recorded (CDR bytes, header stamps untouched) at the recorded
receive times, scaled by ``rate_scale``, from ``start_offset`` into the bag, once or in a
``loop``; the bag's trial events come along, so the graph downstream sees the same trials.
Each topic is offered with the QoS its recorded publishers offered (``ros_io.replay_qos``: a
transient-local topic reaches a late joiner; the graph's descriptions are latched), and
``--ros-args -r old:=new`` remaps a topic as for any node. MCAP bags (Jazzy's) and sqlite3 bags
(Humble's and Iron's) are read; a topic whose serialization format is not ``cdr`` is refused.
Before the first message the player waits up to ``discovery_wait`` for every topic's
subscribers to be matched, so a subscriber started first gets the first message too;
``wait_for_subscribers`` waits for a number of them on any topic it plays.

The bag goes through the checked reader (:func:`puppet_graph.bag.open_bag`) at start-up: a bag
that does not check out (cut, unfinished, a file list that repeats or lacks a file, counts,
times or types that disagree with ``metadata.yaml``, a message that does not deserialize) is
refused with one line naming the bag, the file and the topic (exit code 2), unless
``salvage: true``, which plays the usable messages after a warning with the numbers. No
message is ever waited for outside the bag's recorded time range.
"""

from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass

from rclpy.duration import Duration
from rclpy.node import Node

from puppet_graph import ros_io
from puppet_graph.bag import open_bag
from puppet_graph.param_spec import check_ranges, ranged
from puppet_graph.topics import GRAPH_TOPICS, HUMAN_JOINT_STATES, TRIAL_EVENTS, in_bag

from .errors import MocapBridgeError


class BagReplayOptionsError(MocapBridgeError):
    """A bag_replay parameter is out of range (the message names it)."""


@dataclass(frozen=True)
class BagReplayOptions:
    """Parameters of the ``bag_replay`` node.

    Attributes:
        bag: the bag folder (MCAP or sqlite3 storage; or an .mcap file).
        topics: topics to publish (empty = all in the bag whose message types are installed;
            the others are left out with a warning, as ``ros2 bag play`` does).
        rate_scale: replay speed, 1.0 = as recorded; ``.inf`` = as fast as possible.
        start_offset: start this far into the bag [s] (earlier messages are not played).
        loop: play the bag again from ``start_offset`` after its last message, until stopped.
        start_delay: wait before the first message [s].
        discovery_wait: before the first message, wait up to this long for every topic played
            to have a matched subscriber [s] (0: do not wait).
        wait_for_subscribers: wait until this many subscriptions match each ``wait_topics``.
        wait_topics: the topics whose subscribers are awaited (any topic played, or a graph
            topic).
        wait_for_event_subscribers: for ``trial/events`` among them, wait for this many
            instead (every buffering stage listens to events; -1 = ``wait_for_subscribers``).
        wait_timeout: give up waiting after this long [s] (then start, with a warning).
        exit_when_done: end the process after the last message.
        salvage: play the usable messages of a bag that does not check out (after a
            warning with what was found) instead of refusing it.
    """

    bag: str = ''
    topics: tuple[str, ...] = ()
    rate_scale: float = ranged(1.0, 0.0, math.inf, low_open=True, high_open=False)
    start_offset: float = ranged(0.0, 0.0)
    loop: bool = False
    start_delay: float = ranged(0.0, 0.0)
    discovery_wait: float = ranged(0.5, 0.0)
    wait_for_subscribers: int = ranged(0, 0)
    wait_topics: tuple[str, ...] = (HUMAN_JOINT_STATES, TRIAL_EVENTS)
    wait_for_event_subscribers: int = ranged(-1, -1)
    wait_timeout: float = ranged(10.0, 0.0)
    exit_when_done: bool = True
    salvage: bool = False

    def __post_init__(self) -> None:
        if not self.bag:
            raise BagReplayOptionsError("parameter 'bag' is required: the bag folder to play")
        check_ranges(self, BagReplayOptionsError)


def _installed(msgtype: str) -> bool:
    try:
        ros_io.message_class(msgtype)
    except ValueError:
        return False
    return True


class BagReplayNode(Node):
    """Publishes a recorded bag's messages at their recorded timing."""

    def __init__(self) -> None:
        super().__init__('bag_replay')
        self.options = ros_io.declare_options(self, BagReplayOptions)
        ros_io.freeze_parameters(self)
        bag = self.options.bag
        wanted = set(t.lstrip('/') for t in self.options.topics)
        checked = open_bag(bag, salvage=self.options.salvage)
        if checked.findings:  # salvage: true (else open_bag raised)
            self.get_logger().warning(checked.warning())
        in_the_bag = {t.lstrip('/'): msgtype for t, msgtype in checked.types.items()}
        for topic in sorted(wanted):
            if topic not in in_the_bag:
                raise BagReplayOptionsError(
                    f"{bag}: parameter 'topics': topic /{topic} is not in the bag (it has "
                    f'{", ".join(sorted(checked.types))})'
                )
            if not _installed(in_the_bag[topic]):
                raise BagReplayOptionsError(
                    f"{bag}: parameter 'topics': topic /{topic}: its message type "
                    f'{in_the_bag[topic]} is not installed here'
                )
        installed = {t: _installed(t) for t in {m.msgtype for m in checked.messages}}
        # every topic by default, as ros2 bag play: but a type rclpy does not have here (the
        # recorder's tf2_msgs/TFMessage) is left out and said; a topic asked for by name is not
        self.messages = [
            m
            for m in checked.messages
            if (m.topic.lstrip('/') in wanted if wanted else installed[m.msgtype])
        ]
        left_out = sorted({f'{m.topic} ({m.msgtype})' for m in checked.messages
                           if not wanted and not installed[m.msgtype]})  # fmt: skip
        if left_out:
            self.get_logger().warning(
                f'{self.options.bag}: not played, their message types are not installed here: '
                + ', '.join(left_out)
            )
        if not self.messages:
            raise BagReplayOptionsError(f'{bag}: no messages to replay')
        # the checked range of log times [ns]: every kept message is inside it
        first, last = checked.start_ns, checked.end_ns
        self.time_range = (
            first if first is not None else min(m.log_time_ns for m in self.messages),
            last if last is not None else max(m.log_time_ns for m in self.messages),
        )
        start = self.time_range[0] + round(self.options.start_offset * 1e9)
        self.messages = [m for m in self.messages if m.log_time_ns >= start]
        if not self.messages:
            raise BagReplayOptionsError(
                f"{bag}: parameter 'start_offset': {self.options.start_offset:g} s is past the "
                f'last message ({(self.time_range[1] - self.time_range[0]) * 1e-9:.3f} s in)'
            )
        self.skipped = 0
        self.publishers_by_topic = {}
        for message in self.messages:
            if message.topic not in self.publishers_by_topic:
                self.publishers_by_topic[message.topic] = self.create_publisher(
                    ros_io.message_class(message.msgtype),
                    message.topic,
                    ros_io.replay_qos(
                        checked.qos.get(message.topic, []), ros_io.qos_for(message.topic)
                    ),
                )
        played = {self.resolve_topic_name(t.lstrip('/')) for t in self.publishers_by_topic}
        for topic in self.options.wait_topics:
            if self.resolve_topic_name(topic) not in played and topic not in GRAPH_TOPICS:
                raise BagReplayOptionsError(
                    f"{bag}: parameter 'wait_topics': topic {topic} is neither played from the "
                    'bag nor a graph topic'
                )
        self.events_topic = in_bag(TRIAL_EVENTS)  # as the bag names it
        self.sent = 0
        self.plays = 1
        self.finished = False
        self._stop = threading.Event()
        self.sender = ros_io.SourcePublisher(self, self._stop)
        self.get_logger().info(
            f'{bag}: {len(self.messages)} messages on {len(self.publishers_by_topic)} topics'
        )
        self._thread = threading.Thread(target=self._play, daemon=True)
        self._thread.start()

    def _play(self) -> None:
        opts = self.options
        events = opts.wait_for_event_subscribers
        by_name = {self.resolve_topic_name(t): p for t, p in self.publishers_by_topic.items()}
        for topic in opts.wait_topics:
            count = events if topic == TRIAL_EVENTS and events >= 0 else None
            count = opts.wait_for_subscribers if count is None else count
            if not count:
                continue
            publisher = by_name.get(self.resolve_topic_name(topic)) or self.create_publisher(
                ros_io.message_class(GRAPH_TOPICS[topic]), topic, ros_io.qos_for(topic)
            )
            ros_io.wait_for_subscribers(self, [publisher], count, opts.wait_timeout, self._stop)
        self._await_discovery(opts.discovery_wait)
        if self._stop.wait(opts.start_delay):
            return
        while self._play_once() and opts.loop:
            self.plays += 1
        self.sender.deliver_all(list(self.publishers_by_topic.values()))
        skipped = (
            f', skipped {self.skipped} outside the recorded time range' if self.skipped else ''
        )
        self.get_logger().info(f'sent {self.sent} messages{skipped}')
        self.finished = opts.exit_when_done and not opts.loop

    def _await_discovery(self, timeout: float) -> None:
        """Until every publisher has a matched subscriber, at most ``timeout`` [s]: a
        subscriber that was there first is matched before the first message goes out."""
        deadline = time.monotonic() + timeout
        publishers = list(self.publishers_by_topic.values())
        while time.monotonic() < deadline:
            if all(p.get_subscription_count() > 0 for p in publishers):
                return
            if self._stop.wait(0.01):
                return

    def _play_once(self) -> bool:
        """The messages once, at their recorded timing; False if stopped."""
        opts = self.options
        t0_log = self.messages[0].log_time_ns
        t0 = time.monotonic()
        low, high = self.time_range
        for message in self.messages:
            if not low <= message.log_time_ns <= high:
                # never wait towards a time the bag did not record (the checked reader keeps
                # none such; this holds whatever it hands over)
                self.skipped += 1
                continue
            if not math.isinf(opts.rate_scale):
                delay = t0 + (message.log_time_ns - t0_log) * 1e-9 / opts.rate_scale
                if self._stop.wait(max(0.0, delay - time.monotonic())):
                    return False
            publisher = self.publishers_by_topic[message.topic]
            if not self.sender.publish(publisher, message.data):
                return False
            self.sent += 1
            if message.topic == self.events_topic or self.sent == 1:
                # acknowledged before the next message goes out: a trial event is in its
                # readers (played as fast as possible, a trial's first frames could otherwise
                # overtake its start, and a stage would take them as the last trial's), and
                # the first message shows the subscribers have matched this process's writers.
                # The recorded timing counts on from here: the wait delays what follows, it
                # does not bunch it up (the next frames came in a burst to catch up)
                waited = time.monotonic()
                publisher.wait_for_all_acked(timeout=Duration(seconds=2))
                t0 += time.monotonic() - waited
        return not self._stop.is_set()

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2.0)


def main(args: list[str] | None = None) -> int:
    return ros_io.run(BagReplayNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
