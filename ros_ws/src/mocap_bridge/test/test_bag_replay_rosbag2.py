"""``bag_replay`` against bags the real rosbag2 wrote, as ``ros2 bag play`` plays them (issue 17).

``bags/rosbag2/`` holds three of rosbag2's own sqlite3 test bags (Apache-2.0): ``talker`` (10
strings on ``/topic``, 10 log lines on the transient-local ``/rosout``), ``wrong_rmw_test``
(serialization format ``wrong_format``) and ``convert_a`` (``test_msgs`` types, not on PyPI).
Every message of ``talker`` reaches a default-QoS subscriber started first, at default
parameters, from the sqlite3 bag and from an MCAP copy the project writes itself (the player
waits up to ``discovery_wait`` for the subscriber to match before the first message; here
discovery is done within the player's start-up anyway: 10 of 10 also without the wait, in 2
runs each); ``/rosout``'s recorded durability is offered back, so a
subscriber that joins after the last message still gets all 10; the two others are refused with
one line naming the bag, the topic and what is wrong (exit 2).
"""

from __future__ import annotations

import threading
import time
from pathlib import Path

import pytest
import rclpy
from rcl_interfaces.msg import Log
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile
from std_msgs.msg import String

from puppet_graph.bag import BagWriter, open_bag
from puppet_graph.processes import NodeProcess, child_env

ROOT = Path(__file__).resolve().parents[4]
BAGS = ROOT / 'bags' / 'rosbag2'
TALKER = BAGS / 'talker'
HELLO = [f'Hello, world! {i}' for i in range(10)]


class Listener:
    """Subscriptions in a context of their own, spun by a thread: what each topic got."""

    def __init__(self, domain: int) -> None:
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain)
        self.node = rclpy.create_node('listener', context=self.context)
        self.got: dict[str, list[str]] = {}
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def listen(self, msgtype: type, topic: str, qos: QoSProfile | int, field: str) -> None:
        self.got[topic] = []
        self.node.create_subscription(
            msgtype, topic, lambda m: self.got[topic].append(getattr(m, field)), qos
        )

    def _spin(self) -> None:
        while not self._stop.is_set() and self.context.ok():
            self.executor.spin_once(timeout_sec=0.05)

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=5.0)
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)


def replay(
    tmp_path: Path,
    domain: int,
    bag: Path,
    name: str,
    remaps: dict[str, str] | None = None,
    **params: object,
) -> NodeProcess:
    env = child_env(domain, {'ROS_LOG_DIR': str(tmp_path / 'ros_log')})
    return NodeProcess(
        'mocap_bridge', 'bag_replay', log_dir=tmp_path / name, env=env,
        params={'bag': str(bag), **params}, remaps=remaps,
    ).start()  # fmt: skip


def mcap_copy(tmp_path: Path) -> Path:
    """The talker bag rewritten as a Jazzy MCAP bag by the project's writer, QoS kept."""
    checked = open_bag(TALKER)
    out = tmp_path / 'talker_mcap'
    writer = BagWriter(out)
    for topic, msgtype in checked.types.items():
        writer.add_topic(topic, msgtype, qos_profiles=checked.qos[topic])
    for message in checked.messages:
        writer.write(message.topic, message.log_time_ns, message.data)
    writer.close()
    return out


@pytest.mark.parametrize('storage', ['sqlite3', 'mcap'])
def test_every_message_reaches_a_subscriber_started_first(
    tmp_path: Path, ros_domain: int, storage: str
) -> None:
    bag = TALKER if storage == 'sqlite3' else mcap_copy(tmp_path)
    listener = Listener(ros_domain)
    try:
        listener.listen(String, '/topic', 10, 'data')  # rclpy's default QoS: keep last 10
        node = replay(tmp_path, ros_domain, bag, storage, rate_scale=8.0)
        code = node.wait(60)
        deadline = time.monotonic() + 5
        while len(listener.got['/topic']) < 10 and time.monotonic() < deadline:
            time.sleep(0.05)
        log = node.log_path.read_text(errors='replace')
        assert code == 0, log
        assert 'sent 20 messages' in log, log
        assert listener.got['/topic'] == HELLO
    finally:
        listener.close()


def test_a_transient_local_topic_reaches_a_late_joiner(tmp_path: Path, ros_domain: int) -> None:
    node = replay(tmp_path, ros_domain, TALKER, 'late', rate_scale=8.0, exit_when_done=False)
    listener = Listener(ros_domain)
    try:
        deadline = time.monotonic() + 30
        log = ''
        while 'sent 20 messages' not in log and time.monotonic() < deadline:
            time.sleep(0.1)
            log = node.log_path.read_text(errors='replace')
        assert 'sent 20 messages' in log, log
        late = QoSProfile(
            history=HistoryPolicy.KEEP_ALL, durability=DurabilityPolicy.TRANSIENT_LOCAL
        )
        listener.listen(Log, '/rosout', late, 'msg')
        listener.listen(String, '/topic', late, 'data')  # recorded volatile: none of it
        # /rosout also carries bag_replay's own log lines: the recorded ones are the talker's
        recorded = lambda: [m for m in listener.got['/rosout'] if m.startswith('Publishing:')]  # noqa: E731
        deadline = time.monotonic() + 5
        while len(recorded()) < 10 and time.monotonic() < deadline:
            time.sleep(0.05)
        assert recorded() == [f"Publishing: '{text}'" for text in HELLO]
        assert listener.got['/topic'] == []
    finally:
        listener.close()
        node.stop()


@pytest.mark.parametrize(
    ('bag', 'expected'),
    [
        ('wrong_rmw_test', "topic /test_topic: serialization format 'wrong_format'; expected"),
        ('convert_a', 'topic a_empty: 100 messages unusable; first: message 0: type '
         'test_msgs/msg/Empty is not a ROS 2 Jazzy type'),
    ],
)  # fmt: skip
def test_a_bag_rosbag2_would_not_play_is_refused_naming_the_topic(
    tmp_path: Path, ros_domain: int, bag: str, expected: str
) -> None:
    node = replay(tmp_path, ros_domain, BAGS / bag, bag)
    code = node.wait(60)
    log = node.log_path.read_text(errors='replace')
    fatal = [line for line in log.splitlines() if line.startswith('[FATAL]')]
    assert code == 2 and len(fatal) == 1 and 'Traceback' not in log, log
    assert str(BAGS / bag) in fatal[0] and expected in fatal[0], fatal[0]


def test_a_topic_asked_for_that_is_not_in_the_bag_is_refused(
    tmp_path: Path, ros_domain: int
) -> None:
    node = replay(tmp_path, ros_domain, TALKER, 'missing', topics=['/chatter'])
    code = node.wait(60)
    log = node.log_path.read_text(errors='replace')
    assert code == 2, log
    assert f"{TALKER}: parameter 'topics': topic /chatter is not in the bag" in log, log


def test_start_offset_loop_and_a_remapped_topic(tmp_path: Path, ros_domain: int) -> None:
    """From 2.5 s into the bag (the strings come ~0.5 s apart: the last 5), twice, on the
    topic ``--ros-args -r /topic:=/chatter`` names."""
    listener = Listener(ros_domain)
    try:
        listener.listen(String, '/chatter', 10, 'data')
        node = replay(
            tmp_path, ros_domain, TALKER, 'offset', remaps={'/topic': '/chatter'},
            rate_scale=8.0, start_offset=2.5, loop=True, topics=['/topic'],
        )  # fmt: skip
        deadline = time.monotonic() + 30
        while len(listener.got['/chatter']) < 10 and time.monotonic() < deadline:
            time.sleep(0.05)
        node.stop()
        assert listener.got['/chatter'][:10] == HELLO[5:] * 2
    finally:
        listener.close()
