"""Live mode that holds (issue 14, item 6): command-time stamps, learning from live trials,
the frames at a default-QoS reader.

- ``run_trials --mode live --profile live`` on a short HDM05 trial, with a CPU hog beside it
  (one core of the two busy): exit 0, every stage's frames recorded, ``db/joint_states``
  stamps strictly increasing over the whole run (command time: see ``db_sim_node``) in the
  bags and at a reader with ROS's default QoS (keep last 10, reliable) started before the
  run, the learner learned from every frame of both plays and the second play tracks better.
  That reader gets the frames of ``retarget/joint_states``, ``limits/*/joint_states`` and
  ``db/joint_states`` the bags hold, all but :data:`MISSED_MAX` of them (usually every one):
  the stages pace their end-of-trial flushes (:class:`puppet_graph.ros_io.StageNode`), and
  the recorder keeps a trial's bag open for its late frames after the next trial's start
  (:mod:`puppet_graph.recording`). The latency of the frames the lookahead releases (not
  the flushed tail) is within the budget plus :data:`LATENCY_SLACK_S` at the median (bag
  receive times of one stamp, performer frame → robot command).
- The same checks on the ``fidelity`` profile (0.75 s: flushes of 90 frames) over two short
  trials, one after the other: where the long flushes meet the next trial.
- ``make stress``: the same on the 20 demo trials with two learning iterations.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from sensor_msgs.msg import JointState

from puppet_graph import latency_budget, ros_io
from puppet_graph.bag import open_bag
from puppet_graph.processes import child_env, executable
from puppet_graph.trial import TrialEvent

ROOT = Path(__file__).resolve().parents[1]
HDM05 = ROOT / 'data/mocap/hdm05/amc'
#: the shortest HDM05 trial the project carries (82 frames at 120 Hz: shorter than the
#: chain's lookahead, so nearly all of it leaves the stages in their end-of-trial flushes)
SHORT = HDM05 / 'rotateArmsBothBackward1Reps/HDM_tr_rotateArmsBothBackward1Reps_015_120.amc'
#: the next shortest (83 frames)
SHORT_TOO = HDM05 / 'rotateArmsBothBackward1Reps/HDM_tr_rotateArmsBothBackward1Reps_014_120.amc'
DEMO_SETS = ('rotateArmsBothBackward1Reps', 'elbowToKnee1RepsLelbowStart')
COUNTED = (
    'retarget/joint_states',
    'limits/position/joint_states',
    'limits/velocity/joint_states',
    'db/joint_states',
)
#: ROS's default QoS for a subscription: keep last 10, reliable, volatile
DEFAULT_QOS = 10
#: the latency of a frame the lookahead releases may exceed the budget by this at the
#: median [s] (processing, six hops, a CPU hog beside them, one core left for the graph).
#: Measured on this 2-core VM with the 0.15 s live budget: p50 153-166 ms in a quiet hour,
#: 184-201 ms when the VM runs about twice as slow, and fresh-clone CI runs failed at 250 and
#: 326 ms against a 75 ms slack (before ``replay``'s ``performer_lead``, the IK mapper's set-up
#: of the performer at the first trial's start held that trial's frames 45 ms at the median,
#: up to 130). A whole extra lookahead (+150 ms) still fails it.
LATENCY_SLACK_S = 0.14
#: the part of a topic's frames the default-QoS reader may miss. Beside the CPU hog that
#: reader's own threads are starved too: a fresh-clone CI run on a slow VM lost 3 of 220
#: ``db/joint_states`` frames (its history of 10 overran while its process waited for the
#: core), and ``make stress`` runs lost 43-58 of 7,779 before the robot's hold was fixed, 0
#: in two since; a burst that such a reader cannot take (an unpaced flush: 80 of 90 lost)
#: fails it
MISSED_MAX = 0.02


@contextmanager
def cpu_hog() -> Iterator[subprocess.Popen[bytes]]:
    """A process that keeps one core busy for as long as it runs."""
    hog = subprocess.Popen([sys.executable, '-c', 'while True: pass'])
    try:
        yield hog
    finally:
        hog.kill()
        hog.wait()


class DefaultQosReader:
    """A node with default-QoS subscriptions, spun by a thread of its own in its own context:
    the stamps each topic delivered, in arrival order (its callback may take ``cost_s``)."""

    def __init__(self, domain: int, topics: tuple[str, ...], cost_s: float = 0.0) -> None:
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain)
        self.node = rclpy.create_node('default_qos_reader', context=self.context)
        self.stamps: dict[str, list[int]] = {topic: [] for topic in topics}
        self.cost_s = cost_s
        for topic in topics:
            self.node.create_subscription(
                JointState, topic, lambda msg, t=topic: self._take(t, msg), DEFAULT_QOS
            )
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _take(self, topic: str, msg: JointState) -> None:
        self.stamps[topic].append(ros_io.stamp_ns(msg.header.stamp))
        if self.cost_s:
            time.sleep(self.cost_s)  # a reader busy with each frame (the GIL free meanwhile)

    def _spin(self) -> None:
        while not self._stop.is_set() and self.context.ok():
            self.executor.spin_once(timeout_sec=0.05)

    def matched(self, topic: str) -> int:
        return self.node.count_publishers(topic)

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=5.0)
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)


def run_live(
    tmp_path: Path,
    domain: int,
    trials: list[str],
    iterations: int,
    timeout_s: float,
    profile: str = 'live',
) -> tuple[subprocess.CompletedProcess[str], DefaultQosReader]:
    """``run_trials --mode live --profile PROFILE`` beside a CPU hog, watched by a
    default-QoS reader that is up before the graph (closed by the caller's
    ``reader.close()``)."""
    reader = DefaultQosReader(domain, ('human/joint_states', *COUNTED))
    command = [str(executable('puppet_bringup', 'run_trials')), '--mode', 'live']
    with cpu_hog():
        done = subprocess.run(
            [*command, '--profile', profile, '--trials', *trials]
            + ['--iterations', str(iterations), '--out', str(tmp_path / 'run'), '--timeout', '60'],
            env=child_env(domain),
            capture_output=True,
            text=True,
            timeout=timeout_s,
        )
    time.sleep(0.5)  # the reader's last frames
    return done, reader


def missed_by_reader(bags: list[Path], reader: DefaultQosReader) -> dict[str, tuple[int, int]]:
    """Per topic the reader takes: (frames the bags hold, of those the default-QoS reader
    missed). ``human/joint_states`` (the source, not paced by the graph) tells a reader that
    fell behind from a stage that sent a burst."""
    out: dict[str, tuple[int, int]] = {}
    for topic in ('human/joint_states', *COUNTED):
        recorded: set[int] = set()
        for bag in bags:
            checked = open_bag(bag, topics=(f'/{topic}',))
            recorded |= {ros_io.stamp_ns(msg.header.stamp) for msg in checked.decoded}
        out[topic] = (len(recorded), len(recorded - set(reader.stamps[topic])))
    return out


def release_latencies(bags: list[Path], budget_s: float) -> np.ndarray:
    """Bag receive time of a stamp on ``/limits/velocity/joint_states`` less that on
    ``/human/joint_states`` [s], for every frame the chain's lookahead released — a trial's
    last ``sum of lookaheads`` frames leave the stages in their end-of-trial flushes and are
    left out."""
    out: list[float] = []
    topics = ('/human/joint_states', '/limits/velocity/joint_states', '/trial/events')
    for bag in bags:
        checked = open_bag(bag, topics=topics)
        logged: dict[str, dict[int, int]] = {topic: {} for topic in topics[:2]}
        start: TrialEvent | None = None
        for message, msg in zip(checked.messages, checked.decoded, strict=True):
            if message.topic == '/trial/events':
                event = TrialEvent.from_json(msg.data)
                start = event if event.kind == 'start' else start
            else:
                logged[message.topic][ros_io.stamp_ns(msg.header.stamp)] = message.log_time_ns
        assert start is not None, bag.name
        held = sum(latency_budget.split_budget(budget_s, start.rate_hz).values())
        human = sorted(logged['/human/joint_states'])
        for stamp in human[: max(0, len(human) - held)]:
            sent = logged['/limits/velocity/joint_states'][stamp]
            out.append((sent - logged['/human/joint_states'][stamp]) * 1e-9)
    return np.array(out)


def check_live_run(
    tmp_path: Path,
    done: subprocess.CompletedProcess[str],
    reader: DefaultQosReader,
    plays: int,
    profile: str = 'live',
) -> None:
    out = tmp_path / 'run'
    assert done.returncode == 0, done.stdout + done.stderr
    summary = json.loads((out / 'run.json').read_text())
    assert sum(map(len, summary['rms_rad'].values())) == plays
    bags = sorted(p for p in (out / 'bags').iterdir() if '_iter' in p.name)
    assert len(bags) == plays
    for bag in bags:
        checked = open_bag(bag, topics=('/human/joint_states', '/db/joint_states'))
        per: dict[str, list[int]] = {'/human/joint_states': [], '/db/joint_states': []}
        for message, msg in zip(checked.messages, checked.decoded, strict=True):
            per[message.topic].append(ros_io.stamp_ns(msg.header.stamp))
        human = per['/human/joint_states']
        # every command answered by a robot frame of its stamp (run_trials checked the rest)
        assert set(human) <= set(per['/db/joint_states']), bag.name
        assert np.all(np.diff(per['/db/joint_states']) > 0), bag.name
    # the reader with the default QoS: the robot's stamps strictly increasing over the whole
    # run (hold frames between trials included)
    robot = np.array(reader.stamps['db/joint_states'])
    backward = np.flatnonzero(np.diff(robot) <= 0)
    assert backward.size == 0, (
        f'db/joint_states stamps go back at {backward[:5]}: {robot[backward[:5]]}'
    )
    # the reader with the default QoS got the frames the bags hold, all but MISSED_MAX of them
    # (the bags' stamps are the reference; hold frames of db/joint_states between trials are
    # extra)
    missed = missed_by_reader(bags, reader)
    assert all(
        lost <= MISSED_MAX * recorded
        for topic, (recorded, lost) in missed.items()
        if topic in COUNTED
    ), f'(recorded, missed by a default-QoS reader) per topic: {missed}'
    # the frames the lookahead released reach the robot within the budget (a trial shorter
    # than the lookaheads leaves the stages in their flushes only: nothing to measure)
    budget = latency_budget.profile_budget(profile)
    latency = release_latencies(bags, budget)
    if profile != 'fidelity' or latency.size:
        p50, p99, top = np.percentile(latency, [50, 99, 100])
        ms = ', '.join(
            f'{k} {v * 1e3:.1f} ms' for k, v in (('p50', p50), ('p99', p99), ('max', top))
        )
        print(f'{profile} profile, latency of the frames the lookahead released: {ms}')
        assert p50 <= budget + LATENCY_SLACK_S, (p50, p99, top)
    _check_learning(out, summary, plays)


def _check_learning(out: Path, summary: dict[str, Any], plays: int) -> None:
    # the learner learned from every frame of every live play, and learning helps
    log = (out / 'logs' / 'learner.log').read_text()
    learned = re.findall(r'learned from (\d+) of (\d+) frames', log)
    assert len(learned) == plays and all(a == b for a, b in learned), learned
    for label, rms in summary['rms_rad'].items():
        assert rms[-1] < rms[0], (label, rms)


def test_live_run_trials_beside_a_cpu_hog_records_every_frame_with_rising_stamps(
    tmp_path: Path, ros_domain: int
) -> None:
    done, reader = run_live(tmp_path, ros_domain, [str(SHORT)], 1, timeout_s=150)
    try:
        check_live_run(tmp_path, done, reader, plays=2)
    finally:
        reader.close()


def test_fidelity_profile_flushes_reach_a_default_qos_reader_over_two_short_trials(
    tmp_path: Path, ros_domain: int
) -> None:
    trials = [str(SHORT), str(SHORT_TOO)]
    done, reader = run_live(tmp_path, ros_domain, trials, 1, timeout_s=200, profile='fidelity')
    try:
        check_live_run(tmp_path, done, reader, plays=4, profile='fidelity')
    finally:
        reader.close()


@pytest.mark.stress
@pytest.mark.timeout(3600)
def test_live_run_trials_on_the_20_demo_trials_beside_a_cpu_hog(
    tmp_path: Path, ros_domain: int
) -> None:
    trials = [str(HDM05 / name / '*.amc') for name in DEMO_SETS]
    done, reader = run_live(tmp_path, ros_domain, trials, 2, timeout_s=3000)
    try:
        check_live_run(tmp_path, done, reader, plays=60)
    finally:
        reader.close()
