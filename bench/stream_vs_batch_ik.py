"""How far the streaming retargeter is from the batch one, against its lookahead.

For each lookahead (frames: :data:`LOOKAHEADS`) every trial of a set is pushed frame by frame
through ``retarget_core.streaming.StreamingRetargeter`` (what the ``ik_mapper`` node runs) and
compared with ``Retargeter.retarget`` of the same trial (the offline chain), over all
joint-frames of the set:

* ``rms``, ``max`` — of ``|stream − batch|`` [rad];
* ``far`` — the share of frames on which some joint is more than π/2 from the batch (another
  Euler branch, or a 2π winding) [%].

Sets: the real files the project carries — the HDM05 ASF/AMC trials (``data/mocap/hdm05/amc``,
one set per motion) and the C3D files the real-data tests read (``c3d``). Limits not applied.

Rows ``old`` are the retargeter's modules as committed at :data:`OLD_REV` (``git show``: the
modules this change edits, over a copy of the package, run in a subprocess); ``new`` is the
working tree.

Run: ``python bench/stream_vs_batch_ik.py [--old REV]`` (a few minutes on one core).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / 'ros_ws' / 'src'
PACKAGE = SRC / 'retarget_core' / 'retarget_core'
DATA = ROOT / 'data' / 'mocap'
LOOKAHEADS = (0, 3, 15, 30, 90)
OLD_REV = 'HEAD'
#: The modules whose committed version the ``old`` rows run.
CHANGED = ('streaming.py', 'glitch.py', 'steps.py', 'singular.py', 'euler.py', 'retarget.py')
C3D = (
    DATA / 'cmu_c3d' / '85_02.c3d',
    DATA / 'hdm05' / 'c3d' / 'HDM_bd_rotateArmsBothBackward1Reps_001_120.C3D',
    DATA / 'hdm05' / 'parser_sample' / 'HDM_dg_06-03_03_120.c3d',
)


def sets() -> dict[str, list[Path]]:
    out: dict[str, list[Path]] = {}
    for path in sorted((DATA / 'hdm05' / 'amc').glob('*/*.amc')):
        out.setdefault(path.parent.name, []).append(path)
    out['c3d'] = list(C3D)
    return out


def measure() -> list[dict[str, object]]:
    """Rows ``{set, lookahead, rms, max, far}`` of the retarget_core importable now."""
    import logging

    from mocap_bridge.readers import read_motion
    from retarget_core.config import choose_skeleton_map
    from retarget_core.poses import human_body_from_skeleton, segment_poses_from_motion
    from retarget_core.retarget import Retargeter, RobotKinematics
    from retarget_core.robot_map import load_robot_map
    from retarget_core.streaming import StreamingRetargeter

    logging.disable(logging.WARNING)
    robot = RobotKinematics(load_robot_map())
    rows = []
    for name, paths in sets().items():
        sq = {la: 0.0 for la in LOOKAHEADS}
        big = {la: 0.0 for la in LOOKAHEADS}
        far = {la: 0 for la in LOOKAHEADS}
        count = frames = 0
        for path in paths:
            motion = read_motion(path)
            smap = choose_skeleton_map(motion.format, motion.skeleton.names)
            rt = Retargeter(robot, smap, human_body_from_skeleton(motion.skeleton))
            poses = segment_poses_from_motion(motion)
            batch = rt.retarget(poses).q
            count += batch.size
            frames += batch.shape[0]
            for la in LOOKAHEADS:
                stream = StreamingRetargeter(rt, la)
                out = []
                for i in range(poses.frames):
                    out += stream.push(poses.frames_slice(i, i + 1))
                out += stream.flush()
                diff = np.abs(np.array([f.q for f in out]) - batch)
                sq[la] += float(np.sum(diff * diff))
                big[la] = max(big[la], float(diff.max()))
                far[la] += int((diff > math.pi / 2).any(axis=1).sum())
        for la in LOOKAHEADS:
            rows.append(
                {
                    'set': name,
                    'lookahead': la,
                    'rms': math.sqrt(sq[la] / count),
                    'max': big[la],
                    'far': 100.0 * far[la] / frames,
                }
            )
    return rows


def measure_old(rev: str) -> list[dict[str, object]]:
    """:func:`measure` in a subprocess on a copy of the package with the committed
    :data:`CHANGED` modules of ``rev``."""
    with tempfile.TemporaryDirectory() as tmp:
        copy = Path(tmp) / 'retarget_core'
        shutil.copytree(PACKAGE, copy, ignore=shutil.ignore_patterns('__pycache__'))
        for name in CHANGED:
            rel = (PACKAGE / name).relative_to(ROOT).as_posix()
            text = subprocess.run(
                ['git', '-C', str(ROOT), 'show', f'{rev}:{rel}'],
                check=True,
                capture_output=True,
                text=True,
            ).stdout
            (copy / name).write_text(text)
        env = dict(os.environ)
        env['PYTHONPATH'] = os.pathsep.join(
            [tmp, str(SRC / 'mocap_bridge'), env.get('PYTHONPATH', '')]
        )
        done = subprocess.run(
            [sys.executable, __file__, '--worker'],
            check=True,
            capture_output=True,
            text=True,
            env=env,
        )
        rows: list[dict[str, object]] = json.loads(done.stdout.strip().splitlines()[-1])
        return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--old', default=OLD_REV, help='git revision of the old rows')
    parser.add_argument('--no-old', action='store_true', help='only the working tree')
    parser.add_argument('--worker', action='store_true', help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        print(json.dumps(measure()))
        return
    sys.path[:0] = [
        str(SRC / 'retarget_core'),
        str(SRC / 'mocap_bridge'),
        str(SRC / 'puppet_graph'),
    ]
    versions = {'new': measure()}
    if not args.no_old:
        versions = {'old': measure_old(args.old), **versions}
    heads = ' | '.join(f'{v} rms / max [rad], far [%]' for v in versions)
    print(f'| set | lookahead [frames] | {heads} |')
    print('|---|---|' + '---|' * len(versions))
    keys = [(r['set'], r['lookahead']) for r in versions['new']]
    for key in keys:
        cells = []
        for rows in versions.values():
            row = next(r for r in rows if (r['set'], r['lookahead']) == key)
            cells.append(f'{row["rms"]:.3f} / {row["max"]:.2f}, {row["far"]:.1f}')
        print(f'| {key[0]} | {key[1]} | {" | ".join(cells)} |')


if __name__ == '__main__':
    main()
