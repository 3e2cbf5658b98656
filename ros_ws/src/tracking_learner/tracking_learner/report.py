"""The report of a recorded run (SPEC §2.5): error matrix, tracking and the paper's figures.

No ROS here: a run is read from its bags alone — one rosbag2 folder per trial and iteration,
``<trial>_iter<k>``, in ``DIR/bags/`` or in ``DIR`` itself. In each bag the frames of every
stage are matched by ``header.stamp`` (a frame keeps its stamp through the graph) and joints by
name, never by index (:func:`read_trial`).

What is computed (:func:`summarize`):

- the error matrix ``E[a, b]`` (SPEC §2.5): the mean over frames of the sum over the eight
  assessment joints of ``(θ_human,a − θ_robot,b)²`` in tenths of rad², with human = the IK
  output (``/retarget``, mapped, not limited) of trial ``a`` and robot = what the simulated
  robot executed (``/db``) in trial ``b``'s last iteration. Trials of different length are
  compared over their first ``min(Na, Nb)`` frames (``align='common'``), or along the
  dynamic-time-warping path that minimizes the summed error (``align='dtw'``; the mean is
  then over the path's frame pairs);
- the row counts (:func:`row_counts`): rows whose diagonal entry is the strict minimum, and
  rows whose nearest off-diagonal entry is another take of the same performer (performers
  from the labels by a regex, :func:`performer_of`);
- tracking: RMS of command (``/limits/velocity``) − executed (``/db``) per trial and
  iteration, over all joints and over the eight, and the delay of the eight
  (:func:`tracking_learner.assessment.lag_ms`).

What is drawn (:func:`make_report`, PNG files next to ``summary.json`` and ``index.html`` in
``DIR/report/``): the error matrix (the paper's Figure 7), the IK output, the angle-scaled and
the velocity-scaled command with the joint limits (Figure 3), desired vs executed in the first
and last iteration (Figure 4), RMS per iteration, and a filmstrip every 0.33 s of the
performer's skeleton (forward kinematics of the performer URDF with Pinocchio) above the robot
at the executed pose (MuJoCo, rendered offscreen; Figure 6).
"""

from __future__ import annotations

import html
import json
import math
import os
import re
import time
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
import numpy.typing as npt
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle

from mocap_bridge.bag import open_bag
from mocap_bridge.errors import BagError

from .assessment import lag_ms, rms_error
from .errors import LearningError

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
UInt8Array = npt.NDArray[np.uint8]
Align = Literal['common', 'dtw']

ALIGNS: tuple[Align, ...] = ('common', 'dtw')
#: Performer = group 1 (else the whole match) of this regex on the trial label, else the label.
DEFAULT_PERFORMER_REGEX = r'^HDM_([A-Za-z]+)_'
#: Topics every bag must hold (JointState), and what they are.
HUMAN = '/human/joint_states'
RETARGET = '/retarget/joint_states'
LIMITED = '/limits/position/joint_states'
COMMAND = '/limits/velocity/joint_states'
EXECUTED = '/db/joint_states'
FEEDFORWARD = '/feedforward/effort'
REQUIRED_TOPICS = (HUMAN, RETARGET, LIMITED, COMMAND, EXECUTED)
HUMAN_DESCRIPTION = '/human/robot_description'
ROBOT_DESCRIPTION = '/robot_description'
EVENTS = '/trial/events'
_JOINT_TOPICS = (*REQUIRED_TOPICS, FEEDFORWARD)
_STRING_TOPICS = (HUMAN_DESCRIPTION, ROBOT_DESCRIPTION, EVENTS)

#: Joints of Figure 3 and of the tracking figure (those the robot has are drawn).
FIGURE3_JOINTS = ('L_SFE', 'L_SAA', 'L_EB', 'R_SFE')
TRACKING_JOINTS = ('L_SFE', 'L_SAA', 'L_EB')
#: Filmstrip: one picture every this many seconds; robot picture size [px].
FILMSTRIP_PERIOD_S = 0.33
FILMSTRIP_COLUMNS = 8
RENDER_WIDTH, RENDER_HEIGHT = 320, 240

_BAG_NAME = re.compile(r'^(?P<label>.+)_iter(?P<iteration>\d+)$')


class ReportError(LearningError):
    """The run cannot be reported: no bags, a bag without a needed topic, a bad option."""


# --- reading a run --------------------------------------------------------------------------
@dataclass(frozen=True)
class TrialRun:
    """One iteration of one trial, read from its bag; rows are frames matched by stamp.

    Attributes:
        bag: the bag folder.
        label: the trial's label (the bag name without ``_iter<k>``).
        iteration: ``k``.
        stamps_ns: ``(N,)`` frame stamps [ns], increasing: those every required stage holds.
        rate_hz: frame rate [Hz] (the trial event's, else from the stamps).
        joints: the robot's joints, the column order of the robot arrays.
        retarget: ``(N, J)`` IK output, mapped to the robot, not limited [rad].
        limited: ``(N, J)`` after joint-angle scaling [rad].
        command: ``(N, J)`` after velocity limiting: the robot's command [rad].
        command_velocity: ``(N, J)`` [rad/s].
        executed: ``(N, J)`` executed by the simulated robot [rad].
        executed_velocity: ``(N, J)`` [rad/s].
        effort: ``(N, J)`` applied torque [N·m].
        feedforward: ``(N, J)`` feedforward torque [N·m], or None without that topic.
        human_joints: the performer's joints, the column order of ``human``.
        human: ``(N, H)`` the performer's joint values (``<segment>_<channel>``).
        human_description: the performer's URDF, or None.
        robot_description: the robot's URDF as recorded, or None.
        salvaged: the bag's findings when it was read with ``salvage`` although it does not
            check out (:meth:`mocap_bridge.bag.CheckedBag.warning`); None for a sound bag.
    """

    bag: Path
    label: str
    iteration: int
    stamps_ns: IntArray
    rate_hz: float
    joints: tuple[str, ...]
    retarget: FloatArray
    limited: FloatArray
    command: FloatArray
    command_velocity: FloatArray
    executed: FloatArray
    executed_velocity: FloatArray
    effort: FloatArray
    feedforward: FloatArray | None
    human_joints: tuple[str, ...]
    human: FloatArray
    human_description: str | None
    robot_description: str | None
    salvaged: str | None = None

    @property
    def frames(self) -> int:
        return len(self.stamps_ns)

    @property
    def t(self) -> FloatArray:
        """Time of each frame since the first [s]."""
        return np.asarray((self.stamps_ns - self.stamps_ns[0]) * 1e-9, dtype=np.float64)

    def columns(self, names: Sequence[str]) -> list[int]:
        """Column indices of robot joints ``names``.

        Raises:
            ReportError: a joint the bag does not have.
        """
        missing = [n for n in names if n not in self.joints]
        if missing:
            raise ReportError(f'{self.bag}: {RETARGET}: no joint {missing[0]!r}')
        return [self.joints.index(n) for n in names]


@dataclass(frozen=True)
class Run:
    """A run: per trial label (sorted), its iterations in order.

    Attributes:
        root: the folder that holds the bag folders.
        trials: label → the trial's iterations, by iteration index.
    """

    root: Path
    trials: dict[str, tuple[TrialRun, ...]]

    @property
    def labels(self) -> list[str]:
        return list(self.trials)

    def last(self, label: str) -> TrialRun:
        return self.trials[label][-1]


@dataclass(frozen=True)
class _JointFrame:
    names: tuple[str, ...]
    position: tuple[float, ...]
    velocity: tuple[float, ...]
    effort: tuple[float, ...]


def _is_bag(path: Path) -> bool:
    return path.is_dir() and ((path / 'metadata.yaml').is_file() or any(path.glob('*.mcap')))


def find_bags(directory: str | os.PathLike[str]) -> list[Path]:
    """The bag folders of a run: ``DIR/bags/*``, else ``DIR/*``, sorted by name.

    Raises:
        ReportError: no such directory, or no bag folder in it.
    """
    root = Path(directory)
    if not root.is_dir():
        raise ReportError(f'{root}: no such directory')
    for folder in (root / 'bags', root):
        if folder.is_dir():
            bags = sorted(p for p in folder.iterdir() if _is_bag(p))
            if bags:
                return bags
    raise ReportError(
        f'{root}: no bags found (expected bag folders <trial>_iter<k> in {root / "bags"} '
        f'or {root})'
    )


def _table(
    frames: Mapping[int, _JointFrame],
    stamps: Sequence[int],
    names: Sequence[str],
    field: str,
    where: str,
    finite: bool = True,
) -> FloatArray:
    """``(N, len(names))`` values of ``field`` at ``stamps``, columns by joint name.

    Raises:
        ReportError: a frame without a joint, or without a value per joint.
        mocap_bridge.errors.BagError: (``finite``) a NaN or infinite value: the message names
            ``where`` (bag and topic), the frame and the joint.
    """
    out = np.empty((len(stamps), len(names)), dtype=np.float64)
    index_cache: dict[tuple[str, ...], list[int]] = {}
    for row, stamp in enumerate(stamps):
        frame = frames[stamp]
        columns = index_cache.get(frame.names)
        if columns is None:
            lookup = {n: i for i, n in enumerate(frame.names)}
            missing = [n for n in names if n not in lookup]
            if missing:
                raise ReportError(f'{where}: no joint {missing[0]!r} in the frame at {stamp} ns')
            columns = [lookup[n] for n in names]
            index_cache[frame.names] = columns
        values: tuple[float, ...] = getattr(frame, field)
        if len(values) != len(frame.names):
            raise ReportError(
                f'{where}: {len(values)} {field} values for {len(frame.names)} joints '
                f'in the frame at {stamp} ns'
            )
        out[row] = [values[c] for c in columns]
    if finite and not np.all(np.isfinite(out)):
        bad = np.argwhere(~np.isfinite(out))
        row, col = (int(i) for i in bad[0])
        raise BagError(
            f'{where}: frame {row} (stamp {stamps[row]} ns): {field} of joint {names[col]!r} '
            f'is {out[row, col]}; expected a finite number ({len(bad)} non-finite values)'
        )
    return out


def read_trial(bag: str | os.PathLike[str], salvage: bool = False) -> TrialRun:
    """Read one bag: the stages' arrays matched by frame stamp, joints by name.

    The bag goes through the checked reader (:func:`mocap_bridge.bag.open_bag`): one that does
    not check out (cut, unfinished, counts, files, times or types that disagree with its
    ``metadata.yaml``, a message that does not deserialize) is an error unless ``salvage``,
    which reads its usable messages and keeps the findings in ``TrialRun.salvaged``. The
    label and iteration come from the folder name ``<label>_iter<k>``, else from the bag's
    trial start event.

    Args:
        bag: the bag folder.
        salvage: report a bag that does not check out from its usable messages.

    Raises:
        ReportError: a needed topic without messages, a frame without a needed joint or
            field, no frame that every stage holds (each names the bag and the topic).
        mocap_bridge.errors.BagError: not a bag, a damaged one (without ``salvage``), or a
            non-finite value in a scored stage (naming the bag, topic, frame and joint).
    """
    path = Path(bag)
    checked = open_bag(path, topics=(*_JOINT_TOPICS, *_STRING_TOPICS), salvage=salvage)
    frames: dict[str, dict[int, _JointFrame]] = {t: {} for t in _JOINT_TOPICS}
    strings: dict[str, list[str]] = {t: [] for t in _STRING_TOPICS}
    for message, msg in zip(checked.messages, checked.decoded, strict=True):
        if message.topic in frames:
            stamp = int(msg.header.stamp.sec) * 1_000_000_000 + int(msg.header.stamp.nanosec)
            frames[message.topic][stamp] = _JointFrame(
                tuple(msg.name),
                tuple(float(v) for v in msg.position),
                tuple(float(v) for v in msg.velocity),
                tuple(float(v) for v in msg.effort),
            )
        else:
            strings[message.topic].append(str(msg.data))
    for topic in REQUIRED_TOPICS:
        if not frames[topic]:
            raise ReportError(f'{path}: no messages on {topic}')
    common = set(frames[HUMAN])
    for topic in REQUIRED_TOPICS[1:]:
        common &= set(frames[topic])
    if not common:
        raise ReportError(f'{path}: no frame stamp common to {", ".join(REQUIRED_TOPICS)}')
    stamps = sorted(common)
    events = [_event(text) for text in strings[EVENTS]]
    start = next((e for e in events if e.get('kind') == 'start'), None)
    label, iteration = _bag_identity(path, start)
    rate = _rate_hz(start, stamps)
    joints = frames[RETARGET][stamps[0]].names
    human_joints = frames[HUMAN][stamps[0]].names

    def table(topic: str, field: str = 'position', names: Sequence[str] = joints) -> FloatArray:
        # the performer's values are drawn, not scored: a gap may be NaN there
        return _table(frames[topic], stamps, names, field, f'{path}: {topic}', topic != HUMAN)

    feedforward = None
    if frames[FEEDFORWARD] and common <= set(frames[FEEDFORWARD]):
        feedforward = table(FEEDFORWARD, 'effort')
    return TrialRun(
        bag=path,
        label=label,
        iteration=iteration,
        stamps_ns=np.array(stamps, dtype=np.int64),
        rate_hz=rate,
        joints=joints,
        retarget=table(RETARGET),
        limited=table(LIMITED),
        command=table(COMMAND),
        command_velocity=table(COMMAND, 'velocity'),
        executed=table(EXECUTED),
        executed_velocity=table(EXECUTED, 'velocity'),
        effort=table(EXECUTED, 'effort'),
        feedforward=feedforward,
        human_joints=human_joints,
        human=table(HUMAN, names=human_joints),
        human_description=strings[HUMAN_DESCRIPTION][-1] if strings[HUMAN_DESCRIPTION] else None,
        robot_description=strings[ROBOT_DESCRIPTION][-1] if strings[ROBOT_DESCRIPTION] else None,
        salvaged=checked.warning() if checked.findings else None,
    )


def _event(text: str) -> dict[str, Any]:
    try:
        data = json.loads(text)
    except json.JSONDecodeError:
        return {}
    return data if isinstance(data, dict) else {}


def _bag_identity(path: Path, start: Mapping[str, Any] | None) -> tuple[str, int]:
    match = _BAG_NAME.match(path.name)
    if match is not None:
        return match['label'], int(match['iteration'])
    if start is not None and isinstance(start.get('trial'), str):
        iteration = start.get('iteration')
        if isinstance(iteration, int) and not isinstance(iteration, bool):
            return str(start['trial']), iteration
    raise ReportError(
        f'{path}: cannot tell trial and iteration: expected a folder <trial>_iter<k> '
        f'or a start event on {EVENTS}'
    )


def _rate_hz(start: Mapping[str, Any] | None, stamps: Sequence[int]) -> float:
    rate = start.get('rate_hz') if start is not None else None
    if isinstance(rate, int | float) and not isinstance(rate, bool) and rate > 0:
        return float(rate)
    if len(stamps) > 1:
        step = float(np.median(np.diff(np.asarray(stamps, dtype=np.float64))))
        if step > 0:
            return 1e9 / step
    return 1.0


def load_run(directory: str | os.PathLike[str], salvage: bool = False) -> Run:
    """Every bag of a run (:func:`find_bags`), grouped by trial label and iteration.

    Args:
        directory: the run directory (``DIR/bags/*``) or a folder of bag folders.
        salvage: read bags that do not check out from their usable messages
            (:func:`read_trial`).

    Raises:
        ReportError: see :func:`find_bags` and :func:`read_trial`; two bags of one trial
            and iteration.
    """
    bags = find_bags(directory)
    by_label: dict[str, dict[int, TrialRun]] = {}
    for bag in bags:
        trial = read_trial(bag, salvage)
        iterations = by_label.setdefault(trial.label, {})
        if trial.iteration in iterations:
            raise ReportError(
                f'{bag}: trial {trial.label!r} iteration {trial.iteration} is also in '
                f'{iterations[trial.iteration].bag}'
            )
        iterations[trial.iteration] = trial
    trials = {
        label: tuple(by_label[label][k] for k in sorted(by_label[label]))
        for label in sorted(by_label)
    }
    return Run(root=bags[0].parent, trials=trials)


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
def assessment_joints() -> tuple[str, ...]:
    """The eight joints of SPEC §2.5, from the robot configuration."""
    _offscreen_gl()
    from db_sim_robot.description import load_robot_config

    return tuple(load_robot_config().assessment_joints)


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
    eight = tuple(joints) if joints is not None else assessment_joints()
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


# --- figures ----------------------------------------------------------------------------------
def _save(fig: Figure, path: Path) -> Path:
    FigureCanvasAgg(fig)
    fig.savefig(path, dpi=100)
    return path


def _safe_name(label: str) -> str:
    return re.sub(r'[^A-Za-z0-9_.-]+', '_', label) or 'trial'


def plot_error_matrix(summary: Mapping[str, Any], path: Path) -> Path:
    """Heatmap of the error matrix with its numbers (the paper's Figure 7)."""
    e = np.asarray(summary['matrix'], dtype=np.float64)
    names = list(summary['short_labels'])
    n = len(names)
    size = max(4.0, 0.75 * n + 2.5)
    fig = Figure(figsize=(size + 1.2, size))
    ax = fig.add_subplot()
    image = ax.imshow(e, cmap='Greys', vmin=0.0, vmax=max(float(e.max()), 1e-12))
    fig.colorbar(image, ax=ax, label='tenths of rad²')
    threshold = 0.5 * float(e.max())
    for a in range(n):
        for b in range(n):
            ax.text(
                b,
                a,
                f'{e[a, b]:.2f}',
                ha='center',
                va='center',
                fontsize=9 if n <= 8 else 7,
                color='white' if e[a, b] > threshold else 'black',
                fontweight='bold' if a == b else 'normal',
            )
        best = int(np.argmin(e[a]))
        ax.add_patch(Rectangle((best - 0.5, a - 0.5), 1, 1, fill=False, ec='tab:red', lw=2))
    ax.set_xticks(range(n), names, rotation=45, ha='right')
    ax.set_yticks(range(n), names)
    ax.set_xlabel('robot: executed (/db), last iteration of trial b')
    ax.set_ylabel('human: IK output (/retarget) of trial a')
    ax.set_title(
        f'E[a, b], align={summary["align"]} (red: row minimum)\n'
        + '\n'.join(counts_sentence(summary).split(' | ')),
        fontsize=9,
    )
    fig.tight_layout()
    return _save(fig, path)


def _limits() -> dict[str, tuple[float, float]]:
    _offscreen_gl()
    from db_sim_robot.description import load_limits

    return {
        name: (limit.min_position, limit.max_position)
        for name, limit in load_limits().items()
        if limit.has_position_limits
    }


def plot_stages(trial: TrialRun, path: Path, joints: Sequence[str] = FIGURE3_JOINTS) -> Path:
    """Per joint: IK output, after angle scaling, after velocity scaling, limits (Figure 3)."""
    names = [j for j in joints if j in trial.joints]
    limits = _limits()
    t = trial.t
    fig = Figure(figsize=(8.0, 2.2 * len(names) + 0.8))
    axes = fig.subplots(len(names), 1, sharex=True, squeeze=False)[:, 0]
    for ax, name in zip(axes, names, strict=True):
        c = trial.joints.index(name)
        ax.plot(t, trial.retarget[:, c], color='tab:gray', lw=2.5, label='IK output (/retarget)')
        ax.plot(t, trial.limited[:, c], color='tab:blue', lw=1.5, label='after angle scaling')
        ax.plot(t, trial.command[:, c], 'k--', lw=1.2, label='after velocity scaling')
        if name in limits:
            for value in limits[name]:
                ax.axhline(value, color='tab:red', lw=1, ls=':')
        ax.set_ylabel(f'{name} [rad]')
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8, loc='best')
    axes[0].set_title(
        f'{trial.label}, iteration {trial.iteration} (red: joint limits)', fontsize=9
    )
    axes[-1].set_xlabel('time [s]')
    fig.tight_layout()
    return _save(fig, path)


def plot_tracking(
    iterations: Sequence[TrialRun], path: Path, joints: Sequence[str] = TRACKING_JOINTS
) -> Path:
    """Desired vs executed in the first and the last iteration (Figure 4)."""
    shown = [iterations[0]] if len(iterations) == 1 else [iterations[0], iterations[-1]]
    names = [j for j in joints if j in shown[0].joints]
    fig = Figure(figsize=(5.0 * len(shown) + 0.5, 2.2 * len(names) + 0.8))
    axes = fig.subplots(len(names), len(shown), sharex=True, sharey='row', squeeze=False)
    for col, trial in enumerate(shown):
        t = trial.t
        for row, name in enumerate(names):
            ax = axes[row, col]
            c = trial.joints.index(name)
            ax.plot(t, trial.command[:, c], 'k--', lw=1.2, label='desired (command)')
            ax.plot(t, trial.executed[:, c], color='tab:orange', lw=1.5, label='executed (/db)')
            ax.grid(alpha=0.3)
            if col == 0:
                ax.set_ylabel(f'{name} [rad]')
            if row == 0:
                rms = rms_error(trial.command, trial.executed)
                ax.set_title(f'iteration {trial.iteration} (rms {rms:.4f} rad)', fontsize=9)
        axes[-1, col].set_xlabel('time [s]')
    axes[0, 0].legend(fontsize=8, loc='best')
    fig.suptitle(shown[0].label, fontsize=9)
    fig.tight_layout()
    return _save(fig, path)


def plot_rms(summary: Mapping[str, Any], path: Path) -> Path:
    """RMS tracking error per iteration, one line per trial (all joints; the eight)."""
    many = len(summary['labels']) > 12  # the legend goes beside the axes, in columns
    columns = math.ceil(len(summary['labels']) / 22) if many else 1
    fig = Figure(figsize=(10.0 + 1.4 * columns if many else 10.0, 4.0))
    axes = fig.subplots(1, 2, sharey=True)
    for ax, key, title in (
        (axes[0], 'rms_rad', 'all joints'),
        (axes[1], 'rms_rad_eight', 'the eight assessment joints'),
    ):
        for label, short in zip(summary['labels'], summary['short_labels'], strict=True):
            ax.plot(summary['iterations'][label], summary[key][label], 'o-', label=short)
        ax.set_xlabel('iteration')
        ax.set_title(f'RMS command − executed, {title}', fontsize=9)
        ax.set_yscale('log')
        ax.grid(alpha=0.3, which='both')
        ax.xaxis.get_major_locator().set_params(integer=True)
    axes[0].set_ylabel('RMS [rad]')
    if many:
        handles, names = axes[1].get_legend_handles_labels()
        fig.legend(handles, names, fontsize=6, ncols=columns, loc='center right')
        fig.tight_layout(rect=(0.0, 0.0, 10.0 / (10.0 + 1.4 * columns), 1.0))
    else:
        axes[1].legend(fontsize=8)
        fig.tight_layout()
    return _save(fig, path)


# --- the filmstrip: performer skeleton and rendered robot ------------------------------------
def _offscreen_gl() -> None:
    """Offscreen MuJoCo rendering on the CPU unless the environment chose otherwise (must run
    before mujoco is first imported)."""
    os.environ.setdefault('MUJOCO_GL', 'osmesa')
    os.environ.setdefault('PYOPENGL_PLATFORM', 'osmesa')


def _mirror_names(name: str) -> list[str]:
    out = []
    for left, right in (('left', 'right'), ('Left', 'Right'), ('L_', 'R_'), ('l', 'r')):
        if name.startswith(left):
            out.append(right + name[len(left) :])
    return out


def skeleton_segments(
    urdf: str, names: Sequence[str], poses: npt.ArrayLike
) -> tuple[list[FloatArray], FloatArray]:
    """The performer's bones at each pose, by forward kinematics of its URDF (Pinocchio).

    Args:
        urdf: the performer's URDF text.
        names: joint names of the columns of ``poses`` (as in the model).
        poses: ``(K, len(names))`` joint values.

    Returns:
        Per pose, ``(S, 2, 3)`` segments between each frame and its parent frame [m]
        (zero-length ones left out), and the performer's left direction (unit, horizontal)
        at the first pose: mean of left − right over mirrored joints (``l…``/``r…``,
        ``Left…``/``Right…``), world +y if none.

    Raises:
        ReportError: Pinocchio cannot read the URDF.
    """
    import pinocchio as pin

    try:
        model = pin.buildModelFromXML(urdf)
    except (RuntimeError, ValueError) as err:
        raise ReportError(f'performer URDF: Pinocchio cannot read it: {err}') from None
    data = model.createData()
    q_names = [n for n in names if model.existJointName(n)]
    columns = [list(names).index(n) for n in q_names]
    joint_ids = [model.getJointId(n) for n in q_names]
    values = np.asarray(poses, dtype=np.float64)
    # bones: frame to parent frame, except those hanging off the world or a translation
    # (the root's offset from the world origin is no bone)
    translation = {
        j
        for j in range(model.njoints)
        if j == 0 or model.joints[j].shortname().startswith('JointModelP')
    }
    parents = [
        (f, model.frames[f].parentFrame)
        for f in range(1, model.nframes)
        if model.frames[model.frames[f].parentFrame].parentJoint not in translation
    ]
    segments: list[FloatArray] = []
    left = np.array([0.0, 1.0, 0.0])
    for k, pose in enumerate(values):
        q = pin.neutral(model)
        for c, jid in zip(columns, joint_ids, strict=True):
            joint = model.joints[jid]
            if joint.nq == 1:
                q[joint.idx_q] = pose[c]
            elif joint.nq == 2:  # continuous: cos, sin
                q[joint.idx_q : joint.idx_q + 2] = (math.cos(pose[c]), math.sin(pose[c]))
        pin.framesForwardKinematics(model, data, q)
        points = np.array([data.oMf[f].translation for f in range(model.nframes)])
        pairs = [(f, p) for f, p in parents if np.linalg.norm(points[f] - points[p]) > 1e-6]
        segments.append(
            np.array([[points[p], points[f]] for f, p in pairs], dtype=np.float64).reshape(
                -1, 2, 3
            )
        )
        if k == 0:
            joint_at = {
                str(model.names[i]): np.asarray(data.oMi[i].translation)
                for i in range(1, model.njoints)
            }
            diffs = [
                joint_at[n] - joint_at[m]
                for n in joint_at
                for m in _mirror_names(n)
                if m in joint_at
            ]
            if diffs:
                mean = np.mean(diffs, axis=0)
                mean[2] = 0.0
                if np.linalg.norm(mean) > 1e-9:
                    left = mean / np.linalg.norm(mean)
    return segments, left


def render_robot(
    poses: npt.ArrayLike,
    joints: Sequence[str],
    width: int = RENDER_WIDTH,
    height: int = RENDER_HEIGHT,
) -> list[UInt8Array]:
    """The robot at each pose, rendered by MuJoCo offscreen, seen from the front.

    Args:
        poses: ``(K, len(joints))`` joint angles [rad].
        joints: the robot joints of the columns (others stay at 0).
        width: image width [px].
        height: image height [px].

    Returns:
        ``K`` RGB images ``(height, width, 3)``.
    """
    _offscreen_gl()
    import mujoco

    from db_sim_robot.description import mujoco_joint_addresses, mujoco_model

    model = mujoco_model()
    model.vis.headlight.ambient[:] = (0.45, 0.45, 0.45)
    model.vis.headlight.diffuse[:] = (0.75, 0.75, 0.75)
    model.vis.headlight.specular[:] = (0.2, 0.2, 0.2)
    model.vis.global_.offwidth = max(int(model.vis.global_.offwidth), width)
    model.vis.global_.offheight = max(int(model.vis.global_.offheight), height)
    data = mujoco.MjData(model)
    qpos, _, _ = mujoco_joint_addresses(model, joints)
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.lookat[:] = (0.0, 0.0, 0.35)
    camera.distance = 2.4
    camera.azimuth = 180.0  # from +x (the robot's front) towards -x
    camera.elevation = -8.0
    images: list[UInt8Array] = []
    renderer = mujoco.Renderer(model, height, width)
    try:
        for pose in np.asarray(poses, dtype=np.float64):
            data.qpos[qpos] = pose
            mujoco.mj_kinematics(model, data)
            renderer.update_scene(data, camera=camera)
            images.append(np.asarray(renderer.render(), dtype=np.uint8).copy())
    finally:
        renderer.close()
    return images


def filmstrip_frames(trial: TrialRun, period_s: float = FILMSTRIP_PERIOD_S) -> list[int]:
    """Frame indices every ``period_s`` from the first frame."""
    t = trial.t
    out: list[int] = []
    k = 0
    while k * period_s <= t[-1] + 1e-9:
        index = int(np.argmin(np.abs(t - k * period_s)))
        if not out or index != out[-1]:
            out.append(index)
        k += 1
    return out


def plot_filmstrip(trial: TrialRun, path: Path) -> Path:
    """Every 0.33 s: the performer's skeleton above the robot at the executed pose (Fig. 6).

    Raises:
        ReportError: the bag has no performer URDF.
    """
    if trial.human_description is None:
        raise ReportError(f'{trial.bag}: no messages on {HUMAN_DESCRIPTION}')
    frames = filmstrip_frames(trial)
    segments, left = skeleton_segments(
        trial.human_description, trial.human_joints, trial.human[frames]
    )
    try:
        images: list[UInt8Array] | None = render_robot(trial.executed[frames], trial.joints)
        failure = ''
    except Exception as err:  # no OpenGL: keep the skeletons, say why the robot is missing
        warnings.warn(f'filmstrip: cannot render the robot: {err}', stacklevel=2)
        images, failure = None, str(err)
    # front view: screen x = the performer's left (seen from the front: the viewer's right)
    flat = np.concatenate([s.reshape(-1, 3) for s in segments if len(s)] or [np.zeros((1, 3))])
    horizontal = flat @ left
    lo = np.array([horizontal.min(), flat[:, 2].min()])
    hi = np.array([horizontal.max(), flat[:, 2].max()])
    center, half = (lo + hi) / 2, max(float((hi - lo).max()) / 2 * 1.08, 0.1)
    columns = min(FILMSTRIP_COLUMNS, len(frames))
    strips = math.ceil(len(frames) / columns)
    fig = Figure(figsize=(max(2.4 * columns, 6.0), 4.2 * strips + 0.8))
    grid = fig.add_gridspec(
        2 * strips,
        columns,
        hspace=0.1,
        wspace=0.04,
        left=0.02,
        right=0.98,
        bottom=0.02,
        top=1.0 - 0.8 / (4.2 * strips + 0.8),
    )
    t = trial.t
    for n, index in enumerate(frames):
        strip, col = divmod(n, columns)
        ax = fig.add_subplot(grid[2 * strip, col])
        for a, b in segments[n]:
            ax.plot([a @ left, b @ left], [a[2], b[2]], color='tab:blue', lw=1.8)
        ax.set_xlim(center[0] - half, center[0] + half)
        ax.set_ylim(center[1] - half, center[1] + half)
        ax.set_aspect('equal')
        ax.set_title(f'{t[index]:.2f} s', fontsize=8)
        ax.axis('off')
        ax = fig.add_subplot(grid[2 * strip + 1, col])
        if images is not None:
            ax.imshow(images[n])
        else:
            ax.text(0.5, 0.5, 'robot not rendered', ha='center', va='center', fontsize=7)
        ax.axis('off')
    fig.suptitle(
        f'{trial.label}\nperformer (top) and robot as executed, iteration {trial.iteration}'
        + (f' (render failed: {failure[:60]})' if failure else ''),
        fontsize=8,
    )
    return _save(fig, path)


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
        mocap_bridge.errors.BagError: a damaged bag (without ``salvage``), or a non-finite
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
        plot_stages(run.trials[first][0], out / f'figure3_{_safe_name(first)}.png'),
    ]
    for label, iterations in run.trials.items():
        figures.append(plot_tracking(iterations, out / f'tracking_{_safe_name(label)}.png'))
    for label in run.labels if filmstrip_all else [first]:
        figures.append(plot_filmstrip(run.last(label), out / f'filmstrip_{_safe_name(label)}.png'))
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


def comparison_table(comparison: Mapping[str, Mapping[str, Any]]) -> list[list[str]]:
    """The side-by-side counts as rows of text: a header, then per motion its run names'
    'diagonal smallest' counts ('N of M'), the bound's, and whether the style bar holds."""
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
    summaries: Mapping[str, Mapping[str, Any]],
    out: str | os.PathLike[str],
    bounds: Mapping[str, Mapping[str, Any]] | None = None,
    bench: Mapping[str, Any] | None = None,
    links: Mapping[str, str] | None = None,
) -> Path:
    """A comparison page ``OUT/index.html`` (and ``comparison.json``): per motion the runs'
    style matrices side by side with the feasible bound's (:func:`compare_runs`), and the
    fidelity-vs-budget curve of ``bench`` (:func:`plot_fidelity_vs_budget`) if it has one.

    Args:
        summaries: run name → its report's summary.
        out: the folder to write.
        bounds: motion → the feasible bound (see :func:`compare_runs`).
        bench: the contents of ``bench/results.json``, or None.
        links: run name → a link to its report (relative to ``out``).
    """
    esc = html.escape
    root = Path(out)
    root.mkdir(parents=True, exist_ok=True)
    comparison = compare_runs(summaries, bounds)
    table = comparison_table(comparison)
    names = table[0][1:-2]
    parts = [
        '<!DOCTYPE html>',
        '<html lang="en"><head><meta charset="utf-8"><title>Style: profiles compared</title>',
        '<style>body{font-family:sans-serif;margin:2em;max-width:1800px}'
        'table{border-collapse:collapse;margin:0.5em 0}'
        'td,th{border:1px solid #bbb;padding:3px 8px;text-align:right}'
        'th{background:#eee}td.diag{background:#e4ecf7}td.min{font-weight:bold;color:#b00}'
        '.row{display:flex;gap:2em;flex-wrap:wrap}'
        'img{max-width:100%;border:1px solid #ddd;margin:0.5em 0}</style></head><body>',
        '<h1>Style error matrices: profiles compared</h1>',
        '<p>Per motion set, E[a, b] in tenths of rad² (SPEC §2.5: human = IK output of trial a, '
        'robot = executed motion of trial b, last iteration) for each run, beside the feasible '
        "bound: every robot trial replaced by the best trajectory inside the DB's position and "
        'speed limits (<code>scripts/feasible_bound.py</code>). The style bar: the diagonal '
        'smallest in every row, on every run, for each set whose bound has it. Bold red: row '
        'minimum; shaded: diagonal.</p>',
        '<h2>Diagonal smallest</h2><table>',
        '<tr>' + ''.join(f'<th>{esc(h)}</th>' for h in table[0]) + '</tr>',
        *('<tr>' + ''.join(f'<td>{esc(c)}</td>' for c in row) + '</tr>' for row in table[1:]),
        '</table>',
    ]
    if links:
        parts.append(
            '<p>Reports: '
            + ', '.join(f'<a href="{esc(links[n])}">{esc(n)}</a>' for n in names if n in links)
            + '</p>'
        )
    for motion, c in comparison.items():
        parts.append(f'<h2>{esc(motion or "other")}</h2><div class="row">')
        parts.extend(_matrix_html(name, c['runs'][name]) for name in names if name in c['runs'])
        if c['bound'] is not None:
            parts.append(_matrix_html('feasible bound', c['bound']))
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
        json.dumps(comparison, indent=1, allow_nan=False) + '\n', encoding='utf-8'
    )
    index = root / 'index.html'
    index.write_text('\n'.join(parts) + '\n', encoding='utf-8')
    return index
