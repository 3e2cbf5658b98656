"""``run_trials`` refuses an output folder that holds an earlier run's results (no ROS started)."""

from __future__ import annotations

from pathlib import Path

import pytest

from puppet_bringup.ros_orchestrator import main

ROOT = Path(__file__).resolve().parents[4]
AMC = ROOT / 'data/mocap/hdm05/amc/throwBasketball/HDM_tr_throwBasketball_012_120.amc'


@pytest.mark.parametrize('folder', ['bags', 'feedforward'])
def test_an_earlier_runs_files_are_refused(
    tmp_path: Path, folder: str, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / folder).mkdir()
    (tmp_path / folder / 'HDM_tr_throwBasketball_012_120_1.npz').write_bytes(b'')
    assert main(['--trials', str(AMC), '--out', str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert f'{tmp_path / folder} holds files of an earlier run' in err


def test_an_unknown_plant_mismatch_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code = main(['--trials', str(AMC), '--out', str(tmp_path), '--plant-mismatch', 'heavy'])
    assert code == 2
    assert "--plant-mismatch: plant mismatch 'heavy'" in capsys.readouterr().err
