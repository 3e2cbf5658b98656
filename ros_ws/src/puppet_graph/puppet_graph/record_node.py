"""``record``: the graph's topics → one rosbag2 MCAP bag folder per trial.

Subscribes to every configured topic with raw (CDR) subscriptions and hands the bytes to
:class:`puppet_graph.recording.TrialRecorder`, which splits them into per-trial bags written
by :class:`puppet_graph.bag.BagWriter`. SIGINT/SIGTERM finalize the open bag; a SIGKILL leaves
a readable bag that lacks at most the last ``flush_period_s`` of messages.
"""

from __future__ import annotations

from pathlib import Path

from rclpy.node import Node
from rclpy.serialization import deserialize_message
from std_msgs.msg import String

from . import ros_io, topics
from .bag import BagWriter
from .errors import GraphError
from .recording import RecordOptions, TrialRecorder
from .tf_frames import TfDeriver, graph_trees
from .trial import TrialEvent, description_digest


class RecordNode(Node):
    """Records the graph's topics, one bag per trial."""

    def __init__(self) -> None:
        super().__init__('record')
        self.options = ros_io.declare_options(self, RecordOptions)
        ros_io.freeze_parameters(self)
        entries = self.options.topics or tuple(topics.GRAPH_TOPICS)
        self.wanted: dict[str, str] = {}
        for entry in entries:
            name, _, msgtype = entry.partition(':')
            self.wanted[name.lstrip('/')] = msgtype or topics.GRAPH_TOPICS.get(name, '')
        for msgtype in filter(None, self.wanted.values()):
            ros_io.message_class(msgtype)  # refuse an unknown type at start-up
        self.tf = TfDeriver(graph_trees(self.resolve_topic_name)) if self.options.tf else None
        self.recorder = TrialRecorder(
            self.options,
            open_writer=self._open_writer,
            latched=frozenset(
                self.resolve_topic_name(t)
                for t in self.wanted
                if ros_io.qos_for(t) is ros_io.LATCHED_QOS
            ),
            qos_of=ros_io.offered_qos,
            report=self.get_logger().error,
            derive=self.tf.derive if self.tf is not None else None,
        )
        self.subscriptions_by_topic: dict[str, object] = {}
        self.bad_events = 0
        self.events_topic = self.resolve_topic_name(topics.TRIAL_EVENTS)
        self.human_description_topic = self.resolve_topic_name(topics.HUMAN_DESCRIPTION)
        self._subscribe_known()
        self.create_timer(self.options.flush_period_s / 2, self._tick)
        self.create_timer(0.5, self._subscribe_known)
        self.get_logger().info(
            f'recording {len(self.wanted)} topics into {Path(self.options.output_dir).resolve()}'
        )

    def _open_writer(self, path: Path) -> BagWriter:
        self.get_logger().info(f'bag {path}')
        return BagWriter(path, flush_period_s=self.options.flush_period_s)

    def _subscribe_known(self) -> None:
        """Subscribe to every wanted topic whose type is known (configured or discovered)."""
        discovered = dict(self.get_topic_names_and_types())
        for topic, msgtype in self.wanted.items():
            if topic in self.subscriptions_by_topic:
                continue
            if not msgtype:
                types = discovered.get(self.resolve_topic_name(topic), [])
                if not types:
                    continue
                msgtype = self.wanted[topic] = types[0]
            resolved = self.resolve_topic_name(topic)  # bags hold absolute names, as ros2 bag
            self.subscriptions_by_topic[topic] = self.create_subscription(
                ros_io.message_class(msgtype),
                topic,
                lambda data, t=resolved, m=msgtype: self._received(t, m, data),
                ros_io.qos_for(topic),
                raw=True,
            )

    def _now_ns(self) -> int:
        return self.get_clock().now().nanoseconds

    def _received(self, topic: str, msgtype: str, data: bytes) -> None:
        now = self._now_ns()
        if topic == self.events_topic:
            try:
                event = TrialEvent.from_json(deserialize_message(data, String).data)
            except GraphError as exc:
                self.bad_events += 1
                self.get_logger().warning(
                    f'{topic}: unreadable trial event recorded but ignored '
                    f'({self.bad_events} so far): {exc}'
                )
            else:
                streams = frozenset(
                    self.resolve_topic_name(t)
                    for t, kind in self.wanted.items()
                    if kind == topics.JOINT_STATE and self.count_publishers(t) > 0
                )
                self.recorder.on_event(event, topic, msgtype, data, now, streams)
                return
        digest = ''
        if topic == self.human_description_topic:  # the trial's start event names it
            digest = description_digest(deserialize_message(data, String).data)
        self.recorder.on_message(topic, msgtype, data, now, digest)

    def _tick(self) -> None:
        self.recorder.tick(self._now_ns())

    def close(self) -> None:
        self.recorder.close()
        if self.tf is not None and self.tf.skipped:
            self.get_logger().warning(
                f'TF: joint-state frames without transforms {self.tf.skipped}; last reasons '
                f'{self.tf.errors}'
            )
        self.get_logger().info(
            f'closed; {self.recorder.messages} messages in {len(self.recorder.bags)} bags'
            + (
                f'; {len(self.recorder.refused)} trials refused (bag name taken), '
                f'{self.recorder.dropped} of their messages dropped'
                if self.recorder.refused
                else ''
            )
        )


def main(args: list[str] | None = None) -> int:
    return ros_io.run(RecordNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
