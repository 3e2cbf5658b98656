"""Bad input to ``ik_mapper``: frames before the performer's URDF wait; frames with unknown,
missing or duplicated joints, NaN, values beyond the sanity range or stale stamps are dropped
and counted; reordered names are fine; the node never crashes and its output equals the batch
retargeter's.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import numpy as np
import rclpy
from graph_helpers import joint_state
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from mocap_bridge.readers import read_motion
from mocap_bridge.urdf import skeleton_to_urdf
from puppet_graph import ros_io, topics
from puppet_graph.processes import NodeProcess, child_env
from puppet_graph.trial import TrialEvent, description_digest
from retarget_core.retarget import retarget_motion

ROOT = Path(__file__).resolve().parents[1]
TRIALS = ROOT / 'data/mocap/hdm05/amc/rotateArmsBothBackward1Reps'
AMC = TRIALS / 'HDM_bd_rotateArmsBothBackward1Reps_001_120.amc'


def test_ik_mapper_waits_drops_and_never_crashes(tmp_path: Path, ros_domain: int) -> None:
    motion = read_motion(AMC)
    names = motion.skeleton.channel_names
    urdf = skeleton_to_urdf(motion.skeleton)
    env = child_env(ros_domain, {'ROS_LOG_DIR': str(tmp_path / 'ros_log')})
    # a lookahead longer than the trial: the output must equal the batch retargeter's
    mapper = NodeProcess(
        'retarget_core', 'ik_mapper', log_dir=tmp_path, env=env, params={'lookahead_s': 10.0}
    ).start()
    os.environ['ROS_DOMAIN_ID'] = str(ros_domain)
    rclpy.init()
    received: list[JointState] = []
    robot_urdf: list[str] = []
    try:
        node = rclpy.create_node('ik_bad_input_source')
        joints = node.create_publisher(JointState, topics.HUMAN_JOINT_STATES, ros_io.STREAM_QOS)
        events = node.create_publisher(String, topics.TRIAL_EVENTS, ros_io.EVENT_QOS)
        description = node.create_publisher(String, topics.HUMAN_DESCRIPTION, ros_io.LATCHED_QOS)
        node.create_subscription(
            JointState, 'retarget/joint_states', received.append, ros_io.STREAM_QOS
        )
        node.create_subscription(
            String, 'robot_description', lambda m: robot_urdf.append(m.data), ros_io.LATCHED_QOS
        )
        ros_io.wait_for_graph(
            node,
            {
                topics.HUMAN_JOINT_STATES: (1, 1),
                topics.TRIAL_EVENTS: (1, 1),
                topics.HUMAN_DESCRIPTION: (1, 1),
                'retarget/joint_states': (1, 1),
            },
            timeout=30.0,
        )
        t0 = 2_000_000_000_000
        stamps = [t0 + round(i * 1e9 / motion.rate_hz) for i in range(motion.frames)]
        start = TrialEvent(
            'start',
            'bad',
            0,
            t0,
            motion.frames,
            motion.rate_hz,
            description=description_digest(urdf),
        )
        events.publish(String(data=start.to_json()))
        rng = np.random.default_rng(3)
        for i, q in enumerate(motion.values):
            if i == 20:  # the first 20 frames came before the URDF: they must wait, not drop
                description.publish(String(data=urdf))
            order = rng.permutation(len(names)) if i % 5 == 0 else np.arange(len(names))
            joints.publish(joint_state(stamps[i], [names[k] for k in order], q[order]))
            if i % 15 == 7:
                bad = q.copy()
                bad[4] = np.nan
                joints.publish(joint_state(stamps[i] + 1, names, bad))
                joints.publish(joint_state(stamps[i] + 2, names[1:], q[1:]))
                joints.publish(joint_state(stamps[i] + 3, [*names, 'X_NOPE'], [*q, 0.0]))
                joints.publish(joint_state(stamps[i] + 4, [*names[:-1], names[0]], q))
                joints.publish(joint_state(stamps[i], names, q))
                huge = q.copy()
                huge[5] = 1e300  # beyond the sanity range of a channel (m or rad)
                joints.publish(joint_state(stamps[i] + 5, names, huge))
            rclpy.spin_once(node, timeout_sec=0)
        end = TrialEvent('end', 'bad', 0, stamps[-1], motion.frames, motion.rate_hz)
        events.publish(String(data=end.to_json()))
        deadline = time.monotonic() + 20.0
        while (len(received) < motion.frames or not robot_urdf) and time.monotonic() < deadline:
            rclpy.spin_once(node, timeout_sec=0.05)
        node.destroy_node()
    finally:
        rclpy.shutdown()
        code = mapper.stop()
    assert code == 0, mapper.log_tail()
    assert len(received) == motion.frames, mapper.log_tail()
    assert [ros_io.stamp_ns(m.header.stamp) for m in received] == stamps
    expected = retarget_motion(motion)
    out_names = list(received[0].name)
    assert sorted(out_names) == sorted(expected.names)
    q = np.array([m.position for m in received])
    np.testing.assert_allclose(
        q[:, [out_names.index(n) for n in expected.names]], expected.q, atol=1e-9
    )
    log = mapper.log_path.read_text()
    for reason in (
        'non_finite',
        'missing_joints',
        'unknown_joints',
        'duplicate_joints',
        'duplicate_stamp',
        'out_of_range',
    ):
        assert f'dropped ({reason}' in log, reason
    assert 'no_description' not in log  # the early frames waited for the URDF
    assert robot_urdf and '<robot' in robot_urdf[0]
