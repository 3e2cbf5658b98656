"""Benchmarks: measured figures printed and merged into ``bench/results.json``.

``make bench`` runs this. Each figure is a median over repeats, measured on the machine that
runs it (recorded under ``machine``). The JSON is a flat object of named figures that later
benchmarks extend; figures of other benchmarks already in the file are kept.

Figures:
    reader_fps_bvh, reader_fps_amc, reader_fps_c3d: frames read per second (file → Motion,
        including forward kinematics / segment frames), one core.
    limits_batch_fps, limits_stream_ms_p99, lookahead_deviation_rad: bench/bench_limits.py.
    retarget_batch_fps, retarget_stream_ms_p99: retarget_core/bench_retarget.py.
    sim_realtime_factor, learn_s_per_trial_iteration, collision_check_ms_p99:
        bench/bench_robot.py.
    graph_latency_ms_p50/_p99/_max, graph_hop_latency_ms_p99, graph_robot_latency_ms_p99,
        relay_chain_latency_ms_p99, graph_latency_ratio_p99, frames_lost_120hz,
        frames_lost_1khz: bench/bench_graph.py (the live graph against a relay chain).
    load_1khz_60s_frames_lost, load_1khz_latency_ms_p99, load_1khz_hop_latency_ms_p99,
        load_1khz_source_rate_hz (below 1000: the graph's backpressure slowed the source),
        load_1khz_cpu_ms_per_frame: the graph at 1 kHz input for 60 s
        (bench_graph.bench_load).
    fidelity_vs_budget, live_fidelity_rms_rad, ruckig_fidelity_rms_rad,
        live_vs_ruckig_rms_ratio, command_accel_ratio_max, live_latency_ms_p50/_p99:
        bench/bench_live.py (the latency budget's trade-off, Ruckig as the peer).
    <robot>_retarget_batch_fps, <robot>_retarget_stream_ms_p99, <robot>_limits_batch_fps,
        <robot>_limits_stream_ms_p99, <robot>_sim_realtime_factor,
        <robot>_learn_s_per_trial_iteration: the same per-frame costs on every other shipped
        robot (``robots``; the G1: ``g1_...``), every joint of it.
    mismatch_<case>_ratio2_median/_max, _over_third, _growing, _speed_ratio_max: learning on
        a plant the software does not know exactly, the paper's rule beside the shipped one
        (bench/bench_mismatch.py).
    replay_timing_error_ms_p50, replay_timing_error_ms_p99: |arrival − schedule| of the
        ``replay`` node's frames at 1× (the schedule is the frame's stamp), seen by a
        subscriber in another process (so DDS transport is included), over the 10 HDM05
        rotateArms trials; median over 5 repeats of each repeat's percentile.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / 'data' / 'mocap'
SHARED = ROOT.parent / 'shared' / 'mocap'
BENCHES = (
    'readers', 'limits', 'retarget', 'robot', 'robots', 'mismatch', 'replay', 'graph', 'load',
    'live',
)  # fmt: skip


def machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path('/proc/cpuinfo').read_text().splitlines():
            if line.startswith('model name'):
                cpu = line.split(':', 1)[1].strip()
                break
    except OSError:
        pass
    return f'{platform.node()}: {os.cpu_count()} cores, {cpu}, Python {platform.python_version()}'


def reader_fps(files: list[Path], repeats: int = 5) -> float:
    from mocap_bridge.readers import read_motion

    rates = []
    for _ in range(repeats):
        frames = 0
        start = time.perf_counter()
        for path in files:
            frames += read_motion(path).frames
        rates.append(frames / (time.perf_counter() - start))
    return statistics.median(rates)


def replay_timing(files: list[Path], repeats: int = 5) -> tuple[float, float]:
    """Median over repeats of the p50 and p99 of |arrival − stamp| [ms] at 1×."""
    import rclpy
    from rclpy.node import Node
    from sensor_msgs.msg import JointState
    from std_msgs.msg import String

    from puppet_graph import ros_io, topics
    from puppet_graph.processes import NodeProcess, child_env, wait_until

    p50s: list[float] = []
    p99s: list[float] = []
    log_dir = ROOT / 'log' / 'bench'
    rclpy.init()
    node = Node('bench_replay_timing')
    arrivals: list[float] = []

    def received(msg: JointState) -> None:
        now = node.get_clock().now().nanoseconds
        stamp = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        arrivals.append((now - stamp) * 1e-6)

    node.create_subscription(JointState, topics.HUMAN_JOINT_STATES, received, ros_io.STREAM_QOS)
    node.create_subscription(String, topics.TRIAL_EVENTS, lambda _: None, ros_io.EVENT_QOS)
    node.create_subscription(String, topics.HUMAN_DESCRIPTION, lambda _: None, ros_io.LATCHED_QOS)
    try:
        for _ in range(repeats):
            errors: list[float] = []
            for path in files:
                arrivals.clear()
                replay = NodeProcess(
                    'mocap_bridge',
                    'replay',
                    log_dir=log_dir,
                    env=child_env(),
                    params={'file': str(path), 'wait_for_subscribers': 1},
                ).start()
                while replay.running():
                    rclpy.spin_once(node, timeout_sec=0.01)
                for _ in range(20):
                    rclpy.spin_once(node, timeout_sec=0.01)
                if replay.stop() != 0:
                    raise RuntimeError(replay.log_tail())
                wait_until(lambda: bool(arrivals), 1.0, 'frames')
                errors.extend(abs(a) for a in arrivals)
            p50s.append(float(np.percentile(errors, 50)))
            p99s.append(float(np.percentile(errors, 99)))
    finally:
        node.destroy_node()
        rclpy.shutdown()
    return statistics.median(p50s), statistics.median(p99s)


def other_robots() -> dict[str, object]:
    """The retarget, limits and robot figures of every shipped robot but the DB, each
    figure's name prefixed with the robot's."""
    from bench_limits import bench_costs
    from bench_robot import bench_robot

    from humanoid_description.files import DEFAULT_ROBOT, robot_names
    from retarget_core.bench_retarget import bench_retarget

    figures: dict[str, object] = {}
    for robot in robot_names():
        if robot == DEFAULT_ROBOT:
            continue
        measured = {
            **{k: round(v, 4) for k, v in bench_retarget(robot_name=robot).items()},
            **bench_costs(robot),
            **bench_robot(robot=robot),
        }
        figures.update({f'{robot}_{k}': v for k, v in measured.items()})
    return figures


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--out', type=Path, default=ROOT / 'bench' / 'results.json')
    parser.add_argument(
        '--only',
        nargs='+',
        choices=BENCHES,
        default=list(BENCHES),
        help='run only these benchmarks (the other figures in the file are kept)',
    )
    args = parser.parse_args()
    only = set(args.only)
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    from domain_coordinator import domain_id

    amc = sorted((DATA / 'hdm05' / 'amc').rglob('*.amc'))
    c3d = sorted(DATA.rglob('*.[cC]3[dD]'))
    bvh = sorted((SHARED / 'bandai_namco').rglob('*.bvh')) or sorted(
        (ROOT / 'ros_ws').rglob('test/data/*.bvh')
    )
    results: dict[str, object] = {}
    if args.out.exists():
        results.update(json.loads(args.out.read_text()))
    results['machine'] = machine()
    if 'readers' in only:
        results['reader_fps_bvh'] = round(reader_fps(bvh), 1)
        results['reader_fps_amc'] = round(reader_fps(amc), 1)
        results['reader_fps_c3d'] = round(reader_fps(c3d), 1)
    if 'limits' in only:
        from bench_limits import bench_limits

        results.update(bench_limits())
    if 'retarget' in only:
        from retarget_core.bench_retarget import bench_retarget

        results.update({k: round(v, 4) for k, v in bench_retarget().items()})
    if 'robot' in only:
        from bench_robot import bench_robot

        results.update(bench_robot())
    if 'robots' in only:
        results.update(other_robots())
    if 'mismatch' in only:
        from bench_mismatch import bench_mismatch

        results.update(bench_mismatch())
    if 'replay' in only:
        with domain_id() as domain:
            os.environ['ROS_DOMAIN_ID'] = str(domain)
            trials = sorted((DATA / 'hdm05/amc/rotateArmsBothBackward1Reps').glob('*.amc'))
            p50, p99 = replay_timing(trials)
        results['replay_timing_error_ms_p50'] = round(p50, 3)
        results['replay_timing_error_ms_p99'] = round(p99, 3)
    if 'graph' in only:
        from bench_graph import bench_graph

        results.update(bench_graph())
    if 'load' in only:
        from bench_graph import bench_load

        results.update(bench_load())
    if 'live' in only:
        from bench_live import bench_live

        results.update(bench_live())
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(results, indent=2, sort_keys=True) + '\n')
    for key in sorted(results):
        print(f'{key:32} {results[key]}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
