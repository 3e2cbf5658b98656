"""``puppet.launch.py`` under ROS 2's real ``launch`` (issue 17, item 5), as a ``launch_pytest``
test: the whole graph started from the launch file with ``iterations:=2``; while it runs, a test
waits for both iterations' bags to be closed; after the launch has shut down, what it recorded
is read: each iteration's bag holds its own frames, and iteration 1 ran on the feedforward
learned from iteration 0.

``launch``, ``launch_pytest`` and ``launch_ros`` are not on PyPI: ``make setup`` installs them
from ``../shared/wheels`` (ROS 2 Jazzy's own, built from source) where that folder exists, and
builds ``launch_ros``'s ``composition_interfaces`` in ``interfaces/``; without them this test
skips. ``launch_pytest`` 3.4.3 needs pytest < 8.4 (``requirements.txt`` pins 8.3.5).

Before (found with this test): under the real ``launch`` the replay played iteration 1 half a
second after sending iteration 0, while the lockstep graph was still executing it (the chain's
lookahead, and a second's wait of the simulator for a first feedforward lost before the
learner's writer had matched it), so the learner saw 247 of iteration 0's 281 frames and learned
nothing from it. Now the launched replay starts 2 s after its subscribers match, as
``run_trials`` waits after the graph is up, and in lockstep waits for the robot's state to
reach each iteration's last frame (``wait_for_robot``) before the next.
"""

from __future__ import annotations

import asyncio
import time
from pathlib import Path

import numpy as np
import pytest
from launch_fixtures import graph_launch, launch_domain

launch_pytest = pytest.importorskip('launch_pytest', reason='../shared/wheels not installed')
pytest.importorskip('launch_ros', reason='launch_ros (and composition_interfaces) not installed')

from launch import LaunchDescription  # noqa: E402

from puppet_graph.bag import bag_closed, open_bag  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
AMC = ROOT / 'data/mocap/hdm05/amc/throwBasketball/HDM_bd_throwBasketball_001_120.amc'
BAGS = [f'{AMC.stem}_iter{k}' for k in range(2)]

out = launch_domain('launched_iterations')


@launch_pytest.fixture(scope='module')
def graph(out: Path) -> LaunchDescription:
    return graph_launch(out, {'file': str(AMC), 'iterations': '2'})


@pytest.mark.launch(fixture=graph)
async def test_both_iterations_are_recorded(out: Path) -> None:
    deadline = time.monotonic() + 150.0
    while not all(bag_closed(out / 'bags' / bag) for bag in BAGS):
        assert time.monotonic() < deadline, 'the bags were not closed after 150 s'
        await asyncio.sleep(0.5)
    await asyncio.sleep(2.0)  # the learner's last save after the last bag


@pytest.mark.launch(fixture=graph, shutdown=True)
def test_each_iteration_s_bag_holds_its_own_frames_and_iteration_0_is_learned_from(
    out: Path,
) -> None:
    robot_topic, human_topic, ff_topic = (
        '/db/joint_states',
        '/human/joint_states',
        '/feedforward/effort',
    )
    stamps, effort = [], []
    for bag in BAGS:
        checked = open_bag(out / 'bags' / bag, topics=(robot_topic, human_topic, ff_topic))
        got: dict[str, list] = {robot_topic: [], human_topic: [], ff_topic: []}
        for message, msg in zip(checked.messages, checked.decoded, strict=True):
            got[message.topic].append(msg)
        human = {m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in got[human_topic]}
        robot = [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in got[robot_topic]]
        assert len(human) == 281 and len(robot) == 281, (bag, len(human), len(robot))
        assert set(robot) == human, bag  # its own frames, none of the other iteration's
        stamps.append(human)
        effort.append(np.array([m.effort for m in got[ff_topic]]))
    assert not stamps[0] & stamps[1]
    # iteration 0 ran on zero feedforward; iteration 1 on what was learned from iteration 0
    assert np.abs(effort[0]).max() == 0.0
    assert np.abs(effort[1]).max() > 0.1
    assert list((out / 'feedforward').iterdir()), 'the learner saved nothing'
