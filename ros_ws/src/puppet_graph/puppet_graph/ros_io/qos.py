"""QoS of the graph's topics and message classes by type name."""

from __future__ import annotations

import importlib
from typing import Any

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from puppet_graph import topics

#: frame (ENVIRONMENT.md: KEEP_LAST 10 lost frames at 1 kHz; KEEP_ALL on both ends did not).
STREAM_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_ALL,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)
#: Descriptions (URDF strings): the latest one is kept for subscribers that join later.
LATCHED_QOS = QoSProfile(
    depth=1,
    history=HistoryPolicy.KEEP_LAST,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)
EVENT_QOS = STREAM_QOS


def replay_qos(offered: list[dict[str, Any]], fallback: QoSProfile) -> QoSProfile:
    """The QoS to offer a recorded topic back with, from the profiles its publishers offered
    (a bag's ``offered_qos_profiles``, normalized), as ``ros2 bag play`` adapts them: transient
    local only if every recorded publisher was, reliable unless one was best effort; history
    keep-last with the recorded depth where it is known, else keep-all (discovery does not
    carry history, so a recorded ``unknown``/0 keeps every message for a late joiner).
    ``fallback`` where the bag lists none."""
    if not offered:
        return fallback
    durable = all(p['durability'] == 'transient_local' for p in offered)
    best_effort = any(p['reliability'] == 'best_effort' for p in offered)
    depth = max(int(p['depth']) for p in offered)
    keep_last = all(p['history'] == 'keep_last' for p in offered) and depth > 0
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST if keep_last else HistoryPolicy.KEEP_ALL,
        depth=depth if keep_last else 0,
        reliability=ReliabilityPolicy.BEST_EFFORT if best_effort else ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if durable else DurabilityPolicy.VOLATILE,
    )


def message_class(msgtype: str) -> Any:
    """The Python class of a ROS message type such as ``sensor_msgs/msg/JointState``."""
    parts = msgtype.split('/')
    if len(parts) != 3 or parts[1] != 'msg':
        raise ValueError(f"message type must look like 'pkg/msg/Type', got {msgtype!r}")
    try:
        return getattr(importlib.import_module(f'{parts[0]}.msg'), parts[2])
    except (ImportError, AttributeError):
        raise ValueError(f'message type {msgtype!r} is not installed') from None


def offered_qos(topic: str) -> list[dict[str, Any]]:
    """The QoS a topic is offered with, as rosbag2 metadata lists it."""
    from puppet_graph.bag import qos_profile

    if qos_for(topic) is LATCHED_QOS:
        return [qos_profile(durability='transient_local', history='keep_last', depth=1)]
    return [qos_profile(durability='volatile', history='keep_all')]


def qos_for(topic: str) -> QoSProfile:
    """The QoS the graph uses on a topic (latched for descriptions, else the stream QoS)."""
    latched = topic.rstrip('/').split('/')[-1] == topics.ROBOT_DESCRIPTION
    return LATCHED_QOS if latched else STREAM_QOS
