"""The comparison of several runs' style matrices (the demo's live and fidelity profiles) with
the feasible bound's: :func:`puppet_bringup.report.compare_runs`, ``comparison_table`` and
``write_comparison``, on small summary.json-like inputs."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np
import pytest

os.environ.setdefault('MUJOCO_GL', 'osmesa')
os.environ.setdefault('PYOPENGL_PLATFORM', 'osmesa')

from puppet_bringup import report  # noqa: E402

MOTIONS = ('motA', 'motB')
TAKES = (('bd', '001'), ('bd', '002'), ('bk', '003'), ('bk', '004'))


def _labels(motion: str) -> list[str]:
    return [f'HDM_{p}_{motion}_{t}_120' for p, t in TAKES]


def _block(missed_rows: tuple[int, ...] = ()) -> np.ndarray:
    """4 × 4: diagonal 1, other entries 5; a missed row has an off-diagonal entry of 0.5
    (the next trial's), so its diagonal is not the smallest."""
    e = np.full((4, 4), 5.0)
    np.fill_diagonal(e, 1.0)
    for a in missed_rows:
        e[a, (a + 1) % 4] = 0.5
    return e


def _summary(missed: dict[str, tuple[int, ...]]) -> dict[str, Any]:
    """A report summary of two motions (4 trials each); cross-motion entries are large."""
    labels = [a for m in MOTIONS for a in _labels(m)]
    matrix = np.full((8, 8), 50.0)
    for i, motion in enumerate(MOTIONS):
        matrix[4 * i : 4 * i + 4, 4 * i : 4 * i + 4] = _block(missed.get(motion, ()))
    return {
        'source': 'test',
        'labels': labels,
        'motions': [report.motion_of(a) for a in labels],
        'performers': [report.performer_of(a) for a in labels],
        'performer_regex': report.DEFAULT_PERFORMER_REGEX,
        'matrix': matrix.tolist(),
    }


@pytest.fixture
def summaries() -> dict[str, dict[str, Any]]:
    return {'fidelity': _summary({}), 'live': _summary({'motA': (2,), 'motB': (0,)})}


@pytest.fixture
def bounds() -> dict[str, dict[str, Any]]:
    """motA: the bound has every row (the style bar applies); motB: it misses row 3."""
    return {
        'motA': {'labels': _labels('motA'), 'matrix': _block().tolist()},
        'motB': {'labels': _labels('motB'), 'matrix': _block((3,)).tolist()},
    }


def test_motion_block_is_the_motions_part_of_the_matrix(
    summaries: dict[str, dict[str, Any]],
) -> None:
    block = report.motion_block(summaries['live'], 'motB')
    assert block['labels'] == _labels('motB')
    assert block['short_labels'] == ['bd/001', 'bd/002', 'bk/003', 'bk/004']
    assert np.array_equal(block['matrix'], _block((0,)))
    assert block['rows'] == 4
    assert block['diagonal_smallest_rows'] == 3
    assert block['mean_diagonal'] == pytest.approx(1.0)
    with pytest.raises(report.ReportError, match='motC'):
        report.motion_block(summaries['live'], 'motC')


def test_compare_runs_counts_each_run_and_the_bound_and_says_where_the_bar_applies(
    summaries: dict[str, dict[str, Any]], bounds: dict[str, dict[str, Any]]
) -> None:
    comparison = report.compare_runs(summaries, bounds)
    assert list(comparison) == ['motA', 'motB']
    a, b = comparison['motA'], comparison['motB']
    assert a['runs']['fidelity']['diagonal_smallest_rows'] == 4
    assert a['runs']['live']['diagonal_smallest_rows'] == 3
    assert a['bound']['diagonal_smallest_rows'] == 4
    assert a['required'] is True
    assert a['holds'] == {'fidelity': True, 'live': False}
    assert b['bound']['diagonal_smallest_rows'] == 3
    assert b['required'] is False
    # without a bound the bar is undecided
    assert report.compare_runs(summaries)['motA']['required'] is None


def test_the_side_by_side_table(
    summaries: dict[str, dict[str, Any]], bounds: dict[str, dict[str, Any]]
) -> None:
    table = report.comparison_table(report.compare_runs(summaries, bounds))
    assert table == [
        ['motion', 'live', 'fidelity', 'feasible bound', 'style bar'],
        ['motA', '3 of 4', '4 of 4', '4 of 4', 'does not hold: live'],
        ['motB', '3 of 4', '4 of 4', '3 of 4', 'not required (bound below every row)'],
    ]
    both_hold = report.comparison_table(
        report.compare_runs({'fidelity': summaries['fidelity']}, bounds)
    )
    assert both_hold[1] == ['motA', '4 of 4', '4 of 4', 'holds']


def test_a_run_without_a_motion_shows_a_dash(
    summaries: dict[str, dict[str, Any]],
) -> None:
    only_a = _summary({})
    keep = [i for i, m in enumerate(only_a['motions']) if m == 'motA']
    only_a = {
        **only_a,
        'labels': [only_a['labels'][i] for i in keep],
        'motions': ['motA'] * 4,
        'performers': [only_a['performers'][i] for i in keep],
        'matrix': _block().tolist(),
    }
    table = report.comparison_table(report.compare_runs({'live': summaries['live'], 'x': only_a}))
    assert table[2] == ['motB', '3 of 4', '–', '–', 'no bound']


def test_two_robots_side_by_side_each_against_its_own_bound(
    summaries: dict[str, dict[str, Any]], bounds: dict[str, dict[str, Any]]
) -> None:
    # the second robot: every run keeps every row, and its bound too (so its bar applies)
    other = {'live': _summary({}), 'fidelity': _summary({})}
    its_bounds = {m: {'labels': _labels(m), 'matrix': _block().tolist()} for m in MOTIONS}
    comparisons = report.compare_robots(
        {'db': summaries, 'g1': other}, {'db': bounds, 'g1': its_bounds}
    )
    assert comparisons['db']['motB']['required'] is False
    assert comparisons['g1']['motB']['required'] is True
    assert report.robots_table(comparisons) == [
        ['robot', 'motion', 'live', 'fidelity', 'feasible bound', 'style bar'],
        ['db', 'motA', '3 of 4', '4 of 4', '4 of 4', 'does not hold: live'],
        ['g1', 'motA', '4 of 4', '4 of 4', '4 of 4', 'holds'],
        ['db', 'motB', '3 of 4', '4 of 4', '3 of 4', 'not required (bound below every row)'],
        ['g1', 'motB', '4 of 4', '4 of 4', '4 of 4', 'holds'],
    ]


def test_the_comparison_page_with_and_without_the_bench_curve(
    tmp_path: Path, summaries: dict[str, dict[str, Any]], bounds: dict[str, dict[str, Any]]
) -> None:
    out = tmp_path / 'compare'
    runs, robot_bounds = {'db': summaries}, {'db': bounds}
    links = {'db': {'live': '../db/live/index.html'}}
    index = report.write_comparison(runs, out, robot_bounds, {}, links)
    page = index.read_text()
    assert 'Not drawn' in page and not (out / 'fidelity_vs_budget.png').exists()
    assert page.count('<h4>') == 6  # per motion: live, fidelity, bound
    assert 'does not hold: live' in page and '../db/live/index.html' in page
    saved = json.loads((out / 'comparison.json').read_text())
    assert saved['db']['motA']['holds'] == {'fidelity': True, 'live': False}

    bench = {
        'fidelity_vs_budget': {'0': 0.2, '50': 0.1, '150': 0.05, '750': 0.02},
        'ruckig_fidelity_rms_rad': 0.15,
    }
    page = report.write_comparison(runs, out, robot_bounds, bench).read_text()
    png = out / 'fidelity_vs_budget.png'
    assert png.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    assert 'Not drawn' not in page and 'fidelity_vs_budget.png' in page
    # the curve without Ruckig's point is not drawn, and a stale figure goes
    report.write_comparison(runs, out, robot_bounds, {'fidelity_vs_budget': {'0': 0.2}})
    assert not png.exists()
    # two robots: each motion's matrices robot by robot, each with its own bound
    page = report.write_comparison(
        {'db': summaries, 'g1': summaries}, out, robot_bounds
    ).read_text()
    assert page.count('<h4>') == 6 + 4  # g1 has no bound
    assert page.count('<h3>g1</h3>') == 2
