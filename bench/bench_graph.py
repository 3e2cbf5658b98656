"""Whole-graph benchmark (SPEC §6): added latency of the live graph against a relay chain of
the same length, and frames lost at 120 Hz and 1 kHz input — all in one run, for
``bench/run.py``.

What runs, each node in its own process:

* the graph in live mode — ``ik_mapper`` → ``joint_limit_scaler`` → ``velocity_limiter`` →
  ``db_sim`` (``mode: live``, ``feedforward: optional`` as ``run_trials --mode live``), each
  with its package's parameter file (``graph_spec``), optionally the ``learner``;
* then a chain of four do-nothing relays (``bench/relay_node.py``): relay 3 stands for the
  robot command (three processes between source and command, as ik → scaler → velocity),
  relay 4 for ``db/joint_states``;
* the source (this file with ``--source``): a real HDM05 trial played as one continuous
  trial — the performer's URDF on ``human/robot_description`` (latched), a start event whose
  ``description`` digest names it, ``sensor_msgs/JointState`` frames on
  ``human/joint_states`` stamped and sent on the ``replay`` node's schedule
  (``t0 + i / rate``), then the end event. The trial is played forth and back (no jump at
  its ends) as long as asked; at 1 kHz it is resampled (linear, rotation channels
  unwrapped) and its events say 1000 Hz, so every stage runs its configured 0.25 s
  lookahead at that rate (250 frames).

A probe in this process subscribes (reliable, keep-all, raw) to every stage topic and keeps,
per topic and stamp, the DDS reception time (``received_timestamp`` of the message info, the
system clock, so the probe's own scheduling does not enter). Latencies are differences of
reception times in the probe, so no clock offset enters either.

Per hop (stage input topic → output topic) and frame ``i``, with ``L`` the stage's lookahead
in frames as the node computes it (``ceil(lookahead_s · rate)``: frame ``i`` is released
when frame ``i + L`` arrives) and ``T`` the frame period::

    latency_i = arrival_out(i) − arrival_in(i) − L · T

summed along the path for end to end (``L`` = the sum of the stages'). Frames released by a
trial-end flush (``i + L`` beyond the trial) are left out. ``..._trigger_...`` figures
(details) subtract the lookahead as it actually elapsed instead, ``arrival_out(i) −
arrival_in(i + L)``: the time from the arrival of the frame that releases frame ``i`` to
its release, free of the source's send jitter.

Figures (``bench_graph()``):
    graph_latency_ms_p50, _p99, _max: end to end, human/joint_states → the robot command
        (limits/velocity/joint_states), lookahead subtracted, at 120 Hz.
    graph_hop_latency_ms_p99: per hop (ik_mapper, joint_limit_scaler, velocity_limiter,
        db_sim), each stage's lookahead subtracted, p99 at 120 Hz.
    graph_robot_latency_ms_p99: end to end to db/joint_states (the robot's state), p99.
    relay_chain_latency_ms_p99: human/joint_states → relay 3, at 120 Hz.
    graph_latency_ratio_p99: graph p99 / relay p99, median over the rounds (SPEC bar: <= 1.5);
        graph_latency_ratio_p99_rounds: each round's.
    frames_lost_120hz, frames_lost_1khz: frames sent but never on db/joint_states.
With ``details=True`` also per-hop p50/p99/max, the trigger figures, the 1 kHz latencies,
per-topic losses, backlog after the source's last frame, CPU per process (exact scheduler
run times; ``others`` = every other process on the machine, which a shared machine makes
the main source of spread; ``cpu_pressure_percent`` = share of the time some task waited
for a core, ``/proc/pressure/cpu``), the source's send lateness and the relay chain at 1 kHz.

Order: the relay chain (120 Hz, then 1 kHz), then the graph (120 Hz, then 1 kHz, each a
trial of its own with its own source process); then ``ROUNDS - 1`` more rounds of relay
chain and graph at 120 Hz. The latency figures are medians over the rounds (the ratio: the
median of each round's own ratio, both chains measured minutes apart at most). The whole run
takes about 5 min with the default 5 rounds of 20 s at 120 Hz and 3 s at 1 kHz.

Run alone: ``python bench/bench_graph.py [--seconds 20] [--rounds 5] [--learner]`` (prints the
figures).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import struct
import sys
import threading
import time
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from puppet_graph import topics
from puppet_graph.processes import NodeProcess, child_env

ROOT = Path(__file__).resolve().parents[1]
BENCH = Path(__file__).resolve().parent
#: The longest HDM05 trial (6 s at 120 Hz).
TRIAL = ROOT / 'data/mocap/hdm05/amc/throwBasketball/HDM_tr_throwBasketball_012_120.amc'
RATE_HZ = 120.0
FAST_RATE_HZ = 1000.0
HUMAN = topics.HUMAN_JOINT_STATES
COMMAND = topics.ROBOT_COMMAND
ROBOT = topics.ROBOT_STATE
#: (stage, input topic, output topic), source to robot.
HOPS = (
    ('ik_mapper', HUMAN, topics.RETARGETED),
    ('joint_limit_scaler', topics.RETARGETED, topics.POSITION_LIMITED),
    ('velocity_limiter', topics.POSITION_LIMITED, COMMAND),
    ('db_sim', COMMAND, ROBOT),
)
RELAYS = 4
RELAY_COMMAND = 3  # relay k stands for the graph's k-th stage: 3 = the robot command
START_DELAY_S = 1.0  # the IK mapper builds the performer's model from its URDF meanwhile
START_LEAD_S = 0.1  # as the replay node: the first frame is due this long after the event
QUIET_S = 2.0  # the drain is over when no trial frame arrived for this long
DRAIN_TIMEOUT_S = 600.0  # a backlog drains (loss is measured, not a deadline)
ROUNDS = 5  # relay chain then graph, this many times: medians over the rounds


def relay_topic(k: int) -> str:
    return HUMAN if k == 0 else f'bench/relay{k}/joint_states'


# --- the source process -----------------------------------------------------------------------
def stream_values(
    values: np.ndarray, names: Sequence[str], file_rate: float, rate: float, frames: int
) -> np.ndarray:
    """``frames`` frames at ``rate`` of a trial played forth and back, ``(frames, channels)``.

    At the file's rate these are the file's frames; otherwise linear interpolation between
    them, rotation channels (``*_r[xyz]``) unwrapped first so that no interpolated frame
    swings across a ±π wrap.
    """
    n = values.shape[0]
    if n < 2:
        return np.repeat(values[:1], frames, axis=0)
    t = np.arange(frames) / rate
    duration = (n - 1) / file_rate
    u = np.mod(t, 2 * duration)
    u = np.where(u > duration, 2 * duration - u, u)
    f = u * file_rate
    if abs(rate - file_rate) < 1e-9:
        return values[np.clip(np.rint(f).astype(int), 0, n - 1)]
    rotation = np.array([name[-3:-1] == '_r' for name in names])
    v = values.copy()
    v[:, rotation] = np.unwrap(v[:, rotation], axis=0)
    i0 = np.clip(np.floor(f).astype(int), 0, n - 1)
    i1 = np.minimum(i0 + 1, n - 1)
    w = (f - i0)[:, None]
    out: np.ndarray = v[i0] * (1.0 - w) + v[i1] * w
    return out


def source_main(argv: Sequence[str]) -> int:
    """The source process: URDF, start event, frames at ``--rate``, end event; a summary."""
    import rclpy
    from rclpy.duration import Duration
    from rclpy.utilities import remove_ros_args
    from sensor_msgs.msg import JointState
    from std_msgs.msg import String

    from mocap_bridge.readers import read_motion
    from mocap_bridge.urdf import skeleton_to_urdf
    from puppet_graph import ros_io
    from puppet_graph.trial import TrialEvent, description_digest

    parser = argparse.ArgumentParser(prog='bench_graph.py --source')
    parser.add_argument('--source', type=Path, required=True, help='motion file')
    parser.add_argument('--rate', type=float, required=True)
    parser.add_argument('--seconds', type=float, required=True)
    parser.add_argument('--trial', default='bench')
    parser.add_argument('--wait-joint', type=int, default=1)
    parser.add_argument('--wait-description', type=int, default=0)
    parser.add_argument('--wait-events', type=int, default=1)
    parser.add_argument('--timeout', type=float, default=20.0)
    parser.add_argument('--summary', type=Path, required=True)
    args = parser.parse_args(remove_ros_args(list(argv))[1:])

    motion = read_motion(args.source)
    names = list(motion.skeleton.channel_names)
    frames = max(1, round(args.seconds * args.rate))
    values = stream_values(motion.values, names, motion.rate_hz, args.rate, frames)
    urdf = skeleton_to_urdf(motion.skeleton)
    digest = description_digest(urdf)

    rclpy.init(args=list(argv))
    node = rclpy.create_node('bench_source')
    joint_pub = node.create_publisher(JointState, topics.HUMAN_JOINT_STATES, ros_io.STREAM_QOS)
    event_pub = node.create_publisher(String, topics.TRIAL_EVENTS, ros_io.EVENT_QOS)
    description_pub = node.create_publisher(String, topics.HUMAN_DESCRIPTION, ros_io.LATCHED_QOS)
    description_pub.publish(String(data=urdf))

    def wait(pubs: list[Any], count: int) -> None:
        deadline = time.monotonic() + args.timeout
        while any(p.get_subscription_count() < count for p in pubs):
            if time.monotonic() > deadline:
                raise SystemExit(f'bench source: fewer than {count} subscribers after timeout')
            time.sleep(0.01)

    def event(kind: str, stamp_ns: int, count: int) -> None:
        ev = TrialEvent(kind, args.trial, 0, stamp_ns, count, args.rate, str(args.source), digest)
        event_pub.publish(String(data=ev.to_json()))

    try:
        wait([joint_pub], args.wait_joint)
        wait([description_pub], args.wait_description)
        wait([event_pub], args.wait_events)
        description_pub.wait_for_all_acked(timeout=Duration(seconds=args.timeout))
        time.sleep(START_DELAY_S)
        period_ns = 1e9 / args.rate
        t0_ns = node.get_clock().now().nanoseconds + round(START_LEAD_S * 1e9)
        t0 = time.monotonic() + START_LEAD_S
        event('start', t0_ns, frames)
        event_pub.wait_for_all_acked(timeout=Duration(seconds=START_LEAD_S))
        late: list[float] = []
        sender = ros_io.SourcePublisher(node, threading.Event())
        cpu0, wall0 = time.process_time(), time.monotonic()
        for i in range(frames):
            due = t0 + i / args.rate
            delay = due - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            msg = JointState()
            msg.header.stamp = ros_io.stamp_msg(t0_ns + round(i * period_ns))
            msg.header.frame_id = 'world'
            msg.name = names
            msg.position = values[i].tolist()
            late.append(time.monotonic() - due)
            sender.publish(joint_pub, msg)  # as ``replay``: sent again while refused
        cpu_s = time.process_time() - cpu0
        send_s = time.monotonic() - wall0
        cpu_percent = 100.0 * cpu_s / send_s
        event('end', t0_ns + round((frames - 1) * period_ns), frames)
        sender.deliver_all((joint_pub, event_pub), DRAIN_TIMEOUT_S)
        lateness = np.array(late) * 1e3
        summary = {
            't0_ns': t0_ns,
            'rate_hz': args.rate,
            'frames': frames,
            'sent': frames,
            'pushed_back': sender.pushed_back,
            'send_rate_hz': frames / send_s,  # below rate_hz: the graph slowed the source
            'send_late_ms_p50': float(np.percentile(lateness, 50)),
            'send_late_ms_p99': float(np.percentile(lateness, 99)),
            'send_late_ms_max': float(lateness.max()),
            'cpu_percent': cpu_percent,
            'cpu_s': cpu_s,
        }
        args.summary.write_text(json.dumps(summary) + '\n')
        node.get_logger().info(f'{frames} frames sent at {args.rate:g} Hz')
    except KeyboardInterrupt:
        return 130
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


# --- processes --------------------------------------------------------------------------------
class ScriptProcess(NodeProcess):
    """A Python script of ``bench/`` as a node process, with NodeProcess's start, stop
    (SIGINT, then SIGTERM, SIGKILL) and log file; the script gets ``--ros-args`` at the end."""

    def __init__(
        self,
        script: Path,
        name: str,
        *,
        log_dir: Path,
        env: Mapping[str, str],
        args: Sequence[str] = (),
        remaps: Mapping[str, str] | None = None,
    ) -> None:
        self.package = 'bench'
        self.name = name
        self.log_path = Path(log_dir) / f'{name}.log'
        self.log_path.parent.mkdir(parents=True, exist_ok=True)
        command = [sys.executable, str(script), *args, '--ros-args', '-r', f'__node:={name}']
        for source, target in (remaps or {}).items():
            command += ['-r', f'{source}:={target}']
        self.command = command
        self.env = dict(env)
        self.process = None
        self._log = None


def cpu_seconds(pid: int) -> float:
    """CPU time of a process's threads so far [s], from the scheduler's exact run times
    (``/proc/<pid>/task/*/schedstat``; tick-sampled ``utime`` misjudges processes that run in
    short bursts such as a 1 kHz timer). Threads that ended are not counted; 0 if it is gone."""
    total = 0
    for task in Path(f'/proc/{pid}/task').glob('*/schedstat'):
        try:
            total += int(task.read_text().split()[0])
        except (OSError, ValueError, IndexError):
            continue
    return total * 1e-9


def machine_cpu_seconds() -> float:
    """CPU time of every process on the machine so far [s] (the root cgroup's exact
    accounting, short-lived processes included; NaN where there is none)."""
    try:
        return int(Path('/sys/fs/cgroup/cpuacct/cpuacct.usage').read_text()) * 1e-9
    except (OSError, ValueError):
        pass
    try:  # cgroup v2
        for line in Path('/sys/fs/cgroup/cpu.stat').read_text().splitlines():
            if line.startswith('usage_usec'):
                return int(line.split()[1]) * 1e-6
    except (OSError, ValueError):
        pass
    return math.nan


def cpu_pressure_seconds() -> float:
    """Time some runnable task waited for a core so far (``/proc/pressure/cpu``) [s]."""
    try:
        some = Path('/proc/pressure/cpu').read_text().splitlines()[0]
        return int(some.rsplit('total=', 1)[1]) * 1e-6
    except (OSError, ValueError, IndexError):
        return math.nan


def stop_all(processes: Sequence[NodeProcess]) -> None:
    """Stop every process (SIGINT first); raise naming those that did not exit 0."""
    codes = {p.name: p.stop() for p in processes if p.process is not None}
    bad = [p for p in processes if codes.get(p.name, 0) != 0]
    if bad:
        tails = '\n'.join(f'{p.name} exited {codes[p.name]}:\n{p.log_tail()}' for p in bad)
        raise RuntimeError(f'bench_graph: processes did not exit cleanly:\n{tails}')


# --- the probe --------------------------------------------------------------------------------
def cdr_stamp_ns(raw: bytes) -> int:
    """``header.stamp`` [ns] of a serialized ``std_msgs/Header``-first message (CDR)."""
    endian = '<' if raw[1] == 1 else '>'
    sec, nanosec = struct.unpack_from(endian + 'iI', raw, 4)
    return sec * 1_000_000_000 + nanosec


class Probe:
    """Reception times per topic and stamp, taken from the subscriptions without an executor
    (the DDS reception time is in the message info, so polling late costs no accuracy)."""

    def __init__(self, node: Any, topics: Sequence[str]) -> None:
        from sensor_msgs.msg import JointState

        from puppet_graph import ros_io

        self.arrivals: dict[str, dict[int, int]] = {topic: {} for topic in topics}
        self.subscriptions = []
        for topic in topics:
            sub = node.create_subscription(
                JointState,
                topic,
                lambda raw, info, topic=topic: self._record(topic, raw, info),
                ros_io.STREAM_QOS,
                raw=True,
            )
            self.subscriptions.append((topic, sub))

    def _record(self, topic: str, raw: bytes, info: Mapping[str, int]) -> None:
        self.arrivals[topic].setdefault(cdr_stamp_ns(raw), info['received_timestamp'])

    def poll(self) -> int:
        """Take every message waiting; how many."""
        taken = 0
        for topic, sub in self.subscriptions:
            while True:
                with sub.handle:
                    got = sub.handle.take_message(sub.msg_type, True)
                if got is None:
                    break
                self._record(topic, got[0], got[1])
                taken += 1
        return taken

    def clear(self) -> None:
        self.poll()
        for arrivals in self.arrivals.values():
            arrivals.clear()


# --- one trial through the graph or the chain -------------------------------------------------
@dataclass
class Played:
    """What one trial gave: the stamps sent and, per topic, stamp → reception time [ns]."""

    rate_hz: float
    stamps: list[int]
    arrivals: dict[str, dict[int, int]]
    summary: dict[str, Any]
    cpu_percent: dict[str, float] = field(default_factory=dict)
    drained: bool = True
    wall_s: float = math.nan  # from the first frame's arrival to the end of the drain


def play(
    probe: Probe,
    final_topic: str,
    processes: Sequence[NodeProcess],
    rate: float,
    seconds: float,
    waits: Mapping[str, int],
    log_dir: Path,
    env: Mapping[str, str],
    label: str,
) -> Played:
    """Play one trial from a source process; wait until it has drained through the graph."""
    probe.clear()
    summary_path = log_dir / f'source_{label}.json'
    summary_path.unlink(missing_ok=True)
    source = ScriptProcess(
        Path(__file__),
        f'source_{label}',
        log_dir=log_dir,
        env=env,
        args=[
            '--source',
            str(TRIAL),
            '--rate',
            str(rate),
            '--seconds',
            str(seconds),
            '--trial',
            label,
            '--summary',
            str(summary_path),
            *(f'--wait-{key}={count}' for key, count in waits.items()),
        ],
    ).start()
    cpu0: dict[str, float] | None = None
    wall0 = 0.0
    try:
        deadline = time.monotonic() + 4 * seconds + DRAIN_TIMEOUT_S  # a slowed source drains
        while source.running():
            probe.poll()
            if cpu0 is None and probe.arrivals[HUMAN]:
                cpu0 = {p.name: cpu_seconds(p.pid) for p in processes}
                cpu0['probe'] = time.process_time()
                cpu0['machine'] = machine_cpu_seconds()
                cpu0['pressure'] = cpu_pressure_seconds()
                wall0 = time.monotonic()
            for p in processes:
                if not p.running():
                    raise RuntimeError(f'{p.name} exited during {label}:\n{p.log_tail()}')
            if time.monotonic() > deadline:
                raise RuntimeError(f'source of {label} still running:\n{source.log_tail()}')
            time.sleep(0.002)
    finally:
        code = source.stop()
    if code != 0 or not summary_path.exists():
        raise RuntimeError(f'source of {label} exited {code}:\n{source.log_tail()}')
    summary = json.loads(summary_path.read_text())
    period = 1e9 / summary['rate_hz']
    stamps = [summary['t0_ns'] + round(i * period) for i in range(summary['frames'])]
    # drain: until every frame is at the last topic, or no frame of the trial came for
    # QUIET_S (db_sim's hold frames, stamped with its clock, do not count)
    wanted = set(stamps)
    drained = False
    seen, progress = -1, time.monotonic()
    deadline = progress + DRAIN_TIMEOUT_S
    while time.monotonic() < deadline:
        probe.poll()
        if wanted.issubset(probe.arrivals[final_topic]):
            drained = True
            break
        count = sum(len(wanted.intersection(a)) for a in probe.arrivals.values())
        if count != seen:
            seen, progress = count, time.monotonic()
        elif time.monotonic() - progress > QUIET_S:
            break
        time.sleep(0.05)
    cpu: dict[str, float] = {}
    wall = math.nan
    if cpu0 is not None:
        wall = max(time.monotonic() - wall0, 1e-9)
        for p in processes:
            cpu[p.name] = 100.0 * (cpu_seconds(p.pid) - cpu0[p.name]) / wall
        cpu['probe'] = 100.0 * (time.process_time() - cpu0['probe']) / wall
        cpu['source'] = 100.0 * summary['cpu_s'] / wall  # its frame loop
        machine = 100.0 * (machine_cpu_seconds() - cpu0['machine']) / wall
        # every other process on the machine
        cpu['others'] = machine - sum(cpu.values())
        cpu['cpu_pressure_percent'] = 100.0 * (cpu_pressure_seconds() - cpu0['pressure']) / wall
    arrivals = {topic: dict(a) for topic, a in probe.arrivals.items()}
    return Played(summary['rate_hz'], stamps, arrivals, summary, cpu, drained, wall)


# --- statistics -------------------------------------------------------------------------------
def path_latency_ms(
    played: Played, source: str, target: str, lookahead: int, flushed: int | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """(nominal, trigger) latencies [ms] from ``source`` to ``target``, ``L = lookahead``:
    ``arrival_target(i) − arrival_source(i) − L·T`` and ``arrival_target(i) −
    arrival_source(i + L)``, of the frames released by lookahead only: the trial's last
    ``flushed`` frames (default ``L``; all stages up to ``target``: the sum of their
    lookaheads) come out of a trial-end flush, in a burst, and are left out."""
    up, down, stamps = played.arrivals[source], played.arrivals[target], played.stamps
    period_ns = 1e9 / played.rate_hz
    tail = lookahead if flushed is None else max(flushed, lookahead)
    nominal: list[float] = []
    trigger: list[float] = []
    for i in range(len(stamps) - tail):
        s = stamps[i]
        if s not in down or s not in up:
            continue
        nominal.append((down[s] - up[s] - lookahead * period_ns) * 1e-6)
        released_by = stamps[i + lookahead]
        if released_by in up:
            trigger.append((down[s] - up[released_by]) * 1e-6)
    return np.array(nominal), np.array(trigger)


def stats(values: np.ndarray) -> dict[str, float]:
    if values.size == 0:
        return {'p50': math.nan, 'p99': math.nan, 'max': math.nan, 'n': 0}
    return {
        'p50': round(float(np.percentile(values, 50)), 3),
        'p99': round(float(np.percentile(values, 99)), 3),
        'max': round(float(values.max()), 3),
        'n': int(values.size),
    }


def lost(played: Played, topic: str) -> int:
    return len(set(played.stamps) - played.arrivals[topic].keys())


def backlog_s(played: Played, topic: str) -> float:
    """How long after the source's last frame arrived the last frame reached ``topic`` [s]."""
    human = played.arrivals[HUMAN]
    arrived = [played.arrivals[topic][s] for s in played.stamps if s in played.arrivals[topic]]
    if not arrived or not human:
        return math.nan
    return round((max(arrived) - max(human.values())) * 1e-9, 3)


def cpu_per_frame(played: Played) -> dict[str, float]:
    """CPU time per frame sent [ms] of each node process over the trial (idle work such as
    db_sim's 1 kHz physics clock included)."""
    skip = {'probe', 'source', 'others', 'cpu_pressure_percent'}
    frames = max(len(played.stamps), 1)
    return {
        name: round(percent * 10.0 * played.wall_s / frames, 3)
        for name, percent in played.cpu_percent.items()
        if name not in skip
    }


# --- the benchmark ----------------------------------------------------------------------------
def lookaheads(rate: float, overrides: Mapping[str, Any] | None = None) -> dict[str, int]:
    """Each stage's lookahead [frames] at ``rate`` as the nodes compute it, from the YAMLs
    and ``overrides`` (parameter → value, given to every stage)."""
    import yaml

    from limit_filters.joint_limit_scaler_node import ScalerParams
    from limit_filters.limits import lookahead_frames
    from limit_filters.velocity_limiter_node import VelocityParams
    from puppet_bringup import graph_spec
    from retarget_core.ik_mapper_node import IkParams

    def configured(node: Any) -> dict[str, float]:
        text = yaml.safe_load(node.config().read_text())[node.executable]['ros__parameters']
        keys = ('latency_budget_s', 'lookahead_s')
        return {k: float(dict(text, **(overrides or {}))[k]) for k in keys}

    scaler = ScalerParams(**configured(graph_spec.JOINT_LIMIT_SCALER))
    velocity = VelocityParams(**configured(graph_spec.VELOCITY_LIMITER))
    return {
        'ik_mapper': IkParams(**configured(graph_spec.IK_MAPPER)).lookahead_frames(rate),
        'joint_limit_scaler': lookahead_frames(scaler.lookahead_at(rate), rate),
        'velocity_limiter': lookahead_frames(velocity.lookahead_at(rate), rate),
        'db_sim': 0,
    }


def graph_figures(played: Played) -> dict[str, Any]:
    looks = lookaheads(played.rate_hz)
    out: dict[str, Any] = {'lookahead_frames': looks, 'hops': {}}
    upstream = 0  # lookahead frames of the stages up to this one
    for stage, source, target in HOPS:
        upstream += looks[stage]
        nominal, trigger = path_latency_ms(played, source, target, looks[stage], upstream)
        out['hops'][stage] = {'nominal': stats(nominal), 'trigger': stats(trigger)}
    command = upstream - looks['db_sim']
    nominal, trigger = path_latency_ms(played, HUMAN, COMMAND, command)
    out['command'] = {'nominal': stats(nominal), 'trigger': stats(trigger)}
    nominal, trigger = path_latency_ms(played, HUMAN, ROBOT, upstream)
    out['robot'] = {'nominal': stats(nominal), 'trigger': stats(trigger)}
    out['lost'] = {topic: lost(played, topic) for topic in played.arrivals}
    out['backlog_s'] = {topic: backlog_s(played, topic) for topic in played.arrivals}
    out['cpu_percent'] = {k: round(v, 1) for k, v in played.cpu_percent.items()}
    out['cpu_ms_per_frame'] = cpu_per_frame(played)
    out['send_late_ms_p99'] = round(played.summary['send_late_ms_p99'], 3)
    out['send_late_ms_max'] = round(played.summary['send_late_ms_max'], 3)
    out['sent'] = len(played.stamps)
    out['drained'] = played.drained
    return out


def relay_figures(played: Played) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k in range(1, RELAYS + 1):
        nominal, _ = path_latency_ms(played, HUMAN, relay_topic(k), 0)
        out[f'relay{k}'] = stats(nominal)
    out['lost'] = lost(played, relay_topic(RELAYS))
    out['backlog_s'] = backlog_s(played, relay_topic(RELAYS))
    out['cpu_percent'] = {k: round(v, 1) for k, v in played.cpu_percent.items()}
    out['cpu_ms_per_frame'] = cpu_per_frame(played)
    out['send_late_ms_p99'] = round(played.summary['send_late_ms_p99'], 3)
    out['drained'] = played.drained
    return out


def play_chain(
    node: Any,
    probe: Probe,
    processes: Sequence[NodeProcess],
    endpoints: dict[str, tuple[int, int]],
    final: str,
    waits: dict[str, int],
    log_dir: Path,
    env: Mapping[str, str],
    name: str,
    seconds: tuple[float, float],
) -> tuple[Played, Played | None]:
    """Start a chain of processes, wait for its endpoints, play a trial at 120 Hz then one at
    1 kHz (``seconds`` long each; none at 1 kHz if 0) through it, stop it."""
    from puppet_graph import ros_io

    fast = None
    try:
        for p in processes:
            p.start()
        ros_io.wait_for_graph(node, endpoints, timeout=60.0)
        slow = play(
            probe, final, processes, RATE_HZ, seconds[0], waits, log_dir, env, f'{name}_120hz'
        )
        if seconds[1] > 0:
            fast = play(
                probe, final, processes, FAST_RATE_HZ, seconds[1], waits, log_dir, env,
                f'{name}_1khz',
            )  # fmt: skip
    finally:
        for _, sub in probe.subscriptions:
            node.destroy_subscription(sub)
        stop_all(processes)
    return slow, fast


def run_graph(
    node: Any,
    env: Mapping[str, str],
    log_dir: Path,
    seconds: float,
    fast_seconds: float,
    learner: bool,
    budget_s: float | None = None,
) -> tuple[Played, Played | None]:
    """The graph in live mode, each node with its parameter file (and ``budget_s`` as every
    buffering stage's ``latency_budget_s``); a trial at 120 Hz, one at 1 kHz."""
    from puppet_bringup import graph_spec
    from puppet_graph import latency_budget

    specs = [
        graph_spec.IK_MAPPER,
        graph_spec.JOINT_LIMIT_SCALER,
        graph_spec.VELOCITY_LIMITER,
        graph_spec.DB_SIM,
    ]
    if learner:
        specs.append(graph_spec.LEARNER)
    overrides: dict[str, dict[str, object]] = {
        'velocity_limiter': {'continue_across_trials': True},
        'db_sim': {'mode': 'live', 'feedforward': 'optional'},
        'learner': {'save_dir': ''},
    }
    if budget_s is not None:
        for stage in latency_budget.STAGES:
            overrides.setdefault(stage, {})['latency_budget_s'] = budget_s
    nodes = [
        NodeProcess(
            spec.package,
            spec.executable,
            log_dir=log_dir,
            env=env,
            params_files=[spec.config()],
            params=overrides.get(spec.executable),
        )
        for spec in specs
    ]
    probe = Probe(node, [topic for _, topic, _ in HOPS] + [ROBOT])
    waits = {
        'joint': 2,  # ik_mapper and the probe
        'description': 1,  # ik_mapper
        'events': sum(1 for spec in specs if spec.events),
    }
    endpoints = graph_spec.endpoints(tuple(specs))
    return play_chain(
        node, probe, nodes, endpoints, ROBOT, waits, log_dir, env, 'graph', (seconds, fast_seconds)
    )


def run_relays(
    node: Any, env: Mapping[str, str], log_dir: Path, seconds: float, fast_seconds: float
) -> tuple[Played, Played | None]:

    relays = [
        ScriptProcess(
            BENCH / 'relay_node.py',
            f'relay{k}',
            log_dir=log_dir,
            env=env,
            remaps={'relay/in': relay_topic(k - 1), 'relay/out': relay_topic(k)},
        )
        for k in range(1, RELAYS + 1)
    ]
    topics = [relay_topic(k) for k in range(RELAYS + 1)]
    probe = Probe(node, topics)
    endpoints = {relay_topic(k): (int(k > 0), int(k < RELAYS)) for k in range(RELAYS + 1)}
    waits = {'joint': 2, 'description': 0, 'events': 0}
    final = relay_topic(RELAYS)
    return play_chain(
        node,
        probe,
        relays,
        endpoints,
        final,
        waits,
        log_dir,
        env,
        'relay',
        (seconds, fast_seconds),
    )


@contextmanager
def probe_node(name: str) -> Iterator[tuple[Any, dict[str, str]]]:
    """A private DDS domain for one benchmark (``ROS_DOMAIN_ID`` set meanwhile): the probe's
    node on it, and the environment for the processes it starts."""
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    import rclpy
    from domain_coordinator import domain_id

    previous = os.environ.get('ROS_DOMAIN_ID')
    with domain_id() as domain:
        os.environ['ROS_DOMAIN_ID'] = str(domain)
        rclpy.init(domain_id=domain)
        node = rclpy.create_node(name)
        try:
            yield node, child_env(domain)
        finally:
            node.destroy_node()
            rclpy.try_shutdown()
            if previous is None:
                os.environ.pop('ROS_DOMAIN_ID', None)
            else:
                os.environ['ROS_DOMAIN_ID'] = previous


def bench_graph(
    seconds: float = 20.0,
    fast_seconds: float = 3.0,
    learner: bool = False,
    details: bool = False,
    rounds: int = ROUNDS,
) -> dict[str, Any]:
    """The figures of the module docstring; ``details`` adds the diagnostics.

    ``rounds`` times the relay chain then the graph, each with a 120 Hz trial (the first
    round also at 1 kHz): the latency figures are the medians over the rounds, the ratio the
    median of each round's ratio. A stall of the source process (30-100 ms now and then on
    this VM, in relay rounds too: its sleep oversleeps, the OS does not run it) lands in one
    round and moves its p99 by a factor of 2-3; the median of five is not moved by one or two.
    """
    log_dir = ROOT / 'log' / 'bench' / 'graph'
    load = os.getloadavg()[0]
    played: list[tuple[Played, Played]] = []
    with probe_node('bench_graph_probe') as (node, env):
        relay, fast_relay = run_relays(node, env, log_dir, seconds, fast_seconds)
        graph, fast_graph = run_graph(node, env, log_dir, seconds, fast_seconds, learner)
        played.append((relay, graph))
        for _ in range(rounds - 1):  # 120 Hz only
            relay, _ = run_relays(node, env, log_dir, seconds, 0.0)
            graph, _ = run_graph(node, env, log_dir, seconds, 0.0, learner)
            played.append((relay, graph))
    per_round = [(relay_figures(r), graph_figures(g)) for r, g in played]
    relay_p99 = [r[f'relay{RELAY_COMMAND}']['p99'] for r, _ in per_round]
    command = [g['command']['nominal'] for _, g in per_round]
    ratios = [c['p99'] / r for c, r in zip(command, relay_p99, strict=True)]

    def median(values: Sequence[float]) -> float:
        return round(float(np.median(values)), 3)

    results: dict[str, Any] = {
        'graph_latency_ms_p50': median([c['p50'] for c in command]),
        'graph_latency_ms_p99': median([c['p99'] for c in command]),
        'graph_latency_ms_max': median([c['max'] for c in command]),
        'graph_hop_latency_ms_p99': {
            stage: median([g['hops'][stage]['nominal']['p99'] for _, g in per_round])
            for stage in per_round[0][1]['hops']
        },
        'graph_robot_latency_ms_p99': median([g['robot']['nominal']['p99'] for _, g in per_round]),
        'relay_chain_latency_ms_p99': median(relay_p99),
        'graph_latency_ratio_p99': median(ratios),
        'graph_latency_ratio_p99_rounds': [round(r, 3) for r in ratios],
        'frames_lost_120hz': max(lost(g, ROBOT) for _, g in played),
        'frames_lost_1khz': lost(fast_graph, ROBOT) if fast_graph else None,
    }
    if details:
        results['details'] = {
            'load_average_1min_at_start': load,
            'rounds': [
                {
                    'graph_120hz': g,
                    'relay_120hz': r,
                    'graph_latency_trigger_ratio_p99': round(
                        g['command']['trigger']['p99'] / r[f'relay{RELAY_COMMAND}']['p99'], 3
                    ),
                }
                for r, g in per_round
            ],
            'graph_1khz': graph_figures(fast_graph) if fast_graph else None,
            'relay_1khz': relay_figures(fast_relay) if fast_relay else None,
        }
    return results


def bench_load(seconds: float = 60.0) -> dict[str, Any]:
    """The graph at 1 kHz input for ``seconds`` (SPEC §6, issue 7): frames lost, latency to
    the robot command (lookahead subtracted) and per hop — the hop whose latency grows most is
    what degrades first. (A 1 s run at 120 Hz comes first, as in :func:`bench_graph`.)"""
    log_dir = ROOT / 'log' / 'bench' / 'load'
    with probe_node('bench_load_probe') as (node, env):
        _, fast = run_graph(node, env, log_dir, 1.0, seconds, False)
    assert fast is not None
    g = graph_figures(fast)
    return {
        'load_1khz_60s_frames_lost': lost(fast, ROBOT),
        'load_1khz_latency_ms_p99': g['command']['nominal']['p99'],
        'load_1khz_hop_latency_ms_p99': {
            stage: hop['nominal']['p99'] for stage, hop in g['hops'].items()
        },
        'load_1khz_source_rate_hz': round(fast.summary['send_rate_hz'], 1),
        'load_1khz_cpu_ms_per_frame': g['cpu_ms_per_frame'],
    }


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv if argv is None else argv)
    if '--source' in argv:
        return source_main(argv)
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--seconds', type=float, default=20.0, help='120 Hz trial length [s]')
    parser.add_argument('--fast-seconds', type=float, default=3.0, help='1 kHz trial [s]')
    parser.add_argument('--learner', action='store_true', help='run the learner too')
    parser.add_argument('--rounds', type=int, default=ROUNDS, help='relay chain + graph rounds')
    parser.add_argument('--json', type=Path, help='also write every figure here')
    args = parser.parse_args(argv[1:])
    results = bench_graph(
        args.seconds, args.fast_seconds, args.learner, details=True, rounds=args.rounds
    )
    if args.json:
        args.json.write_text(json.dumps(results, indent=1) + '\n')
    for key, value in results.items():
        if key == 'details':
            continue
        print(f'{key:32} {value}')
    print(json.dumps(results['details'], indent=1))
    return 0


if __name__ == '__main__':
    sys.exit(main())
