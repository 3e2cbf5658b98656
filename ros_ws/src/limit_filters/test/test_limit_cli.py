"""``limit IN.npz --out OUT.npz``: a good trial in, both stages out; bad input, exit 2."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from limit_test_helpers import assert_inside, assert_speed

from limit_filters.limit_cli import main


@pytest.fixture
def trial(tmp_path: Path, arm_trials) -> tuple[Path, tuple[str, ...], np.ndarray, np.ndarray]:
    _, names, t, q = next(trial for trial in arm_trials if trial[0].startswith('HDM_bd_throw'))
    path = tmp_path / 'retarget.npz'
    np.savez(path, names=np.array(names), t=t, q=q, solution_track=np.zeros(len(t)))
    return path, names, t, q


def run(args: list[str], capsys) -> tuple[int, str, str]:
    code = main(args)
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_a_good_trial(trial, tmp_path, capsys, robot) -> None:
    path, names, t, q = trial
    out = tmp_path / 'out' / 'limited.npz'
    code, stdout, stderr = run([str(path), '--out', str(out)], capsys)
    assert code == 0, stderr
    assert str(out) in stdout and stderr == ''
    with np.load(out) as data:
        assert tuple(data['names']) == names
        assert np.array_equal(data['t'], t) and np.array_equal(data['q_ik'], q)
        limits = robot.limits.select(names)
        assert np.array_equal(data['min_position'], limits.min_position)
        assert np.array_equal(data['max_position'], limits.max_position)
        assert np.array_equal(data['max_velocity'], limits.max_velocity)
        for key in ('q_position', 'q_velocity'):
            assert data[key].shape == q.shape
            assert_inside(data[key], limits.min_position, limits.max_position)
        assert_speed(data['q_velocity'], limits.max_velocity / 120.0)
        assert float(data['rate_hz']) == pytest.approx(120.0)
        assert data['position_segments'].sum() > 0 and data['velocity_saturated'].sum() > 0
        assert tuple(data['modes']) == ('local',) * len(names)
        for key in ('position_clamped', 'velocity_clamped', 'position_pivots_clipped'):
            assert data[key].shape == (len(names),)


def test_modes_and_options(trial, tmp_path, capsys) -> None:
    path, names, _, q = trial
    out = tmp_path / 'coupled.npz'
    args = [str(path), '--out', str(out), '--mode', 'coupled', '--joint-mode', 'L_EB=clamp']
    code, _, stderr = run([*args, '--margin', '0.5', '--k-s', '0.1'], capsys)
    assert code == 0, stderr
    with np.load(out) as data:
        modes = dict(zip(data['names'], data['modes'], strict=True))
        assert modes['L_EB'] == 'clamp' and modes['L_SFE'] == 'coupled'
        assert np.all(data['k_s'] == 0.1) and float(data['margin']) == 0.5
        eb = list(names).index('L_EB')
        lo, hi = data['min_position'][eb], data['max_position'][eb]
        assert np.array_equal(data['q_position'][:, eb], np.clip(q[:, eb], lo, hi))


def write(tmp_path: Path, **arrays: object) -> Path:
    path = tmp_path / 'bad.npz'
    np.savez(path, **arrays)  # type: ignore[arg-type]
    return path


GOOD_NAMES = np.array(['L_SFE', 'L_EB'])
GOOD_T = np.arange(5) / 120.0
GOOD_Q = np.zeros((5, 2))


@pytest.mark.parametrize(
    ('arrays', 'message'),
    [
        ({'names': GOOD_NAMES, 't': GOOD_T}, "missing key 'q'"),
        ({'t': GOOD_T, 'q': GOOD_Q}, "missing key 'names'"),
        (
            {'names': GOOD_NAMES, 't': GOOD_T, 'q': np.where(np.eye(5, 2) > 0, np.nan, 0.0)},
            'q: not finite at frame 0, joint L_SFE',
        ),
        ({'names': GOOD_NAMES, 't': GOOD_T, 'q': np.zeros((5, 3))}, 'q: expected shape (N, 2)'),
        ({'names': GOOD_NAMES, 't': GOOD_T[:4], 'q': GOOD_Q}, 't: expected shape (5,)'),
        ({'names': GOOD_NAMES, 't': GOOD_T[::-1], 'q': GOOD_Q}, 't: frame 1 is not after'),
        (
            {'names': GOOD_NAMES, 't': np.array([0, 1, 2, 3, 10]) / 120, 'q': GOOD_Q},
            't: frames are not evenly spaced',
        ),
        ({'names': np.array(['L_SFE', 'X_Y']), 't': GOOD_T, 'q': GOOD_Q}, "no joint named 'X_Y'"),
        ({'names': np.array([1, 2]), 't': GOOD_T, 'q': GOOD_Q}, 'names: expected a 1-D array'),
    ],
)
def test_bad_input_exits_2_with_a_located_message(tmp_path, capsys, arrays, message) -> None:
    path = write(tmp_path, **arrays)
    code, stdout, stderr = run([str(path), '--out', str(tmp_path / 'o.npz')], capsys)
    assert code == 2
    assert stderr.startswith(f'{path}: ') and message in stderr, stderr
    assert 'Traceback' not in stderr and stderr.count('\n') == 1
    assert not (tmp_path / 'o.npz').exists()


def test_missing_and_unreadable_files(tmp_path, capsys) -> None:
    missing = tmp_path / 'none.npz'
    code, _, stderr = run([str(missing), '--out', str(tmp_path / 'o.npz')], capsys)
    assert code == 2 and stderr.strip() == f'{missing}: no such file'
    junk = tmp_path / 'junk.npz'
    junk.write_text('not a zip')
    code, _, stderr = run([str(junk), '--out', str(tmp_path / 'o.npz')], capsys)
    assert code == 2 and stderr.startswith(f'{junk}: not a readable npz file')


@pytest.mark.parametrize(
    ('extra', 'message'),
    [
        (['--margin', '-1'], 'limit: margin: expected a finite number >= 0'),
        (['--mode', 'shrink'], 'limit: --mode: expected one of'),
        (['--joint-mode', 'L_EB'], 'limit: --joint-mode: expected JOINT=MODE'),
        (['--k-s', '0.9'], 'limit: k_s.L_SFE: 0.9 makes the filter unstable'),
    ],
)
def test_bad_options_exit_2(tmp_path, capsys, extra, message) -> None:
    path = write(tmp_path, names=GOOD_NAMES, t=GOOD_T, q=GOOD_Q)
    code, _, stderr = run([str(path), '--out', str(tmp_path / 'o.npz'), *extra], capsys)
    assert code == 2 and message in stderr, stderr


def test_a_bad_robot_description_names_its_file(tmp_path, capsys) -> None:
    path = write(tmp_path, names=GOOD_NAMES, t=GOOD_T, q=GOOD_Q)
    urdf = tmp_path / 'robot.urdf'
    urdf.write_text('<robot name="r"><joint name="j" type="revolute"></robot>')
    code, _, stderr = run(
        [str(path), '--out', str(tmp_path / 'o.npz'), '--robot-urdf', str(urdf)], capsys
    )
    assert code == 2 and stderr.startswith(f'{urdf}:'), stderr
