"""The main job on the data the project carries: trials through the ROS graph, learning, report.

Runs ``run_trials`` (every node its own process, on a private DDS domain, lockstep mode) on
four HDM05 sets, 5 performers × 2 takes each — ``rotateArmsBothBackward1Reps``,
``elbowToKnee1RepsLelbowStart``, ``grabHighR`` and ``throwBasketball`` (``--sets``) — with two
learning iterations (each trial played three times), once per latency-budget profile
(``--profiles``: ``live`` 0.15 s and ``fidelity`` 0.75 s, each into ``OUT/<profile>/``), then
``report`` on each profile's bags, and a comparison page ``OUT/compare/index.html``: per set
the profiles' style error matrices side by side with the feasible bound's
(``scripts/feasible_bound.py``: the best the DB's limits allow; ``OUT/feasible_bound.json``),
and ``bench/results.json``'s fidelity-vs-budget curve when it has one. Trials replay as fast
as the graph goes (``--rate-scale inf``; lockstep gives bitwise the same robot motion at any
replay speed, docs/failure_behaviour.md).

Prints, per profile and set, in how many rows of the error matrix the diagonal is smallest
(the paper: all) and the same performer's other take nearest, beside the bound's counts, and
the RMS tracking error after two iterations against the first trial's.

Bars (exit code 1 if one fails, or if a run or a report fails):

- learning: RMS after the iterations ≤ ⅓ of the first trial's, every trial, every profile;
- style: the diagonal smallest in every row, on every profile, for each set whose feasible
  bound has it (``rotateArmsBothBackward1Reps``'s does not: it is shown against its bound).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import sys
import time
from pathlib import Path
from typing import Any

from domain_coordinator import domain_id
from feasible_bound import feasible_bound

ROOT = Path(__file__).resolve().parents[1]
SETS = (
    'rotateArmsBothBackward1Reps',
    'elbowToKnee1RepsLelbowStart',
    'grabHighR',
    'throwBasketball',
)
PROFILES = ('live', 'fidelity')
#: The sets issue 14 names for the style bar (the bar itself follows the bound, as computed).
ISSUE_STYLE_SETS = ('elbowToKnee1RepsLelbowStart', 'grabHighR', 'throwBasketball')


def _trials(name: str) -> str:
    return str(ROOT / 'data/mocap/hdm05/amc' / name / '*.amc')


def _bounds(sets: list[str], out: Path) -> dict[str, dict[str, Any]]:
    """The feasible bound of each set (best feasible robots at the DB's limits)."""
    bounds = {}
    for name in sets:
        bound = feasible_bound([_trials(name)])
        bounds[name] = {'labels': bound['labels'], **bound['best'], 'commands': bound['commands']}
    (out / 'feasible_bound.json').write_text(json.dumps(bounds, indent=1) + '\n')
    return bounds


def _run_profile(profile: str, out: Path, sets: list[str], args: argparse.Namespace) -> int:
    from puppet_bringup import report_cli, ros_orchestrator

    for old in ('bags', 'feedforward', 'report'):  # this run's results only
        shutil.rmtree(out / old, ignore_errors=True)
    code = ros_orchestrator.main(
        [
            '--trials',
            *(_trials(name) for name in sets),
            '--iterations',
            str(args.iterations),
            '--out',
            str(out),
            '--profile',
            profile,
            '--rate-scale',
            str(args.rate_scale),
        ]
    )
    if code != 0:
        return code
    return report_cli.main([str(out)])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--out', type=Path, default=ROOT / 'out' / 'demo')
    parser.add_argument('--iterations', type=int, default=2)
    parser.add_argument('--sets', nargs='+', default=list(SETS), help='HDM05 motion sets')
    parser.add_argument(
        '--profiles', nargs='+', choices=PROFILES, default=list(PROFILES), help='latency budgets'
    )
    parser.add_argument(
        '--rate-scale',
        type=float,
        default=math.inf,
        help='replay speed (inf: as fast as the graph goes; lockstep gives the same robot '
        'motion at any speed)',
    )
    parser.add_argument('--bench', type=Path, default=ROOT / 'bench' / 'results.json')
    args = parser.parse_args()
    from puppet_bringup.report import compare_runs, comparison_table, write_comparison

    start = time.monotonic()
    out = args.out.resolve()
    out.mkdir(parents=True, exist_ok=True)
    for old in ('bags', 'feedforward', 'report', 'logs', 'run.json'):  # the one-profile layout
        path = out / old
        if path.is_dir():
            shutil.rmtree(path, ignore_errors=True)
        else:
            path.unlink(missing_ok=True)
    bounds = _bounds(args.sets, out)
    summaries: dict[str, dict[str, Any]] = {}
    with domain_id() as domain:
        os.environ['ROS_DOMAIN_ID'] = str(domain)
        for profile in args.profiles:
            print(f'--- profile {profile}: run_trials, then report ({out / profile})', flush=True)
            code = _run_profile(profile, out / profile, args.sets, args)
            if code != 0:
                print(f'profile {profile}: run or report failed (exit {code})', file=sys.stderr)
                return code
            summaries[profile] = json.loads((out / profile / 'report/summary.json').read_text())
    bench = json.loads(args.bench.read_text()) if args.bench.is_file() else {}
    page = write_comparison(
        summaries,
        out / 'compare',
        bounds,
        bench,
        {p: f'../{p}/report/index.html' for p in summaries},
    )

    print()
    failures: list[str] = []
    for profile, summary in summaries.items():
        for motion, counts in summary['by_motion'].items():
            bound = bounds.get(motion)
            beside = (
                ''
                if bound is None
                else f' | feasible bound: diagonal {bound["diagonal_smallest_rows"]} of '
                f'{bound["rows"]}, same performer {bound["same_performer_nearest_rows"]} of '
                f'{bound["rows_with_other_take"]}'
            )
            print(
                f'{profile:8s} {motion}: diagonal smallest in {counts["diagonal_smallest_rows"]} '
                f"of {counts['rows']} rows, same performer's other take nearest in "
                f'{counts["same_performer_nearest_rows"]} of {counts["rows_with_other_take"]}'
                + beside
            )
    for profile, summary in summaries.items():
        learned = {
            label: rms[min(args.iterations, len(rms) - 1)] / rms[0]
            for label, rms in summary['rms_rad'].items()
        }
        worst = max(learned, key=learned.__getitem__)
        print(
            f'{profile:8s} RMS after {args.iterations} iterations / first trial: worst '
            f'{learned[worst]:.3f} ({worst}) (bar: <= 0.333)'
        )
        if learned[worst] > 1 / 3:
            failures.append(f'learning bar, profile {profile}: {learned[worst]:.3f} ({worst})')

    print()
    table = comparison_table(compare_runs(summaries, bounds))
    widths = [max(len(row[i]) for row in table) for i in range(len(table[0]))]
    for row in table:
        print('  '.join(cell.ljust(w) for cell, w in zip(row, widths, strict=True)).rstrip())
    required = [m for m in args.sets if _bound_has_it(bounds[m])]
    not_required = [m for m in args.sets if m not in required]
    print(
        f'style bar (diagonal smallest in every row, on {", ".join(summaries)}) for the sets '
        f'whose feasible bound has it: {", ".join(required) or "none"}'
        + (f'; shown against the bound: {", ".join(not_required)}' if not_required else '')
    )
    for name in ISSUE_STYLE_SETS:
        if name in args.sets and name not in required:
            bound = bounds[name]
            print(
                f'!!! FINDING: issue 14 names {name} for the style bar, but its feasible bound '
                f'has the diagonal smallest in only {bound["diagonal_smallest_rows"]} of '
                f'{bound["rows"]} rows ({_missed_rows(bound)}): even the best trajectories '
                "the DB's limits allow miss it, so the set is shown against its bound instead",
                file=sys.stderr,
            )
    for motion in required:
        for profile, summary in summaries.items():
            counts = summary['by_motion'].get(motion)
            if counts is not None and counts['diagonal_smallest_rows'] < counts['rows']:
                failures.append(
                    f'style bar, profile {profile}, {motion}: diagonal smallest in '
                    f'{counts["diagonal_smallest_rows"]} of {counts["rows"]} rows (bound: all)'
                )
    print(f'style bar: {"holds" if not any(f.startswith("style") for f in failures) else "FAILS"}')
    for profile in summaries:
        print(f'report ({profile}): {out / profile / "report" / "index.html"}')
    print(f'comparison: {page}')
    print(f'demo wall time: {time.monotonic() - start:.0f} s')
    for failure in failures:
        print(f'!!! BAR FAILS: {failure}', file=sys.stderr)
    return 1 if failures else 0


def _missed_rows(bound: dict[str, Any]) -> str:
    """E.g. 'row mm/018 nearest mm/017': the rows whose diagonal is not the smallest."""
    from puppet_bringup.report import short_label

    shorts = [short_label(a) for a in bound['labels']]
    missed = []
    for a, row in enumerate(bound['matrix']):
        nearest = min((b for b in range(len(row)) if b != a), key=row.__getitem__, default=a)
        if nearest != a and row[nearest] <= row[a]:
            missed.append(f'row {shorts[a]} nearest {shorts[nearest]}')
    return ', '.join(missed)


def _bound_has_it(bound: dict[str, Any]) -> bool:
    return bool(bound['diagonal_smallest_rows'] == bound['rows'])


if __name__ == '__main__':
    sys.exit(main())
