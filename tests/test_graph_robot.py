"""The whole graph as separate processes: replay → ik_mapper → joint_limit_scaler →
velocity_limiter → db_sim ⇄ learner, all recorded.

launch_testing style (real executables on a private DDS domain, readiness polled, exit codes
checked). Lockstep mode is driven by the frames' stamps alone, so the same trial replayed at
1× and as fast as possible must give bitwise the same ``db/joint_states`` — on the first
iteration and on the second, which runs with the feedforward the learner learned from the
first (and must track better).
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
import pytest
from rosbags.typesys import Stores, get_typestore
from test_graph_pipeline import probe_graph  # noqa: I001  (tests/ is on the path)

from db_sim_robot.description import load_limits, load_robot_config
from mocap_bridge.bag import read_bag
from mocap_bridge.graph import NodeProcess, child_env, wait_until
from mocap_bridge.readers import read_motion
from tracking_learner.assessment import rms_error
from tracking_learner.learning_params import config_file

ROOT = Path(__file__).resolve().parents[1]
TRIALS = ROOT / 'data/mocap/hdm05/amc/rotateArmsBothBackward1Reps'
AMC = TRIALS / 'HDM_bk_rotateArmsBothBackward1Reps_006_120.amc'
TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
ITERATIONS = 2


def run_robot_graph(tmp_path: Path, domain: int, rate_scale: float) -> list[Path]:
    env = child_env(domain, {'ROS_LOG_DIR': str(tmp_path / 'ros_log')})
    logs = tmp_path / 'logs'
    nodes = [
        NodeProcess(
            'mocap_bridge',
            'record',
            log_dir=logs,
            env=env,
            params={'output_dir': str(tmp_path / 'bags')},
        ),
        NodeProcess('retarget_core', 'ik_mapper', log_dir=logs, env=env),
        NodeProcess('limit_filters', 'joint_limit_scaler', log_dir=logs, env=env),
        NodeProcess('limit_filters', 'velocity_limiter', log_dir=logs, env=env),
        NodeProcess(
            'db_sim_robot',
            'db_sim',
            log_dir=logs,
            env=env,
            params={'mode': 'lockstep', 'feedforward': 'wait'},
        ),
        NodeProcess(
            'tracking_learner',
            'learner',
            log_dir=logs,
            env=env,
            params_files=[config_file('learner.yaml')],
            params={'save_dir': str(tmp_path / 'learned')},
        ),
    ]
    for node in nodes:
        node.start()
    probe_graph(
        domain,
        {
            'retarget/joint_states': (1, 2),
            'limits/position/joint_states': (1, 2),
            'limits/velocity/joint_states': (1, 3),  # → db_sim, learner, recorder
            'db/joint_states': (1, 2),  # → learner, recorder
            'feedforward/effort': (1, 2),  # → db_sim, recorder
            'human/joint_states': (0, 2),
        },
    )
    replay = NodeProcess(
        'mocap_bridge',
        'replay',
        log_dir=logs,
        env=env,
        params={
            'file': str(AMC),
            'rate_scale': rate_scale,
            'iterations': ITERATIONS,
            'iteration_pause': 1.5,
            'wait_for_subscribers': 2,
            'wait_for_event_subscribers': 6,
            'wait_timeout': 30.0,
        },
    ).start()
    bags = [tmp_path / 'bags' / f'{AMC.stem}_iter{k}' for k in range(ITERATIONS)]
    try:
        assert replay.wait(120) == 0, replay.log_tail()
        wait_until(lambda: (bags[-1] / 'metadata.yaml').exists(), 15, 'the last trial bag')
        time.sleep(1.0)
    finally:
        codes = {node.name: node.stop() for node in nodes}
    assert codes == {node.name: 0 for node in nodes}, '\n'.join(n.log_tail() for n in nodes)
    return bags


def frames(bag: Path, topic: str) -> dict[str, np.ndarray]:
    msgs = [
        TYPESTORE.deserialize_cdr(m.data, m.msgtype) for m in read_bag(bag) if m.topic == topic
    ]
    return {
        'stamp': np.array([m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in msgs]),
        'position': np.array([m.position for m in msgs]),
        'velocity': np.array([m.velocity for m in msgs]),
        'effort': np.array([m.effort for m in msgs]),
    }


@pytest.fixture(scope='module')
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, list[Path]]:
    from domain_coordinator import domain_id  # the tests' own DDS domains

    out = {}
    for label, scale in (('1x', 1.0), ('fast', math.inf)):
        with domain_id() as domain:
            out[label] = run_robot_graph(tmp_path_factory.mktemp(label), domain, scale)
    return out


def test_lockstep_is_deterministic_at_any_replay_speed(runs: dict[str, list[Path]]) -> None:
    n = read_motion(AMC).frames
    for k in range(ITERATIONS):
        a = frames(runs['1x'][k], '/db/joint_states')
        b = frames(runs['fast'][k], '/db/joint_states')
        assert len(a['stamp']) == len(b['stamp']) == n, f'iteration {k}'
        # stamps are trial time: equal up to the trial's start
        np.testing.assert_array_equal(a['stamp'] - a['stamp'][0], b['stamp'] - b['stamp'][0])
        for key in ('position', 'velocity', 'effort'):
            np.testing.assert_array_equal(a[key], b[key], err_msg=f'iteration {k}: {key}')


def test_the_robot_stays_inside_and_learns(runs: dict[str, list[Path]]) -> None:
    limits = load_limits()
    names = list(limits)
    lo = np.array([limits[j].min_position for j in names])
    hi = np.array([limits[j].max_position for j in names])
    eight = [names.index(j) for j in load_robot_config().assessment_joints]
    rms = []
    for bag in runs['1x']:
        robot = frames(bag, '/db/joint_states')
        command = frames(bag, '/limits/velocity/joint_states')
        ff = frames(bag, '/feedforward/effort')
        assert len(ff['stamp']) == len(command['stamp'])  # one feedforward frame per command
        np.testing.assert_array_equal(robot['stamp'], command['stamp'])
        # the joint stops give by a few mrad (MuJoCo limit constraint, 2-step time constant)
        assert np.all(robot['position'] >= lo - 5e-3) and np.all(robot['position'] <= hi + 5e-3)
        rms.append(rms_error(command['position'], robot['position'], eight))
    assert rms[1] < 0.6 * rms[0], rms  # the learned feedforward helps on the next iteration
