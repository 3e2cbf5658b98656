"""A plain rclpy tf2 consumer for tests/test_live_tf.py, in a process of its own (as RViz or a
tf2 listener would be): ``/tf`` keeping the last DEPTH messages (the second argument; tf2's
listeners keep 100), ``/tf_static`` latched; on SIGTERM it writes what it received to the JSON
file named by its first argument and exits.

    python tests/tf_listener.py OUT.json [DEPTH]
"""

from __future__ import annotations

import json
import signal
import sys

import rclpy
from rclpy.qos import DurabilityPolicy, QoSProfile
from tf2_msgs.msg import TFMessage


def _rows(msg: TFMessage) -> list[list[object]]:
    return [
        [t.header.frame_id, t.child_frame_id, t.header.stamp.sec * 10**9 + t.header.stamp.nanosec]
        for t in msg.transforms
    ]


def main() -> int:
    out = sys.argv[1]
    depth = int(sys.argv[2]) if len(sys.argv) > 2 else 100
    got: dict[str, list[list[list[object]]]] = {'tf': [], 'static': []}
    rclpy.init()
    node = rclpy.create_node('tf_listener')
    node.create_subscription(TFMessage, '/tf', lambda m: got['tf'].append(_rows(m)), depth)
    latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    node.create_subscription(
        TFMessage, '/tf_static', lambda m: got['static'].append(_rows(m)), latched
    )
    stop = []
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
    print('listening', flush=True)
    while not stop:
        rclpy.spin_once(node, timeout_sec=0.05)
    with open(out, 'w') as stream:
        json.dump(got, stream)
    node.destroy_node()
    rclpy.shutdown()
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
