"""``report DIR [--align common|dtw] [--performer-regex R] [--filmstrip-all] [--salvage]``.

Reads the bags of a run (``DIR/bags/<trial>_iter<k>/``, or ``DIR/<trial>_iter<k>/``) and
writes ``DIR/report/``: ``index.html`` (the error matrix, its row counts, RMS per iteration
and every figure), ``summary.json`` (the numbers) and the PNG figures (see
:mod:`puppet_bringup.report`). Prints where the report is.

Every bag goes through the checked reader (:func:`puppet_graph.bag.open_bag`): a bag that
does not check out (cut, unfinished, a file list that repeats or lacks a file, counts, times
or types that disagree with its ``metadata.yaml``, a message that does not deserialize) is an
error; ``--salvage`` reports it from its usable messages instead, with one warning line per
such bag on stderr (and on the page).

Errors — no bags, a bag without a needed topic or that does not check out (named with the
bag, file and topic), a NaN in a scored stage (bag, topic, frame, joint), a bad option — are
one line on stderr and exit status 2.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from .report import (
    ALIGNS,
    DEFAULT_PERFORMER_REGEX,
    ReportError,
    check_performer_regex,
    counts_sentence,
    make_report,
)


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
    parser.add_argument(
        '--salvage',
        action='store_true',
        help='report bags that do not check out from their usable messages (with a warning)',
    )
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    from mocap_bridge.errors import MocapBridgeError
    from puppet_graph.errors import GraphError

    args = _parser().parse_args(argv)
    try:
        check_performer_regex(args.performer_regex, '--performer-regex')
    except ReportError as err:
        print(f'report: {err}', file=sys.stderr)
        return 2
    try:
        report = make_report(
            args.dir, args.align, args.performer_regex, args.filmstrip_all, args.salvage
        )
    except (ReportError, GraphError, MocapBridgeError) as err:
        print(f'report: {" ".join(str(err).split())}', file=sys.stderr)
        return 2
    except OSError as err:  # the report folder cannot be written
        print(f'report: {err.filename or args.dir}: {err.strerror or err}', file=sys.stderr)
        return 2
    summary = report.summary
    for text in summary.get('salvaged', []):
        print(f'report: warning: {text}', file=sys.stderr)
    print(
        f'{len(summary["labels"])} trials, align {summary["align"]}: '
        f'{counts_sentence(summary)} ({report.wall_s:.1f} s)'
    )
    print(f'report: {report.index}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
