"""``inspect FILE [--asf SKELETON.asf] [--json]``: what a motion file holds.

Prints frames, rate, duration, joints or markers, units and the marker gaps found. Exit code 0
on success; on a malformed file, 2 with ``<file>:<line or frame>: <what was expected>`` on
stderr and no traceback.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence

from .errors import MocapBridgeError
from .motion import Motion
from .readers import read_motion


def summary(motion: Motion) -> dict[str, object]:
    """The facts ``inspect`` reports, as a JSON-ready dict."""
    skeleton = motion.skeleton
    out: dict[str, object] = {
        'file': motion.source,
        'format': motion.format,
        'frames': motion.frames,
        'rate_hz': motion.rate_hz,
        'duration_s': motion.duration_s,
        'joints': {
            name: list(chans)
            for name, chans in zip(skeleton.names, skeleton.channels, strict=True)
        },
        'joint_state_names': skeleton.channel_names,
        'gaps': [
            {
                'marker': g.marker,
                'first': g.first,
                'last': g.last,
                'frames': g.length,
                'filled': g.filled,
            }
            for g in motion.gaps
        ],
        'info': motion.info,
    }
    if motion.markers:
        out['markers'] = sorted(motion.markers)
    return out


def _text(report: dict[str, object]) -> str:
    lines = [
        f'{report["file"]}',
        f'  format    {report["format"]}',
        f'  frames    {report["frames"]}  at {report["rate_hz"]:g} Hz'
        f'  ({report["duration_s"]:.3f} s)',
    ]
    joints = report['joints']
    assert isinstance(joints, dict)
    lines.append(f'  segments  {len(joints)}: ' + ', '.join(joints))
    markers = report.get('markers')
    if isinstance(markers, list):
        lines.append(f'  markers   {len(markers)}: ' + ', '.join(markers))
    gaps = report['gaps']
    assert isinstance(gaps, list)
    filled = sum(1 for g in gaps if g['filled'])
    lines.append(f'  gaps      {len(gaps)} ({filled} filled, {len(gaps) - filled} left)')
    for gap in gaps:
        if not gap['filled']:
            lines.append(f'    {gap["marker"]}: frames {gap["first"]}-{gap["last"]} not filled')
    info = report['info']
    assert isinstance(info, dict)
    for key, value in info.items():
        lines.append(f'  {key:<9} {value}')
    return '\n'.join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog='inspect', description=__doc__.splitlines()[0])
    parser.add_argument('file', help='a .bvh, .amc or .c3d motion file')
    parser.add_argument('--asf', help="the AMC file's skeleton (default: found by file name)")
    parser.add_argument('--json', action='store_true', help='print JSON')
    parser.add_argument('--length-unit', type=float, help='BVH: metres per file unit')
    parser.add_argument('--max-gap', type=float, default=0.1, help='C3D: longest gap filled [s]')
    args = parser.parse_args(argv)
    try:
        motion = read_motion(
            args.file, asf=args.asf, length_unit=args.length_unit, max_gap_s=args.max_gap
        )
    except MocapBridgeError as exc:
        print(exc, file=sys.stderr)
        return 2
    except OSError as exc:
        print(f'{args.file}:file: cannot read ({exc.strerror or exc})', file=sys.stderr)
        return 2
    report = summary(motion)
    print(json.dumps(report, indent=2, default=str) if args.json else _text(report))
    return 0


if __name__ == '__main__':
    sys.exit(main())
