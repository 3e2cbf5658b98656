"""Benchmark of the retargeter on the HDM05 ASF/AMC trials the project carries.

:func:`bench_retarget` returns the two figures ``bench/run.py`` records:

* ``retarget_batch_fps``: frames per second of :meth:`Retargeter.retarget` (whole trials,
  the 20-DOF DB, one core), file reading and set-up excluded; median over repeats;
* ``retarget_stream_ms_p99``: the 99th percentile of one :meth:`StreamingRetargeter.push`
  (one frame in, with a 30-frame = 0.25 s lookahead at 120 Hz) [ms]; median over repeats.

:func:`bench_details` says where the time goes. ``python -m retarget_core.bench_retarget``
prints both.
"""

from __future__ import annotations

import os
import statistics
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from .config import DEFAULT_ROBOT
from .poses import SegmentPoses
from .retarget import Retargeter
from .streaming import StreamingRetargeter

#: 0.25 s at 120 Hz, the lookahead SPEC §6 states its streaming bar for.
LOOKAHEAD = 30


def _project_root() -> Path:
    env = os.environ.get('PUPPET_ROOT')
    return Path(env) if env else Path(__file__).resolve().parents[4]


def default_files() -> list[Path]:
    """The 40 HDM05 AMC trials under ``data/mocap/hdm05/amc``."""
    return sorted((_project_root() / 'data' / 'mocap' / 'hdm05' / 'amc').glob('*/*.amc'))


def _trials(files: Sequence[Path], robot_name: str) -> list[tuple[Retargeter, SegmentPoses]]:
    from mocap_bridge.readers import read_motion

    from .config import choose_skeleton_map, robot_map_path
    from .poses import human_body_from_skeleton, segment_poses_from_motion
    from .robot import RobotKinematics
    from .robot_map import load_robot_map

    robot = RobotKinematics(load_robot_map(robot_map_path(robot_name)))  # the map's URDF
    out = []
    for path in files:
        motion = read_motion(path)
        smap = choose_skeleton_map(motion.format, motion.skeleton.names)
        retargeter = Retargeter(robot, smap, human_body_from_skeleton(motion.skeleton))
        out.append((retargeter, segment_poses_from_motion(motion)))
    if not out:
        raise FileNotFoundError('bench_retarget: no trials to run on')
    return out


def _batch_fps(trials: list[tuple[Retargeter, SegmentPoses]]) -> float:
    frames = sum(p.frames for _, p in trials)
    start = time.perf_counter()
    for retargeter, poses in trials:
        retargeter.retarget(poses)
    return frames / (time.perf_counter() - start)


def _push_times(trials: list[tuple[Retargeter, SegmentPoses]], lookahead: int) -> np.ndarray:
    times = []
    for retargeter, poses in trials:
        frames = [poses.frames_slice(i, i + 1) for i in range(poses.frames)]
        stream = StreamingRetargeter(retargeter, lookahead)
        for frame in frames:
            start = time.perf_counter()
            stream.push(frame)
            times.append(time.perf_counter() - start)
        stream.flush()
    return np.array(times) * 1e3


def bench_retarget(
    files: Sequence[Path] | None = None,
    repeats: int = 5,
    lookahead: int = LOOKAHEAD,
    robot_name: str = DEFAULT_ROBOT,
) -> dict[str, float]:
    """Batch frames/s and the streaming per-frame cost p99.

    Args:
        files: Motion files (default :func:`default_files`).
        repeats: Repeats; the figures are medians over them.
        lookahead: The streaming lookahead [frames].
        robot_name: The robot retargeted to.

    Returns:
        ``{'retarget_batch_fps': …, 'retarget_stream_ms_p99': …}``.
    """
    trials = _trials(files if files is not None else default_files(), robot_name)
    _batch_fps(trials)  # warm-up
    fps = statistics.median(_batch_fps(trials) for _ in range(repeats))
    p99 = statistics.median(
        float(np.percentile(_push_times(trials, lookahead), 99)) for _ in range(repeats)
    )
    return {'retarget_batch_fps': fps, 'retarget_stream_ms_p99': p99}


def bench_details(
    files: Sequence[Path] | None = None, repeats: int = 3, lookahead: int = LOOKAHEAD
) -> dict[str, float]:
    """Where the time goes [µs per frame; streaming percentiles in ms].

    Returns:
        Batch: ``batch_raw_us`` (targets, Euler splits, marks: vectorised) and
        ``batch_solve_us`` (tracks and singular periods, a Python loop over runs and periods);
        streaming: ``stream_push_ms_p50``/``p99``, ``stream_raw_ms_p50`` (the per-frame
        quantities of one frame: some 60 small numpy calls and three scipy calls) and the rest
        is the tracks' bookkeeping; ``human_fk_ms_p50`` (the node's Pinocchio forward kinematics
        of the performer URDF for the segments the map needs).
    """
    trials = _trials(files if files is not None else default_files(), DEFAULT_ROBOT)
    frames = sum(p.frames for _, p in trials)
    raw_t, solve_t = [], []
    for _ in range(repeats):
        t_raw = t_solve = 0.0
        for retargeter, poses in trials:
            start = time.perf_counter()
            raw = retargeter.raw(poses)
            t_raw += time.perf_counter() - start
            start = time.perf_counter()
            retargeter.solve(raw)
            t_solve += time.perf_counter() - start
        raw_t.append(t_raw)
        solve_t.append(t_solve)
    pushes = np.concatenate([_push_times(trials, lookahead) for _ in range(repeats)])
    raws = []
    for retargeter, poses in trials:
        for i in range(poses.frames):
            frame = poses.frames_slice(i, i + 1)
            start = time.perf_counter()
            retargeter.raw(frame)
            raws.append(time.perf_counter() - start)
    out = {
        'batch_raw_us': statistics.median(raw_t) / frames * 1e6,
        'batch_solve_us': statistics.median(solve_t) / frames * 1e6,
        'stream_push_ms_p50': float(np.median(pushes)),
        'stream_push_ms_p99': float(np.percentile(pushes, 99)),
        'stream_raw_ms_p50': float(np.median(raws)) * 1e3,
    }
    try:
        out['human_fk_ms_p50'] = _human_fk_ms(files if files is not None else default_files())
    except ImportError:  # pragma: no cover - mocap_bridge is a dependency
        pass
    return out


def _human_fk_ms(files: Sequence[Path]) -> float:
    from mocap_bridge.readers import read_motion
    from mocap_bridge.urdf import skeleton_to_urdf

    from .config import choose_skeleton_map
    from .poses import HumanUrdfKinematics

    motion = read_motion(files[0])
    smap = choose_skeleton_map(motion.format, motion.skeleton.names)
    kin = HumanUrdfKinematics(skeleton_to_urdf(motion.skeleton), segments=smap.segments)
    names = motion.skeleton.channel_names
    times = []
    for values in motion.values:
        start = time.perf_counter()
        kin.poses(kin.q_from_joint_states(names, values))
        times.append(time.perf_counter() - start)
    return float(np.median(times)) * 1e3


if __name__ == '__main__':
    for key, value in {**bench_retarget(), **bench_details()}.items():
        print(f'{key}: {value:.4g}')
