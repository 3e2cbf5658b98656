"""The simulator's last line of safety, as a separate process fed a bad command stream.

In both modes the ``db_sim`` node gets, at 120 Hz in real time: good frames, positions far
outside the range, velocity spikes and position jumps, NaN frames, and a 1 s silence. What
it executes must stay inside the position limits; its log must count what it clamped (per
reason) and dropped; during the silence the robot must hold still (live mode: the hold
frames it publishes, in command time: every stamp past the last; lockstep: the first frame
after the gap starts where the robot was).
"""

from __future__ import annotations

import os
import re
import time
from pathlib import Path

import numpy as np
import pytest
import rclpy
from graph_helpers import joint_state
from sensor_msgs.msg import JointState

from humanoid_description.limits import load_limits
from puppet_graph import ros_io
from puppet_graph.processes import NodeProcess, child_env

RATE = 120.0
FRAMES = 240  # before and after the silence, 120 each
SILENCE_S = 1.0
NAN_FRAMES = (60, 61, 62)
#: the joint stops give by a few mrad (MuJoCo limit constraint, 2-step time constant)
STOP_GIVE = 5e-3


def command_stream(names: list[str]) -> list[tuple[int, JointState | None]]:
    """(send time offset [ns], frame) pairs; the silence is a jump in both."""
    limits = load_limits()
    lo = np.array([limits[n].min_position for n in names])
    hi = np.array([limits[n].max_position for n in names])
    mid, amp = (lo + hi) / 2, 0.15 * (hi - lo)
    out = []
    eb, sfe = names.index('L_EB'), names.index('L_SFE')
    for i in range(FRAMES):
        t = i / RATE + (SILENCE_S if i >= FRAMES // 2 else 0.0)
        stamp = round(t * 1e9)
        q = mid + amp * np.sin(2 * np.pi * 0.5 * t)
        qd = amp * 2 * np.pi * 0.5 * np.cos(2 * np.pi * 0.5 * t)
        if 20 <= i < 30:
            q[eb] = 3.0  # outside [0, 120°]
        if i in (40, 41):
            q[sfe] += 1.0  # a jump: 120 rad/s at 120 Hz
            qd[sfe] = 50.0  # a velocity spike
        if i in NAN_FRAMES[:2]:
            q[5] = np.nan
        msg = joint_state(stamp, names, q)
        msg.velocity = [float(v) for v in qd]
        if i == NAN_FRAMES[2]:
            msg.velocity[7] = float('nan')
        out.append((stamp, msg))
    return out


@pytest.mark.parametrize('mode', ['live', 'lockstep'])
def test_bad_commands_are_clamped_dropped_and_the_robot_holds(
    tmp_path: Path, ros_domain: int, mode: str
) -> None:
    limits = load_limits()
    names = list(limits)
    lo = np.array([limits[n].min_position for n in names])
    hi = np.array([limits[n].max_position for n in names])
    env = child_env(ros_domain, {'ROS_LOG_DIR': str(tmp_path / 'ros_log')})
    sim = NodeProcess(
        'db_sim_robot', 'db_sim', log_dir=tmp_path, env=env, params={'mode': mode}
    ).start()
    os.environ['ROS_DOMAIN_ID'] = str(ros_domain)
    rclpy.init()
    received: list[tuple[float, JointState]] = []
    try:
        node = rclpy.create_node('bad_command_source')
        pub = node.create_publisher(JointState, 'limits/velocity/joint_states', ros_io.STREAM_QOS)
        node.create_subscription(
            JointState,
            'db/joint_states',
            lambda m: received.append((time.monotonic(), m)),
            ros_io.STREAM_QOS,
        )
        ros_io.wait_for_graph(
            node, {'limits/velocity/joint_states': (1, 1), 'db/joint_states': (1, 1)}, 30.0
        )
        stream = command_stream(names)
        start = time.monotonic()
        silence: list[float] = []
        for i, (offset, msg) in enumerate(stream):
            while time.monotonic() - start < offset * 1e-9:
                rclpy.spin_once(node, timeout_sec=0.002)
            if i == FRAMES // 2:
                silence = [start + (FRAMES // 2 - 1) / RATE, time.monotonic()]
            pub.publish(msg)
        deadline = time.monotonic() + 3.0
        while time.monotonic() < deadline:
            rclpy.spin_once(node, timeout_sec=0.05)
        node.destroy_node()
    finally:
        rclpy.shutdown()
        code = sim.stop()
    log = sim.log_path.read_text()
    assert code == 0, log
    q = np.array([m.position for _, m in received])
    assert np.all(q >= lo - STOP_GIVE) and np.all(q <= hi + STOP_GIVE)
    # counters: every kind of violation clamped, the NaN frames dropped, a hold
    clamped = re.search(r'safety: clamped (\{[^}]*\})', log)
    assert clamped, log
    for reason in ('position', 'step', 'velocity'):
        assert f"'{reason}'" in clamped.group(1), clamped.group(1)
    assert "'position:L_EB'" in log and "'step:L_SFE'" in log and "'velocity:L_SFE'" in log
    # acceleration is checked (reported), not enforced: this stream's jumps exceed it
    ratio = re.search(r'largest \|acceleration\| / limit ([0-9.]+) \((\w+)\)', log)
    assert ratio and float(ratio.group(1)) > 1.0, log
    assert "'acceleration:" in log, log
    assert f'{FRAMES} frames in, ' in log
    assert f'{len(NAN_FRAMES)} dropped' in log and 'dropped (non_finite' in log
    assert re.search(r'holds [1-9]', log), log
    sent = {stamp for stamp, _ in stream}
    commands = [m for _, m in received if ros_io.stamp_ns(m.header.stamp) in sent]
    assert len(commands) == FRAMES - len(NAN_FRAMES)  # one state per executed command
    before = FRAMES // 2 - 1 - len(NAN_FRAMES)  # the last command before the silence
    if mode == 'live':
        # hold frames (command time run on by the robot's clock) while no command came: the
        # robot reaches its last setpoint (it lagged the moving command by up to ~0.05 rad;
        # settled ~0.5 s after the silence began) and stays put, and the stamps of all frames
        # strictly increase
        hold = np.array(
            [
                m.position
                for t, m in received
                if silence[0] + 0.6 < t < silence[1]
                and ros_io.stamp_ns(m.header.stamp) not in sent
            ]
        )
        assert len(hold) >= 10, len(hold)  # ~50 Hz for ~0.4 s
        assert np.ptp(hold, axis=0).max() < 0.01
        stamps = np.array([ros_io.stamp_ns(m.header.stamp) for _, m in received])
        assert np.all(np.diff(stamps) > 0), np.flatnonzero(np.diff(stamps) <= 0)
    else:
        # the silence was simulated as a hold: the next frame starts from where the robot was
        step = np.abs(commands[before + 1].position - np.asarray(commands[before].position))
        vmax = np.array([limits[n].max_velocity for n in names])
        assert np.all(step <= vmax / RATE + 0.02), step
