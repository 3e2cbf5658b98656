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

import json
import math
import signal
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from puppet_graph import ros_io, topics
from puppet_graph.bag import bag_closed, open_bag
from puppet_graph.errors import BagError
from puppet_graph.processes import (
    NodeProcess,
    NodeProcessError,
    ProcessGroup,
    child_env,
    clean_shm,
)
from puppet_graph.trial import TrialRequest
from tracking_learner.assessment import rms_error
from tracking_learner.errors import LearningError

from . import graph_spec
from .errors import BringupError
from .ros_launch import graph_overrides
from .run_plan import (
    RunOptions,
    arguments_parser,
    check_domain_free,
    domain_of,
    plays_of,
    run_options,
)

#: Stages whose frames a trial's bag must hold in full (one per replayed frame).
STAGE_TOPICS = tuple(topics.in_bag(t) for t in (*topics.STAGE_STREAMS, topics.FEEDFORWARD))


class GraphFailed(BringupError):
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
                    options.robot,
                    options.view_port,
                    options.plant_mismatch,
                ),
                group=self.group,
            )
            for node in graph_spec.graph_nodes(options.tf, options.view_port is not None)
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
        endpoints = graph_spec.endpoints(
            graph_spec.graph_nodes(self.options.tf, self.options.view_port is not None)
        )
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
            params['topics'] = [topics.in_bag(t) for t in graph_spec.BAG_REPLAY.publishes]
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
        args = arguments_parser().parse_args(argv)
    except SystemExit as done:  # --help (0), or a bad argument (2: one line said so)
        return done.code if isinstance(done.code, int) else 2
    env = child_env(None)
    try:
        options = run_options(args)
        check_domain_free(domain_of(env))
    except BringupError as err:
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
        except (GraphFailed, NodeProcessError, BringupError, LearningError) as err:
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
        'robot': options.robot,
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
