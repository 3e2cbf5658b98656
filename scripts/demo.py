"""The main job on the data the project carries: trials through the ROS graph, learning, report.

Runs ``run_trials`` (every node its own process, on a private DDS domain, lockstep mode) on
four HDM05 sets, 5 performers × 2 takes each — ``rotateArmsBothBackward1Reps``,
``elbowToKnee1RepsLelbowStart``, ``grabHighR`` and ``throwBasketball`` (``--sets``) — with two
learning iterations (each trial played three times), once per robot (``--robots``: the DB
by default; ``make demo ROBOT=g1`` adds the G1) and latency-budget profile (``--profiles``:
``live`` 0.15 s and ``fidelity`` 0.75 s), each into ``OUT/<robot>/<profile>/``, then
``report`` on each run's bags, and a comparison page ``OUT/compare/index.html``: per set and
robot the profiles' style error matrices side by side with the robot's feasible bound
(``scripts/feasible_bound.py``: the best its limits allow; ``OUT/<robot>/feasible_bound.json``),
and ``bench/results.json``'s fidelity-vs-budget curve when it has one. Trials replay as fast
as the graph goes (``--rate-scale inf``; lockstep gives bitwise the same robot motion at any
replay speed, docs/failure_behaviour.md).

Prints, per robot, profile and set, in how many rows of the error matrix the diagonal is smallest
(the paper: all) and the same performer's other take nearest, beside the bound's counts, and
the RMS tracking error after two iterations against the first trial's.

Bars (exit code 1 if one fails, or if a run or a report fails):

- learning: RMS after the iterations ≤ ⅓ of the first trial's, every trial, robot, profile;
- style: the diagonal smallest in every row, on every profile, for each robot and set whose
  feasible bound has it (the DB's ``rotateArmsBothBackward1Reps`` does not: it is shown
  against its bound).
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

from humanoid_description.files import DEFAULT_ROBOT, robot_names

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


def _bounds(sets: list[str], out: Path, robot: str) -> dict[str, dict[str, Any]]:
    """The feasible bound of each set (best feasible robots at ``robot``'s limits)."""
    bounds = {}
    for name in sets:
        bound = feasible_bound([_trials(name)], robot_name=robot)
        bounds[name] = {'labels': bound['labels'], **bound['best'], 'commands': bound['commands']}
    (out / 'feasible_bound.json').write_text(json.dumps(bounds, indent=1) + '\n')
    return bounds


def _run_profile(
    robot: str, profile: str, out: Path, sets: list[str], args: argparse.Namespace
) -> int:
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
            '--robot',
            robot,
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
        '--robots', nargs='+', choices=robot_names(), default=[DEFAULT_ROBOT], help='robots'
    )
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
    from puppet_bringup.report import compare_robots, robots_table, write_comparison

    start = time.monotonic()
    robots = list(dict.fromkeys(args.robots))  # each once, in order
    out = args.out.resolve()
    out.mkdir(parents=True, exist_ok=True)
    # earlier layouts: one profile (bags/, report/, ...), then one robot (live/, fidelity/)
    for old in (
        'bags',
        'feedforward',
        'report',
        'logs',
        'run.json',
        'feasible_bound.json',
        *PROFILES,
    ):
        path = out / old
        if path.is_dir():
            shutil.rmtree(path, ignore_errors=True)
        else:
            path.unlink(missing_ok=True)
    bounds = {}
    for robot in robots:
        (out / robot).mkdir(exist_ok=True)
        bounds[robot] = _bounds(args.sets, out / robot, robot)
    summaries: dict[str, dict[str, dict[str, Any]]] = {robot: {} for robot in robots}
    with domain_id() as domain:
        os.environ['ROS_DOMAIN_ID'] = str(domain)
        for robot in robots:
            for profile in args.profiles:
                run = out / robot / profile
                print(
                    f'--- {robot}, profile {profile}: run_trials, then report ({run})', flush=True
                )
                code = _run_profile(robot, profile, run, args.sets, args)
                if code != 0:
                    print(
                        f'{robot} {profile}: run or report failed (exit {code})', file=sys.stderr
                    )
                    return code
                summaries[robot][profile] = json.loads((run / 'report/summary.json').read_text())
    bench = json.loads(args.bench.read_text()) if args.bench.is_file() else {}
    links = {r: {p: f'../{r}/{p}/report/index.html' for p in summaries[r]} for r in robots}
    page = write_comparison(summaries, out / 'compare', bounds, bench, links)

    print()
    failures: list[str] = []
    for robot in robots:
        for profile, summary in summaries[robot].items():
            for motion, counts in summary['by_motion'].items():
                bound = bounds[robot].get(motion)
                beside = (
                    ''
                    if bound is None
                    else f' | feasible bound: diagonal {bound["diagonal_smallest_rows"]} of '
                    f'{bound["rows"]}, same performer {bound["same_performer_nearest_rows"]} of '
                    f'{bound["rows_with_other_take"]}'
                )
                print(
                    f'{robot} {profile:8s} {motion}: diagonal smallest in '
                    f'{counts["diagonal_smallest_rows"]} of {counts["rows"]} rows, same '
                    f"performer's other take nearest in {counts['same_performer_nearest_rows']} "
                    f'of {counts["rows_with_other_take"]}' + beside
                )
    for robot in robots:
        for profile, summary in summaries[robot].items():
            learned = {
                label: rms[min(args.iterations, len(rms) - 1)] / rms[0]
                for label, rms in summary['rms_rad'].items()
            }
            worst = max(learned, key=learned.__getitem__)
            print(
                f'{robot} {profile:8s} RMS after {args.iterations} iterations / first trial: '
                f'worst {learned[worst]:.3f} ({worst}) (bar: <= 0.333)'
            )
            if learned[worst] > 1 / 3:
                failures.append(f'learning bar, {robot} {profile}: {learned[worst]:.3f} ({worst})')

    print()
    comparisons = compare_robots(summaries, bounds)
    table = robots_table(comparisons)
    widths = [max(len(row[i]) for row in table) for i in range(len(table[0]))]
    for row in table:
        print('  '.join(cell.ljust(w) for cell, w in zip(row, widths, strict=True)).rstrip())
    for robot in robots:
        failures += _style_failures(robot, args.sets, bounds[robot], summaries[robot])
    print(f'style bar: {"holds" if not any(f.startswith("style") for f in failures) else "FAILS"}')
    for robot in robots:
        for profile in summaries[robot]:
            print(f'report ({robot} {profile}): {out / robot / profile / "report" / "index.html"}')
    print(f'comparison: {page}')
    print(f'demo wall time: {time.monotonic() - start:.0f} s')
    for failure in failures:
        print(f'!!! BAR FAILS: {failure}', file=sys.stderr)
    return 1 if failures else 0


def _style_failures(
    robot: str,
    sets: list[str],
    bounds: dict[str, dict[str, Any]],
    summaries: dict[str, dict[str, Any]],
) -> list[str]:
    """Prints which sets the style bar applies to on ``robot`` (those whose feasible bound
    keeps every row) and returns the failures of the bar."""
    required = [m for m in sets if _bound_has_it(bounds[m])]
    not_required = [m for m in sets if m not in required]
    print(
        f'{robot}: style bar (diagonal smallest in every row, on {", ".join(summaries)}) for '
        f'the sets whose feasible bound has it: {", ".join(required) or "none"}'
        + (f'; shown against the bound: {", ".join(not_required)}' if not_required else '')
    )
    for name in ISSUE_STYLE_SETS:
        if name in sets and name not in required:
            bound = bounds[name]
            print(
                f'!!! FINDING: issue 14 names {name} for the style bar, but on {robot} its '
                f'feasible bound has the diagonal smallest in only '
                f'{bound["diagonal_smallest_rows"]} of {bound["rows"]} rows '
                f"({_missed_rows(bound)}): even the best trajectories the robot's limits allow "
                'miss it, so the set is shown against its bound instead',
                file=sys.stderr,
            )
    failures = []
    for motion in required:
        for profile, summary in summaries.items():
            counts = summary['by_motion'].get(motion)
            if counts is not None and counts['diagonal_smallest_rows'] < counts['rows']:
                failures.append(
                    f'style bar, {robot} {profile}, {motion}: diagonal smallest in '
                    f'{counts["diagonal_smallest_rows"]} of {counts["rows"]} rows (bound: all)'
                )
    return failures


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
