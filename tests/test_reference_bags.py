"""The recorded reference bags (``bags/reference``) replayed through a fresh graph.

launch_testing style: ``run_trials`` starts every node of the graph as its own process with
the shipped parameter files; each reference bag's human topics and trial events are fed back
with ``bag_replay``, in the order they were recorded; what the graph records is compared
with the reference stage by stage. Lockstep mode is deterministic, so every stage must give
exactly the recorded frames (positions, velocities, efforts), the learned feedforward
included; every process must exit 0.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from graph_helpers import assert_same_stage_frames

from puppet_bringup.ros_orchestrator import main

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = ROOT / 'bags' / 'reference'
BAGS = sorted(p for p in REFERENCE.iterdir() if (p / 'metadata.yaml').exists())


@pytest.fixture(scope='module')
def rerun(tmp_path_factory: pytest.TempPathFactory) -> Path:
    from domain_coordinator import domain_id

    out = tmp_path_factory.mktemp('rerun')
    with domain_id() as domain, pytest.MonkeyPatch.context() as patch:
        patch.setenv('ROS_DOMAIN_ID', str(domain))
        code = main(['--trials', *map(str, BAGS), '--out', str(out), '--rate-scale', 'inf'])
    run = json.loads((out / 'run.json').read_text())
    assert code == 0, (out / 'logs').iterdir()
    assert set(run['exit_codes'].values()) == {0}, run['exit_codes']
    return out


def test_there_are_reference_bags() -> None:
    assert len(BAGS) == 4


@pytest.mark.parametrize('bag', [b.name for b in BAGS])
def test_every_stage_reproduces_the_reference(rerun: Path, bag: str) -> None:
    assert_same_stage_frames(REFERENCE / bag, rerun / 'bags' / bag)


def test_learning_is_in_the_reference() -> None:
    run = json.loads((REFERENCE / 'run.json').read_text())
    for label, rms in run['rms_rad'].items():
        assert rms[1] <= rms[0] / 3, (label, rms)
