"""The ``report`` command (``report_cli.main``) on the reference bags, and its pure parts."""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path
from typing import Any

import numpy as np
import pytest

# offscreen rendering on the CPU, before anything imports mujoco (scripts/env.sh sets them)
os.environ.setdefault('MUJOCO_GL', 'osmesa')
os.environ.setdefault('PYOPENGL_PLATFORM', 'osmesa')

from puppet_bringup import report  # noqa: E402
from puppet_bringup.report_cli import main  # noqa: E402
from puppet_graph.bag import BagWriter, read_bag  # noqa: E402

ROOT = Path(__file__).resolve().parents[4]
REFERENCE = ROOT / 'bags' / 'reference'
EIGHT = ['L_SFE', 'L_SAA', 'L_HR', 'L_EB', 'R_SFE', 'R_SAA', 'R_HR', 'R_EB']
SUMMARY_KEYS = {
    'labels',
    'performers',
    'matrix',
    'diagonal_smallest_rows',
    'same_performer_nearest_rows',
    'rows_with_other_take',
    'rms_rad',
    'rms_rad_eight',
    'lag_ms',
    'iterations',
    'frames',
    'joints',
    'align',
}


@pytest.fixture(scope='module')
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A copy of the reference bags (a folder of bag folders), reported once."""
    out = tmp_path_factory.mktemp('report') / 'reference'
    shutil.copytree(REFERENCE, out)
    assert main([str(out)]) == 0
    return out


@pytest.fixture(scope='module')
def summary(run_dir: Path) -> dict[str, Any]:
    data: dict[str, Any] = json.loads((run_dir / 'report' / 'summary.json').read_text())
    return data


def _joint_states(bag: Path, topic: str) -> tuple[list[int], list[list[str]], np.ndarray]:
    """Stamps, names and positions of a topic, straight from the bag (sorted by stamp)."""
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    rows = []
    for message in read_bag(bag, topics=[topic]):
        msg = store.deserialize_cdr(message.data, message.msgtype)
        stamp = msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec
        rows.append((stamp, list(msg.name), list(msg.position)))
    rows.sort(key=lambda r: r[0])
    return [r[0] for r in rows], [r[1] for r in rows], np.array([r[2] for r in rows])


def _eight(bag: Path, topic: str) -> np.ndarray:
    _, names, positions = _joint_states(bag, topic)
    return np.array(
        [[p[n.index(j)] for j in EIGHT] for n, p in zip(names, positions, strict=True)]
    )


def test_summary_keys_and_shapes(summary: dict[str, Any]) -> None:
    assert SUMMARY_KEYS <= set(summary)
    labels = summary['labels']
    assert labels == [
        'HDM_bd_rotateArmsBothBackward1Reps_001_120',
        'HDM_bk_rotateArmsBothBackward1Reps_006_120',
    ]
    assert summary['performers'] == ['bd', 'bk']
    assert summary['joints'] == EIGHT
    assert summary['align'] == 'common'
    matrix = np.array(summary['matrix'])
    assert matrix.shape == (2, 2) and np.all(np.isfinite(matrix)) and np.all(matrix >= 0)
    for label in labels:
        assert summary['iterations'][label] == [0, 1]
        assert len(summary['rms_rad'][label]) == len(summary['rms_rad_eight'][label]) == 2
        assert len(summary['lag_ms'][label]) == 2
        assert all(set(lags) == set(EIGHT) for lags in summary['lag_ms'][label])
    assert summary['frames'] == {labels[0]: [92, 92], labels[1]: [125, 125]}
    # learning: the second iteration tracks better
    assert all(rms[1] < rms[0] for rms in summary['rms_rad'].values())


def test_rms_agrees_with_the_recorded_run(summary: dict[str, Any]) -> None:
    recorded = json.loads((REFERENCE / 'run.json').read_text())['rms_rad']
    for label, values in recorded.items():
        np.testing.assert_allclose(summary['rms_rad'][label], values, rtol=1e-9)


@pytest.mark.parametrize('cell', [(0, 1), (1, 1)])
def test_matrix_entry_recomputed_from_the_bags(
    summary: dict[str, Any], cell: tuple[int, int]
) -> None:
    a, b = cell
    labels = summary['labels']
    human = _eight(REFERENCE / f'{labels[a]}_iter1', '/retarget/joint_states')
    robot = _eight(REFERENCE / f'{labels[b]}_iter1', '/db/joint_states')
    n = min(len(human), len(robot))
    difference = np.angle(np.exp(1j * (human[:n] - robot[:n])))  # wrapped to a turn
    expected = 10 * np.mean(np.sum(difference**2, axis=1))
    assert summary['matrix'][a][b] == pytest.approx(expected, rel=1e-9)


def test_angle_differences_are_wrapped_to_a_turn() -> None:
    full_turn = np.array([[2 * np.pi + 0.1, -0.2]])
    np.testing.assert_allclose(report.angle_difference(full_turn, [[0.0, 0.1]]), [[0.1, -0.3]])
    assert report.pair_error(full_turn, [[0.1, -0.2]]) == pytest.approx(0.0, abs=1e-24)


def test_row_counts_match_the_matrix(summary: dict[str, Any]) -> None:
    matrix = np.array(summary['matrix'])
    diagonal = [bool(matrix[a, a] < np.delete(matrix[a], a).min()) for a in range(len(matrix))]
    assert summary['diagonal_smallest'] == diagonal
    assert summary['diagonal_smallest_rows'] == sum(diagonal)
    # two performers with one take each: no row has another take to be nearest
    assert summary['rows_with_other_take'] == 0
    assert summary['same_performer_nearest_rows'] == 0
    assert summary['same_performer_nearest'] == [None, None]


def test_row_counts_hand_made() -> None:
    matrix = [
        [1.0, 2.0, 3.0],  # diagonal smallest; nearest other: 1 (same performer)
        [4.0, 5.0, 0.5],  # diagonal not smallest; nearest other: 2 (another performer)
        [9.0, 1.0, 1.0],  # a tie with the diagonal: not strictly smallest
    ]
    counts = report.row_counts(matrix, ['p', 'p', 'q'])
    assert counts.diagonal_smallest == (True, False, False)
    assert counts.diagonal_smallest_rows == 1
    assert counts.same_performer_nearest == (True, False, None)
    assert counts.nearest_other == (1, 2, 1)
    assert counts.rows_with_other_take == 2
    assert counts.same_performer_nearest_rows == 1
    with pytest.raises(report.ReportError, match='shape'):
        report.row_counts(matrix, ['p', 'q'])


def test_performer_and_take_from_labels() -> None:
    label = 'HDM_bd_rotateArmsBothBackward1Reps_001_120'
    assert report.performer_of(label) == 'bd'
    assert report.take_of(label) == '001'
    assert report.short_label(label) == 'bd/001'
    assert report.performer_of('walk_03') == 'walk_03'  # no match: the label itself
    assert report.performer_of('subject7-walk', r'^subject(\d+)') == '7'
    assert report.performer_of('subject7-walk', r'^subject\d+') == 'subject7'


def test_dtw_alignment() -> None:
    t = np.linspace(0.0, 1.0, 100)[:, None]
    slow = np.sin(np.linspace(0.0, 2 * np.pi, 100))[:, None] * np.ones((1, 8))
    fast = np.sin(np.linspace(0.0, 2 * np.pi, 150))[:, None] * np.ones((1, 8))
    assert report.pair_error(slow, fast, 'dtw') < 0.01 * report.pair_error(slow, fast)
    other = slow + 0.3 * t
    assert report.pair_error(slow, other, 'dtw') <= report.pair_error(slow, other) + 1e-12
    assert report.pair_error(slow, slow, 'dtw') == pytest.approx(0.0, abs=1e-12)


def test_dtw_summary_on_the_reference(run_dir: Path, summary: dict[str, Any]) -> None:
    warped = report.summarize(report.load_run(run_dir), align='dtw')
    assert warped['align'] == 'dtw'
    # equal lengths on the diagonal: the warping path is never worse than frame by frame
    warped_diagonal = np.diag(np.array(warped['matrix']))
    assert np.all(warped_diagonal <= np.diag(np.array(summary['matrix'])) + 1e-9)
    assert np.all(warped_diagonal > 0)


def test_figures_and_page_are_written(run_dir: Path, summary: dict[str, Any]) -> None:
    out = run_dir / 'report'
    first = summary['labels'][0]
    expected = [
        'error_matrix.png',
        'rms_per_iteration.png',
        f'figure3_{first}.png',
        *(f'tracking_{label}.png' for label in summary['labels']),
        f'filmstrip_{first}.png',
    ]
    assert summary['figures'] == expected
    for name in expected:
        data = (out / name).read_bytes()
        assert data[:8] == b'\x89PNG\r\n\x1a\n', name
        assert len(data) > 15_000, name
    page = (out / 'index.html').read_text()
    for name in expected:
        assert f'src="{name}"' in page
    assert '/tmp' not in page.split('<h2>')[1]  # image links are relative
    assert report.counts_sentence(summary) in page.replace('&#x27;', "'")
    assert f'{summary["matrix"][0][1]:.2f}' in page


def test_filmstrip_robot_is_not_blank() -> None:
    trial = report.read_trial(REFERENCE / 'HDM_bd_rotateArmsBothBackward1Reps_001_120_iter1')
    frames = report.filmstrip_frames(trial)
    assert frames == [0, 40, 79]  # every 0.33 s at 120 Hz, 92 frames
    images = report.render_robot(trial.executed[frames], trial.joints)
    assert len(images) == 3
    for image in images:
        assert image.shape == (report.RENDER_HEIGHT, report.RENDER_WIDTH, 3)
        assert image.std() > 10  # not one colour
        assert (image.max(axis=2) > 0).mean() > 0.02  # the robot fills part of the picture
    assert np.abs(images[0].astype(float) - images[1].astype(float)).mean() > 0.1  # it moved
    segments, left = report.skeleton_segments(
        trial.human_description or '', trial.human_joints, trial.human[frames]
    )
    assert len(segments) == 3 and all(len(s) > 20 for s in segments)
    assert abs(np.linalg.norm(left) - 1) < 1e-9 and left[2] == 0


def test_no_bags_is_one_line_and_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / 'empty' / 'bags').mkdir(parents=True)
    assert main([str(tmp_path / 'empty')]) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and err.startswith('report: ') and 'no bags found' in err
    assert main([str(tmp_path / 'missing')]) == 2
    assert 'no such directory' in capsys.readouterr().err


def test_bag_without_a_topic_is_named(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    source = REFERENCE / 'HDM_bd_rotateArmsBothBackward1Reps_001_120_iter0'
    target = tmp_path / 'run' / 'bags' / source.name
    target.parent.mkdir(parents=True)
    with BagWriter(target) as writer:
        added: set[str] = set()
        for message in read_bag(source):
            if message.topic == '/db/joint_states':
                continue
            if message.topic not in added:
                writer.add_topic(message.topic, message.msgtype)
                added.add(message.topic)
            writer.write(message.topic, message.log_time_ns, message.data)
    assert main([str(tmp_path / 'run')]) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1
    assert source.name in err and '/db/joint_states' in err
    assert not (tmp_path / 'run' / 'report').exists()
