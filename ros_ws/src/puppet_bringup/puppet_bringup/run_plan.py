"""What a ``run_trials`` run plays, checked before anything starts: its command line, the
trials (motion files read, recorded bags read through the checked reader), each play's trial
label and iteration, an output folder free of an earlier run's files, and a ROS domain free of
another graph of the project.
"""

from __future__ import annotations

import argparse
import glob
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from db_sim_robot.errors import SimulationError
from db_sim_robot.plant import load_mismatch
from humanoid_description.errors import DescriptionError
from humanoid_description.files import DEFAULT_ROBOT, robot_files
from mocap_bridge.errors import MocapBridgeError
from mocap_bridge.readers import read_motion
from puppet_graph import latency_budget, topics
from puppet_graph.bag import open_bag
from puppet_graph.errors import BagError, GraphError
from puppet_graph.processes import NodeProcessError, executable, running_executables
from puppet_graph.trial import TrialEvent

from . import graph_spec
from .errors import BringupError


def trial_files(patterns: Sequence[str]) -> list[Path]:
    """Files named or matched by ``patterns`` (globs), in order, without repeats.

    Raises:
        BringupError: a pattern that matches no file.
    """
    files: list[Path] = []
    for pattern in patterns:
        matched = sorted(glob.glob(pattern)) or ([pattern] if Path(pattern).exists() else [])
        if not matched:
            raise BringupError(f'--trials: no file matches {pattern!r}')
        files.extend(Path(m).resolve() for m in matched if Path(m).resolve() not in files)
    return files


@dataclass(frozen=True)
class RunOptions:
    """What ``run_trials`` was asked to do."""

    trials: tuple[Path, ...]
    iterations: int
    out: Path
    mode: str = 'lockstep'
    rate_scale: float = 1.0
    timeout_s: float = 120.0
    #: the chain's lookahead budget [s] (``--profile`` / ``--latency-budget``), given to
    #: every buffering stage (:mod:`puppet_graph.latency_budget`)
    latency_budget_s: float = latency_budget.PROFILES['fidelity']
    #: the robot by name (``humanoid_description.files.robot_files``), given to every node
    #: that knows the robot
    robot: str = DEFAULT_ROBOT
    #: also publish ``/tf`` and ``/tf_static`` live (``tf_publisher``)
    tf: bool = False
    #: also serve the Foxglove live view on this port (``live_view``; None: no view)
    view_port: int | None = None
    #: the simulated plant's difference from the description (``db_sim``'s
    #: ``plant_mismatch``: ``exact``, ``realistic`` or a YAML file; None: its file's)
    plant_mismatch: str | None = None


#: The topics of a recorded trial bag that ``run_trials`` plays (``bag_replay``), and their types.
PLAYED_TOPICS = {
    topics.in_bag(topic): topics.GRAPH_TOPICS[topic] for topic in graph_spec.BAG_REPLAY.publishes
}


def check_input_bag(bag: Path) -> TrialEvent:
    """Read a recorded trial bag given to ``--trials`` through the checked reader, before
    the graph starts: the topics it plays must have their graph types, and it must hold
    frames and a trial start event. That event.

    Raises:
        BringupError: naming the bag (and the topic and message where it is at fault).
    """
    try:
        checked = open_bag(bag, topics=PLAYED_TOPICS)
    except BagError as err:
        raise BringupError(str(err)) from None
    for topic, expected in PLAYED_TOPICS.items():
        got = checked.types.get(topic, expected)
        if got != expected:
            raise BringupError(f'{bag}: {topic}: expected {expected}, got {got}')
    events = topics.in_bag(topics.TRIAL_EVENTS)
    start: TrialEvent | None = None
    for n, (message, msg) in enumerate(zip(checked.messages, checked.decoded, strict=True)):
        if message.topic == events and start is None:
            try:
                event = TrialEvent.from_json(msg.data)
            except GraphError as err:
                raise BringupError(f'{bag}: {events} message {n + 1}: {err}') from None
            start = event if event.kind == 'start' else None
    if start is None:
        raise BringupError(f'{bag}: no trial start event on {events}')
    if not checked.counts.get(topics.in_bag(topics.HUMAN_JOINT_STATES)):
        raise BringupError(f'{bag}: /{topics.HUMAN_JOINT_STATES} holds no frame')
    return start


def plays_of(options: RunOptions) -> list[tuple[Path, str, int]]:
    """(source, trial label, iteration) in playing order: each motion file K + 1 times,
    each recorded bag once (its label and iteration are its trial's).

    Raises:
        BringupError: a recorded bag that does not read (see :func:`check_input_bag`),
            or two sources of the same trial and iteration (one bag name for both).
    """
    out: list[tuple[Path, str, int]] = []
    for trial in options.trials:
        if trial.is_dir():
            event = check_input_bag(trial)
            out.append((trial, event.trial, event.iteration))
        else:
            out.extend((trial, trial.stem, k) for k in range(options.iterations + 1))
    seen: dict[tuple[str, int], Path] = {}
    for trial, label, k in out:
        if (label, k) in seen:
            raise BringupError(
                f'--trials: {seen[label, k]} and {trial} are both trial {label} iteration '
                f'{k} (one bag, {label}_iter{k}, for both): give one of them'
            )
        seen[label, k] = trial
    return out


class _Parser(argparse.ArgumentParser):
    """argparse, with its errors on one line (exit code 2)."""

    def error(self, message: str) -> Any:
        self.exit(2, f'{self.prog}: {message}\n')


def arguments_parser() -> argparse.ArgumentParser:
    """``run_trials``'s command line."""
    parser = _Parser(
        prog='run_trials', description='Trials through the ROS graph with learning, recorded.'
    )
    parser.add_argument(
        '--trials',
        nargs='+',
        required=True,
        help='motion files (each played K + 1 times) or recorded trial bags (each played once: '
        'its human topics and events), or globs of them',
    )
    parser.add_argument('--iterations', type=int, default=2, help='learning iterations (2)')
    parser.add_argument('--out', type=Path, required=True, help='output directory')
    parser.add_argument('--mode', choices=('lockstep', 'live'), default='lockstep')
    parser.add_argument(
        '--profile',
        choices=tuple(latency_budget.PROFILES),
        default='fidelity',
        help='latency budget of the chain: '
        + ', '.join(f'{k} {v:g} s' for k, v in latency_budget.PROFILES.items())
        + ' (fidelity)',
    )
    parser.add_argument(
        '--latency-budget',
        type=float,
        metavar='S',
        help='the budget [s] itself (performer frame -> robot command, every lookahead); '
        'overrides --profile',
    )
    parser.add_argument('--robot', default=DEFAULT_ROBOT, help='the robot by name (db)')
    parser.add_argument('--rate-scale', type=float, default=1.0, help='replay speed (1; inf)')
    parser.add_argument('--timeout', type=float, default=120.0, help='longest wait [s] (120)')
    parser.add_argument(
        '--tf',
        action='store_true',
        help='also publish /tf and /tf_static of the robot and the performer live (tf_publisher)',
    )
    parser.add_argument(
        '--plant-mismatch',
        metavar='NAME|FILE',
        help='the simulated plant differs from the description the learner knows: exact '
        "(db_sim.yaml's), realistic, or a YAML file of the same form (db_sim_robot/config/plant)",
    )
    parser.add_argument(
        '--view',
        nargs='?',
        type=int,
        const=topics.LIVE_VIEW_PORT,
        metavar='PORT',
        help='also serve the Foxglove live view on ws://127.0.0.1:PORT (8765; this machine '
        'only: live_view)',
    )
    return parser


#: The executables whose processes make a graph of the project on a domain (and run_trials).
GRAPH_EXECUTABLES = (
    *((node.package, node.executable) for node in graph_spec.graph_nodes(tf=True, view=True)),
    (graph_spec.REPLAY.package, graph_spec.REPLAY.executable),
    (graph_spec.BAG_REPLAY.package, graph_spec.BAG_REPLAY.executable),
    ('puppet_bringup', 'run_trials'),
)


def domain_of(env: dict[str, str]) -> int:
    """The ROS domain of ``env`` (``ROS_DOMAIN_ID``; unset or empty: 0).

    Raises:
        BringupError: not a whole number.
    """
    text = env.get('ROS_DOMAIN_ID', '').strip() or '0'
    if not text.isdigit():
        raise BringupError(f'ROS_DOMAIN_ID: expected a whole number 0-232, got {text!r}')
    return int(text)


def check_domain_free(domain: int) -> None:
    """Refuse a domain on which processes of the project's graph run already (an earlier
    run's orphans would feed this run's recorder, or take its requests).

    Raises:
        BringupError: naming their pids and executables.
    """
    try:
        paths = [executable(package, name) for package, name in GRAPH_EXECUTABLES]
    except NodeProcessError as err:
        raise BringupError(str(err)) from None
    alive = running_executables(paths, domain)
    if alive:
        listed = ', '.join(f'pid {pid} ({name})' for pid, name in alive)
        raise BringupError(
            f'ROS_DOMAIN_ID {domain}: a graph of the project is running on it already: '
            f'{listed}; stop it (kill {" ".join(str(pid) for pid, _ in alive)}) or choose '
            'another ROS_DOMAIN_ID'
        )


def run_options(args: argparse.Namespace) -> RunOptions:
    """The checked options of a run; its inputs read, its output folder made.

    Raises:
        BringupError: naming the argument (or the input bag) at fault.
    """
    if args.iterations < 0:
        raise BringupError(f'--iterations: expected >= 0, got {args.iterations}')
    if not (args.rate_scale > 0):
        raise BringupError(f'--rate-scale: expected > 0, got {args.rate_scale}')
    if not (math.isfinite(args.timeout) and args.timeout > 0):
        raise BringupError(f'--timeout: expected a finite time > 0 [s], got {args.timeout}')
    budget = latency_budget.profile_budget(args.profile)
    if args.latency_budget is not None:
        budget = args.latency_budget
        if not 0.0 <= budget <= latency_budget.MAX_S:  # NaN fails
            raise BringupError(
                f'--latency-budget: expected 0 <= S <= {latency_budget.MAX_S:g} [s], got {budget}'
            )
    out = args.out.resolve()
    if out.exists() and not out.is_dir():
        raise BringupError(f'--out: {out} exists and is not a folder')
    options = RunOptions(
        tuple(trial_files(args.trials)),
        args.iterations,
        out,
        args.mode,
        args.rate_scale,
        args.timeout,
        budget,
        args.robot,
        args.tf,
        args.view,
        args.plant_mismatch,
    )
    try:
        if args.plant_mismatch is not None:
            load_mismatch(args.plant_mismatch)
    except SimulationError as err:
        raise BringupError(f'--plant-mismatch: {err}') from None
    try:
        robot_files(args.robot)
    except DescriptionError as err:
        raise BringupError(f'--robot: {err}') from None
    # every motion file read and every recorded bag read through the checked reader, and no
    # two plays of one trial and iteration (one bag name), before anything starts
    for trial in options.trials:
        if not trial.is_dir():
            try:
                read_motion(trial)
            except MocapBridgeError as err:
                raise BringupError(f'--trials: {err}') from None
    plays_of(options)
    for folder in ('bags', 'feedforward'):
        old = out / folder
        if old.is_dir() and any(old.iterdir()):
            # the run waits for each trial's bag and learned feedforward to appear there,
            # and a restarted learner would take an old run's feedforward: only this run's
            raise BringupError(
                f'--out: {old} holds files of an earlier run: choose another folder or remove them'
            )
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise BringupError(f'--out: cannot make the folder {out}: {err.strerror}') from None
    return options
