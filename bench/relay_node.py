"""A do-nothing relay for ``bench/bench_graph.py``: ``relay/in`` → ``relay/out``, unchanged.

Each received ``sensor_msgs/JointState`` is republished as it is (stamp, names, values), with
the graph's stream QoS on both ends and the graph's own node plumbing
(:func:`puppet_graph.ros_io.run`: the same executor loop as every stage), so a chain of these
is the baseline the stages' added latency is compared with. Run as a plain script, topics
remapped: ``python bench/relay_node.py --ros-args -r __node:=relay1
-r relay/in:=human/joint_states -r relay/out:=bench/relay1/joint_states``.
"""

from __future__ import annotations

import sys

from rclpy.node import Node
from sensor_msgs.msg import JointState

from puppet_graph import ros_io


class RelayNode(Node):
    """Republishes every frame it receives, doing nothing else."""

    def __init__(self) -> None:
        super().__init__('relay')
        self.frames = 0
        self.output = self.create_publisher(JointState, 'relay/out', ros_io.STREAM_QOS)
        self.create_subscription(JointState, 'relay/in', self._frame, ros_io.STREAM_QOS)

    def _frame(self, msg: JointState) -> None:
        self.output.publish(msg)
        self.frames += 1

    def close(self) -> None:
        self.get_logger().info(f'{self.frames} frames relayed')


def main(args: list[str] | None = None) -> int:
    return ros_io.run(RelayNode, args)


if __name__ == '__main__':
    sys.exit(main())
