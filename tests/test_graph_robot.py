"""The whole graph as separate processes: replay → ik_mapper → joint_limit_scaler →
velocity_limiter → db_sim ⇄ learner, all recorded, started by ``run_trials``.

launch_testing style (real executables on a private DDS domain, readiness polled, exit codes
checked). Lockstep mode is driven by the frames' stamps alone, so the same trial replayed at
1× and as fast as possible must give bitwise the same ``db/joint_states`` — on the first
iteration and on the second, which runs with the feedforward the learner learned from the
first (and must track better).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from rosbags.typesys import Stores, get_typestore

from humanoid_description.limits import load_limits
from humanoid_description.robot_yaml import load_robot_config
from mocap_bridge.readers import read_motion
from puppet_bringup.ros_orchestrator import main as run_trials
from puppet_graph.bag import read_bag
from tracking_learner.assessment import rms_error

ROOT = Path(__file__).resolve().parents[1]
TRIALS = ROOT / 'data/mocap/hdm05/amc/rotateArmsBothBackward1Reps'
AMC = TRIALS / 'HDM_bk_rotateArmsBothBackward1Reps_006_120.amc'
TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
ITERATIONS = 2


def run_robot_graph(out: Path, domain: int, rate_scale: float) -> list[Path]:
    """``run_trials`` of the trial, ITERATIONS times, at ``rate_scale``; the bags."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv('ROS_DOMAIN_ID', str(domain))
        code = run_trials(
            ['--trials', str(AMC), '--iterations', str(ITERATIONS - 1), '--out', str(out)]
            + ['--rate-scale', str(rate_scale)]
        )
    assert code == 0, '\n'.join(p.read_text()[-2000:] for p in (out / 'logs').glob('*.log'))
    run = json.loads((out / 'run.json').read_text())
    assert set(run['exit_codes'].values()) == {0}, run['exit_codes']
    return [out / 'bags' / f'{AMC.stem}_iter{k}' for k in range(ITERATIONS)]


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
    assert rms[1] <= rms[0] / 3, rms  # the learned feedforward, one iteration later
