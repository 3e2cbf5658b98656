"""Benchmarks of the limit filters (limit_filters), for ``bench/run.py``.

Input: the retargeter's output (``retarget_core.retarget.retarget_motion``, IK angles of the
20 DB joints, limits not applied) of the 40 HDM05 trials in ``data/mocap/hdm05/amc``; each
trial is retargeted once up front, outside every timed or compared part.

:func:`bench_limits` returns:

* ``limits_batch_fps`` — offline frames per second through both stages (joint-limit scaling,
  then velocity limiting) for the 20 DB joints, one core: one call per retargeted trial,
  median over repeats.
* ``limits_stream_ms_p99`` — per-frame cost of the two streaming filters together (one push
  into the scaler, one into the velocity limiter) with a 0.25 s lookahead at 120 Hz, 20
  joints, p99 [ms] over the retargeted trials.
* ``lookahead_deviation_rad`` — lookahead L [frames] → max |streaming − offline| [rad] of the
  velocity limiter over the 40 retargeted trials on the 6 arm joints (input: the offline
  joint-limit scaler's output), L in 0, 2, 5, 10, 20, 40, 80.

With ``details=True`` also the per-stage stream costs, the batch rate on one long trajectory
(the trials concatenated), the deviation of both streams chained (each with lookahead L) from
both offline stages, its 95th percentile, the fitted decay rates, and — labelled
``..._human_angles_...`` — the headline deviation on the former stand-in input (HDM05 human
Euler angles on the DB joints, ``limit_filters.sample_input``), for comparison.

Run alone (after ``source scripts/env.sh``): ``python bench/bench_limits.py`` (prints the figures).
"""

from __future__ import annotations

import gc
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from humanoid_description.files import DEFAULT_ROBOT, robot_files
from limit_filters.joint_limit_scaling import scale_trajectory
from limit_filters.limits import (
    LimitArrays,
    ScalerOptions,
    VelocityOptions,
    load_robot_limits,
    reorder,
)
from limit_filters.sample_input import (
    ARM_JOINTS,
    hdm05_joint_trajectories,
    hdm05_trials,
)
from limit_filters.streaming import (
    StreamingJointLimitScaler,
    StreamingVelocityLimiter,
    run_stream,
)
from limit_filters.velocity_limiting import limit_trajectory_velocity

LOOKAHEADS = (0, 2, 5, 10, 20, 40, 80)
RATE = 120.0
PERIOD_NS = 8_333_333


def retargeted_trials(
    paths: list[Path], names: tuple[str, ...], robot_name: str = DEFAULT_ROBOT
) -> list[np.ndarray]:
    """The retargeter's output (IK angles, limits not applied) on ``robot_name`` of each
    trial, columns in the order of ``names`` [rad]; every trial must be at :data:`RATE`."""
    from mocap_bridge.readers import read_motion
    from retarget_core.config import robot_map_path
    from retarget_core.retarget import retarget_motion
    from retarget_core.robot import RobotKinematics
    from retarget_core.robot_map import load_robot_map

    kinematics = RobotKinematics(
        load_robot_map(robot_map_path(robot_name)), robot_files(robot_name)[0]
    )
    out: list[np.ndarray] = []
    for path in paths:
        motion = read_motion(path)
        if abs(motion.rate_hz - RATE) > 1e-9:
            raise ValueError(f'{path}: {motion.rate_hz} Hz, the benchmark assumes {RATE} Hz')
        result = retarget_motion(motion, robot=kinematics)
        out.append(np.ascontiguousarray(reorder(result.q, result.names, names)))
    return out


def _offline(q: np.ndarray, limits: LimitArrays, velocity: VelocityOptions) -> np.ndarray:
    position, _ = scale_trajectory(q, limits)
    out: np.ndarray = limit_trajectory_velocity(position, limits, velocity)[0]
    return out


def batch_fps(
    trials: list[np.ndarray], limits: LimitArrays, velocity: VelocityOptions, repeats: int = 5
) -> float:
    """Median over repeats of frames / s through both offline stages, one call per trial."""
    frames = sum(int(q.shape[0]) for q in trials)
    rates: list[float] = []
    for _ in range(repeats):
        start = time.perf_counter()
        for q in trials:
            _offline(q, limits, velocity)
        rates.append(frames / (time.perf_counter() - start))
    return float(statistics.median(rates))


def stream_cost_ms(
    trials: list[np.ndarray],
    limits: LimitArrays,
    velocity: VelocityOptions,
    lookahead_s: float = 0.25,
) -> tuple[np.ndarray, np.ndarray]:
    """Per-frame cost [ms] of the scaler's and the velocity limiter's push, over ``trials``."""
    scaler = StreamingJointLimitScaler(limits, ScalerOptions(lookahead_s=lookahead_s))
    limiter = StreamingVelocityLimiter(
        limits, VelocityOptions(k_s=velocity.k_s, lookahead_s=lookahead_s, rate_hz=RATE)
    )
    first: list[float] = []
    second: list[float] = []
    clock = time.perf_counter_ns
    stamp = 0
    gc_was = gc.isenabled()
    gc.disable()
    try:
        for q in trials:
            for row in q:
                stamp += PERIOD_NS
                t0 = clock()
                emitted = scaler.push(stamp, row)
                t1 = clock()
                for frame in emitted:
                    limiter.push(frame.stamp, frame.q)
                t2 = clock()
                first.append((t1 - t0) * 1e-6)
                second.append((t2 - t1) * 1e-6)
            for frame in scaler.flush():
                limiter.push(frame.stamp, frame.q)
            limiter.flush()
    finally:
        if gc_was:
            gc.enable()
    return np.array(first), np.array(second)


def deviation(
    trials: list[np.ndarray],
    limits: LimitArrays,
    velocity: VelocityOptions,
    lookahead: int,
    chain: bool,
    percentile: float = 100.0,
) -> float:
    """|stream − offline| [rad] over ``trials`` (max, or a percentile over every frame and
    joint) with a lookahead of ``lookahead`` frames."""
    errors = []
    for q in trials:
        stamps = PERIOD_NS * np.arange(q.shape[0], dtype=np.int64)
        position, _ = scale_trajectory(q, limits)
        offline, _ = limit_trajectory_velocity(position, limits, velocity)
        options = VelocityOptions(k_s=velocity.k_s, lookahead_s=lookahead / RATE, rate_hz=RATE)
        if chain:
            scaler = StreamingJointLimitScaler(limits, ScalerOptions(lookahead_s=lookahead / RATE))
            _, position, _ = run_stream(scaler, stamps, q)
        _, streamed, _ = run_stream(StreamingVelocityLimiter(limits, options), stamps, position)
        errors.append(np.abs(streamed - offline).ravel())
    return float(np.percentile(np.concatenate(errors), percentile))


def decay_per_frame(table: dict[str, float], start: int = 10) -> float:
    """Fitted d ln(deviation) / dL over the lookaheads >= ``start`` [1/frame]."""
    points = [(int(k), v) for k, v in table.items() if int(k) >= start and v > 0]
    lookahead, value = np.array(points, dtype=float).T
    return float(np.polyfit(lookahead, np.log(value), 1)[0])


def bench_costs(robot_name: str, repeats: int = 5) -> dict[str, float]:
    """``limits_batch_fps`` and ``limits_stream_ms_p99`` on the robot named ``robot_name``
    (every joint of it)."""
    robot = load_robot_limits(*robot_files(robot_name))
    velocity = VelocityOptions(k_s=dict(robot.k_s), rate_hz=RATE)
    full = retargeted_trials(hdm05_trials(), robot.limits.names, robot_name)
    scaler_ms, velocity_ms = stream_cost_ms(full, robot.limits, velocity)
    return {
        'limits_batch_fps': round(batch_fps(full, robot.limits, velocity, repeats), 1),
        'limits_stream_ms_p99': round(float(np.percentile(scaler_ms + velocity_ms, 99)), 4),
    }


def bench_limits(details: bool = False, repeats: int = 5) -> dict[str, object]:
    """The limit filters' figures (module docstring)."""
    robot = load_robot_limits()
    limits = robot.limits
    velocity = VelocityOptions(k_s=dict(robot.k_s), rate_hz=RATE)
    paths = hdm05_trials()
    full = retargeted_trials(paths, limits.names)
    arms = limits.select(ARM_JOINTS)
    arm_velocity = VelocityOptions(k_s={n: robot.k_s[n] for n in ARM_JOINTS}, rate_hz=RATE)
    arm = [reorder(q, limits.names, ARM_JOINTS) for q in full]
    scaler_ms, velocity_ms = stream_cost_ms(full, limits, velocity)
    both_ms = scaler_ms + velocity_ms
    results: dict[str, object] = {
        'limits_batch_fps': round(batch_fps(full, limits, velocity, repeats), 1),
        'limits_stream_ms_p99': round(float(np.percentile(both_ms, 99)), 4),
        'lookahead_deviation_rad': {
            str(lookahead): float(f'{deviation(arm, arms, arm_velocity, lookahead, False):.3g}')
            for lookahead in LOOKAHEADS
        },
    }
    if details:
        long = np.concatenate(full)
        start = time.perf_counter()
        _offline(long, limits, velocity)
        results['limits_batch_fps_one_long_trial'] = round(
            long.shape[0] / (time.perf_counter() - start), 1
        )
        results['limits_stream_ms_p50'] = round(float(np.percentile(both_ms, 50)), 4)
        results['limits_stream_scaler_ms_p99'] = round(float(np.percentile(scaler_ms, 99)), 4)
        results['limits_stream_velocity_ms_p99'] = round(float(np.percentile(velocity_ms, 99)), 4)
        results['lookahead_deviation_chain_rad'] = {
            str(lookahead): float(f'{deviation(arm, arms, arm_velocity, lookahead, True):.3g}')
            for lookahead in LOOKAHEADS
        }
        results['lookahead_deviation_p95_rad'] = {
            str(lookahead): float(
                f'{deviation(arm, arms, arm_velocity, lookahead, False, 95.0):.3g}'
            )
            for lookahead in LOOKAHEADS
        }
        # The same input with the speed limits lifted: the filter's linear regime.
        free = LimitArrays(
            arms.names, arms.min_position, arms.max_position, arms.max_velocity * 1e6
        )
        unsaturated = {
            str(lookahead): float(f'{deviation(arm, free, arm_velocity, lookahead, False):.3g}')
            for lookahead in LOOKAHEADS
        }
        results['lookahead_deviation_unsaturated_rad'] = unsaturated
        k_s = float(np.median(list(arm_velocity.k_s.values())))
        slope = decay_per_frame(unsaturated)
        results['lookahead_decay_unsaturated_per_frame'] = round(slope, 4)
        results['lookahead_decay_unsaturated_per_L_sqrt_k_s'] = round(slope / k_s**0.5, 3)
        damping = 2 * np.sqrt(k_s)
        slow_pole = 0.5 * (
            (2 - k_s - damping) + np.sqrt((2 - k_s - damping) ** 2 - 4 * (1 - damping))
        )
        results['lookahead_decay_slow_pole_per_frame'] = round(float(np.log(slow_pole)), 4)
        headline = results['lookahead_deviation_rad']
        assert isinstance(headline, dict)
        # One exponential fitted over every L (a poor fit when the passes saturate).
        results['lookahead_decay_per_frame'] = round(decay_per_frame(headline, start=0), 4)
        # The former stand-in input, for comparison only: HDM05 *human* Euler angles on the DB
        # arm joints (limit_filters.sample_input), not robot angles.
        human = [hdm05_joint_trajectories(p, limits, ARM_JOINTS)[2] for p in paths]
        results['lookahead_deviation_human_angles_rad'] = {
            str(lookahead): float(f'{deviation(human, arms, arm_velocity, lookahead, False):.3g}')
            for lookahead in LOOKAHEADS
        }
    return results


def main() -> int:
    results = bench_limits(details=True)
    for key, value in results.items():
        print(f'{key:36} {value}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
