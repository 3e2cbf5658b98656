"""Reading a run from its bags alone: the recorded topics, :class:`TrialRun`, :class:`Run`,
:func:`read_trial` (frames matched by ``header.stamp``, joints by name) and :func:`load_run`.
"""

from __future__ import annotations

import json
import os
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from humanoid_description.files import DEFAULT_ROBOT, description_path, robot_names
from humanoid_description.limits import load_limits
from puppet_graph import topics
from puppet_graph.bag import open_bag
from puppet_graph.errors import BagError

from .common import FloatArray, IntArray, ReportError

#: Topics every bag must hold (JointState), and what they are.
REQUIRED_TOPICS = tuple(topics.in_bag(t) for t in topics.STAGE_STREAMS)
HUMAN, RETARGET, LIMITED, COMMAND, EXECUTED = REQUIRED_TOPICS
FEEDFORWARD = topics.in_bag(topics.FEEDFORWARD)
HUMAN_DESCRIPTION = topics.in_bag(topics.HUMAN_DESCRIPTION)
ROBOT_DESCRIPTION = topics.in_bag(topics.ROBOT_DESCRIPTION)
EVENTS = topics.in_bag(topics.TRIAL_EVENTS)
_JOINT_TOPICS = (*REQUIRED_TOPICS, FEEDFORWARD)
_STRING_TOPICS = (HUMAN_DESCRIPTION, ROBOT_DESCRIPTION, EVENTS)

_BAG_NAME = re.compile(r'^(?P<label>.+)_iter(?P<iteration>\d+)$')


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
            check out (:meth:`puppet_graph.bag.CheckedBag.warning`); None for a sound bag.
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
        robot: the robot that ran them, by name (the one whose joints the bags hold).
    """

    root: Path
    trials: dict[str, tuple[TrialRun, ...]]
    robot: str = DEFAULT_ROBOT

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
        puppet_graph.errors.BagError: (``finite``) a NaN or infinite value: the message names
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

    The bag goes through the checked reader (:func:`puppet_graph.bag.open_bag`): one that does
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
        puppet_graph.errors.BagError: not a bag, a damaged one (without ``salvage``), or a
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
    first = next(iter(trials.values()))[0]
    return Run(root=bags[0].parent, trials=trials, robot=robot_of(first.joints, first.bag))


def robot_of(joints: Sequence[str], bag: Path) -> str:
    """The shipped robot whose actuated joints are ``joints`` (a bag's ``/db`` joints).

    Raises:
        ReportError: No shipped robot has those joints.
    """
    for robot in robot_names():
        if set(load_limits(description_path(robot))) == set(joints):
            return robot
    raise ReportError(
        f"{bag}: its robot joints are no shipped robot's ({', '.join(robot_names())}): "
        f'{", ".join(joints[:4])}, ...'
    )
