"""The SPEC §2.5 assessment: the error matrix, the row counts, the performer labels and the
run's summary (tracking RMS and delay). Imports neither matplotlib nor MuJoCo.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from humanoid_description.files import DEFAULT_ROBOT
from tracking_learner.assessment import lag_ms, rms_error
from tracking_learner.errors import LearningError

from .bags import Run, TrialRun
from .common import ALIGNS, DEFAULT_PERFORMER_REGEX, Align, FloatArray, ReportError, _offscreen_gl


# --- the error matrix -------------------------------------------------------------------------
def angle_difference(a: npt.ArrayLike, b: npt.ArrayLike) -> FloatArray:
    """``a − b`` wrapped to [−π, π) [rad]: joint angles are compared modulo a turn (the IK
    output is unwrapped for continuity, so an arm circling the shoulder is several turns
    from the robot's angle for the same pose)."""
    d = np.asarray(a, dtype=np.float64) - np.asarray(b, dtype=np.float64)
    wrapped: FloatArray = (d + np.pi) % (2 * np.pi) - np.pi
    return wrapped


def _squared_distances(a: FloatArray, b: FloatArray) -> FloatArray:
    """``(len(a), len(b))`` sums over columns of squared angle differences (by row blocks)."""
    out = np.empty((len(a), len(b)), dtype=np.float64)
    block = max(1, 4_000_000 // max(1, len(b) * a.shape[1]))
    for i in range(0, len(a), block):
        d = angle_difference(a[i : i + block, None, :], b[None, :, :])
        out[i : i + block] = np.sum(d**2, axis=2)
    return out


def dtw_mean_cost(a: npt.ArrayLike, b: npt.ArrayLike) -> float:
    """Mean per frame pair of the summed squared difference along the best warping path.

    Dynamic time warping (steps (1, 1), (1, 0), (0, 1); both ends matched) of ``a`` ``(Na,
    K)`` against ``b`` ``(Nb, K)`` minimizing the path's summed cost ``Σ_k (a_i,k − b_j,k)²``;
    returns that sum divided by the path's number of pairs. Never more than the common-length
    mean for sequences of equal length (the diagonal is one of the paths).
    """
    x, y = _frames(a), _frames(b)
    if x.shape[1] != y.shape[1]:
        raise ReportError(f'dtw: {x.shape[1]} and {y.shape[1]} columns')
    n, m = len(x), len(y)
    cost = _squared_distances(x, y)
    acc = np.full((n + 1, m + 1), np.inf)
    acc[0, 0] = 0.0
    steps = np.zeros((n + 1, m + 1), dtype=np.int64)
    # anti-diagonals d = i + j (1-based cells) depend only on the two before
    for d in range(2, n + m + 1):
        i = np.arange(max(1, d - m), min(n, d - 1) + 1)
        j = d - i
        candidates = np.stack((acc[i - 1, j - 1], acc[i - 1, j], acc[i, j - 1]))
        lengths = np.stack((steps[i - 1, j - 1], steps[i - 1, j], steps[i, j - 1]))
        best = np.argmin(candidates, axis=0)
        cols = np.arange(len(i))
        acc[i, j] = cost[i - 1, j - 1] + candidates[best, cols]
        steps[i, j] = lengths[best, cols] + 1
    return float(acc[n, m] / steps[n, m])


def _frames(values: npt.ArrayLike) -> FloatArray:
    array = np.asarray(values, dtype=np.float64)
    if array.ndim != 2 or len(array) == 0:
        raise ReportError(f'expected a non-empty (frames, joints) array, got shape {array.shape}')
    return array


def pair_error(human: npt.ArrayLike, robot: npt.ArrayLike, align: Align = 'common') -> float:
    """Mean over frames of the sum over columns of (human − robot)² [rad²], differences
    wrapped to a turn (:func:`angle_difference`).

    ``align='common'`` compares frame ``i`` with frame ``i`` over the first
    ``min(Na, Nb)`` frames; ``'dtw'`` along the warping path (:func:`dtw_mean_cost`).
    """
    h, r = _frames(human), _frames(robot)
    if h.shape[1] != r.shape[1]:
        raise ReportError(f'human has {h.shape[1]} columns, robot {r.shape[1]}')
    if align == 'common':
        n = min(len(h), len(r))
        return float(np.mean(np.sum(angle_difference(h[:n], r[:n]) ** 2, axis=1)))
    if align == 'dtw':
        return dtw_mean_cost(h, r)
    raise ReportError(f'align: expected one of {ALIGNS}, got {align!r}')


def error_matrix(
    humans: Sequence[npt.ArrayLike], robots: Sequence[npt.ArrayLike], align: Align = 'common'
) -> FloatArray:
    """SPEC §2.5's ``E[a, b]`` in tenths of rad²: :func:`pair_error` of human ``a`` and robot
    ``b`` (each ``(frames, eight joints)``), times 10."""
    return np.array(
        [[10.0 * pair_error(h, r, align) for r in robots] for h in humans], dtype=np.float64
    ).reshape(len(humans), len(robots))


@dataclass(frozen=True)
class RowCounts:
    """What the rows of an error matrix show (SPEC §2.5; the paper's Figure 7 text).

    Attributes:
        diagonal_smallest: per row, whether ``E[a, a]`` is the strict minimum of the row.
        same_performer_nearest: per row, whether the smallest off-diagonal entry is another
            take of the same performer (strictly smaller than every other performer's);
            None for a row whose performer has no other take.
        nearest_other: per row, the column of the smallest off-diagonal entry (None: 1×1).
        diagonal_smallest_rows: how many rows have the diagonal smallest.
        same_performer_nearest_rows: how many rows have the same performer's other take
            nearest (of ``rows_with_other_take``).
        rows_with_other_take: rows whose performer has another take.
    """

    diagonal_smallest: tuple[bool, ...]
    same_performer_nearest: tuple[bool | None, ...]
    nearest_other: tuple[int | None, ...]
    diagonal_smallest_rows: int
    same_performer_nearest_rows: int
    rows_with_other_take: int


def row_counts(matrix: npt.ArrayLike, performers: Sequence[str]) -> RowCounts:
    """Count, in a square error matrix, the rows that show good retargeting.

    Args:
        matrix: ``(n, n)``; row = human trial, column = robot trial.
        performers: the performer of each trial (``n``).

    Raises:
        ReportError: not square, or ``performers`` of another length.
    """
    e = np.asarray(matrix, dtype=np.float64)
    n = len(performers)
    if e.shape != (n, n):
        raise ReportError(f'error matrix of shape {e.shape} for {n} trials: expected ({n}, {n})')
    diagonal: list[bool] = []
    same: list[bool | None] = []
    nearest: list[int | None] = []
    for a in range(n):
        others = [b for b in range(n) if b != a]
        off = e[a, others]
        diagonal.append(bool(e[a, a] < (off.min() if len(others) else math.inf)))
        nearest.append(others[int(np.argmin(off))] if others else None)
        takes = [b for b in others if performers[b] == performers[a]]
        if not takes:
            same.append(None)
            continue
        strangers = [b for b in others if performers[b] != performers[a]]
        best_stranger = float(e[a, strangers].min()) if strangers else math.inf
        same.append(bool(float(e[a, takes].min()) < best_stranger))
    return RowCounts(
        diagonal_smallest=tuple(diagonal),
        same_performer_nearest=tuple(same),
        nearest_other=tuple(nearest),
        diagonal_smallest_rows=sum(diagonal),
        same_performer_nearest_rows=sum(1 for s in same if s),
        rows_with_other_take=sum(1 for s in same if s is not None),
    )


def _performer_match(label: str, regex: str) -> re.Match[str] | None:
    try:
        return re.search(regex, label)
    except re.error as err:
        raise ReportError(f'performer regex {regex!r}: {err}') from None


def check_performer_regex(regex: str, name: str = 'performer regex') -> re.Pattern[str]:
    """The compiled performer regex of a report: it must compile and have a group 1 (the
    performer's part of a trial label), else every label would be its own performer, or
    the whole match everyone's, and the same-performer counts would be silently wrong.

    Args:
        regex: the regex.
        name: what the message calls it (``--performer-regex`` on the command line).

    Raises:
        ReportError: ``<name> '<regex>': <what is wrong>``.
    """
    try:
        pattern = re.compile(regex)
    except re.error as err:
        raise ReportError(f'{name} {regex!r}: not a valid regex ({err})') from None
    if pattern.groups < 1:
        raise ReportError(
            f'{name} {regex!r}: expected a group 1 that captures the performer '
            f'(e.g. {DEFAULT_PERFORMER_REGEX!r}), got no group'
        )
    return pattern


def performer_of(label: str, regex: str = DEFAULT_PERFORMER_REGEX) -> str:
    """The performer of a trial: group 1 of ``regex`` on the label (the whole match if the
    regex has no group), else the label itself."""
    match = _performer_match(label, regex)
    if match is None:
        return label
    return match.group(1) if match.re.groups else match.group(0)


def take_of(label: str, regex: str = DEFAULT_PERFORMER_REGEX) -> str:
    """The take of a trial: the first all-digit ``_``-separated token after the performer
    match (HDM05: ``HDM_bd_<motion>_001_120`` → ``001``), else the rest of the label."""
    match = _performer_match(label, regex)
    rest = label[match.end() :] if match is not None else label
    digits = re.findall(r'(?:^|_)(\d+)(?=_|$)', rest)
    return str(digits[0]) if digits else rest


def motion_of(label: str, regex: str = DEFAULT_PERFORMER_REGEX) -> str:
    """The motion a trial performs: what is between the performer match and the take
    (HDM05: ``HDM_bd_rotateArmsBothBackward1Reps_001_120`` → ``rotateArmsBothBackward1Reps``),
    else ''."""
    match = _performer_match(label, regex)
    if match is None:
        return ''
    rest = label[match.end() :]
    take = take_of(label, regex)
    return rest.split(f'_{take}')[0].strip('_') if take else rest


def short_label(label: str, regex: str = DEFAULT_PERFORMER_REGEX) -> str:
    """``performer/take`` when the regex matches the label, else the label."""
    if _performer_match(label, regex) is None:
        return label
    take = take_of(label, regex)
    performer = performer_of(label, regex)
    return f'{performer}/{take}' if take else performer


# --- the summary ------------------------------------------------------------------------------
def assessment_joints(robot: str = DEFAULT_ROBOT) -> tuple[str, ...]:
    """The eight joints of SPEC §2.5, from the robot configuration."""
    _offscreen_gl()
    from humanoid_description.robot_yaml import robot_config

    return tuple(robot_config(robot).assessment_joints)


def figure_joints(figure: str, robot: str = DEFAULT_ROBOT) -> tuple[str, ...]:
    """The joints the report's ``figure`` (``stages``, ``tracking``) plots, from the robot
    configuration."""
    from humanoid_description.robot_yaml import robot_config

    return robot_config(robot).figure_joints(figure)


def _finite(values: npt.ArrayLike, digits: int = 3) -> list[float | None]:
    return [
        None if not math.isfinite(float(v)) else round(float(v), digits)
        for v in np.asarray(values, dtype=np.float64).ravel()
    ]


def _lags(trial: TrialRun, columns: Sequence[int]) -> FloatArray:
    try:
        return lag_ms(trial.command[:, columns], trial.executed[:, columns], trial.rate_hz)
    except LearningError:  # too short to measure
        return np.full(len(columns), np.nan)


def summarize(
    run: Run,
    align: Align = 'common',
    performer_regex: str = DEFAULT_PERFORMER_REGEX,
    joints: Sequence[str] | None = None,
) -> dict[str, Any]:
    """The numbers of the report (``summary.json``; see the module docstring).

    Keys: ``labels``, ``short_labels``, ``performers``, ``takes``, ``joints`` (the eight),
    ``align``, ``matrix_unit``, ``matrix`` (rows: human = ``/retarget`` of trial a's last
    iteration; columns: robot = ``/db`` of trial b's last iteration), ``diagonal_smallest``,
    ``same_performer_nearest``, ``nearest_other`` (per row), ``diagonal_smallest_rows``,
    ``same_performer_nearest_rows``, ``rows_with_other_take``, ``motions`` (per row) and
    ``by_motion`` (the counts within each motion's block of the matrix), ``iterations`` (per label,
    the iteration indices), ``frames`` (per label, frames per iteration), ``rate_hz``,
    ``rms_rad``, ``rms_rad_eight`` (per label, per iteration), ``lag_ms`` (per label, per
    iteration, joint → ms or null), ``bags``.
    """
    if align not in ALIGNS:
        raise ReportError(f'align: expected one of {ALIGNS}, got {align!r}')
    eight = tuple(joints) if joints is not None else assessment_joints(run.robot)
    labels = run.labels
    humans = [run.last(a).retarget[:, run.last(a).columns(eight)] for a in labels]
    robots = [run.last(b).executed[:, run.last(b).columns(eight)] for b in labels]
    matrix = error_matrix(humans, robots, align)
    performers = [performer_of(a, performer_regex) for a in labels]
    counts = row_counts(matrix, performers)
    motions = [motion_of(a, performer_regex) for a in labels]
    by_motion: dict[str, dict[str, int]] = {}
    for motion in sorted(set(motions)):
        rows = [i for i, m in enumerate(motions) if m == motion]
        part = row_counts(matrix[np.ix_(rows, rows)], [performers[i] for i in rows])
        by_motion[motion] = {
            'rows': len(rows),
            'diagonal_smallest_rows': part.diagonal_smallest_rows,
            'same_performer_nearest_rows': part.same_performer_nearest_rows,
            'rows_with_other_take': part.rows_with_other_take,
        }
    rms: dict[str, list[float]] = {}
    rms_eight: dict[str, list[float]] = {}
    lags: dict[str, list[dict[str, float | None]]] = {}
    for label, iterations in run.trials.items():
        rms[label], rms_eight[label], lags[label] = [], [], []
        for trial in iterations:
            columns = trial.columns(eight)
            rms[label].append(rms_error(trial.command, trial.executed))
            rms_eight[label].append(rms_error(trial.command, trial.executed, columns))
            lags[label].append(dict(zip(eight, _finite(_lags(trial, columns)), strict=True)))
    return {
        'source': str(run.root),
        'labels': labels,
        'short_labels': [
            short_label(a, performer_regex) + (f' {m[:10]}' if len(by_motion) > 1 else '')
            for a, m in zip(labels, motions, strict=True)
        ],
        'performers': performers,
        'takes': [take_of(a, performer_regex) for a in labels],
        'performer_regex': performer_regex,
        'joints': list(eight),
        'align': align,
        'matrix_unit': 'tenths of rad^2 (10 x mean over frames of the sum over joints)',
        'matrix': matrix.tolist(),
        'diagonal_smallest': list(counts.diagonal_smallest),
        'same_performer_nearest': list(counts.same_performer_nearest),
        'nearest_other': [None if b is None else labels[b] for b in counts.nearest_other],
        'diagonal_smallest_rows': counts.diagonal_smallest_rows,
        'same_performer_nearest_rows': counts.same_performer_nearest_rows,
        'rows_with_other_take': counts.rows_with_other_take,
        'rows': len(labels),
        'motions': motions,
        'by_motion': by_motion,
        'iterations': {a: [t.iteration for t in run.trials[a]] for a in labels},
        'frames': {a: [t.frames for t in run.trials[a]] for a in labels},
        'rate_hz': {a: run.last(a).rate_hz for a in labels},
        'rms_rad': rms,
        'rms_rad_eight': rms_eight,
        'lag_ms': lags,
        'bags': {a: [t.bag.name for t in run.trials[a]] for a in labels},
        'salvaged': [t.salvaged for a in labels for t in run.trials[a] if t.salvaged],
    }


def counts_sentence(summary: Mapping[str, Any]) -> str:
    """E.g. 'diagonal smallest in 4 of 4 rows; same performer's other take nearest in 4 of 4',
    then the same per motion when the run has several."""

    def sentence(counts: Mapping[str, Any]) -> str:
        return (
            f'diagonal smallest in {counts["diagonal_smallest_rows"]} of {counts["rows"]} rows; '
            f"same performer's other take nearest in {counts['same_performer_nearest_rows']} of "
            f'{counts["rows_with_other_take"]}'
        )

    text = sentence(summary)
    by_motion = summary.get('by_motion', {})
    if len(by_motion) > 1:
        text += ''.join(f' | {m or "other"}: {sentence(c)}' for m, c in by_motion.items())
    return text
