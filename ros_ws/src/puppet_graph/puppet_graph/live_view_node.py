"""``live_view``: the running graph served to the Foxglove app (WebSocket, ``foxglove-sdk``):
the robot and the performer posed live, the commands and the robot state as plots, with no ROS
install on the viewing side (:mod:`puppet_graph.live_view`; ``run_trials --view``, launch
``view:=true``). Open ``ws://127.0.0.1:8765`` in the Foxglove app with the layout
``docs/foxglove/puppet.json``. It listens on 127.0.0.1 only unless ``host`` says otherwise
(and then says so in its log). A frame it cannot pose is counted, logged once a second at
most, and skipped.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from . import ros_io, topics
from .live_view import PLOTTED, LiveView
from .param_spec import ranged
from .tf_frames import graph_trees

LOOPBACK = ('127.0.0.1', 'localhost', '::1')


@dataclass(frozen=True)
class LiveViewOptions:
    """Parameters of the ``live_view`` node.

    Attributes:
        host: the address the WebSocket server listens on (127.0.0.1: this machine only;
            0.0.0.0 opens it to the network — anyone who reaches the port sees the robot).
        port: its TCP port (the Foxglove app's default 8765; 0 = any free one, logged).
        performer: serve the performer's tree too (else the robot's alone).
    """

    host: str = '127.0.0.1'
    port: int = ranged(topics.LIVE_VIEW_PORT, 0, 65535)
    performer: bool = True


class LiveViewNode(Node):
    """Feeds :class:`puppet_graph.live_view.LiveView` from the graph's topics."""

    def __init__(self) -> None:
        super().__init__('live_view')
        self.options = ros_io.declare_options(self, LiveViewOptions)
        ros_io.freeze_parameters(self)
        opts = self.options
        trees = graph_trees(self.resolve_topic_name)
        trees = trees if opts.performer else trees[:1]
        self.view = LiveView(trees, opts.host, opts.port)
        self._skips = ros_io.GrowingCountWarning(self)
        streams = {t.joint_states_topic for t in trees}
        streams |= {self.resolve_topic_name(topic) for topic in PLOTTED}
        for topic in sorted(streams):
            self.create_subscription(
                JointState, topic, lambda msg, t=topic: self._frame(t, msg), ros_io.STREAM_QOS
            )
        for tree in trees:
            self.create_subscription(
                String,
                tree.description_topic,
                lambda msg, t=tree.description_topic: self.view.description(t, msg.data),
                ros_io.LATCHED_QOS,
            )
        url = f'ws://{opts.host}:{self.view.port}'
        if opts.host in LOOPBACK:
            self.get_logger().info(f'Foxglove live view on {url} (this machine only)')
        else:
            self.get_logger().warning(
                f'Foxglove live view on {url}: open to every machine that reaches {opts.host}'
            )

    def _frame(self, topic: str, msg: Any) -> None:
        self.view.joint_state(
            topic,
            ros_io.stamp_ns(msg.header.stamp),
            msg.name,
            msg.position,
            msg.velocity,
            msg.effort,
        )
        self._skips.update(
            sum(self.view.skipped.values()),
            lambda: (
                f'frames without transforms {self.view.skipped}; last reasons {self.view.errors}'
            ),
        )

    def close(self) -> None:
        self.get_logger().info(
            f'sent {topics.TF} messages {self.view.sent}; frames without transforms '
            f'{self.view.skipped or 0}'
        )
        self.view.close()


def main(args: list[str] | None = None) -> int:
    return ros_io.run(LiveViewNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
