"""A recorded bag through the launched graph, as a ``launch_pytest`` test (issue 17, item 5):
``puppet.launch.py source:=bag mode:=lockstep`` under ROS 2's real ``launch``, started by
``launch_pytest``'s own fixture machinery; the bag is the reference bag of a first iteration
(``bags/reference``); while the graph runs, a test waits for the recorder to close the trial's
bag; after the launch has shut down, every stage's recorded frames equal the reference's
(positions, velocities, efforts: lockstep mode is deterministic), and the learner saved what
it learned.

``launch``, ``launch_pytest`` and ``launch_ros`` are not on PyPI: ``make setup`` installs them
from ``../shared/wheels`` (ROS 2 Jazzy's own, built from source) where that folder exists, and
builds ``launch_ros``'s ``composition_interfaces`` in ``interfaces/``; without them this test
skips. ``launch_pytest`` 3.4.3 needs pytest < 8.4 (``requirements.txt`` pins 8.3.5).
"""

from __future__ import annotations

import asyncio
import time
from pathlib import Path

import pytest
from graph_helpers import assert_same_stage_frames
from launch_fixtures import graph_launch, launch_domain

launch_pytest = pytest.importorskip('launch_pytest', reason='../shared/wheels not installed')
pytest.importorskip('launch_ros', reason='launch_ros (and composition_interfaces) not installed')

from launch import LaunchDescription  # noqa: E402

from puppet_graph.bag import bag_closed  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = ROOT / 'bags' / 'reference' / 'HDM_bd_rotateArmsBothBackward1Reps_001_120_iter0'

out = launch_domain('launched_bag')


@launch_pytest.fixture(scope='module')
def graph(out: Path) -> LaunchDescription:
    return graph_launch(out, {'source': 'bag', 'bag': str(REFERENCE), 'mode': 'lockstep'})


@pytest.mark.launch(fixture=graph)
async def test_the_launched_graph_records_the_replayed_trial(out: Path) -> None:
    bag = out / 'bags' / REFERENCE.name
    deadline = time.monotonic() + 120.0
    while not bag_closed(bag):
        assert time.monotonic() < deadline, f'{bag} not closed after 120 s'
        await asyncio.sleep(0.5)


@pytest.mark.launch(fixture=graph, shutdown=True)
def test_every_stage_reproduces_the_reference_and_the_learner_saved(out: Path) -> None:
    assert_same_stage_frames(REFERENCE, out / 'bags' / REFERENCE.name)
    assert list((out / 'feedforward').iterdir()), 'the learner saved nothing'
