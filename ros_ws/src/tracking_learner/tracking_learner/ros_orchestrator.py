"""``run_trials --trials FILES --iterations K --out DIR [--mode lockstep|live] [--profile
live|fidelity | --latency-budget S]``: the main job.

Starts the graph — ``record``, ``ik_mapper``, ``joint_limit_scaler``, ``velocity_limiter``,
``db_sim``, ``learner`` — as separate processes, each with its package's parameter file from
``config/`` (plus the few overrides this run needs: the output folders, the simulator's
mode, the latency budget of ``--profile`` / ``--latency-budget`` for the three buffering
stages, and in lockstep mode trials that start at their own first frame), waits until every
topic has its publishers and subscribers, then plays each trial K + 1 times: one ``replay``
process serves every motion file, an iteration per request (``trial/requests``), so the
graph need not discover a new process per iteration.
After each play it waits until the trial's bag is closed and, before the next iteration,
until the learner has saved the feedforward learned from it, and checks from the bag that
every stage holds every frame. One bag per trial and iteration lands in ``DIR/bags/``, the
learned feedforward in ``DIR/feedforward/``, node logs in ``DIR/logs/``, and ``DIR/run.json``
lists the trials with their RMS tracking error per iteration.

Every process is stopped with SIGINT at the end and must exit 0. A node that dies, a stage
that loses frames, a trial whose bag holds no frame or already exists, or a wait that times
out (naming the trial and bag it waited for) ends the run with exit code 1, naming the node
and showing its log tail; SIGINT ends it with 130, SIGTERM with 143. Bad arguments, a
recorded trial bag that does not read (checked before the graph starts), two plays of the
same trial and iteration, a ``DIR`` whose ``bags/`` or ``feedforward/`` hold an earlier run's
files, or a graph of the project's nodes already running on the same ``ROS_DOMAIN_ID``: one
line and exit code 2.

The graph runs in a process group of its own (:class:`puppet_graph.processes.ProcessGroup`,
printed at the start and kept in ``run.json``): on every way out — an error, a timeout,
SIGINT, SIGTERM — what the polite stop left of it is killed, so no process outlives the run.
"""

from __future__ import annotations

import argparse
import glob
import json
import math
import signal
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from mocap_bridge.errors import MocapBridgeError
from mocap_bridge.readers import read_motion
from puppet_graph import latency_budget, ros_io, topics
from puppet_graph.bag import bag_closed, open_bag
from puppet_graph.errors import BagError, GraphError
from puppet_graph.processes import (
    NodeProcess,
    NodeProcessError,
    ProcessGroup,
    child_env,
    clean_shm,
    executable,
    running_executables,
)
from puppet_graph.ros_io import MAX_LOOKAHEAD_S
from puppet_graph.trial import TrialEvent, TrialRequest

from . import graph_spec
from .assessment import rms_error
from .errors import LearningError
from .ros_launch import graph_overrides

#: Stages whose frames a trial's bag must hold in full (one per replayed frame).
STAGE_TOPICS = tuple(topics.in_bag(t) for t in (*topics.STAGE_STREAMS, topics.FEEDFORWARD))


def trial_files(patterns: Sequence[str]) -> list[Path]:
    """Files named or matched by ``patterns`` (globs), in order, without repeats.

    Raises:
        LearningError: a pattern that matches no file.
    """
    files: list[Path] = []
    for pattern in patterns:
        matched = sorted(glob.glob(pattern)) or ([pattern] if Path(pattern).exists() else [])
        if not matched:
            raise LearningError(f'--trials: no file matches {pattern!r}')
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


class GraphFailed(Exception):
    """A node died, exited badly or a stage lost frames (the message says which)."""


class Interrupted(BaseException):
    """SIGTERM (or SIGINT) arrived: the run ends (the graph is stopped first)."""

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


def frames_of(bag: Path, topics: Sequence[str]) -> dict[str, list[Any]]:
    """The deserialized messages per topic of a bag, read through the checked reader.

    Raises:
        BagError: the bag does not check out (names it, the file and the topic).
    """
    checked = open_bag(bag, topics=topics)
    out: dict[str, list[Any]] = {topic: [] for topic in topics}
    for message, decoded in zip(checked.messages, checked.decoded, strict=True):
        out[message.topic].append(decoded)
    return out


def check_bag(bag: Path) -> tuple[int, float]:
    """Check that every stage holds every frame the source sent in a trial's bag; the number
    of those frames and the RMS tracking error [rad].

    Raises:
        GraphFailed: the bag does not read, holds no human frame, a topic is short of
            frames, or the RMS error is not a number (each naming the bag).
    """
    try:
        msgs = frames_of(bag, STAGE_TOPICS)
    except BagError as err:
        raise GraphFailed(str(err)) from None
    stamps = {
        ros_io.stamp_ns(m.header.stamp) for m in msgs[topics.in_bag(topics.HUMAN_JOINT_STATES)]
    }
    frames = len(msgs[topics.in_bag(topics.HUMAN_JOINT_STATES)])
    if frames == 0:
        raise GraphFailed(f'{bag}: /human/joint_states holds no frame (expected the trial)')
    for topic in STAGE_TOPICS:
        have = {ros_io.stamp_ns(m.header.stamp) for m in msgs[topic]}
        if len(have & stamps) < frames:
            raise GraphFailed(f'{bag.name}: {topic} holds {len(have & stamps)} of {frames} frames')
    command = {
        ros_io.stamp_ns(m.header.stamp): m.position
        for m in msgs[topics.in_bag(topics.ROBOT_COMMAND)]
    }
    robot = [
        (ros_io.stamp_ns(m.header.stamp), m.position)
        for m in msgs[topics.in_bag(topics.ROBOT_STATE)]
    ]
    pairs = [(command[s], q) for s, q in robot if s in command]
    error = rms_error(np.array([c for c, _ in pairs]), np.array([q for _, q in pairs]))
    if not math.isfinite(error):
        raise GraphFailed(f'{bag}: the RMS tracking error is {error} (expected a number)')
    return frames, error


#: The topics of a recorded trial bag that ``run_trials`` plays (``bag_replay``), and their types.
PLAYED_TOPICS = {
    f'/{topic}': topics.GRAPH_TOPICS[topic] for topic in graph_spec.BAG_REPLAY.publishes
}


def check_input_bag(bag: Path) -> TrialEvent:
    """Read a recorded trial bag given to ``--trials`` through the checked reader, before
    the graph starts: the topics it plays must have their graph types, and it must hold
    frames and a trial start event. That event.

    Raises:
        LearningError: naming the bag (and the topic and message where it is at fault).
    """
    try:
        checked = open_bag(bag, topics=PLAYED_TOPICS)
    except BagError as err:
        raise LearningError(str(err)) from None
    for topic, expected in PLAYED_TOPICS.items():
        got = checked.types.get(topic, expected)
        if got != expected:
            raise LearningError(f'{bag}: {topic}: expected {expected}, got {got}')
    events = topics.in_bag(topics.TRIAL_EVENTS)
    start: TrialEvent | None = None
    for n, (message, msg) in enumerate(zip(checked.messages, checked.decoded, strict=True)):
        if message.topic == events and start is None:
            try:
                event = TrialEvent.from_json(msg.data)
            except GraphError as err:
                raise LearningError(f'{bag}: {events} message {n + 1}: {err}') from None
            start = event if event.kind == 'start' else None
    if start is None:
        raise LearningError(f'{bag}: no trial start event on {events}')
    if not checked.counts.get(topics.in_bag(topics.HUMAN_JOINT_STATES)):
        raise LearningError(f'{bag}: /{topics.HUMAN_JOINT_STATES} holds no frame')
    return start


def request_channel(node: Any, on_status: Callable[[TrialRequest], object]) -> Any:
    """On ``node``: the publisher of requests to a serving ``replay`` (play this iteration
    of this file), and a subscription that hands each of its answers to ``on_status``."""
    from std_msgs.msg import String

    node.create_subscription(
        String,
        topics.TRIAL_REQUEST_STATUS,
        lambda msg: on_status(TrialRequest.from_json(msg.data)),
        ros_io.EVENT_QOS,
    )
    return node.create_publisher(String, topics.TRIAL_REQUESTS, ros_io.EVENT_QOS)


class Orchestrator:
    """Starts the graph, plays the trials, stops the graph (see the module docstring)."""

    def __init__(self, options: RunOptions, env: dict[str, str]) -> None:
        self.options = options
        self.env = env
        #: every process of the graph, the per-bag sources included, ends with it
        self.group = ProcessGroup(grace_s=5.0)
        self.source: NodeProcess | None = None  # a recorded bag's player, while it plays
        out = options.out
        self.bags, self.learned, self.logs = out / 'bags', out / 'feedforward', out / 'logs'
        self.nodes = [
            NodeProcess(
                node.package,
                node.executable,
                log_dir=self.logs,
                env=env,
                params_files=[node.config()],
                params=graph_overrides(
                    node.executable,
                    options.mode,
                    str(self.bags),
                    str(self.learned),
                    options.latency_budget_s,
                ),
                group=self.group,
            )
            for node in graph_spec.NODES
        ]
        if any(not trial.is_dir() for trial in options.trials):
            # one replay for every motion file: it plays each iteration on request, so no
            # new process has to be discovered by the graph per iteration
            self.nodes.append(self._source(None))
        self.probe: Any = None
        self._status: list[TrialRequest] = []

    def _check_alive(self) -> None:
        for node in self.nodes:
            if not node.running():
                code = node.wait(0)
                raise GraphFailed(f'node {node.name} exited (code {code}):\n{node.log_tail()}')

    def _wait(self, condition: object, what: str) -> None:
        import rclpy

        deadline = time.monotonic() + self.options.timeout_s
        while not condition():  # type: ignore[operator]
            self._check_alive()
            if time.monotonic() > deadline:
                raise GraphFailed(
                    f'timed out after {self.options.timeout_s:g} s waiting for {what}'
                )
            rclpy.spin_once(self.probe, timeout_sec=0.02)

    def start(self) -> None:
        import rclpy
        from rclpy.signals import SignalHandlerOptions

        clean_shm()  # what processes killed in an earlier run left in /dev/shm
        for node in self.nodes:
            node.start()
        # SIGINT and SIGTERM stay Python's (main's handlers): the graph is stopped first
        rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
        self.probe = rclpy.create_node('run_trials')
        self.requests = request_channel(self.probe, self._status.append)
        endpoints = graph_spec.endpoints()
        if any(node.name == 'replay' for node in self.nodes):
            endpoints[topics.TRIAL_REQUESTS] = (1, 1)  # this node → replay
            endpoints[topics.TRIAL_REQUEST_STATUS] = (1, 1)  # and back
        try:
            # the probe sees every endpoint; the nodes' own writers and readers match each
            # other pairwise, a little later (a frame sent before that is lost to a volatile
            # reader): 2 s more, once (discovery takes 0.1-0.3 s per pair, more when loaded)
            ros_io.wait_for_graph(
                self.probe, endpoints, timeout=self.options.timeout_s, settle=2.0
            )
        except TimeoutError as err:
            self._check_alive()
            raise GraphFailed(str(err)) from None

    def _source(self, bag: Path | None) -> NodeProcess:
        """The serving ``replay`` of motion files (``bag`` None), or ``bag_replay`` of a
        recorded trial bag's human topics (its own events included)."""
        events = graph_spec.endpoints()[topics.TRIAL_EVENTS][1]
        params: dict[str, object] = {
            'rate_scale': self.options.rate_scale,
            'wait_timeout': self.options.timeout_s,
            'wait_for_subscribers': 2,
            'wait_for_event_subscribers': events,
        }
        if bag is None:
            node = graph_spec.REPLAY
            params['serve'] = True
        else:
            node = graph_spec.BAG_REPLAY
            params['bag'] = str(bag)
            params['topics'] = [f'/{t}' for t in graph_spec.BAG_REPLAY.publishes]
        return NodeProcess(
            node.package,
            node.executable,
            log_dir=self.logs,
            env=self.env,
            params_files=[node.config()],
            params=params,
            group=self.group,
        )

    def _request(self, trial: Path, iteration: int) -> None:
        """Ask the serving replay to play one iteration; wait until it has."""
        from std_msgs.msg import String

        request = TrialRequest(str(trial), iteration)
        self._status.clear()
        self.requests.publish(String(data=request.to_json()))
        self._wait(lambda: bool(self._status), f'the replay of {trial.name}')
        answer = self._status[0]
        if not answer.ok:
            raise GraphFailed(f'replay of {trial}: {answer.error}')

    def play(self, trial: Path, label: str, iteration: int) -> tuple[int, float]:
        """Play one iteration of a trial; (frames, RMS tracking error [rad]).

        Raises:
            GraphFailed: naming the trial, its iteration and the bag.
        """
        bag = self.bags / f'{label}_iter{iteration}'
        try:
            return self._play(trial, label, bag, iteration)
        except GraphFailed as err:
            raise GraphFailed(f'{label} iteration {iteration} ({trial} -> {bag}): {err}') from None

    def _play(self, trial: Path, label: str, bag: Path, iteration: int) -> tuple[int, float]:
        if bag.exists():
            # another source on the domain was recorded under this trial's name, or a
            # trial was played twice: the recorder would refuse this one
            raise GraphFailed(f'{bag} exists before its trial was played')
        if trial.is_dir():
            self.source = source = self._source(trial).start()
            self._wait(lambda: not source.running(), f'{source.name} of {trial.name}')
            self.source = None
            code = source.stop()
            if code != 0:
                raise GraphFailed(
                    f'node {source.name} ({trial}) exited {code}:\n{source.log_tail()}'
                )
        else:
            self._request(trial, iteration)
        learned = self.learned / f'{label}_{iteration + 1}.npz'
        self._wait(lambda: bag_closed(bag), f'the recorder to close {bag}')
        self._wait(learned.exists, f'the learner to learn from {bag.name}')
        return check_bag(bag)

    def stop(self) -> dict[str, int]:
        """Stop every node (SIGINT; see :meth:`NodeProcess.stop`), then end what is left of
        the process group; the nodes' exit codes (a bag's player that was still playing
        included)."""
        import rclpy

        codes: dict[str, int] = {}
        try:
            for node in [*self.nodes, *([self.source] if self.source else [])]:
                if node.process is not None:
                    codes[node.name] = node.stop()
            self.source = None
            if self.probe is not None:
                self.probe.destroy_node()
                self.probe = None
            rclpy.try_shutdown()
        finally:
            self.group.close()
        return codes

    def plays(self) -> list[tuple[Path, str, int]]:
        """(source, trial label, iteration) in playing order (see :func:`plays_of`)."""
        return plays_of(self.options)

    def run(self) -> dict[str, list[float]]:
        """Every play; RMS tracking error per trial label, in iteration order."""
        results: dict[str, list[float]] = {}
        plays = self.plays()
        for n, (trial, label, k) in enumerate(plays, 1):
            start = time.monotonic()
            frames, error = self.play(trial, label, k)
            results.setdefault(label, []).append(error)
            print(
                f'[{n}/{len(plays)}] {label} iteration {k}: {frames} frames, '
                f'rms {error:.4f} rad, {time.monotonic() - start:.1f} s',
                flush=True,
            )
        return results


def plays_of(options: RunOptions) -> list[tuple[Path, str, int]]:
    """(source, trial label, iteration) in playing order: each motion file K + 1 times,
    each recorded bag once (its label and iteration are its trial's).

    Raises:
        LearningError: a recorded bag that does not read (see :func:`check_input_bag`),
            or two sources of the same trial and iteration (one bag name for both).
    """
    out: list[tuple[Path, str, int]] = []
    for trial in options.trials:
        if trial.is_dir():
            event = bag_trial(trial)
            out.append((trial, event.trial, event.iteration))
        else:
            out.extend((trial, trial.stem, k) for k in range(options.iterations + 1))
    seen: dict[tuple[str, int], Path] = {}
    for trial, label, k in out:
        if (label, k) in seen:
            raise LearningError(
                f'--trials: {seen[label, k]} and {trial} are both trial {label} iteration '
                f'{k} (one bag, {label}_iter{k}, for both): give one of them'
            )
        seen[label, k] = trial
    return out


def bag_trial(bag: Path) -> TrialEvent:
    """The start event of a recorded trial bag.

    Raises:
        LearningError: the bag does not read, or holds no trial start event.
    """
    return check_input_bag(bag)


class _Parser(argparse.ArgumentParser):
    """argparse, with its errors on one line (exit code 2)."""

    def error(self, message: str) -> Any:
        self.exit(2, f'{self.prog}: {message}\n')


def _parser() -> argparse.ArgumentParser:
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
    parser.add_argument('--rate-scale', type=float, default=1.0, help='replay speed (1; inf)')
    parser.add_argument('--timeout', type=float, default=120.0, help='longest wait [s] (120)')
    return parser


#: The executables whose processes make a graph of the project on a domain (and run_trials).
GRAPH_EXECUTABLES = (
    *((node.package, node.executable) for node in graph_spec.NODES),
    (graph_spec.REPLAY.package, graph_spec.REPLAY.executable),
    (graph_spec.BAG_REPLAY.package, graph_spec.BAG_REPLAY.executable),
    ('tracking_learner', 'run_trials'),
)


def domain_of(env: dict[str, str]) -> int:
    """The ROS domain of ``env`` (``ROS_DOMAIN_ID``; unset or empty: 0).

    Raises:
        LearningError: not a whole number.
    """
    text = env.get('ROS_DOMAIN_ID', '').strip() or '0'
    if not text.isdigit():
        raise LearningError(f'ROS_DOMAIN_ID: expected a whole number 0-232, got {text!r}')
    return int(text)


def check_domain_free(domain: int) -> None:
    """Refuse a domain on which processes of the project's graph run already (an earlier
    run's orphans would feed this run's recorder, or take its requests).

    Raises:
        LearningError: naming their pids and executables.
    """
    try:
        paths = [executable(package, name) for package, name in GRAPH_EXECUTABLES]
    except NodeProcessError as err:
        raise LearningError(str(err)) from None
    alive = running_executables(paths, domain)
    if alive:
        listed = ', '.join(f'pid {pid} ({name})' for pid, name in alive)
        raise LearningError(
            f'ROS_DOMAIN_ID {domain}: a graph of the project is running on it already: '
            f'{listed}; stop it (kill {" ".join(str(pid) for pid, _ in alive)}) or choose '
            'another ROS_DOMAIN_ID'
        )


def _options(args: argparse.Namespace) -> RunOptions:
    """The checked options of a run; its inputs read, its output folder made.

    Raises:
        LearningError: naming the argument (or the input bag) at fault.
    """
    if args.iterations < 0:
        raise LearningError(f'--iterations: expected >= 0, got {args.iterations}')
    if not (args.rate_scale > 0):
        raise LearningError(f'--rate-scale: expected > 0, got {args.rate_scale}')
    if not (math.isfinite(args.timeout) and args.timeout > 0):
        raise LearningError(f'--timeout: expected a finite time > 0 [s], got {args.timeout}')
    budget = latency_budget.profile_budget(args.profile)
    if args.latency_budget is not None:
        budget = args.latency_budget
        if not 0.0 <= budget <= MAX_LOOKAHEAD_S:  # NaN fails
            raise LearningError(
                f'--latency-budget: expected 0 <= S <= {MAX_LOOKAHEAD_S:g} [s], got {budget}'
            )
    out = args.out.resolve()
    if out.exists() and not out.is_dir():
        raise LearningError(f'--out: {out} exists and is not a folder')
    options = RunOptions(
        tuple(trial_files(args.trials)),
        args.iterations,
        out,
        args.mode,
        args.rate_scale,
        args.timeout,
        budget,
    )
    # every motion file read and every recorded bag read through the checked reader, and no
    # two plays of one trial and iteration (one bag name), before anything starts
    for trial in options.trials:
        if not trial.is_dir():
            try:
                read_motion(trial)
            except MocapBridgeError as err:
                raise LearningError(f'--trials: {err}') from None
    plays_of(options)
    for folder in ('bags', 'feedforward'):
        old = out / folder
        if old.is_dir() and any(old.iterdir()):
            # the run waits for each trial's bag and learned feedforward to appear there,
            # and a restarted learner would take an old run's feedforward: only this run's
            raise LearningError(
                f'--out: {old} holds files of an earlier run: choose another folder or remove them'
            )
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise LearningError(f'--out: cannot make the folder {out}: {err.strerror}') from None
    return options


@contextmanager
def _signals(handler: Callable[[int, Any], object]) -> Iterator[None]:
    """SIGINT and SIGTERM go to ``handler`` inside (in the main thread; elsewhere nothing
    changes); the previous handlers are restored after."""
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = {sig: signal.signal(sig, handler) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for sig, previous in old.items():
            signal.signal(sig, previous)


def _interrupt(signum: int, _: Any) -> None:
    raise Interrupted(signum)


def main(argv: Sequence[str] | None = None) -> int:
    try:
        args = _parser().parse_args(argv)
    except SystemExit as done:  # --help (0), or a bad argument (2: one line said so)
        return done.code if isinstance(done.code, int) else 2
    env = child_env(None)
    try:
        options = _options(args)
        check_domain_free(domain_of(env))
    except LearningError as err:
        print(f'run_trials: {err}', file=sys.stderr)
        return 2
    env['ROS_LOG_DIR'] = str(options.out / 'logs' / 'ros')
    start = time.monotonic()
    code = 0
    results: dict[str, list[float]] = {}
    codes: dict[str, int] = {}
    late: list[int] = []  # signals that came while the graph was being stopped
    orchestrator: Orchestrator | None = None
    with _signals(_interrupt):
        try:
            orchestrator = Orchestrator(options, env)
            print(
                f'graph in process group {orchestrator.group.pgid} (domain {domain_of(env)})',
                flush=True,
            )
            orchestrator.start()
            print(
                f'graph up ({len(orchestrator.nodes)} nodes, {options.mode} mode, latency budget '
                f'{options.latency_budget_s:g} s, domain '
                f'{domain_of(env)}); {len(options.trials)} trials × {options.iterations + 1}',
                flush=True,
            )
            results = orchestrator.run()
        except (GraphFailed, NodeProcessError, LearningError) as err:
            print(f'run_trials: {err}', file=sys.stderr)
            code = 1
        except (Interrupted, KeyboardInterrupt) as err:
            signum = err.signum if isinstance(err, Interrupted) else signal.SIGINT
            print(f'run_trials: interrupted ({signal.Signals(signum).name})', file=sys.stderr)
            code = 128 + signum
        finally:
            # the graph's stop is not to be cut short by another signal
            signal.signal(signal.SIGINT, lambda signum, _: late.append(signum))
            signal.signal(signal.SIGTERM, lambda signum, _: late.append(signum))
            if orchestrator is not None:
                codes = orchestrator.stop()
    if late and code == 0:
        code = 128 + late[0]
    bad = {name: c for name, c in codes.items() if c != 0}
    if bad and orchestrator is not None:
        for node in [*orchestrator.nodes]:
            if node.name in bad:
                print(
                    f'run_trials: node {node.name} exited {bad[node.name]}:\n{node.log_tail()}',
                    file=sys.stderr,
                )
        code = code or 1
    summary = {
        'trials': [str(t) for t in options.trials],
        'iterations': options.iterations,
        'mode': options.mode,
        'latency_budget_s': options.latency_budget_s,
        'rate_scale': options.rate_scale if math.isfinite(options.rate_scale) else 'inf',
        'rms_rad': results,
        'exit_codes': codes,
        'process_group': orchestrator.group.last_pgid if orchestrator else None,
        'wall_s': round(time.monotonic() - start, 1),
    }
    text = json.dumps(summary, indent=1, allow_nan=False)  # a NaN error is a failure above
    (options.out / 'run.json').write_text(text + '\n', encoding='utf-8')
    if code == 0 and orchestrator is not None:
        print(f'{sum(map(len, results.values()))} trial runs recorded in {orchestrator.bags}')
    return code


if __name__ == '__main__':
    raise SystemExit(main())
