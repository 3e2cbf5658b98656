"""``run_trials --trials FILES --iterations K --out DIR [--mode lockstep|live]``: the main job.

Starts the graph — ``record``, ``ik_mapper``, ``joint_limit_scaler``, ``velocity_limiter``,
``db_sim``, ``learner`` — as separate processes, each with its package's parameter file from
``config/`` (plus the few overrides this run needs: the output folders, the simulator's
mode, and in lockstep mode trials that start at their own first frame), waits until every
topic has its publishers and subscribers, then plays each trial K + 1 times: one ``replay``
process serves every motion file, an iteration per request (``trial/requests``), so the
graph need not discover a new process per iteration.
After each play it waits until the trial's bag is closed and, before the next iteration,
until the learner has saved the feedforward learned from it, and checks from the bag that
every stage holds every frame. One bag per trial and iteration lands in ``DIR/bags/``, the
learned feedforward in ``DIR/feedforward/``, node logs in ``DIR/logs/``, and ``DIR/run.json``
lists the trials with their RMS tracking error per iteration.

Every process is stopped with SIGINT at the end and must exit 0. A node that dies, or a
stage that loses frames, ends the run with exit code 1, naming the node and showing its log
tail. Bad arguments, or a ``DIR`` whose ``bags/`` or ``feedforward/`` hold an earlier run's
files: one line and exit code 2.
"""

from __future__ import annotations

import argparse
import glob
import json
import math
import os
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from rosbags.typesys import Stores, get_typestore

from mocap_bridge import ros_io
from mocap_bridge.bag import read_bag
from mocap_bridge.graph import NodeProcess, NodeProcessError, child_env, clean_shm
from mocap_bridge.trial import TrialEvent, TrialRequest

from . import graph_spec
from .assessment import rms_error
from .errors import LearningError

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)

#: Stages whose frames a trial's bag must hold in full (one per replayed frame).
STAGE_TOPICS = (
    '/human/joint_states',
    '/retarget/joint_states',
    '/limits/position/joint_states',
    '/limits/velocity/joint_states',
    '/db/joint_states',
    '/feedforward/effort',
)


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


class GraphFailed(Exception):
    """A node died, exited badly or a stage lost frames (the message says which)."""


def frames_of(bag: Path, topics: Sequence[str]) -> dict[str, list[object]]:
    """The deserialized messages per topic of a bag."""
    out: dict[str, list[object]] = {topic: [] for topic in topics}
    for message in read_bag(bag):
        if message.topic in out:
            out[message.topic].append(TYPESTORE.deserialize_cdr(message.data, message.msgtype))
    return out


def check_bag(bag: Path) -> tuple[int, float]:
    """Check that every stage holds every frame the source sent in a trial's bag; the number
    of those frames and the RMS tracking error [rad].

    Raises:
        GraphFailed: naming the topic that is short of frames.
    """
    msgs = frames_of(bag, STAGE_TOPICS)
    stamps = {ros_io.stamp_ns(m.header.stamp) for m in msgs['/human/joint_states']}  # type: ignore[attr-defined]
    frames = len(msgs['/human/joint_states'])
    for topic in STAGE_TOPICS:
        have = {ros_io.stamp_ns(m.header.stamp) for m in msgs[topic]}  # type: ignore[attr-defined]
        if len(have & stamps) < frames:
            raise GraphFailed(f'{bag.name}: {topic} holds {len(have & stamps)} of {frames} frames')
    command = {
        ros_io.stamp_ns(m.header.stamp): m.position for m in msgs['/limits/velocity/joint_states']
    }  # type: ignore[attr-defined]
    robot = [(ros_io.stamp_ns(m.header.stamp), m.position) for m in msgs['/db/joint_states']]  # type: ignore[attr-defined]
    pairs = [(command[s], q) for s, q in robot if s in command]
    return frames, rms_error(np.array([c for c, _ in pairs]), np.array([q for _, q in pairs]))


def request_channel(node: Any, on_status: Callable[[TrialRequest], object]) -> Any:
    """On ``node``: the publisher of requests to a serving ``replay`` (play this iteration
    of this file), and a subscription that hands each of its answers to ``on_status``."""
    from std_msgs.msg import String

    node.create_subscription(
        String,
        ros_io.TRIAL_REQUEST_STATUS,
        lambda msg: on_status(TrialRequest.from_json(msg.data)),
        ros_io.EVENT_QOS,
    )
    return node.create_publisher(String, ros_io.TRIAL_REQUESTS, ros_io.EVENT_QOS)


class Orchestrator:
    """Starts the graph, plays the trials, stops the graph (see the module docstring)."""

    def __init__(self, options: RunOptions, env: dict[str, str]) -> None:
        self.options = options
        self.env = env
        out = options.out
        self.bags, self.learned, self.logs = out / 'bags', out / 'feedforward', out / 'logs'
        lockstep = options.mode == 'lockstep'
        overrides: dict[str, dict[str, object]] = {
            'record': {'output_dir': str(self.bags)},
            # lockstep: each iteration's command starts at the trial's own first frame, and
            # the simulator brings the robot there before it (a repeatable trial to learn on)
            'velocity_limiter': {'continue_across_trials': not lockstep},
            'db_sim': {'mode': options.mode, 'feedforward': 'wait' if lockstep else 'optional'},
            'learner': {'save_dir': str(self.learned)},
        }
        self.nodes = [
            NodeProcess(
                node.package,
                node.executable,
                log_dir=self.logs,
                env=env,
                params_files=[node.config()],
                params=overrides.get(node.executable),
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

        clean_shm()  # what processes killed in an earlier run left in /dev/shm
        for node in self.nodes:
            node.start()
        rclpy.init()
        self.probe = rclpy.create_node('run_trials')
        self.requests = request_channel(self.probe, self._status.append)
        endpoints = graph_spec.endpoints()
        if any(node.name == 'replay' for node in self.nodes):
            endpoints[ros_io.TRIAL_REQUESTS] = (1, 1)  # this node → replay
            endpoints[ros_io.TRIAL_REQUEST_STATUS] = (1, 1)  # and back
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
        events = graph_spec.endpoints()[graph_spec.TRIAL_EVENTS][1]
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
        """Play one iteration of a trial; (frames, RMS tracking error [rad])."""
        if trial.is_dir():
            source = self._source(trial).start()
            self._wait(lambda: not source.running(), f'{source.name} of {trial.name}')
            code = source.stop()
            if code != 0:
                raise GraphFailed(
                    f'node {source.name} ({trial}) exited {code}:\n{source.log_tail()}'
                )
        else:
            self._request(trial, iteration)
        bag = self.bags / f'{label}_iter{iteration}'
        learned = self.learned / f'{label}_{iteration + 1}.npz'
        self._wait(lambda: (bag / 'metadata.yaml').exists(), f'the bag {bag.name} to close')
        self._wait(learned.exists, f'the learner to learn from {bag.name}')
        return check_bag(bag)

    def stop(self) -> dict[str, int]:
        import rclpy

        codes = {node.name: node.stop() for node in self.nodes}
        if self.probe is not None:
            self.probe.destroy_node()
            self.probe = None
        rclpy.try_shutdown()
        return codes

    def plays(self) -> list[tuple[Path, str, int]]:
        """(source, trial label, iteration) in playing order: each motion file K + 1 times,
        each recorded bag once (its label and iteration are its trial's)."""
        out: list[tuple[Path, str, int]] = []
        for trial in self.options.trials:
            if trial.is_dir():
                event = bag_trial(trial)
                out.append((trial, event.trial, event.iteration))
            else:
                out.extend((trial, trial.stem, k) for k in range(self.options.iterations + 1))
        return out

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


def bag_trial(bag: Path) -> TrialEvent:
    """The start event of a recorded trial bag.

    Raises:
        LearningError: the bag holds no trial start event.
    """
    for message in read_bag(bag):
        if message.topic == f'/{graph_spec.TRIAL_EVENTS}':
            event = TrialEvent.from_json(
                TYPESTORE.deserialize_cdr(message.data, message.msgtype).data
            )
            if event.kind == 'start':
                return event
    raise LearningError(f'{bag}: no trial start event on /{graph_spec.TRIAL_EVENTS}')


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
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
    parser.add_argument('--rate-scale', type=float, default=1.0, help='replay speed (1; inf)')
    parser.add_argument('--timeout', type=float, default=120.0, help='longest wait [s] (120)')
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        if args.iterations < 0:
            raise LearningError(f'--iterations: expected >= 0, got {args.iterations}')
        if not (args.rate_scale > 0):
            raise LearningError(f'--rate-scale: expected > 0, got {args.rate_scale}')
        options = RunOptions(
            tuple(trial_files(args.trials)),
            args.iterations,
            args.out.resolve(),
            args.mode,
            args.rate_scale,
            args.timeout,
        )
        for folder in ('bags', 'feedforward'):
            old = options.out / folder
            if old.is_dir() and any(old.iterdir()):
                # the run waits for each trial's bag and learned feedforward to appear there,
                # and a restarted learner would take an old run's feedforward: only this run's
                raise LearningError(
                    f'--out: {old} holds files of an earlier run: choose another folder or '
                    'remove them'
                )
    except LearningError as err:
        print(f'run_trials: {err}', file=sys.stderr)
        return 2
    options.out.mkdir(parents=True, exist_ok=True)
    env = child_env(None, {'ROS_LOG_DIR': str(options.out / 'logs' / 'ros')})
    orchestrator = Orchestrator(options, env)
    start = time.monotonic()
    code = 0
    results: dict[str, list[float]] = {}
    try:
        orchestrator.start()
        print(
            f'graph up ({len(orchestrator.nodes)} nodes, {options.mode} mode, domain '
            f'{os.environ.get("ROS_DOMAIN_ID", "0")}); {len(options.trials)} trials × '
            f'{options.iterations + 1}',
            flush=True,
        )
        results = orchestrator.run()
    except (GraphFailed, NodeProcessError) as err:
        print(f'run_trials: {err}', file=sys.stderr)
        code = 1
    except KeyboardInterrupt:
        print('run_trials: interrupted', file=sys.stderr)
        code = 130
    finally:
        codes = orchestrator.stop()
    bad = {name: c for name, c in codes.items() if c != 0}
    if bad:
        for node in orchestrator.nodes:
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
        'rate_scale': options.rate_scale if math.isfinite(options.rate_scale) else 'inf',
        'rms_rad': results,
        'exit_codes': codes,
        'wall_s': round(time.monotonic() - start, 1),
    }
    (options.out / 'run.json').write_text(json.dumps(summary, indent=1) + '\n', encoding='utf-8')
    if code == 0:
        print(f'{sum(map(len, results.values()))} trial runs recorded in {orchestrator.bags}')
    return code


if __name__ == '__main__':
    raise SystemExit(main())
