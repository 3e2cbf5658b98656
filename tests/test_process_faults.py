"""Process faults in the live graph: a middle node SIGKILLed during a trial, and restarted.

The graph (``replay`` → ``ik_mapper`` → ``joint_limit_scaler`` → ``velocity_limiter`` →
``db_sim`` live, all recorded) plays a 6 s HDM05 trial twice at 1×. About 1.5 s into the robot's
commands a middle stage is SIGKILLed — the robot's command stream stops — and restarted a
second later, as a supervisor (systemd, a launch file's ``respawn``) would: restarting is the
supervisor's job, not the graph's. Checked: while it is down the robot holds still; after the
restart commands flow again and stay inside the limits; the topics upstream of the killed
stage are complete in the bag; the shared-memory files the killed process left are removed;
every other process exits 0. The velocity limiter in ``make test``; the ik_mapper and the
joint-limit scaler in ``make stress``.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import numpy as np
import pytest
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


UPSTREAM = {  # the topics a stage's death must not touch
    'ik_mapper': ('/human/joint_states',),
    'joint_limit_scaler': ('/human/joint_states', '/retarget/joint_states'),
    'velocity_limiter': (
        '/human/joint_states',
        '/retarget/joint_states',
        '/limits/position/joint_states',
    ),
}


@pytest.mark.parametrize(
    'victim',
    [
        pytest.param('ik_mapper', marks=pytest.mark.stress),
        pytest.param('joint_limit_scaler', marks=pytest.mark.stress),
        'velocity_limiter',
    ],
)
def test_a_killed_stage_is_restarted_and_the_robot_holds_meanwhile(
    tmp_path: Path, ros_domain: int, victim: str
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
    specs = {n.executable: n for n in (graph_spec.IK_MAPPER, graph_spec.JOINT_LIMIT_SCALER,
                                       graph_spec.VELOCITY_LIMITER)}  # fmt: skip
    stages = {name: process(spec) for name, spec in specs.items()}
    sim = process(graph_spec.DB_SIM, mode='live', feedforward='off')
    nodes = [record, *stages.values(), sim]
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
            iterations=2,  # the second one runs through the restarted stage
            wait_for_subscribers=2,
            wait_for_event_subscribers=5,
            wait_timeout=30.0,
        ).start()
        while not commands:
            spin(0.05)
        spin(1.5)
        shm_before = shm_files()
        assert stages[victim].kill() == -9
        killed = time.monotonic()
        assert shm_files() <= shm_before  # kill() ran `fastdds shm clean`
        spin(3.0)  # (the stages downstream flush their lookahead buffers after 0.5 s idle)
        stages[victim] = process(specs[victim]).start()  # the supervisor's restart
        restarted = time.monotonic()
        assert replay.wait(40) == 0
        spin(3.0)
        probe.destroy_node()
    finally:
        rclpy.shutdown()
        codes = {n.name: n.stop() for n in [record, *stages.values(), sim]}
        if replay is not None:
            replay.stop()
    assert set(codes.values()) == {0}, {n.name: n.log_tail() for n in nodes}
    # once the commands stopped (what the stages downstream held is flushed first), the robot
    # held still until the restart
    stopped = max(t for t, _ in commands if t < restarted)
    assert stopped > killed - 0.1
    held = np.array([m.position for t, m in states if stopped + 0.8 < t < restarted])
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
    for topic in UPSTREAM[victim]:
        assert counts.get(topic) == frames, (topic, counts)
    assert counts.get('/limits/velocity/joint_states', 0) < frames  # the outage shows


def shm_files() -> set[str]:
    """Fast DDS's shared-memory files."""
    return {p.name for p in Path('/dev/shm').glob('fastrtps_*')}
