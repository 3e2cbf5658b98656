"""``run_trials --plant-mismatch realistic`` (issue 18): the graph's simulator runs the
mismatched plant (its log says so), the learner keeps the description and identifies the
plant's lag from each trial in the node (30 ms: it logs 25-35 ms where it states 20), and the
second play tracks better than the first."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from puppet_bringup.ros_orchestrator import main as run_trials

ROOT = Path(__file__).resolve().parents[1]
AMC = ROOT / 'data/mocap/hdm05/amc/throwBasketball/HDM_bd_throwBasketball_001_120.amc'


def test_the_graph_learns_on_the_realistic_plant(
    tmp_path: Path, ros_domain: int, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv('ROS_DOMAIN_ID', str(ros_domain))
    out = tmp_path / 'run'
    args = ['--trials', str(AMC), '--iterations', '1', '--out', str(out), '--rate-scale', 'inf']
    assert run_trials([*args, '--plant-mismatch', 'realistic']) == 0
    assert 'plant realistic' in (out / 'logs' / 'db_sim.log').read_text()
    lags = re.findall(r'actuator lag ([\d.]+) ms', (out / 'logs' / 'learner.log').read_text())
    assert len(lags) == 2 and all(25.0 < float(lag) < 35.0 for lag in lags), lags
    (rms,) = json.loads((out / 'run.json').read_text())['rms_rad'].values()
    assert rms[1] < rms[0] / 2, rms
