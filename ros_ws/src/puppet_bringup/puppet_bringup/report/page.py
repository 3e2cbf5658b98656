"""The run's HTML page and everything behind it: :func:`write_html` and :func:`make_report`
(summary, figures, filmstrip, ``summary.json`` and ``index.html``).
"""

from __future__ import annotations

import html
import json
import math
import os
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .bags import load_run
from .common import ALIGNS, DEFAULT_PERFORMER_REGEX, Align, ReportError
from .compare import matrix_table
from .figures import _safe_name, plot_error_matrix, plot_rms, plot_stages, plot_tracking
from .filmstrip import plot_filmstrip
from .metrics import check_performer_regex, counts_sentence, figure_joints, summarize


# --- the page ---------------------------------------------------------------------------------
def _fmt(value: float | None, digits: int = 4) -> str:
    return '–' if value is None else f'{value:.{digits}f}'


def write_html(summary: Mapping[str, Any], figures: Sequence[Path], path: Path) -> Path:
    """A self-contained page: the matrix, the counts, RMS per iteration, every figure."""
    esc = html.escape
    labels: list[str] = summary['labels']
    shorts: list[str] = summary['short_labels']
    e = np.asarray(summary['matrix'], dtype=np.float64)
    parts = [
        '<!DOCTYPE html>',
        '<html lang="en"><head><meta charset="utf-8"><title>Run report</title>',
        '<style>body{font-family:sans-serif;margin:2em;max-width:1400px}'
        'table{border-collapse:collapse;margin:1em 0}'
        'td,th{border:1px solid #bbb;padding:3px 8px;text-align:right}'
        'th{background:#eee}td.diag{background:#e4ecf7}td.min{font-weight:bold;color:#b00}'
        'img{max-width:100%;border:1px solid #ddd;margin:0.5em 0}</style></head><body>',
        '<h1>Run report</h1>',
        f'<p>Bags: <code>{esc(str(summary["source"]))}</code>; {len(labels)} trials; '
        f'alignment <code>{esc(str(summary["align"]))}</code>; joints '
        f'{esc(", ".join(summary["joints"]))}.</p>',
        *(
            f'<p style="color:#b00">Salvaged (does not check out): {esc(text)}</p>'
            for text in summary.get('salvaged', [])
        ),
        '<h2>Error matrix (SPEC §2.5)</h2>',
        '<p>E[a, b] in tenths of rad²: mean over frames of the sum over the eight joints of '
        '(θ<sub>human,a</sub> − θ<sub>robot,b</sub>)², human = IK output (/retarget) of trial '
        'a, robot = executed (/db) in the last iteration of trial b. Bold red: row minimum; '
        'shaded: diagonal.</p>',
        f'<p><strong>{esc(counts_sentence(summary))}</strong>.</p>',
        matrix_table(e, shorts, labels),
    ]
    parts.append(
        '<table><tr><th>trial</th><th>performer</th><th>take</th><th>frames</th>'
        '<th>diagonal smallest</th><th>nearest other</th><th>same performer nearest</th></tr>'
    )
    for a, label in enumerate(labels):
        same = summary['same_performer_nearest'][a]
        nearest = summary['nearest_other'][a]
        parts.append(
            f'<tr><th>{esc(label)}</th><td>{esc(summary["performers"][a])}</td>'
            f'<td>{esc(summary["takes"][a])}</td><td>{summary["frames"][label][-1]}</td>'
            f'<td>{"yes" if summary["diagonal_smallest"][a] else "no"}</td>'
            f'<td>{esc(shorts[labels.index(nearest)]) if nearest is not None else "–"}</td>'
            f'<td>{"–" if same is None else ("yes" if same else "no")}</td></tr>'
        )
    parts.append('</table>')
    iterations = sorted({k for a in labels for k in summary['iterations'][a]})
    parts.append('<h2>Tracking: RMS command − executed [rad] per iteration</h2>')
    parts.append(
        '<table><tr><th>trial</th><th>joints</th>'
        + ''.join(f'<th>iteration {k}</th>' for k in iterations)
        + '<th>mean lag of the eight, last iteration [ms]</th></tr>'
    )
    for label, short in zip(labels, shorts, strict=True):
        lags = [v for v in summary['lag_ms'][label][-1].values() if v is not None]
        lag = f'{np.mean(lags):.1f}' if lags else '–'
        for key, which in (('rms_rad', 'all'), ('rms_rad_eight', 'eight')):
            by_k = dict(zip(summary['iterations'][label], summary[key][label], strict=True))
            row = ''.join(f'<td>{_fmt(by_k.get(k))}</td>' for k in iterations)
            head = (
                f'<th rowspan="2" title="{esc(label)}">{esc(short)}</th>' if which == 'all' else ''
            )
            tail = f'<td rowspan="2">{lag}</td>' if which == 'all' else ''
            parts.append(f'<tr>{head}<td>{which}</td>{row}{tail}</tr>')
    parts.append('</table>')
    parts.append('<h2>Figures</h2>')
    for figure in figures:
        name = esc(figure.name)
        parts.append(f'<h3>{name}</h3><a href="{name}"><img src="{name}" alt="{name}"></a>')
    parts.append('<p>Numbers in <a href="summary.json">summary.json</a>.</p></body></html>')
    path.write_text('\n'.join(parts) + '\n', encoding='utf-8')
    return path


# --- everything -------------------------------------------------------------------------------
@dataclass(frozen=True)
class Report:
    """What :func:`make_report` wrote.

    Attributes:
        out: the report folder.
        index: ``index.html``.
        summary: the contents of ``summary.json``.
        figures: the PNG files, in page order.
        wall_s: how long it took [s].
    """

    out: Path
    index: Path
    summary: dict[str, Any]
    figures: tuple[Path, ...]
    wall_s: float


def _non_finite(value: object, where: str = 'summary') -> str | None:
    """Where a JSON-ready value holds a NaN or infinity (e.g. ``"rms_rad['x'][1]"``)."""
    if isinstance(value, float):
        return None if math.isfinite(value) else f'{where} = {value}'
    if isinstance(value, Mapping):
        items: Sequence[tuple[object, object]] = list(value.items())
    elif isinstance(value, list | tuple):
        items = list(enumerate(value))
    else:
        return None
    for key, item in items:
        found = _non_finite(item, f'{where}[{key!r}]')
        if found is not None:
            return found
    return None


def make_report(
    directory: str | os.PathLike[str],
    align: Align = 'common',
    performer_regex: str = DEFAULT_PERFORMER_REGEX,
    filmstrip_all: bool = False,
    salvage: bool = False,
) -> Report:
    """Read a run's bags and write ``DIR/report/``: index.html, summary.json and the figures.

    Args:
        directory: the run directory (``DIR/bags/*``) or a folder of bag folders.
        align: ``'common'`` (first ``min(Na, Nb)`` frames) or ``'dtw'``.
        performer_regex: how a trial label names its performer (:func:`performer_of`);
            it must have a group 1 (:func:`check_performer_regex`).
        filmstrip_all: a filmstrip for every trial (default: the first only).
        salvage: report bags that do not check out from their usable messages; their
            findings are in ``summary['salvaged']`` and on the page.

    Raises:
        ReportError: see :func:`load_run` and :func:`summarize`; a number of the summary
            that is not finite.
        puppet_graph.errors.BagError: a damaged bag (without ``salvage``), or a non-finite
            value in a scored stage.
    """
    start = time.perf_counter()
    check_performer_regex(performer_regex)  # a bad regex fails before the bags are read
    if align not in ALIGNS:
        raise ReportError(f'align: expected one of {ALIGNS}, got {align!r}')
    root = Path(directory)
    run = load_run(root, salvage)
    summary = summarize(run, align, performer_regex)
    out = root / 'report'
    out.mkdir(parents=True, exist_ok=True)
    first = run.labels[0]
    figures = [
        plot_error_matrix(summary, out / 'error_matrix.png'),
        plot_rms(summary, out / 'rms_per_iteration.png'),
        plot_stages(
            run.trials[first][0],
            out / f'figure3_{_safe_name(first)}.png',
            figure_joints('stages', run.robot),
            run.robot,
        ),
    ]
    tracking = figure_joints('tracking', run.robot)
    for label, iterations in run.trials.items():
        figures.append(
            plot_tracking(iterations, out / f'tracking_{_safe_name(label)}.png', tracking)
        )
    for label in run.labels if filmstrip_all else [first]:
        figures.append(
            plot_filmstrip(run.last(label), out / f'filmstrip_{_safe_name(label)}.png', run.robot)
        )
    for stale in out.glob('*.png'):  # figures of an earlier report (other trials or options)
        if stale not in figures and stale.name.startswith(('figure3_', 'tracking_', 'filmstrip_')):
            stale.unlink()
    summary['figures'] = [f.name for f in figures]
    summary['wall_s'] = round(time.perf_counter() - start, 3)
    bad = _non_finite(summary)
    if bad is not None:
        raise ReportError(f'{root}: summary.json: {bad} is not a finite number')
    (out / 'summary.json').write_text(
        json.dumps(summary, indent=1, allow_nan=False) + '\n', encoding='utf-8'
    )
    index = write_html(summary, figures, out / 'index.html')
    return Report(out, index, summary, tuple(figures), time.perf_counter() - start)
