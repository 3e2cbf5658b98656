"""``report DIR [--align common|dtw] [--performer-regex R] [--filmstrip-all]``: a run's report.

Reads the bags of a run (``DIR/bags/<trial>_iter<k>/``, or ``DIR/<trial>_iter<k>/``) and
writes ``DIR/report/``: ``index.html`` (the error matrix, its row counts, RMS per iteration
and every figure), ``summary.json`` (the numbers) and the PNG figures (see
:mod:`tracking_learner.report`). Prints where the report is.

Errors — no bags, a bag without a needed topic (named with the bag), a bad option — are one
line on stderr and exit status 2.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from .report import ALIGNS, DEFAULT_PERFORMER_REGEX, ReportError, counts_sentence, make_report


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog='report', description="A recorded run's assessment (SPEC §2.5) and figures."
    )
    parser.add_argument('dir', type=Path, help='run directory (DIR/bags/*) or a folder of bags')
    parser.add_argument(
        '--align',
        choices=ALIGNS,
        default='common',
        help='trials of different length: common frames (default) or dynamic time warping',
    )
    parser.add_argument(
        '--performer-regex',
        default=DEFAULT_PERFORMER_REGEX,
        help=f'performer = group 1 of this regex on the trial label ({DEFAULT_PERFORMER_REGEX})',
    )
    parser.add_argument(
        '--filmstrip-all',
        action='store_true',
        help='a filmstrip for every trial (not only the first)',
    )
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    from mocap_bridge.errors import MocapBridgeError

    args = _parser().parse_args(argv)
    try:
        report = make_report(args.dir, args.align, args.performer_regex, args.filmstrip_all)
    except (ReportError, MocapBridgeError) as err:
        print(f'report: {err}', file=sys.stderr)
        return 2
    summary = report.summary
    print(
        f'{len(summary["labels"])} trials, align {summary["align"]}: '
        f'{counts_sentence(summary)} ({report.wall_s:.1f} s)'
    )
    print(f'report: {report.index}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
