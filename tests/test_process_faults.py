"""Process faults in the live graph: a middle node SIGKILLed during a trial, and restarted.

The graph (``replay`` → ``ik_mapper`` → ``joint_limit_scaler`` → ``velocity_limiter`` →
``db_sim`` live, all recorded) plays a 6 s HDM05 trial at 1×. Two seconds in, the
``velocity_limiter`` is SIGKILLed — the robot's command stream stops — and restarted a
second later, as a supervisor (systemd, a launch file's ``respawn``) would: restarting is the
supervisor's job, not the graph's. Checked: while it is down the robot holds still; after the
restart commands flow again and stay inside the limits; the other stages' topics in the bag
are complete; every other process exits 0.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import numpy as np
import rclpy
from rosbags.typesys import Stores, get_typestore
from sensor_msgs.msg import JointState

from db_sim_robot.description import load_limits
from mocap_bridge import ros_io
from mocap_bridge.bag import read_bag
from mocap_bridge.graph import NodeProcess, child_env
from mocap_bridge.readers import read_motion
from tracking_learner import graph_spec

ROOT = Path(__file__).resolve().parents[1]
AMC = ROOT / 'data/mocap/hdm05/amc/throwBasketball/HDM_tr_throwBasketball_012_120.amc'
TYPESTORE = get_typestore(Stores.ROS2_JAZZY)


def test_a_killed_stage_is_restarted_and_the_robot_holds_meanwhile(
    tmp_path: Path, ros_domain: int
) -> None:
    limits = load_limits()
    names = list(limits)
    lo = np.array([limits[j].min_position for j in names])
    hi = np.array([limits[j].max_position for j in names])
    env = child_env(ros_domain, {'ROS_LOG_DIR': str(tmp_path / 'ros_log')})

    def process(node: graph_spec.GraphNode, **params: object) -> NodeProcess:
        return NodeProcess(
            node.package,
            node.executable,
            log_dir=tmp_path,
            env=env,
            params_files=[node.config()],
            params=params or None,
        )

    record = process(graph_spec.RECORD, output_dir=str(tmp_path / 'bags'))
    stages = [process(n) for n in (graph_spec.IK_MAPPER, graph_spec.JOINT_LIMIT_SCALER)]
    limiter = process(graph_spec.VELOCITY_LIMITER)
    sim = process(graph_spec.DB_SIM, mode='live', feedforward='off')
    nodes = [record, *stages, limiter, sim]
    for node in nodes:
        node.start()
    os.environ['ROS_DOMAIN_ID'] = str(ros_domain)
    rclpy.init()
    states: list[tuple[float, JointState]] = []
    commands: list[tuple[float, JointState]] = []
    replay = None
    try:
        probe = rclpy.create_node('process_fault_probe')
        probe.create_subscription(
            JointState, 'db/joint_states', lambda m: states.append((time.monotonic(), m)), 100
        )
        probe.create_subscription(
            JointState,
            'limits/velocity/joint_states',
            lambda m: commands.append((time.monotonic(), m)),
            ros_io.STREAM_QOS,
        )
        ros_io.wait_for_graph(
            probe,
            {
                'retarget/joint_states': (1, 2),
                'limits/position/joint_states': (1, 2),
                'limits/velocity/joint_states': (1, 3),
                'db/joint_states': (1, 2),
            },
            timeout=30.0,
            settle=2.0,
        )

        def spin(seconds: float) -> None:
            end = time.monotonic() + seconds
            while time.monotonic() < end:
                rclpy.spin_once(probe, timeout_sec=0.01)

        replay = process(
            graph_spec.REPLAY,
            file=str(AMC),
            wait_for_subscribers=2,
            wait_for_event_subscribers=5,
            wait_timeout=30.0,
        ).start()
        while not commands:
            spin(0.05)
        spin(1.5)
        assert limiter.kill() == -9
        killed = time.monotonic()
        spin(1.0)
        limiter = process(graph_spec.VELOCITY_LIMITER).start()  # the supervisor's restart
        restarted = time.monotonic()
        assert replay.wait(30) == 0
        spin(3.0)
        probe.destroy_node()
    finally:
        rclpy.shutdown()
        codes = {n.name: n.stop() for n in [record, *stages, sim, limiter]}
        if replay is not None:
            replay.stop()
    assert set(codes.values()) == {0}, {n.name: n.log_tail() for n in nodes}
    # while the limiter was down the robot held still
    held = np.array([m.position for t, m in states if killed + 0.5 < t < restarted])
    assert len(held) >= 10
    assert np.ptp(held, axis=0).max() < 0.01
    # after the restart the commands flow again, inside the limits
    after = [m for t, m in commands if t > restarted]
    assert len(after) > 100
    q = np.array([m.position for m in after])[:, [list(after[0].name).index(j) for j in names]]
    assert np.all(q >= lo - 1e-12) and np.all(q <= hi + 1e-12)
    # the other stages' topics are complete in the trial's bag
    frames = read_motion(AMC).frames
    (bag,) = [p for p in (tmp_path / 'bags').iterdir() if p.name.endswith('_iter0')]
    counts: dict[str, int] = {}
    for message in read_bag(bag):
        counts[message.topic] = counts.get(message.topic, 0) + 1
    for topic in (
        '/human/joint_states',
        '/retarget/joint_states',
        '/limits/position/joint_states',
    ):
        assert counts.get(topic) == frames, (topic, counts)
    assert 0 < counts.get('/limits/velocity/joint_states', 0) < frames  # the outage shows
