"""``inspect FILE [--asf SKELETON.asf] [--json]``: what a motion file or a bag holds.

For a motion file: frames, rate, duration, joints or markers, units and the marker gaps found.
Exit code 0 on success; on a malformed file, 2 with ``<file>:<line or frame>: <what was
expected>`` on stderr and no traceback.

For a bag (a rosbag2 folder, or its ``.mcap`` file): its files, topics with their types and
message counts (read, and what ``metadata.yaml`` says), the recorded time range and whether it
checks out, through the same checked reader as ``bag_replay`` and ``report``
(:func:`puppet_graph.bag.check_bag`). A bag that does not check out is still described, with
every finding; then exit code 2 and the findings as one line on stderr.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Sequence
from pathlib import Path

from puppet_graph.bag import CheckedBag, check_bag
from puppet_graph.errors import GraphError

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


def _bag_text(checked: CheckedBag) -> str:
    report = checked.as_dict()
    said = report['metadata_message_count']
    files = ', '.join(report['files']) or '(none readable)'
    lines = [
        f'{report["path"]}',
        f'  files     {files} ({"finished" if report["finished"] else "NOT finished"})',
        f'  messages  {report["message_count"]}'
        + (f' (metadata.yaml: {said})' if said is not None else ' (no metadata.yaml)'),
    ]
    if checked.start_ns is not None:
        lines.append(
            f'  duration  {report["duration_s"]:.3f} s  from '
            f'{checked.start_ns // 10**9}.{checked.start_ns % 10**9:09d} s (log time)'
        )
    topics = report['topics']
    lines.append(f'  topics    {len(topics)}')
    width = max((len(name) for name in topics), default=0)
    for name, entry in topics.items():
        count = f'{entry["message_count"]}'
        if entry['metadata_message_count'] not in (None, entry['message_count']):
            count += f' (metadata.yaml: {entry["metadata_message_count"]})'
        lines.append(f'    {name:<{width}}  {entry["type"]:<28}  {count}')
    if checked.ok:
        lines.append('  check     checks out')
    else:
        lines.append(f'  check     does NOT check out: {len(checked.findings)} findings')
        lines.extend(f'    - {finding}' for finding in checked.findings)
    return '\n'.join(lines)


def _inspect_bag(path: str, as_json: bool) -> int:
    try:
        checked = check_bag(path)
    except GraphError as exc:
        print(f'inspect: {exc}', file=sys.stderr)
        return 2
    print(json.dumps(checked.as_dict(), indent=2) if as_json else _bag_text(checked))
    if not checked.ok:
        print(f'inspect: {checked.error()}', file=sys.stderr)
        return 2
    return 0


def _is_bag(path: str) -> bool:
    target = Path(path)
    return target.suffix == '.mcap' or target.is_dir()


def _number(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'expected a number, got {text!r}') from None


def _length_unit(text: str) -> float:
    """``--length-unit``: metres per BVH file unit, finite and > 0 [m]."""
    value = _number(text)
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(
            f'expected metres per file unit, a finite number > 0 (0.01 for cm), got {text!r}'
        )
    return value


def _max_gap(text: str) -> float:
    """``--max-gap``: the longest C3D marker gap filled, >= 0 [s] (inf: every gap)."""
    value = _number(text)
    if not value >= 0:  # NaN fails
        raise argparse.ArgumentTypeError(
            f'expected a gap length >= 0 [s] (0: fill none, inf: fill all), got {text!r}'
        )
    return value


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog='inspect', description=__doc__.splitlines()[0])
    parser.add_argument(
        'file', help='a .bvh, .amc or .c3d motion file, or a bag folder (or its .mcap file)'
    )
    parser.add_argument('--asf', help="the AMC file's skeleton (default: found by file name)")
    parser.add_argument('--json', action='store_true', help='print JSON')
    parser.add_argument(
        '--length-unit',
        type=_length_unit,
        help='BVH: metres per file unit, > 0 (default: inferred)',
    )
    parser.add_argument(
        '--max-gap',
        type=_max_gap,
        default=0.1,
        help='C3D: longest gap filled [s], >= 0 (inf: all)',
    )
    args = parser.parse_args(argv)
    if _is_bag(args.file):
        return _inspect_bag(args.file, args.json)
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
