"""``retarget FILE [--asf A] [--map MAP.yaml] [--robot NAME | --robot-map R] [--robot-urdf U]
--out OUT.npz``
(also ``--threshold-deg`` and ``--track-window``).

Reads a motion file (BVH, ASF/AMC, C3D), maps it onto the robot's joints (joint limits not
applied) and writes an ``.npz`` with:

* ``names`` (J,) robot joint names; ``t`` (N,) frame times [s]; ``q`` (N, J) angles [rad];
* ``human_upperarm_dir``, ``human_forearm_dir`` (N, A, 3): the performer's unit bone
  directions in the robot root frame (relative to the pelvis, calibrated), ``arm_sides`` (A,);
* ``group_names`` (G,) and ``singular`` (N, G): frames inside each group's singular period;
* ``limited`` (N, G): frames where the step bound changed the group (``retarget_core.steps``);
* ``glitches`` (K, 3) int: the source glitches repaired, ``(group index, first frame, frame it
  returns on)`` (``retarget_core.glitch``);
* ``source``, ``format``, ``rate_hz``, ``skeleton_map``, ``robot``, ``singular_threshold``
  [rad], ``track_window`` [frames, −1: whole runs].

Without ``--map`` the skeleton map is chosen from the file's format and segment names; the
robot is ``--robot`` (``db``, ``g1``: the shipped ``config/robots/<name>.yaml``), or the map
``--robot-map`` names; ``--robot-urdf`` overrides the map's URDF. Exit 0 on success; 2 with
``<file>:<where>: <what>`` on stderr, no traceback, on bad input (unreadable motion file, maps
that do not fit, non-finite poses).
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from .config import choose_skeleton_map, load_skeleton_map, robot_map_path
from .errors import RetargetError, RetargetInputError
from .options import RetargetOptions
from .retarget import retarget_motion
from .robot import RobotKinematics
from .robot_map import load_robot_map


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog='retarget', description='Map a motion file onto the robot joints (no limits).'
    )
    p.add_argument('file', type=Path, help='motion file: .bvh, .amc or .c3d')
    p.add_argument('--asf', type=Path, help='ASF skeleton of an AMC file (default: by name)')
    p.add_argument('--map', type=Path, help='skeleton map YAML (default: chosen by format)')
    p.add_argument('--robot', default='db', help='robot by name (default %(default)s)')
    p.add_argument('--robot-map', type=Path, help='robot map YAML (default: the --robot one)')
    p.add_argument('--robot-urdf', type=Path, help="robot URDF (default: the robot map's)")
    p.add_argument(
        '--threshold-deg',
        type=float,
        default=math.degrees(RetargetOptions().singular_threshold),
        help='singular band half-width [deg] (default %(default)g)',
    )
    p.add_argument(
        '--track-window',
        type=int,
        default=None,
        help='judge each run on its first N frames [frames] (default: the whole run); the '
        'ik_mapper node judges on its lookahead, so N = lookahead + 1 reproduces it',
    )
    p.add_argument(
        '--out', type=Path, required=True, help="output file ('.npz' is added if missing)"
    )
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command; returns the exit code (0 ok, 2 bad input)."""
    args = _parser().parse_args(argv)
    from mocap_bridge.errors import MocapBridgeError
    from mocap_bridge.readers import read_motion

    # np.savez adds '.npz' to a name without it: the file written is the one reported
    out = args.out if args.out.suffix == '.npz' else args.out.with_name(args.out.name + '.npz')
    if args.out.is_dir() or out.is_dir():
        print(f'{args.out}: is a folder; expected an output file name (.npz)', file=sys.stderr)
        return 2
    if not 0.0 < args.threshold_deg < 45.0:  # NaN fails too
        print(
            f'retarget: --threshold-deg: expected an angle in (0, 45) [deg], '
            f'got {args.threshold_deg:g}',
            file=sys.stderr,
        )
        return 2
    if args.track_window is not None and args.track_window < 1:
        print(
            f'retarget: --track-window: expected an integer >= 1 [frames], '
            f'got {args.track_window}',
            file=sys.stderr,
        )
        return 2
    try:
        motion = read_motion(args.file, asf=args.asf)
        options = RetargetOptions(
            singular_threshold=math.radians(args.threshold_deg), track_window=args.track_window
        )
        smap = (
            load_skeleton_map(args.map)
            if args.map is not None
            else choose_skeleton_map(motion.format, motion.skeleton.names)
        )
        map_path = args.robot_map if args.robot_map is not None else robot_map_path(args.robot)
        robot = RobotKinematics(load_robot_map(map_path), args.robot_urdf)
        result = retarget_motion(motion, smap, robot, options)
    except MocapBridgeError as err:
        print(err, file=sys.stderr)
        return 2
    except RetargetInputError as err:
        print(f'{args.file}:{err}', file=sys.stderr)
        return 2
    except RetargetError as err:
        print(f'{args.file}: {err}', file=sys.stderr)
        return 2
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        np.savez(
            out,
            names=np.array(result.names),
            t=motion.times,
            q=result.q,
            human_upperarm_dir=result.human_upperarm_dir,
            human_forearm_dir=result.human_forearm_dir,
            arm_sides=np.array(result.arm_sides),
            group_names=np.array(result.group_names),
            singular=result.singular,
            limited=result.limited if result.limited is not None else result.singular & False,
            glitches=np.array(
                [[result.group_names.index(g.group), g.start, g.stop] for g in result.glitches],
                dtype=np.int64,
            ).reshape(-1, 3),
            source=np.array(str(args.file)),
            format=np.array(motion.format),
            rate_hz=np.array(motion.rate_hz),
            skeleton_map=np.array(smap.family),
            robot=np.array(robot.robot_map.name),
            singular_threshold=np.array(options.singular_threshold),
            track_window=np.array(-1 if options.track_window is None else options.track_window),
        )
    except OSError as err:
        print(f'{out}: cannot write: {err.strerror or err}', file=sys.stderr)
        return 2
    sing = ', '.join(
        f'{g} {100 * f:.0f}%'
        for g, f in zip(result.group_names, result.singular.mean(axis=0), strict=True)
        if f > 0
    )
    fixed = ', '.join(f'{g.group} {g.start}-{g.stop - 1}' for g in result.glitches)
    bounded = int(result.limited.any(axis=1).sum()) if result.limited is not None else 0
    print(
        f'{args.file}: {motion.frames} frames at {motion.rate_hz:g} Hz, map {smap.family}, '
        f'{len(result.names)} joints of {robot.robot_map.name} -> {out}'
        + (f' (singular periods: {sing})' if sing else '')
        + (f'; {len(result.glitches)} source glitch(es) repaired: {fixed}' if fixed else '')
        + (f'; step bound acted on {bounded} frames' if bounded else '')
    )
    return 0


if __name__ == '__main__':
    sys.exit(main())
