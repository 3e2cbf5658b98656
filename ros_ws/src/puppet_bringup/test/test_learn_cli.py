"""The ``learn`` command (``learn_cli.main``) on one HDM05 trial: its output and its errors."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from limit_filters.sample_input import hdm05_trials
from puppet_bringup.learn_cli import main
from tracking_learner.learning_params import learning_options

ARRAYS_PER_FRAME = (
    'q_ik',
    'desired',
    'desired_velocity',
    'executed',
    'executed_velocity',
    'effort',
    'feedforward',
)


@pytest.fixture(scope='module')
def trial_file() -> Path:
    trials = hdm05_trials()
    assert trials, 'the HDM05 trials are missing from data/mocap/hdm05/amc'
    return min(trials, key=lambda path: path.stat().st_size)  # the shortest, for speed


@pytest.fixture(scope='module')
def run(trial_file: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp('learn') / 'out'  # not there yet: the command makes it
    assert main([str(trial_file), '--iterations', '3', '--out', str(out)]) == 0
    return out


def test_writes_one_npz_per_iteration(run: Path) -> None:
    assert sorted(p.name for p in run.glob('iteration_*.npz')) == [
        f'iteration_{k}.npz' for k in range(3)
    ]
    summary = json.loads((run / 'summary.json').read_text())
    frames, names = summary['frames'], summary['names']
    for k in range(3):
        with np.load(run / f'iteration_{k}.npz') as data:
            assert set(data.files) == {'names', 't', *ARRAYS_PER_FRAME}
            assert data['names'].tolist() == names
            assert data['t'].shape == (frames,)
            np.testing.assert_allclose(np.diff(data['t']), 1 / summary['rate_hz'])
            for key in ARRAYS_PER_FRAME:
                assert data[key].shape == (frames, len(names)), key
                assert np.isfinite(data[key]).all(), key
            if k == 0:
                assert not data['feedforward'].any()  # the first iteration runs without
            else:
                assert data['feedforward'].any()
    with np.load(run / 'iteration_0.npz') as a, np.load(run / 'iteration_2.npz') as b:
        assert np.array_equal(a['desired'], b['desired'])  # the same command every time


def test_summary(run: Path, trial_file: Path, capsys: pytest.CaptureFixture[str]) -> None:
    summary = json.loads((run / 'summary.json').read_text())
    assert summary['trial'] == trial_file.stem
    assert summary['rate_hz'] == 120.0
    assert len(summary['names']) == 20
    assert summary['assessment_joints'] == [
        'L_SFE',
        'L_SAA',
        'L_HR',
        'L_EB',
        'R_SFE',
        'R_SAA',
        'R_HR',
        'R_EB',
    ]
    for key in ('rms_rad', 'rms_rad_eight'):
        assert len(summary[key]) == 3
        assert all(isinstance(v, float) and v > 0 for v in summary[key])
        assert summary[key][2] < summary[key][0]  # it learned
    assert len(summary['lag_ms']) == 3
    for lags in summary['lag_ms']:
        assert len(lags) == 20
        assert all(v is None or isinstance(v, float) for v in lags)
    assert summary['options'] == learning_options().__dict__  # the shipped learner.yaml
    assert summary['wall_s'] > 0
    # the rms agrees with the arrays it was computed from
    with np.load(run / 'iteration_1.npz') as data:
        rms = np.sqrt(np.mean((data['desired'] - data['executed']) ** 2))
    assert summary['rms_rad'][1] == pytest.approx(rms)


def test_paper_rule(trial_file: Path, tmp_path: Path) -> None:
    assert (
        main([str(trial_file), '--iterations', '1', '--paper-rule', '--out', str(tmp_path)]) == 0
    )
    summary = json.loads((tmp_path / 'summary.json').read_text())
    assert summary['options'] == {
        'gain': 1.0,
        'lowpass_hz': 0.0,
        'actuator_lag_s': 0.0,
        'model_gain': 0.0,
        'identify_lag': False,
    }
    assert len(summary['rms_rad']) == 1


def one_line_error(capsys: pytest.CaptureFixture[str]) -> str:
    captured = capsys.readouterr()
    assert captured.out == ''
    lines = captured.err.splitlines()
    assert len(lines) == 1, captured.err
    return lines[0]


def test_missing_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    missing = tmp_path / 'nothing_here.amc'
    assert main([str(missing), '--out', str(tmp_path / 'out')]) == 2
    line = one_line_error(capsys)
    assert line.startswith('learn: ')
    assert str(missing) in line
    assert not (tmp_path / 'out').exists()


@pytest.mark.parametrize('iterations', ['0', '-2'])
def test_iterations_must_be_positive(
    trial_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str], iterations: str
) -> None:
    code = main([str(trial_file), '--iterations', iterations, '--out', str(tmp_path / 'o')])
    assert code == 2
    line = one_line_error(capsys)
    assert '--iterations' in line and iterations in line


def test_params_with_a_wrong_type(
    trial_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    params = tmp_path / 'learner.yaml'
    params.write_text(
        'learner:\n  ros__parameters:\n'
        "    gain: 'x'\n    lowpass_hz: 5.0\n    actuator_lag_s: 0.02\n    model_gain: 1.0\n"
    )
    code = main([str(trial_file), '--params', str(params), '--out', str(tmp_path / 'o')])
    assert code == 2
    line = one_line_error(capsys)
    assert str(params) in line and 'gain' in line
    assert not (tmp_path / 'o').exists()


@pytest.mark.parametrize(
    ('text', 'words'),
    [
        ('learner:\n  ros__parameters:\n    gain: 0.5\n', ['lowpass_hz', 'missing']),
        (
            'learner:\n  ros__parameters:\n    gain: 3.0\n    lowpass_hz: 5.0\n'
            '    actuator_lag_s: 0.02\n    model_gain: 1.0\n',
            ['gain', '0 < gain < 2'],
        ),
        ('other: {}\n', ['learner.ros__parameters']),
        ('learner:\n', ['learner.ros__parameters']),
        ('learner: 5\n', ['learner.ros__parameters']),
        ('learner: [\n', ['not valid YAML']),
    ],
)
def test_bad_params_files(
    trial_file: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    text: str,
    words: list[str],
) -> None:
    params = tmp_path / 'learner.yaml'
    params.write_text(text)
    code = main([str(trial_file), '--params', str(params), '--out', str(tmp_path / 'o')])
    assert code == 2
    line = one_line_error(capsys)
    assert str(params) in line
    for word in words:
        assert word in line


def test_missing_params_file(
    trial_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    params = tmp_path / 'nope.yaml'
    code = main([str(trial_file), '--params', str(params), '--out', str(tmp_path / 'o')])
    assert code == 2
    line = one_line_error(capsys)
    assert str(params) in line and 'no such file' in line
