"""Stream faults into the live graph: nothing unsafe reaches the robot, every drop is counted.

``ik_mapper`` → ``joint_limit_scaler`` → ``velocity_limiter`` → ``db_sim`` (live mode) run as
separate processes with their shipped parameter files. This test is the source: a real HDM05
performer (played forth and back), with the faults a live capture has — NaN frames, missing
and unknown joints, reordered names, duplicated and out-of-order stamps, 10 % of the frames
dropped at random, bursts of frames sent at once — and then it stops mid-trial (no end
event). Checked: every command that reaches the simulator (``limits/velocity/joint_states``)
is inside the position limits and within the speed limit of the command before it; the
simulator clamped no position and no velocity (only, at the stream's start, steps from its
resting pose); every bad frame is counted by reason in the ``ik_mapper``'s log; after the
source stops, the buffers are flushed by the idle timeout (every frame the ``ik_mapper``
used comes out as a command); then the robot holds still.

``FRAMES`` frames here; ``make stress`` runs the same with ``STRESS_FRAMES`` (≥ 100,000, at
1 kHz, bursts of 1000).
"""

from __future__ import annotations

import gc
import os
import re
import threading
import time
from pathlib import Path

import numpy as np
import pytest
import rclpy
from graph_helpers import joint_state
from rclpy._rclpy_pybind11 import RCLError
from rclpy.experimental import EventsExecutor
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from humanoid_description.limits import load_limits
from mocap_bridge.readers import read_motion
from mocap_bridge.urdf import skeleton_to_urdf
from puppet_bringup import graph_spec
from puppet_graph import ros_io, topics
from puppet_graph.processes import NodeProcess, child_env
from puppet_graph.trial import TrialEvent, description_digest

ROOT = Path(__file__).resolve().parents[1]
AMC = ROOT / 'data/mocap/hdm05/amc/throwBasketball/HDM_tr_throwBasketball_012_120.amc'
FRAMES, STRESS_FRAMES = 2400, 100_000


def faulty_stream(
    names: list[str], values: np.ndarray, frames: int, rate: float, burst: int, seed: int = 3
) -> tuple[list[tuple[float, JointState]], dict[str, int]]:
    """(send offset [s], frame) in sending order, and how many of each fault it holds."""
    rng = np.random.default_rng(seed)
    n = len(values)
    cycle = np.concatenate([np.arange(n), np.arange(n - 2, 0, -1)])  # forth and back
    out: list[tuple[float, JointState]] = []
    faults = dict.fromkeys(
        ('dropped', 'non_finite', 'missing_joints', 'unknown_extra', 'reordered',
         'duplicate_stamp', 'stamp_out_of_order'), 0
    )  # fmt: skip
    period_ns = 1e9 / rate
    for i in range(frames):
        stamp = round(i * period_ns)
        send = i / rate
        if (i // burst) % 5 == 4:  # every fifth block of `burst` frames goes out at once
            send = (i // burst) * burst / rate
        q = values[cycle[i % len(cycle)]]
        if rng.random() < 0.10:
            faults['dropped'] += 1
            continue
        order = np.arange(len(names))
        if rng.random() < 0.05:
            order = rng.permutation(len(names))
            faults['reordered'] += 1
        extra: list[str] = []
        if rng.random() < 0.03:
            extra = ['X_UNKNOWN_rx']  # a joint the graph does not know: ignored
            faults['unknown_extra'] += 1
        msg = joint_state(
            stamp, [names[k] for k in order] + extra, [*q[order], *[0.0] * len(extra)]
        )
        out.append((send, msg))
        roll = rng.random()
        if roll < 0.02:
            bad = q.copy()
            bad[rng.integers(len(q))] = np.nan
            out.append((send, joint_state(stamp + 1, names, bad)))
            faults['non_finite'] += 1
        elif roll < 0.04:
            out.append((send, joint_state(stamp + 2, names[:-3], q[:-3])))
            faults['missing_joints'] += 1
        elif roll < 0.06:
            out.append((send, joint_state(stamp, names, q)))
            faults['duplicate_stamp'] += 1
        elif roll < 0.08 and i > 10:
            out.append((send, joint_state(stamp - 5 * round(period_ns), names, q)))
            faults['stamp_out_of_order'] += 1
    return out, faults


def run_faults(tmp_path: Path, domain: int, frames: int, rate: float, burst: int) -> None:
    limits = load_limits()
    robot = list(limits)
    lo = np.array([limits[j].min_position for j in robot])
    hi = np.array([limits[j].max_position for j in robot])
    vmax = np.array([limits[j].max_velocity for j in robot])
    motion = read_motion(AMC)
    names = list(motion.skeleton.channel_names)
    urdf = skeleton_to_urdf(motion.skeleton)
    stream, faults = faulty_stream(names, motion.values, frames, rate, burst)
    # This process holds the whole stream (100,000 messages in the stress run): out of the
    # garbage collector's sight. Otherwise its full collections (0.6-1.7 s in one run, growing
    # with the heap) pause the thread that collects the commands: every gap over 0.3 s seen
    # mid-stream was one (no node logged a gap in its input), and one at the end is the
    # likely cause of the stress test's flake (its drain rule stopped before the last flush).
    gc.collect()
    gc.freeze()
    env = child_env(domain, {'ROS_LOG_DIR': str(tmp_path / 'ros_log')})
    stages = [graph_spec.IK_MAPPER, graph_spec.JOINT_LIMIT_SCALER, graph_spec.VELOCITY_LIMITER]
    nodes = [
        NodeProcess(n.package, n.executable, log_dir=tmp_path, env=env, params_files=[n.config()])
        for n in stages
    ]
    nodes.append(
        NodeProcess(
            'db_sim_robot',
            'db_sim',
            log_dir=tmp_path,
            env=env,
            params_files=[graph_spec.DB_SIM.config()],
            params={'mode': 'live', 'feedforward': 'off'},
        )
    )
    for node in nodes:
        node.start()
    os.environ['ROS_DOMAIN_ID'] = str(domain)
    rclpy.init()
    # what arrives is kept as stamps and arrays, not messages: see the gc.freeze above
    commands: list[tuple[int, np.ndarray]] = []  # (stamp, positions)
    command_names: list[str] = []
    states: list[tuple[float, int, np.ndarray]] = []  # (arrival, stamp, positions)
    pushed_back = 0  # publishes refused because the graph's queues were full
    stop = threading.Event()
    try:
        src = rclpy.create_node('fault_source')
        joints = src.create_publisher(JointState, topics.HUMAN_JOINT_STATES, ros_io.STREAM_QOS)
        events = src.create_publisher(String, topics.TRIAL_EVENTS, ros_io.EVENT_QOS)
        description = src.create_publisher(String, topics.HUMAN_DESCRIPTION, ros_io.LATCHED_QOS)
        # what reaches the simulator is taken by a node of its own, spun by its own thread:
        # a source blocked by the graph's backpressure must not stop the graph's last reader
        # (its queue would fill and push back up to the source: a deadlock)
        watch = rclpy.create_node('fault_watch')
        arrived: list[float] = []  # when each command came (diagnostics of the drain)

        def command(msg: JointState) -> None:
            if not command_names:
                command_names.extend(msg.name)
            commands.append((ros_io.stamp_ns(msg.header.stamp), np.array(msg.position)))
            arrived.append(time.monotonic())

        def state(msg: JointState) -> None:
            stamp = ros_io.stamp_ns(msg.header.stamp)
            states.append((time.monotonic(), stamp, np.array(msg.position)))

        watch.create_subscription(
            JointState, 'limits/velocity/joint_states', command, ros_io.STREAM_QOS
        )
        watch.create_subscription(
            JointState,
            'db/joint_states',
            state,
            ros_io.STREAM_QOS,
        )
        executor = EventsExecutor()
        executor.add_node(watch)

        def spin() -> None:
            while not stop.is_set():
                executor.spin_once(timeout_sec=0.05)

        watcher = threading.Thread(target=spin, daemon=True)
        watcher.start()
        description.publish(String(data=urdf))
        ros_io.wait_for_graph(
            src,
            {
                topics.HUMAN_JOINT_STATES: (1, 1),
                'retarget/joint_states': (1, 1),
                'limits/position/joint_states': (1, 1),
                'limits/velocity/joint_states': (1, 2),
                'db/joint_states': (1, 1),
                topics.TRIAL_EVENTS: (1, 4),
            },
            timeout=30.0,
            settle=2.0,
        )
        t0 = src.get_clock().now().nanoseconds + 200_000_000
        for _, msg in stream:  # trial time: the stamps start at the start event's
            stamp = t0 + ros_io.stamp_ns(msg.header.stamp)
            msg.header.stamp = ros_io.stamp_msg(stamp)
        event = TrialEvent(
            'start', 'faults', 0, t0, frames, rate, str(AMC), description_digest(urdf)
        )
        events.publish(String(data=event.to_json()))
        time.sleep(0.2)
        start = time.monotonic()
        for send, msg in stream:
            delay = start + send - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            while True:  # a reliable keep-all queue that is full pushes back: retry
                try:
                    joints.publish(msg)
                    break
                except RCLError:
                    pushed_back += 1
                    time.sleep(0.005)
        # the source stops mid-trial (no end event); wait until the graph has drained its
        # backlog (at 1 kHz it falls behind) and the robot has held for a while
        last = [time.monotonic(), len(commands)]
        deadline = time.monotonic() + 60.0 + frames / 100
        while time.monotonic() - last[0] < 4.0 and time.monotonic() < deadline:
            time.sleep(0.05)
            if len(commands) != last[1]:
                last[:] = [time.monotonic(), len(commands)]
        stopped_at = time.monotonic()
        stop.set()
        watcher.join()
        src.destroy_node()
        watch.destroy_node()
    finally:
        stop.set()
        rclpy.shutdown()
        gc.unfreeze()
        codes = {node.name: node.stop() for node in nodes}
    logs = {node.name: node.log_path.read_text() for node in nodes}
    print(f'{frames} frames at {rate:g} Hz: {pushed_back} publishes pushed back')
    gaps = np.diff(arrived)
    long_gaps = [(round(float(gaps[i]), 2), int(i)) for i in np.flatnonzero(gaps > 0.3)]
    print(
        f'commands: last {stopped_at - arrived[-1]:.2f} s before the stop; gaps over 0.3 s '
        f'(s, after command #): {long_gaps}'
    )
    assert codes == dict.fromkeys(codes, 0), logs
    for name, log in logs.items():  # a clean stop: no callback interrupted by the signal
        assert 'Exception in' not in log, (name, log[-2000:])
    # every command reaching the simulator is inside the limits, every step within the speed
    q = np.array([position for _, position in commands])
    order = [command_names.index(j) for j in robot]
    q = q[:, order]
    assert np.all(q >= lo - 1e-12) and np.all(q <= hi + 1e-12)
    stamps = np.array([stamp for stamp, _ in commands])
    assert np.all(np.diff(stamps) > 0)
    assert np.all(np.abs(np.diff(q, axis=0)) <= vmax / rate + 1e-9)
    clamped = re.search(r'safety: clamped (\{[^}]*\})', logs['db_sim'])
    assert (
        clamped and "'position'" not in clamped.group(1) and "'velocity'" not in clamped.group(1)
    )
    # every bad frame is counted, by reason, at the first stage
    ik = logs['ik_mapper']
    for reason in ('non_finite', 'missing_joints', 'duplicate_stamp', 'stamp_out_of_order'):
        if faults[reason]:
            assert f'dropped ({reason}' in ik, (reason, faults)
    counts = re.search(r'(\d+) frames in, (\d+) out, (\d+) dropped', ik)
    assert counts, ik
    frames_in, frames_out, dropped = map(int, counts.groups())
    assert frames_in == len(stream)
    bad = sum(faults[r] for r in ('non_finite', 'missing_joints', 'duplicate_stamp'))
    assert dropped >= bad  # out-of-order ones may land behind a dropped frame and still count
    # the source stopped without an end event: the idle timeout flushed every buffer
    assert len(commands) == frames_out
    # and then the robot holds (live mode: hold frames stamped with its clock)
    command_stamps = set(stamps.tolist())
    last_command = max(t for t, stamp, _ in states if stamp in command_stamps)
    # (the stream goes stale 0.1 s after the last command, the servo then settles: a
    # robot caught mid-motion by the stop overshoots its hold pose by up to ~0.1 rad)
    hold = np.array([position for t, _, position in states if t > last_command + 1.0])
    assert len(hold) >= 20
    assert np.ptp(hold, axis=0).max() < 0.01


def test_stream_faults_into_the_live_graph(tmp_path: Path, ros_domain: int) -> None:
    run_faults(tmp_path, ros_domain, FRAMES, rate=120.0, burst=100)


@pytest.mark.stress
@pytest.mark.timeout(1800)
def test_stream_faults_100k_frames(tmp_path: Path, ros_domain: int) -> None:
    run_faults(tmp_path, ros_domain, STRESS_FRAMES, rate=1000.0, burst=1000)
