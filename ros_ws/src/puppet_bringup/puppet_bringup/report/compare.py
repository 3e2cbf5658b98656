"""Comparing runs (the demo's live and fidelity profiles, on one robot or several) against
each robot's feasible bound: the per-motion blocks, the comparison table, the
fidelity-vs-budget figure and the comparison page.
"""

from __future__ import annotations

import html
import json
import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
from matplotlib.figure import Figure

from .common import DEFAULT_PERFORMER_REGEX, ReportError
from .figures import _save
from .metrics import performer_of, row_counts, short_label


# --- comparing runs (the demo's live and fidelity profiles) ------------------------------------
def motion_block(summary: Mapping[str, Any], motion: str) -> dict[str, Any]:
    """One motion's block of a report's error matrix (``summary.json``) and its row counts.

    Returns ``labels``, ``short_labels`` (performer/take), ``matrix`` (the block, rows human,
    columns robot), ``rows``, ``diagonal_smallest_rows``, ``same_performer_nearest_rows``,
    ``rows_with_other_take`` and ``mean_diagonal``.

    Raises:
        ReportError: the summary has no trial of ``motion``.
    """
    rows = [i for i, m in enumerate(summary['motions']) if m == motion]
    if not rows:
        raise ReportError(f'{summary.get("source", "summary")}: no trial of motion {motion!r}')
    e = np.asarray(summary['matrix'], dtype=np.float64)[np.ix_(rows, rows)]
    labels = [summary['labels'][i] for i in rows]
    regex = summary.get('performer_regex', DEFAULT_PERFORMER_REGEX)
    return _block(labels, e, [summary['performers'][i] for i in rows], regex)


def _block(
    labels: Sequence[str], matrix: npt.ArrayLike, performers: Sequence[str], regex: str
) -> dict[str, Any]:
    e = np.asarray(matrix, dtype=np.float64)
    counts = row_counts(e, performers)
    return {
        'labels': list(labels),
        'short_labels': [short_label(a, regex) for a in labels],
        'matrix': e.tolist(),
        'rows': len(labels),
        'diagonal_smallest_rows': counts.diagonal_smallest_rows,
        'same_performer_nearest_rows': counts.same_performer_nearest_rows,
        'rows_with_other_take': counts.rows_with_other_take,
        'mean_diagonal': float(np.trace(e) / len(labels)) if len(labels) else math.nan,
    }


def compare_runs(
    summaries: Mapping[str, Mapping[str, Any]],
    bounds: Mapping[str, Mapping[str, Any]] | None = None,
) -> dict[str, dict[str, Any]]:
    """The style matrices of several runs (e.g. profile → ``summary.json``) side by side.

    Args:
        summaries: run name → its report's summary.
        bounds: motion → the feasible bound's best robots for that set
            (``scripts/feasible_bound.py``: ``labels`` and ``matrix``, rows human, columns
            robot); a motion without one has ``bound`` None.

    Returns:
        motion (every motion of any run, sorted) → ``runs`` (name → :func:`motion_block`, only
        the runs that have the motion), ``bound`` (the bound's block or None), ``required``
        (the style bar applies: the bound has the diagonal smallest in every row; None
        without a bound) and ``holds`` (name → the run has it in every row).
    """
    bounds = bounds or {}
    motions = sorted({m for s in summaries.values() for m in s['motions']} | set(bounds))
    result: dict[str, dict[str, Any]] = {}
    for motion in motions:
        runs = {
            name: motion_block(s, motion)
            for name, s in summaries.items()
            if motion in s['motions']
        }
        bound = None
        if motion in bounds:
            b = bounds[motion]
            labels = list(b['labels'])
            regex = b.get('performer_regex', DEFAULT_PERFORMER_REGEX)
            bound = _block(labels, b['matrix'], [performer_of(a, regex) for a in labels], regex)
        result[motion] = {
            'runs': runs,
            'bound': bound,
            'required': None
            if bound is None
            else bound['diagonal_smallest_rows'] == bound['rows'],
            'holds': {
                name: block['diagonal_smallest_rows'] == block['rows']
                for name, block in runs.items()
            },
        }
    return result


def compare_robots(
    runs: Mapping[str, Mapping[str, Mapping[str, Any]]],
    bounds: Mapping[str, Mapping[str, Mapping[str, Any]]],
) -> dict[str, dict[str, dict[str, Any]]]:
    """:func:`compare_runs` per robot: ``runs`` robot → run name → summary, ``bounds`` robot →
    motion → that robot's feasible bound; returns robot → motion → the comparison."""
    return {robot: compare_runs(summaries, bounds.get(robot)) for robot, summaries in runs.items()}


def robots_table(comparisons: Mapping[str, Mapping[str, Mapping[str, Any]]]) -> list[list[str]]:
    """:func:`comparison_table` of every robot (:func:`compare_robots`) under one header, a
    robot column first: the robots side by side, motion by motion."""
    names = sorted(
        {n for comparison in comparisons.values() for c in comparison.values() for n in c['runs']},
        key=_run_order,
    )
    rows = [['robot', *comparison_table({}, names)[0]]]
    for motion in sorted({m for comparison in comparisons.values() for m in comparison}):
        for robot, comparison in comparisons.items():
            if motion in comparison:
                rows.append([robot, *comparison_table({motion: comparison[motion]}, names)[1]])
    return rows


def comparison_table(
    comparison: Mapping[str, Mapping[str, Any]], names: Sequence[str] | None = None
) -> list[list[str]]:
    """The side-by-side counts as rows of text: a header, then per motion its run names'
    'diagonal smallest' counts ('N of M'), the bound's, and whether the style bar holds
    (``names``: the run columns; default every run's, live first)."""
    if names is None:
        names = sorted({n for c in comparison.values() for n in c['runs']}, key=_run_order)
    rows = [['motion', *names, 'feasible bound', 'style bar']]
    for motion, c in comparison.items():
        cells = [motion or 'other']
        for name in names:
            block = c['runs'].get(name)
            cells.append(
                '–' if block is None else f'{block["diagonal_smallest_rows"]} of {block["rows"]}'
            )
        bound = c['bound']
        cells.append(
            '–' if bound is None else f'{bound["diagonal_smallest_rows"]} of {bound["rows"]}'
        )
        if c['required'] is None:
            cells.append('no bound')
        elif not c['required']:
            cells.append('not required (bound below every row)')
        else:
            failed = [n for n in names if n in c['holds'] and not c['holds'][n]]
            cells.append('holds' if not failed else f'does not hold: {", ".join(failed)}')
        rows.append(cells)
    return rows


def _run_order(name: str) -> tuple[int, str]:
    order = ('live', 'fidelity')
    return (order.index(name) if name in order else len(order), name)


def plot_fidelity_vs_budget(bench: Mapping[str, Any], path: Path) -> Path | None:
    """``bench/results.json``'s ``fidelity_vs_budget`` (budget ms → RMS rad) with Ruckig's
    point (``ruckig_fidelity_rms_rad``, no lookahead: at 0 ms); None if either is missing."""
    curve = bench.get('fidelity_vs_budget')
    ruckig = bench.get('ruckig_fidelity_rms_rad')
    if not isinstance(curve, Mapping) or not curve or not isinstance(ruckig, int | float):
        return None
    points = sorted((float(ms), float(rms)) for ms, rms in curve.items())
    ms, rms = np.array(points).T
    fig = Figure(figsize=(7.0, 4.2))
    ax = fig.add_subplot()
    ax.plot(ms, rms, 'o-', color='tab:blue', label='streaming chain (budget split by the rule)')
    ax.plot([0.0], [float(ruckig)], 's', color='tab:red', ms=9, label='Ruckig (no lookahead)')
    ax.axhline(float(ruckig), color='tab:red', ls=':', lw=1)
    ax.axhline(0.5 * float(ruckig), color='tab:gray', ls='--', lw=1, label='½ of Ruckig (bar)')
    for profile, budget_ms in (('live', 150.0), ('fidelity', 750.0)):
        if budget_ms in ms:
            y = float(rms[list(ms).index(budget_ms)])
            right = budget_ms >= 0.8 * float(ms.max())
            ax.annotate(
                profile,
                (budget_ms, y),
                textcoords='offset points',
                xytext=(-4 if right else 4, 6),
                ha='right' if right else 'left',
            )
    ax.set_xlabel('latency budget [ms] (performer frame → robot command, lookahead)')
    ax.set_ylabel('RMS vs offline chain [rad]')
    ax.set_ylim(bottom=0.0)
    ax.set_title('Fidelity against the latency budget (bench/results.json)', fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return _save(fig, path)


def matrix_table(e: np.ndarray, shorts: Sequence[str], labels: Sequence[str] | None = None) -> str:
    """An error matrix as an HTML table: human trial a (rows) against robot trial b, the
    diagonal shaded, each row's minimum bold red; ``labels`` (full names) as tooltips."""
    esc = html.escape
    titles = [f' title="{esc(label)}"' for label in labels] if labels else [''] * len(shorts)
    rows = [
        '<table><tr><th>human \\ robot</th>'
        + ''.join(f'<th{t}>{esc(s)}</th>' for t, s in zip(titles, shorts, strict=True))
        + '</tr>'
    ]
    for a, (title, short) in enumerate(zip(titles, shorts, strict=True)):
        best = int(np.argmin(e[a]))
        cells = []
        for b in range(len(shorts)):
            classes = ' '.join(c for c, on in (('diag', a == b), ('min', b == best)) if on)
            attr = f' class="{classes}"' if classes else ''
            cells.append(f'<td{attr}>{e[a, b]:.2f}</td>')
        rows.append(f'<tr><th{title}>{esc(short)}</th>{"".join(cells)}</tr>')
    rows.append('</table>')
    return '\n'.join(rows)


def _matrix_html(title: str, block: Mapping[str, Any]) -> str:
    esc = html.escape
    e = np.asarray(block['matrix'], dtype=np.float64)
    shorts = block['short_labels']
    parts = [
        f'<div><h4>{esc(title)}: diagonal smallest in {block["diagonal_smallest_rows"]} of '
        f'{block["rows"]}, mean diagonal {block["mean_diagonal"]:.2f}</h4>',
        matrix_table(e, shorts),
        '</div>',
    ]
    return '\n'.join(parts)


def write_comparison(
    runs: Mapping[str, Mapping[str, Mapping[str, Any]]],
    out: str | os.PathLike[str],
    bounds: Mapping[str, Mapping[str, Mapping[str, Any]]] | None = None,
    bench: Mapping[str, Any] | None = None,
    links: Mapping[str, Mapping[str, str]] | None = None,
) -> Path:
    """A comparison page ``OUT/index.html`` (and ``comparison.json``): per motion, robot by
    robot, the runs' style matrices side by side with that robot's feasible bound
    (:func:`compare_robots`), and the fidelity-vs-budget curve of ``bench``
    (:func:`plot_fidelity_vs_budget`) if it has one.

    Args:
        runs: robot → run name → its report's summary.
        out: the folder to write.
        bounds: robot → motion → the robot's feasible bound (see :func:`compare_runs`).
        bench: the contents of ``bench/results.json``, or None.
        links: robot → run name → a link to its report (relative to ``out``).
    """
    esc = html.escape
    root = Path(out)
    root.mkdir(parents=True, exist_ok=True)
    comparisons = compare_robots(runs, bounds or {})
    table = robots_table(comparisons)
    names = table[0][2:-2]
    parts = [
        '<!DOCTYPE html>',
        '<html lang="en"><head><meta charset="utf-8"><title>Style: runs compared</title>',
        '<style>body{font-family:sans-serif;margin:2em;max-width:1800px}'
        'table{border-collapse:collapse;margin:0.5em 0}'
        'td,th{border:1px solid #bbb;padding:3px 8px;text-align:right}'
        'th{background:#eee}td.diag{background:#e4ecf7}td.min{font-weight:bold;color:#b00}'
        '.row{display:flex;gap:2em;flex-wrap:wrap}'
        'img{max-width:100%;border:1px solid #ddd;margin:0.5em 0}</style></head><body>',
        f'<h1>Style error matrices: {esc(", ".join(runs))}, {esc(", ".join(names))}</h1>',
        '<p>Per motion set and robot, E[a, b] in tenths of rad² (SPEC §2.5: human = IK output '
        'of trial a, robot = executed motion of trial b, last iteration) for each run, beside '
        "the robot's feasible bound: every robot trial replaced by the best trajectory inside "
        "that robot's position, speed and acceleration limits, from rest "
        '(<code>scripts/feasible_bound.py</code>). The style bar: the diagonal smallest in every '
        'row, on every run, for each set whose bound has it. Bold red: row minimum; shaded: '
        'diagonal.</p>',
        '<h2>Diagonal smallest</h2><table>',
        '<tr>' + ''.join(f'<th>{esc(h)}</th>' for h in table[0]) + '</tr>',
        *('<tr>' + ''.join(f'<td>{esc(c)}</td>' for c in row) + '</tr>' for row in table[1:]),
        '</table>',
    ]
    for robot, robot_links in (links or {}).items():
        parts.append(
            f'<p>Reports ({esc(robot)}): '
            + ', '.join(
                f'<a href="{esc(robot_links[n])}">{esc(n)}</a>' for n in names if n in robot_links
            )
            + '</p>'
        )
    for motion in sorted({m for comparison in comparisons.values() for m in comparison}):
        parts.append(f'<h2>{esc(motion or "other")}</h2>')
        for robot, comparison in comparisons.items():
            c = comparison.get(motion)
            if c is None:
                continue
            parts.append(f'<h3>{esc(robot)}</h3><div class="row">')
            parts.extend(
                _matrix_html(f'{robot} {name}', c['runs'][name])
                for name in names
                if name in c['runs']
            )
            if c['bound'] is not None:
                parts.append(_matrix_html(f'{robot} feasible bound', c['bound']))
            parts.append('</div>')
    parts.append('<h2>Fidelity against the latency budget</h2>')
    figure = plot_fidelity_vs_budget(bench or {}, root / 'fidelity_vs_budget.png')
    if figure is None:
        stale = root / 'fidelity_vs_budget.png'
        stale.unlink(missing_ok=True)
        parts.append(
            '<p>Not drawn: <code>bench/results.json</code> has no <code>fidelity_vs_budget</code>'
            ' and <code>ruckig_fidelity_rms_rad</code> yet (<code>make bench</code> writes '
            'them).</p>'
        )
    else:
        parts.append(
            f'<a href="{figure.name}"><img src="{figure.name}" alt="fidelity vs budget"></a>'
        )
    parts.append('<p>Numbers in <a href="comparison.json">comparison.json</a>.</p></body></html>')
    (root / 'comparison.json').write_text(
        json.dumps(comparisons, indent=1, allow_nan=False) + '\n', encoding='utf-8'
    )
    index = root / 'index.html'
    index.write_text('\n'.join(parts) + '\n', encoding='utf-8')
    return index
