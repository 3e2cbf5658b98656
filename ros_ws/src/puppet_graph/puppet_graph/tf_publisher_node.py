"""``tf_publisher``: the robot's and the performer's TF, live, as ``robot_state_publisher``
gives it (issue 17).

Subscribes (raw CDR) to ``robot_description`` and ``db/joint_states`` — the robot's executed
state — and to ``human/robot_description`` and ``human/joint_states``, and publishes
``/tf_static`` (once per description, both trees in one latched message, as tf2's static
broadcaster keeps it) and ``/tf`` (one message per joint-state frame, stamped with the frame's
header stamp), the same messages the recorder writes into every bag
(:class:`puppet_graph.tf_frames.TfDeriver`, frames ``robot/<link>`` and ``performer/<link>``
under ``world``). RViz, Foxglove and any tf2 listener then see both live and can look a link
up. ``tf2_msgs`` is not on PyPI: the workspace builds it (``interfaces/tf2_msgs``); a full ROS 2
install has its own. A frame it cannot use is counted, logged once a second at most, and
skipped.
"""

from __future__ import annotations

from dataclasses import dataclass

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from . import ros_io, topics
from .tf_frames import TfDeriver, graph_trees

#: ``/tf`` and ``/tf_static`` as tf2's broadcasters offer them.
TF_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
TF_STATIC_QOS = QoSProfile(
    depth=1,
    history=HistoryPolicy.KEEP_LAST,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)


@dataclass(frozen=True)
class TfPublisherOptions:
    """Parameters of the ``tf_publisher`` node.

    Attributes:
        performer: publish the performer's tree too (else the robot's alone).
    """

    performer: bool = True


class TfPublisherNode(Node):
    """Publishes ``/tf`` and ``/tf_static`` from the graph's descriptions and joint states."""

    def __init__(self) -> None:
        super().__init__('tf_publisher')
        from tf2_msgs.msg import TFMessage  # the workspace's interfaces/tf2_msgs

        self.options = ros_io.declare_options(self, TfPublisherOptions)
        ros_io.freeze_parameters(self)
        trees = graph_trees(self.resolve_topic_name)
        self.trees = trees if self.options.performer else trees[:1]
        self.tf = TfDeriver(self.trees)
        self.tf_publisher = self.create_publisher(TFMessage, topics.TF, TF_QOS)
        self.static_publisher = self.create_publisher(TFMessage, topics.TF_STATIC, TF_STATIC_QOS)
        self.sent: dict[str, int] = {t.prefix: 0 for t in self.trees}
        self._prefix = {t.joint_states_topic: t.prefix for t in self.trees}
        self._skips = ros_io.GrowingCountWarning(self)
        for tree in self.trees:
            for msgtype, topic, qos in (
                (String, tree.description_topic, ros_io.LATCHED_QOS),
                (JointState, tree.joint_states_topic, ros_io.STREAM_QOS),
            ):
                self.create_subscription(
                    msgtype, topic, lambda cdr, t=topic: self._take(t, cdr), qos, raw=True
                )
        self.get_logger().info(
            f'publishing {topics.TF} and {topics.TF_STATIC} of '
            + ', '.join(f'{t.prefix} ({t.joint_states_topic})' for t in self.trees)
        )

    def _take(self, topic: str, cdr: bytes) -> None:
        for out_topic, _, data, _ in self.tf.derive(topic, cdr):
            if out_topic == topics.TF:
                self.tf_publisher.publish(data)
                self.sent[self._prefix[topic]] += 1
            else:
                self.static_publisher.publish(self.tf.static_union())
        self._skips.update(
            sum(self.tf.skipped.values()),
            lambda: f'frames without transforms {self.tf.skipped}; last reasons {self.tf.errors}',
        )

    def close(self) -> None:
        self.get_logger().info(
            f'sent {topics.TF} messages {self.sent}; frames without transforms '
            f'{self.tf.skipped or 0}'
        )


def main(args: list[str] | None = None) -> int:
    return ros_io.run(TfPublisherNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
