"""The live path's trade-off (issue 14): latency against fidelity to the offline chain.

Fidelity is the RMS over every frame and joint of (what the robot is commanded) − (the
offline chain's ``q_velocity``: the whole trial retargeted, scaled and velocity-limited at
once, :func:`puppet_bringup.trial_pipeline.limited_trial`), over all HDM05 trials the project
carries, both at the same stamp: a lag counts as error.

* ``fidelity_vs_budget``: budget [ms] → RMS [rad] of the three streaming stages chained
  (``StreamingRetargeter`` → ``StreamingJointLimitScaler`` → ``StreamingVelocityLimiter``,
  the cores the nodes run, each with its share of the budget by
  :func:`puppet_graph.latency_budget.split_budget`).
* ``ruckig_fidelity_rms_rad``: the peer a MoveIt Servo user would have — the retargeted
  angles clipped into the position limits, then Ruckig (``ruckig`` from PyPI) tracking each
  new frame as its target, with the same velocity and acceleration limits, one control
  cycle per frame.
* ``live_vs_ruckig_rms_ratio``: the ``live`` profile's RMS / Ruckig's.
* ``live_fidelity_rms_rad``: the ``live`` profile's point of that curve.
* ``command_accel_ratio_max``: the largest |second difference| · f² / max_acceleration over
  every command the live-profile chain emits (all joints with a limit).

* ``live_latency_ms_p50`` / ``_p99``: performer frame → robot command in the live graph at the
  ``live`` profile, every lookahead included (:func:`live_latency_ms`).

Run alone: ``python bench/bench_live.py [--no-graph] [--splits BUDGET_S] [--decompose
BUDGET_S]`` (``--splits``: the RMS of other splits of one budget at 120 Hz, the measurement
behind the rule in :mod:`puppet_graph.latency_budget`; ``--decompose``: each stage's share of
the distance, and the bound no causal chain with that lookahead beats, :func:`decompose`).
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
HDM05 = ROOT / 'data/mocap/hdm05/amc'
BUDGETS_MS = (0, 50, 100, 150, 250, 500, 750)


@dataclass(frozen=True)
class Trial:
    """One trial, offline and ready to stream."""

    name: str
    rate_hz: float
    retargeter: object
    poses: object
    offline: np.ndarray  # (N, J) q_velocity of the offline chain, retargeter.names order


@cache
def trials() -> tuple[Trial, ...]:
    from limit_filters.joint_limit_scaling import scale_trajectory
    from limit_filters.velocity_limiting import limit_trajectory_velocity
    from mocap_bridge.readers import read_motion
    from retarget_core.config import choose_skeleton_map
    from retarget_core.poses import human_body_from_skeleton, segment_poses_from_motion
    from retarget_core.retarget import Retargeter, RobotKinematics
    from retarget_core.robot_map import load_robot_map

    robot_kin = RobotKinematics(load_robot_map())
    out = []
    for path in sorted(HDM05.glob('*/*.amc')):
        motion = read_motion(path)
        smap = choose_skeleton_map(motion.format, motion.skeleton.names)
        retargeter = Retargeter(robot_kin, smap, human_body_from_skeleton(motion.skeleton))
        poses = segment_poses_from_motion(motion)
        q_ik = retargeter.retarget(poses).q
        limits, velocity = chain_limits(tuple(retargeter.names), motion.rate_hz)
        position, _ = scale_trajectory(q_ik, limits)
        offline, _ = limit_trajectory_velocity(position, limits, velocity)
        out.append(Trial(path.stem, motion.rate_hz, retargeter, poses, offline))
    return tuple(out)


@cache
def chain_limits(names: tuple[str, ...], rate_hz: float) -> tuple[object, object]:
    from limit_filters.limits import VelocityOptions, load_robot_limits

    robot = load_robot_limits()
    return robot.limits.select(names), VelocityOptions(k_s=dict(robot.k_s), rate_hz=rate_hz)


def stream_chain(trial: Trial, frames: dict[str, int]) -> np.ndarray:
    """The commands of the three streaming stages chained, lookaheads ``frames``, (N, J)."""
    from dataclasses import replace

    from limit_filters.limits import ScalerOptions
    from limit_filters.streaming import StreamingJointLimitScaler, StreamingVelocityLimiter
    from retarget_core.streaming import StreamingRetargeter

    limits, velocity = chain_limits(tuple(trial.retargeter.names), trial.rate_hz)
    rate = trial.rate_hz
    ik = StreamingRetargeter(trial.retargeter, frames['ik_mapper'])
    scaler = StreamingJointLimitScaler(
        limits, ScalerOptions(lookahead_s=frames['joint_limit_scaler'] / rate, rate_hz=rate)
    )
    limiter = StreamingVelocityLimiter(
        limits, replace(velocity, lookahead_s=frames['velocity_limiter'] / rate)
    )
    out: list[np.ndarray] = []

    def downstream(emitted: list, end: bool) -> None:
        scaled = [f for r in emitted for f in scaler.push(int(r.tag), r.q)]
        if end:
            scaled += scaler.flush()
        out.extend(f.q for s in scaled for f in limiter.push(s.stamp, s.q))
        if end:
            out.extend(f.q for f in limiter.flush())

    poses = trial.poses
    for i in range(poses.frames):
        downstream(ik.push(poses.frames_slice(i, i + 1), tag=i), False)
    downstream(ik.flush(), True)
    return np.array(out)


def streamed_ik(trial: Trial, lookahead: int = 0) -> np.ndarray:
    """The streaming retargeter's angles (N, J) at ``lookahead`` frames: what a per-frame IK
    gives."""
    from retarget_core.streaming import StreamingRetargeter

    ik = StreamingRetargeter(trial.retargeter, lookahead)
    out = []
    for i in range(trial.poses.frames):
        out += ik.push(trial.poses.frames_slice(i, i + 1))
    out += ik.flush()
    return np.array([f.q for f in out])


def ruckig_track(trial: Trial, target_velocity: bool = True) -> np.ndarray:
    """Ruckig as the online limiter (the peer): each frame of the per-frame IK, clipped into
    the position limits, is the target of one control cycle of 1/f with the robot's velocity
    and acceleration limits (jerk unbounded, each joint on its own: no synchronisation); the
    target velocity is the frames' backward difference clipped to the limit (``False``: 0,
    Servo's stop-at-each-target; on the HDM05 trials 0.1327 rad against 0.1323 with it, so
    the peer gets the better). Returns the positions it commands, (N, J)."""
    from ruckig import InputParameter, OutputParameter, Result, Ruckig, Synchronization

    limits, _ = chain_limits(tuple(trial.retargeter.names), trial.rate_hz)
    q = np.clip(streamed_ik(trial), limits.min_position, limits.max_position)
    joints, dt = q.shape[1], 1.0 / trial.rate_hz
    vmax = np.asarray(limits.max_velocity, dtype=float)
    amax = np.asarray(limits.acceleration, dtype=float)
    amax = np.where(np.isfinite(amax), amax, 1e6)  # Ruckig needs a finite bound
    otg, inp, out = Ruckig(joints, dt), InputParameter(joints), OutputParameter(joints)
    inp.max_velocity, inp.max_acceleration = vmax.tolist(), amax.tolist()
    inp.synchronization = Synchronization.No
    inp.current_position = q[0].tolist()
    inp.current_velocity = inp.current_acceleration = [0.0] * joints
    commands = [q[0]]
    for i in range(1, q.shape[0]):
        inp.target_position = q[i].tolist()
        v = np.clip((q[i] - q[i - 1]) / dt, -vmax, vmax) if target_velocity else np.zeros(joints)
        inp.target_velocity = v.tolist()
        result = otg.update(inp, out)
        if result not in (Result.Working, Result.Finished):
            raise RuntimeError(f'{trial.name} frame {i}: Ruckig {result}')
        out.pass_to_input(inp)
        commands.append(np.array(out.new_position))
    return np.array(commands)


def rms(errors: Sequence[np.ndarray]) -> float:
    flat = np.concatenate([e.ravel() for e in errors])
    return float(np.sqrt(np.mean(flat**2)))


def chain_at(budget_s: float) -> list[np.ndarray]:
    """Every trial's commands from the streaming chain at ``budget_s`` split by the rule."""
    from puppet_graph.latency_budget import split_budget

    return [stream_chain(t, split_budget(budget_s, t.rate_hz)) for t in trials()]


def accel_ratio_max(commands: Sequence[np.ndarray]) -> float:
    """max |second difference| · f² / max_acceleration over every command and limited joint."""
    worst = 0.0
    for trial, q in zip(trials(), commands, strict=True):
        limits, _ = chain_limits(tuple(trial.retargeter.names), trial.rate_hz)
        amax = np.asarray(limits.acceleration, dtype=float)
        limited = np.isfinite(amax)
        accel = np.abs(np.diff(q, n=2, axis=0)) * trial.rate_hz**2
        worst = max(worst, float((accel[:, limited] / amax[limited]).max(initial=0.0)))
    return worst


def live_latency_ms(budget_s: float, seconds: float = 20.0, rounds: int = 3) -> dict[str, float]:
    """Performer frame → robot command in the live graph (``bench_graph``'s run, every node
    its own process, real DDS) at ``budget_s``: reception time of a stamp on
    ``limits/velocity/joint_states`` minus that of the same stamp on ``human/joint_states``,
    every lookahead included (frames released by the trial-end flush left out); the medians
    over ``rounds`` of each round's p50 and p99."""
    from bench_graph import COMMAND, HUMAN, lookaheads, path_latency_ms, probe_node, run_graph

    p50, p99 = [], []
    with probe_node('bench_live_probe') as (node, env):
        for _ in range(rounds):
            played, _ = run_graph(
                node, env, ROOT / 'log/bench/live', seconds, 0.0, False, budget_s
            )
            held = sum(lookaheads(played.rate_hz, {'latency_budget_s': budget_s}).values())
            latency, _ = path_latency_ms(played, HUMAN, COMMAND, 0, flushed=held)
            p50.append(float(np.percentile(latency, 50)))
            p99.append(float(np.percentile(latency, 99)))
    return {'p50': round(float(np.median(p50)), 2), 'p99': round(float(np.median(p99)), 2)}


def bench_live(graph: bool = True) -> dict[str, object]:
    """The module's figures (``graph=False``: without the live graph's latency)."""
    from puppet_graph.latency_budget import PROFILES

    live = chain_at(PROFILES['live'])
    live_rms = rms([q - t.offline for q, t in zip(live, trials(), strict=True)])
    ruckig = rms([ruckig_track(t) - t.offline for t in trials()])
    results: dict[str, object] = {
        'fidelity_vs_budget': {
            str(ms): round(
                rms([q - t.offline for q, t in zip(chain_at(ms / 1000), trials(), strict=True)]),
                4,
            )
            for ms in BUDGETS_MS
        },
        'live_fidelity_rms_rad': round(live_rms, 4),
        'ruckig_fidelity_rms_rad': round(ruckig, 4),
        'live_vs_ruckig_rms_ratio': round(live_rms / ruckig, 3),
        'command_accel_ratio_max': round(accel_ratio_max(live), 3),
    }
    if graph:
        latency = live_latency_ms(PROFILES['live'])
        results['live_latency_ms_p50'] = latency['p50']
        results['live_latency_ms_p99'] = latency['p99']
    return results


def decompose(budget_s: float, stride: int = 10) -> None:
    """Print where the chain's distance from the offline chain comes from at ``budget_s``
    (split by the rule), and a bound no causal chain with that lookahead can beat.

    * each streaming stage alone, the others offline: the velocity limiter on the offline
      scaler's output; the scaler (then the offline velocity limiter) on the offline IK;
    * the velocity limiter alone without its safety rate limiter (steps beyond the speed
      limit: not a command, the cost of the rate limiter);
    * the bound: a chain that sees ``n`` frames ahead sees the same on a take and on the take
      cut ``n`` frames after frame ``t`` with the performer then standing still, so on one of
      the two it is off by at least half the difference of the offline chain's outputs at
      ``t`` (every ``stride``-th frame; the RMS over frames and joints).
    """
    from dataclasses import replace

    import limit_filters.streaming.velocity as streaming_velocity
    from limit_filters.joint_limit_scaling import scale_trajectory
    from limit_filters.limits import ScalerOptions
    from limit_filters.streaming import StreamingJointLimitScaler, StreamingVelocityLimiter
    from limit_filters.velocity_limiting import limit_trajectory_velocity
    from puppet_graph.latency_budget import split_budget

    def run(stage: Any, q: np.ndarray) -> np.ndarray:
        out = [f.q for i, row in enumerate(q) for f in stage.push(i, row)]
        return np.array(out + [f.q for f in stage.flush()])

    rows: dict[str, list[np.ndarray]] = {k: [] for k in ('vl', 'vl_free', 'scaler', 'bound')}
    rate_limit = streaming_velocity._rate_limit
    for t in trials():
        limits, velocity = chain_limits(tuple(t.retargeter.names), t.rate_hz)
        frames = split_budget(budget_s, t.rate_hz)
        n_vl, n_sc = frames['velocity_limiter'], frames['joint_limit_scaler']
        q_ik = t.retargeter.retarget(t.poses).q
        position, _ = scale_trajectory(q_ik, limits)
        vl_options = replace(velocity, lookahead_s=n_vl / t.rate_hz)
        rows['vl'].append(run(StreamingVelocityLimiter(limits, vl_options), position) - t.offline)
        try:  # the same limiter with its rate limiter's bounds made infinite
            streaming_velocity._rate_limit = lambda f, b, last, step, v, a, *rest: rate_limit(
                f, b, last, step, np.full_like(v, np.inf), np.full_like(a, np.inf), *rest
            )
            free = run(StreamingVelocityLimiter(limits, vl_options), position)
        finally:
            streaming_velocity._rate_limit = rate_limit
        rows['vl_free'].append(free - t.offline)
        scaler = StreamingJointLimitScaler(
            limits, ScalerOptions(lookahead_s=n_sc / t.rate_hz, rate_hz=t.rate_hz)
        )
        scaled, _ = limit_trajectory_velocity(run(scaler, q_ik), limits, velocity)
        rows['scaler'].append(scaled - t.offline)
        n = sum(frames.values())
        for k in range(0, len(q_ik) - n - 1, stride):
            cut = np.vstack([q_ik[: k + n + 1], np.repeat(q_ik[k + n : k + n + 1], 240, axis=0)])
            alt, _ = limit_trajectory_velocity(scale_trajectory(cut, limits)[0], limits, velocity)
            rows['bound'].append(0.5 * (alt[k] - t.offline[k]))
    print(f'budget {budget_s * 1e3:g} ms, split {split_budget(budget_s, 120.0)} at 120 Hz')
    chain = rms([q - t.offline for q, t in zip(chain_at(budget_s), trials(), strict=True)])
    print(f'  the chain:                                {chain:.4f} rad')
    print(f'  velocity limiter alone:                   {rms(rows["vl"]):.4f} rad')
    print(f'  ... without its safety rate limiter:      {rms(rows["vl_free"]):.4f} rad')
    print(f'  scaler alone (offline velocity limiter):  {rms(rows["scaler"]):.4f} rad')
    print(f'  bound for any causal chain:               {rms(rows["bound"]):.4f} rad')


def splits(budget_s: float) -> None:
    """Print the RMS of every split of ``budget_s`` (IK 0-4 frames, scaler in steps of 3)."""
    n = round(budget_s * 120)
    for ik in range(5):
        for scaler in range(0, n + 1 - ik, 3):
            f = {
                'ik_mapper': ik,
                'joint_limit_scaler': scaler,
                'velocity_limiter': n - ik - scaler,
            }
            r = rms([stream_chain(t, f) - t.offline for t in trials()])
            print(f'ik {ik:2d} scaler {scaler:2d} velocity {n - ik - scaler:2d}: {r:.4f} rad')


def main(argv: Sequence[str] | None = None) -> int:
    import logging

    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--splits', type=float, metavar='BUDGET_S', help='print the splits')
    parser.add_argument('--no-graph', action='store_true', help='without the live graph')
    parser.add_argument(
        '--decompose', type=float, metavar='BUDGET_S', help='where the distance comes from'
    )
    args = parser.parse_args(argv)
    logging.disable(logging.WARNING)  # the retargeter's per-glitch log lines
    if args.splits is not None:
        splits(args.splits)
        return 0
    if args.decompose is not None:
        decompose(args.decompose)
        return 0
    print(json.dumps(bench_live(graph=not args.no_graph), indent=2))
    return 0


if __name__ == '__main__':
    sys.exit(main())
