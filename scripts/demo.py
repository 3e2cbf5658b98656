"""The main job on the data the project carries: trials through the ROS graph, learning, report.

Runs ``run_trials`` (every node its own process, on a private DDS domain, lockstep mode) on
two HDM05 sets of the same content, 5 performers × 2 takes each —
``rotateArmsBothBackward1Reps`` and ``elbowToKnee1RepsLelbowStart`` — with two learning
iterations (each trial played three times), then ``report`` on the recorded bags, and prints
where the report is and what it found: per motion, in how many rows of the error matrix the
diagonal is smallest (the paper: all) and the same performer's other take nearest, and the
RMS tracking error after two iterations against the first trial's (the bar: at most ⅓ for
every trial). Exit code 1 if the run or the report fails, or the learning bar does not hold;
the matrix counts are findings (README: the DB cannot make the arm circles of
rotateArmsBothBackward1Reps).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
from pathlib import Path

from domain_coordinator import domain_id

ROOT = Path(__file__).resolve().parents[1]
SETS = ('rotateArmsBothBackward1Reps', 'elbowToKnee1RepsLelbowStart')


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--out', type=Path, default=ROOT / 'out' / 'demo')
    parser.add_argument('--iterations', type=int, default=2)
    parser.add_argument('--sets', nargs='+', default=list(SETS), help='HDM05 motion sets')
    args = parser.parse_args()
    from tracking_learner import report_cli, ros_orchestrator

    out = args.out.resolve()
    for old in ('bags', 'feedforward', 'report'):  # this run's results only
        shutil.rmtree(out / old, ignore_errors=True)
    trials = [str(ROOT / 'data/mocap/hdm05/amc' / name / '*.amc') for name in args.sets]
    with domain_id() as domain:
        os.environ['ROS_DOMAIN_ID'] = str(domain)
        code = ros_orchestrator.main(
            ['--trials', *trials, '--iterations', str(args.iterations), '--out', str(out)]
        )
    if code != 0:
        return code
    code = report_cli.main([str(out)])
    if code != 0:
        return code
    summary = json.loads((out / 'report' / 'summary.json').read_text())
    learned = {
        label: rms[min(2, len(rms) - 1)] / rms[0] for label, rms in summary['rms_rad'].items()
    }
    worst = max(learned, key=learned.__getitem__)
    for motion, counts in summary['by_motion'].items():
        print(
            f'{motion}: diagonal smallest in {counts["diagonal_smallest_rows"]} of '
            f"{counts['rows']} rows, same performer's other take nearest in "
            f'{counts["same_performer_nearest_rows"]} of {counts["rows_with_other_take"]}'
        )
    print(
        f'RMS after {args.iterations} iterations / first trial: worst {learned[worst]:.3f} '
        f'({worst}) (bar: <= 0.333)'
    )
    print(f'report: {out / "report" / "index.html"}')
    if learned[worst] > 1 / 3:
        print('the learning bar does not hold', file=sys.stderr)
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
