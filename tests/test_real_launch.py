"""``puppet.launch.py`` under ROS 2's real ``launch`` (issue 17, item 5): the whole graph started
from the launch file with ``iterations:=2`` by ``launch.LaunchService`` (``launch_until.py``, a
process of its own), and what it recorded read afterwards.

``launch`` and ``launch_ros`` are not on PyPI: ``make setup`` installs them from
``../shared/wheels`` (ROS 2 Jazzy's own, built from source) where that folder exists, and builds
``launch_ros``'s ``composition_interfaces`` in ``interfaces/``; without them this test skips.
``launch_pytest`` 3.4.3 and ``launch_testing``'s pytest hooks do not load under the project's
pytest 9 (``pyproject.toml`` blocks them), so the test drives the launch service itself.

Before (found with this test): under the real ``launch`` the replay played iteration 1 half a
second after sending iteration 0, while the lockstep graph was still executing it (the chain's
lookahead, and a second's wait of the simulator for a first feedforward lost before the
learner's writer had matched it), so the learner saw 247 of iteration 0's 281 frames and learned
nothing from it. Now the launched replay starts 2 s after its subscribers match, as
``run_trials`` waits after the graph is up, and in lockstep waits for the robot's state to
reach each iteration's last frame (``wait_for_robot``) before the next.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip('launch', reason='ROS 2 launch: ../shared/wheels not installed')
pytest.importorskip('launch_ros', reason='launch_ros (and composition_interfaces) not installed')

from puppet_graph.bag import open_bag  # noqa: E402
from puppet_graph.files import package_file  # noqa: E402
from puppet_graph.processes import child_env  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
AMC = ROOT / 'data/mocap/hdm05/amc/throwBasketball/HDM_bd_throwBasketball_001_120.amc'


def test_each_iteration_s_bag_holds_its_own_frames_and_iteration_0_is_learned_from(
    tmp_path: Path, ros_domain: int
) -> None:
    bags = [tmp_path / 'bags' / f'{AMC.stem}_iter{k}' for k in range(2)]
    launch_file = package_file('puppet_bringup', 'launch/puppet.launch.py')
    arguments = [f'file:={AMC}', 'iterations:=2', f'output_dir:={tmp_path / "bags"}',
                 f'save_dir:={tmp_path / "feedforward"}']  # fmt: skip
    done = subprocess.run(
        [sys.executable, str(ROOT / 'tests' / 'launch_until.py'), str(launch_file), '150',
         *map(str, bags), '--', *arguments],
        env=child_env(ros_domain, {'ROS_LOG_DIR': str(tmp_path / 'ros_log')}),
        capture_output=True, text=True, timeout=240,
    )  # fmt: skip
    log = done.stdout + done.stderr
    assert done.returncode == 0, log[-3000:]
    assert 'learned from 281 of 281 frames' in log, log[-3000:]
    robot_topic, human_topic, ff_topic = (
        '/db/joint_states',
        '/human/joint_states',
        '/feedforward/effort',
    )
    stamps, effort = [], []
    for bag in bags:
        checked = open_bag(bag, topics=(robot_topic, human_topic, ff_topic))
        got: dict[str, list] = {robot_topic: [], human_topic: [], ff_topic: []}
        for message, msg in zip(checked.messages, checked.decoded, strict=True):
            got[message.topic].append(msg)
        human = {m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in got[human_topic]}
        robot = [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in got[robot_topic]]
        assert len(human) == 281 and len(robot) == 281, (bag.name, len(human), len(robot))
        assert set(robot) == human, bag.name  # its own frames, none of the other iteration's
        stamps.append(human)
        effort.append(np.array([m.effort for m in got[ff_topic]]))
    assert not stamps[0] & stamps[1]
    # iteration 0 ran on zero feedforward; iteration 1 on what was learned from iteration 0
    assert np.abs(effort[0]).max() == 0.0
    assert np.abs(effort[1]).max() > 0.1
