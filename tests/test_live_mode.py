"""Live mode that holds (issue 14, item 6): command-time stamps, learning from live trials.

- ``run_trials --mode live`` on a short HDM05 trial, with a CPU hog beside it (one core of
  the two busy): exit 0, every stage's frames recorded, ``db/joint_states`` stamps strictly
  increasing over the whole run (command time: see ``db_sim_node``) in the bags and at a
  reader with ROS's default QoS started before the run, the learner learned from every frame
  of both plays and the second play tracks better.
- ``make stress``: the same on the 20 demo trials with two learning iterations.

Not held yet (issue 14): that a default-QoS reader (keep last 10) gets *every* frame: the
stages' end-of-trial flushes still go out as a burst (pacing them pushed frames past a
back-to-back next trial's start, at which the recorder closes the bag).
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

import numpy as np
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from sensor_msgs.msg import JointState

from mocap_bridge import ros_io
from mocap_bridge.bag import open_bag
from mocap_bridge.graph import child_env, executable

ROOT = Path(__file__).resolve().parents[1]
HDM05 = ROOT / 'data/mocap/hdm05/amc'
#: the shortest HDM05 trial the project carries (82 frames at 120 Hz: shorter than the
#: chain's lookahead, so nearly all of it leaves the stages in their end-of-trial flushes)
SHORT = HDM05 / 'rotateArmsBothBackward1Reps/HDM_tr_rotateArmsBothBackward1Reps_015_120.amc'
DEMO_SETS = ('rotateArmsBothBackward1Reps', 'elbowToKnee1RepsLelbowStart')
COUNTED = (
    'retarget/joint_states',
    'limits/position/joint_states',
    'limits/velocity/joint_states',
    'db/joint_states',
)
#: ROS's default QoS for a subscription: keep last 10, reliable, volatile
DEFAULT_QOS = 10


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
    tmp_path: Path, domain: int, trials: list[str], iterations: int, timeout_s: float
) -> tuple[subprocess.CompletedProcess[str], DefaultQosReader]:
    """``run_trials --mode live`` beside a CPU hog, watched by a default-QoS reader that is
    up before the graph (closed by the caller's ``reader.close()``)."""
    reader = DefaultQosReader(domain, ('human/joint_states', *COUNTED))
    command = [str(executable('tracking_learner', 'run_trials')), '--mode', 'live']
    with cpu_hog():
        done = subprocess.run(
            [*command, '--trials', *trials, '--iterations', str(iterations)]
            + ['--out', str(tmp_path / 'run'), '--timeout', '60'],
            env=child_env(domain),
            capture_output=True,
            text=True,
            timeout=timeout_s,
        )
    time.sleep(0.5)  # the reader's last frames
    return done, reader


def check_live_run(
    tmp_path: Path, done: subprocess.CompletedProcess[str], reader: DefaultQosReader, plays: int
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
