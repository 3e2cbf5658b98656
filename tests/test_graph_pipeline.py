"""The graph's first stages as separate processes: replay → ik_mapper → joint_limit_scaler →
velocity_limiter, all recorded.

launch_testing style: real executables on a private DDS domain, readiness polled (the replay
waits until the recorder and the IK mapper subscribe), the bag checked stage by stage, exit
codes checked after shutdown. With a lookahead longer than the trial, each streaming stage
flushes at the trial's end and must equal the offline pipeline; with the default 0.25 s it
must still keep every frame inside the limits.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
import rclpy
from rosbags.typesys import Stores, get_typestore

from humanoid_description.limits import load_limits
from limit_filters.joint_limit_scaling import scale_trajectory
from limit_filters.limits import ScalerOptions, VelocityOptions, load_robot_limits
from limit_filters.velocity_limiting import limit_trajectory_velocity
from mocap_bridge.readers import read_motion
from puppet_graph import ros_io
from puppet_graph.bag import bag_closed, read_bag
from puppet_graph.processes import NodeProcess, child_env, wait_until
from retarget_core.retarget import retarget_motion

ROOT = Path(__file__).resolve().parents[1]
TRIALS = ROOT / 'data/mocap/hdm05/amc/rotateArmsBothBackward1Reps'
AMC = TRIALS / 'HDM_mm_rotateArmsBothBackward1Reps_011_120.amc'
TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
STAGES = {
    'retarget': '/retarget/joint_states',
    'position': '/limits/position/joint_states',
    'velocity': '/limits/velocity/joint_states',
}


def probe_graph(domain: int, endpoints: dict[str, tuple[int, int]]) -> None:
    """Wait until the stages' endpoints are in the graph (a probe node on the test's domain)."""
    os.environ['ROS_DOMAIN_ID'] = str(domain)
    rclpy.init()
    try:
        node = rclpy.create_node('graph_probe')
        ros_io.wait_for_graph(node, endpoints, timeout=30.0)
        node.destroy_node()
    finally:
        rclpy.shutdown()


def run_graph(tmp_path: Path, domain: int, lookahead_s: float) -> Path:
    env = child_env(domain, {'ROS_LOG_DIR': str(tmp_path / 'ros_log')})
    logs = tmp_path / 'logs'
    stage = {'lookahead_s': lookahead_s}
    nodes = [
        NodeProcess(
            'puppet_graph',
            'record',
            log_dir=logs,
            env=env,
            params={'output_dir': str(tmp_path / 'bags')},
        ),
        NodeProcess('retarget_core', 'ik_mapper', log_dir=logs, env=env, params=stage),
        NodeProcess('limit_filters', 'joint_limit_scaler', log_dir=logs, env=env, params=stage),
        NodeProcess('limit_filters', 'velocity_limiter', log_dir=logs, env=env, params=stage),
    ]
    for node in nodes:
        node.start()
    probe_graph(
        domain,
        {
            'retarget/joint_states': (1, 2),  # ik_mapper → scaler, recorder
            'limits/position/joint_states': (1, 2),  # scaler → limiter, recorder
            'limits/velocity/joint_states': (1, 1),  # limiter → recorder
            'human/joint_states': (0, 2),  # → ik_mapper, recorder
            'robot_description': (1, 1),  # ik_mapper → recorder
        },
    )
    replay = NodeProcess(
        'mocap_bridge',
        'replay',
        log_dir=logs,
        env=env,
        params={
            'file': str(AMC),
            'rate_scale': 2.0,
            'wait_for_subscribers': 2,
            'wait_for_event_subscribers': 4,
            'wait_timeout': 30.0,
        },
    ).start()
    bag = tmp_path / 'bags' / f'{AMC.stem}_iter0'
    try:
        assert replay.wait(90) == 0, replay.log_tail()
        wait_until(lambda: (bag / 'metadata.yaml').exists(), 10, 'the trial bag')
        # the stages' flushes go out at the trial's pace (a 10 s lookahead: the whole trial,
        # once per stage); the bag closes once every stream holds the trial
        wait_until(lambda: bag_closed(bag), 30, 'the trial bag to close')
    finally:
        codes = {node.name: node.stop() for node in nodes}
    assert codes == {node.name: 0 for node in nodes}, '\n'.join(n.log_tail() for n in nodes)
    return bag


def stage_frames(bag: Path) -> dict[str, tuple[np.ndarray, list[str], np.ndarray, list]]:
    out: dict[str, tuple[np.ndarray, list[str], np.ndarray, list]] = {}
    for key, topic in STAGES.items():
        msgs = [
            TYPESTORE.deserialize_cdr(m.data, m.msgtype) for m in read_bag(bag) if m.topic == topic
        ]
        stamps = np.array([s.header.stamp.sec * 10**9 + s.header.stamp.nanosec for s in msgs])
        q = np.array([s.position for s in msgs])
        out[key] = (
            stamps,
            list(msgs[0].name) if msgs else [],
            q,
            [np.asarray(s.velocity) for s in msgs],
        )
    return out


def offline(names: list[str]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    motion = read_motion(AMC)
    result = retarget_motion(motion)
    order = [list(result.names).index(n) for n in names]
    q_ik = result.q[:, order]
    robot = load_robot_limits()
    limits = robot.limits.select(names)
    q_pos = scale_trajectory(q_ik, limits, ScalerOptions())[0]
    k_s = {n: robot.k_s[n] for n in names}
    q_vel = limit_trajectory_velocity(q_pos, limits, VelocityOptions(k_s=k_s))[0]
    return q_ik, q_pos, q_vel


@pytest.mark.parametrize('lookahead_s', [10.0, 0.25])
def test_pipeline_stages_keep_every_frame_and_the_limits(
    tmp_path: Path, ros_domain: int, lookahead_s: float
) -> None:
    bag = run_graph(tmp_path, ros_domain, lookahead_s)
    topics = {m.topic for m in read_bag(bag)}
    assert {'/robot_description', '/human/robot_description'} <= topics  # both URDFs in the bag
    frames = stage_frames(bag)
    motion = read_motion(AMC)
    stamps = frames['retarget'][0]
    assert len(stamps) == motion.frames
    for key in STAGES:
        np.testing.assert_array_equal(frames[key][0], stamps, err_msg=key)  # stamps kept
    names = frames['velocity'][1]
    limits = load_limits()
    lo = np.array([limits[n].min_position for n in names])
    hi = np.array([limits[n].max_position for n in names])
    vmax = np.array([limits[n].max_velocity for n in names])
    q_vel = frames['velocity'][2]
    assert np.all(q_vel >= lo - 1e-12) and np.all(q_vel <= hi + 1e-12)
    steps = np.abs(np.diff(q_vel, axis=0))
    assert np.all(steps <= vmax / motion.rate_hz + 1e-9)
    velocities = np.array(frames['velocity'][3])
    assert velocities.shape == q_vel.shape and np.all(np.abs(velocities) <= vmax + 1e-6)
    if lookahead_s * motion.rate_hz >= motion.frames:
        q_ik, q_pos, q_expected = offline(names)
        np.testing.assert_allclose(frames['retarget'][2], q_ik, atol=1e-9)
        np.testing.assert_allclose(frames['position'][2], q_pos, atol=1e-9)
        np.testing.assert_allclose(q_vel, q_expected, atol=1e-9)
