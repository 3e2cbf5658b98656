"""Bad frames into the limit-filter nodes: counted, logged drops; output continuous and inside
the limits; never a crash.

The joint_limit_scaler → velocity_limiter chain runs as separate processes; the test
publishes a stream mixing good frames with NaN, unknown, missing and reordered joints,
values beyond the sanity range (1e300 rad), duplicate and out-of-order stamps and a gap —
its first frames ahead of the trial's start event — and reads what comes out of the velocity
limiter.
"""

from __future__ import annotations

import os
import re
import time
from pathlib import Path

import numpy as np
import pytest
import rclpy
from graph_helpers import joint_state
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from humanoid_description.files import description_path
from humanoid_description.limits import load_limits
from puppet_graph import ros_io, topics
from puppet_graph.processes import NodeProcess, child_env
from puppet_graph.trial import TrialEvent

RATE = 120.0


def test_bad_frames_are_dropped_and_limits_hold(tmp_path: Path, ros_domain: int) -> None:
    limits = load_limits()
    names = list(limits)
    lo = np.array([limits[n].min_position for n in names])
    hi = np.array([limits[n].max_position for n in names])
    vmax = np.array([limits[n].max_velocity for n in names])
    env = child_env(ros_domain, {'ROS_LOG_DIR': str(tmp_path / 'ros_log')})
    nodes = [
        NodeProcess('limit_filters', 'joint_limit_scaler', log_dir=tmp_path, env=env).start(),
        NodeProcess('limit_filters', 'velocity_limiter', log_dir=tmp_path, env=env).start(),
    ]
    os.environ['ROS_DOMAIN_ID'] = str(ros_domain)
    rclpy.init()
    received: list[JointState] = []
    try:
        node = rclpy.create_node('bad_input_source')
        pub = node.create_publisher(JointState, 'retarget/joint_states', ros_io.STREAM_QOS)
        events = node.create_publisher(String, topics.TRIAL_EVENTS, ros_io.EVENT_QOS)
        node.create_subscription(
            JointState, 'limits/velocity/joint_states', received.append, ros_io.STREAM_QOS
        )
        ros_io.wait_for_graph(
            node,
            {
                'retarget/joint_states': (1, 1),
                'limits/position/joint_states': (1, 1),
                'limits/velocity/joint_states': (1, 1),
                topics.TRIAL_EVENTS: (1, 2),
            },
            timeout=30.0,
        )
        rng = np.random.default_rng(7)
        t0 = 1_000_000_000_000
        # a fast, large human-like motion: far outside the DB's range and speed
        good = 2.5 * np.sin(np.linspace(0, 6 * np.pi, 240))[:, None] * rng.uniform(0.5, 1.5, 20)
        sent_good = 0
        start = String(data=TrialEvent('start', 'bad', 0, t0, 240, RATE).to_json())
        for i, q in enumerate(good):
            if i == 3:  # the trial's first frames overtake its start event: they must be kept
                events.publish(start)
            stamp = t0 + round(i * 1e9 / RATE)
            if 100 <= i < 110:
                continue  # a gap in the stream
            order = rng.permutation(20) if i % 7 == 0 else np.arange(20)  # reordered names
            pub.publish(joint_state(stamp, [names[k] for k in order], q[order]))
            sent_good += 1
            if i % 20 == 5:
                bad = q.copy()
                bad[3] = np.nan
                pub.publish(joint_state(stamp + 1, names, bad))  # NaN
                pub.publish(joint_state(stamp + 2, names[:-1], q[:-1]))  # a joint missing
                pub.publish(joint_state(stamp + 3, [*names[:-1], 'X_NOPE'], q))  # unknown joint
                pub.publish(joint_state(stamp, names, q))  # duplicate stamp
                pub.publish(joint_state(stamp - 5_000_000, names, q))  # out of order
                huge = q.copy()
                huge[6] = 1e300  # beyond the sanity range: would move the whole window
                pub.publish(joint_state(stamp + 4, names, huge))
            if i % 10 == 0:
                rclpy.spin_once(node, timeout_sec=0)
        last = t0 + round(239 * 1e9 / RATE)
        events.publish(String(data=TrialEvent('end', 'bad', 0, last, 240, RATE).to_json()))
        deadline = time.monotonic() + 20.0
        while len(received) < sent_good and time.monotonic() < deadline:
            rclpy.spin_once(node, timeout_sec=0.05)
        node.destroy_node()
    finally:
        rclpy.shutdown()
        codes = [n.stop() for n in nodes]
    assert codes == [0, 0], '\n'.join(n.log_tail() for n in nodes)
    assert len(received) == sent_good  # every good frame, no bad one
    out_names = list(received[0].name)
    q = np.array([m.position for m in received])[:, [out_names.index(n) for n in names]]
    assert np.all(np.isfinite(q))
    assert np.all(q >= lo - 1e-12) and np.all(q <= hi + 1e-12)
    assert np.all(np.abs(np.diff(q, axis=0)) <= vmax / RATE + 1e-9)
    scaler_log = nodes[0].log_path.read_text()
    for reason in (
        'non_finite',
        'missing_joints',
        'duplicate_stamp',
        'stamp_out_of_order',
        'out_of_range',
    ):
        assert f'dropped ({reason}' in scaler_log, reason
    # the unknown joint comes with all 20 known ones: the scaler ignores extra joints
    assert 'dropped (' not in nodes[1].log_path.read_text()  # nothing bad reached the limiter


NEEDS_LIMIT = "joint 'L_EB': a revolute joint needs <limit>"


@pytest.mark.parametrize(
    ('package', 'name', 'override', 'message'),
    [
        (
            'limit_filters',
            'joint_limit_scaler',
            'joint_limits.L_EB.max_position:=3.0',
            'joint_limits.L_EB.max_position: may only tighten',
        ),
        (
            'limit_filters',
            'velocity_limiter',
            'joint_limits.L_SFE.max_velocity:=-1.0',
            'joint_limits.L_SFE',
        ),
        (
            'limit_filters',
            'joint_limit_scaler',
            'joint_limits.L_EB.min_position:=1.5',
            'joint_limits.L_EB',
        ),  # inverted: max_position is set to 1.0 below
        ('limit_filters', 'joint_limit_scaler', 'modes:=[L_EB]', "modes: expected 'JOINT:mode'"),
        ('limit_filters', 'velocity_limiter', 'lookahead_s:=fast', 'lookahead_s'),
        ('retarget_core', 'ik_mapper', 'hold_s:=-1.0', 'hold_s'),
        ('db_sim_robot', 'db_sim', 'stale_timeout:=0.2', 'unknown parameter(s) stale_timeout'),
        ('db_sim_robot', 'db_sim', 'mode:=fast', 'mode: expected one of'),
        ('db_sim_robot', 'db_sim', 'stale_timeout_s:=soon', 'stale_timeout_s'),
        ('tracking_learner', 'learner', 'gain:=2.5', 'gain: expected 0 < gain < 2'),
        ('tracking_learner', 'learner', 'lowpas_hz:=5.0', 'unknown parameter(s) lowpas_hz'),
        ('limit_filters', 'velocity_limiter', 'lookahead:=0.1', 'unknown parameter(s) lookahead'),
        ('puppet_graph', 'record', 'output:=x', 'unknown parameter(s) output'),
        # a robot description with a limit missing: the DB's URDF, L_EB's <limit> removed
        ('limit_filters', 'joint_limit_scaler', 'robot_description_file:=NO_LIMIT', NEEDS_LIMIT),
        ('limit_filters', 'velocity_limiter', 'robot_description_file:=NO_LIMIT', NEEDS_LIMIT),
        ('db_sim_robot', 'db_sim', 'robot_description_file:=NO_LIMIT', NEEDS_LIMIT),
    ],
)
def test_bad_parameters_are_refused_at_start(
    tmp_path: Path, ros_domain: int, package: str, name: str, override: str, message: str
) -> None:
    env = child_env(ros_domain, {'ROS_LOG_DIR': str(tmp_path / 'ros_log')})
    extra = ['-p', 'joint_limits.L_EB.max_position:=1.0'] if 'min_position' in override else []
    if 'NO_LIMIT' in override:
        urdf = tmp_path / 'no_limit.urdf'
        text = description_path().read_text()
        joint = re.search(r'<joint name="L_EB".*?</joint>', text, re.S)
        assert joint is not None
        cut = re.sub(r'\s*<limit[^>]*/>', '', joint.group(0))
        urdf.write_text(text.replace(joint.group(0), cut))
        override = override.replace('NO_LIMIT', str(urdf))
    node = NodeProcess(
        package, name, log_dir=tmp_path, env=env, args=['--ros-args', '-p', override, *extra]
    ).start()
    assert node.wait(60) == 2
    log = node.log_path.read_text()
    assert message in log, log
    assert 'Traceback' not in log
