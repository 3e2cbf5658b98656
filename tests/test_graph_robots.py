"""The whole graph on the other robots: ``run_trials --robot g1`` and ``--robot h1`` (every node
its own process, real DDS, lockstep) on a real HDM05 take, then the report of its bags (issue
16). The H1 is the third robot, added as data only (its URDF, robot YAML and robot map).

Every node takes the robot by name (``robot`` parameter): the IK its map, the filters its
limits, ``db_sim`` MuJoCo of the robot's own MJCF, the learner its model and its 5 ms lag. The
bags carry the robot's joints and its URDF; every command is inside its position, velocity and
acceleration limits; the learner learns (measured, rms over the robot's joints: G1 0.0434,
0.0141, 0.0092 rad on this take; H1 0.0327, 0.0086, 0.0081); the report finds the robot from
the bags' joints.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from rosbags.typesys import Stores, get_typestore

from humanoid_description.files import robot_files
from humanoid_description.limits import limit_arrays, load_limits
from humanoid_description.robot_yaml import robot_config
from puppet_bringup.report import make_report
from puppet_bringup.ros_orchestrator import main as run_trials
from puppet_graph.bag import read_bag
from tracking_learner.assessment import rms_error

ROOT = Path(__file__).resolve().parents[1]
AMC = ROOT / 'data/mocap/hdm05/amc/throwBasketball/HDM_bd_throwBasketball_001_120.amc'
TYPESTORE = get_typestore(Stores.ROS2_JAZZY)


def _topic(bag: Path, topic: str) -> list:
    return [
        TYPESTORE.deserialize_cdr(m.data, m.msgtype) for m in read_bag(bag) if m.topic == topic
    ]


@pytest.fixture(scope='module', params=['g1', 'h1'])
def run(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> Path:
    from domain_coordinator import domain_id

    robot = request.param
    out = tmp_path_factory.mktemp(robot)
    with domain_id() as domain, pytest.MonkeyPatch.context() as patch:
        patch.setenv('ROS_DOMAIN_ID', str(domain))
        code = run_trials(
            ['--trials', str(AMC), '--iterations', '2', '--robot', robot, '--out', str(out)]
        )
    assert code == 0, '\n'.join(p.read_text()[-2000:] for p in (out / 'logs').glob('*.log'))
    assert json.loads((out / 'run.json').read_text())['robot'] == robot
    return out


def _robot(run: Path) -> str:
    return str(json.loads((run / 'run.json').read_text())['robot'])


def test_the_robot_runs_the_graph_inside_its_limits_and_learns(run: Path) -> None:
    robot_name = _robot(run)
    urdf, config = robot_files(robot_name)
    limits = load_limits(urdf, config_path=config)
    rms = []
    for k in range(3):
        bag = run / 'bags' / f'{AMC.stem}_iter{k}'
        commands = _topic(bag, '/limits/velocity/joint_states')
        robot = _topic(bag, '/db/joint_states')
        names = tuple(commands[0].name)
        assert names == tuple(limits) and tuple(robot[0].name) == names
        arrays = limit_arrays(limits, names)
        q = np.array([m.position for m in commands])
        assert (q >= arrays.min_position).all() and (q <= arrays.max_position).all()
        rate = 120.0
        step = np.diff(q, axis=0) * rate
        assert (np.abs(step) <= arrays.max_velocity * (1 + 1e-9)).all()
        assert (np.abs(np.diff(step, axis=0)) * rate <= arrays.acceleration * (1 + 1e-6)).all()
        executed = np.array([m.position for m in robot])
        rms.append(rms_error(q, executed))
    description = _topic(run / 'bags' / f'{AMC.stem}_iter0', '/robot_description')
    assert f'<robot name="unitree_{robot_name}">' in description[0].data
    print(f'{robot_name}: rms {[round(float(r), 4) for r in rms]} rad')
    assert rms[2] <= rms[0] / 3 and rms[1] < rms[0], rms


def test_the_report_reads_the_run(run: Path) -> None:
    report = make_report(run)
    assert report.summary['joints'][0] == robot_config(_robot(run)).assessment_joints[0]
    assert (run / 'report' / f'filmstrip_{AMC.stem}.png').is_file()
