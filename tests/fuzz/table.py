"""Run fuzz cases outside pytest and print their outcome classes per group.

    python tests/fuzz/table.py                      # every case (~25 min on 2 cores)
    python tests/fuzz/table.py --sample             # make test's sample
    python tests/fuzz/table.py --group bag-meta --group params:db_sim --json out.jsonl

Run it in the project's environment (``source scripts/env.sh``). The ROS domain is one
``domain_coordinator`` hands out unless ``--domain`` says.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from collections import Counter
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from fuzz.cases import all_cases  # noqa: E402
from fuzz.outcome import KINDS, run  # noqa: E402

COLUMNS = ('good', 'traceback', 'hang', 'exit0-on-damage', 'accepted', 'bad-exit', 'unlocated',
           'refused-intact', 'orphans')  # fmt: skip
assert set(COLUMNS) == set(KINDS)


def table(rows: list[dict[str, Any]]) -> str:
    """A Markdown table: per group, how many cases fell in each outcome class."""
    groups: dict[str, Counter[str]] = {}
    for row in rows:
        groups.setdefault(row['group'], Counter())[row['kind']] += 1
    head = ['group', 'cases', *COLUMNS]
    lines = ['| ' + ' | '.join(head) + ' |', '|' + '---|' * len(head)]
    total: Counter[str] = Counter()
    for group, counts in groups.items():
        total.update(counts)
        cells = [group, str(sum(counts.values())), *(str(counts[k] or '') for k in COLUMNS)]
        lines.append('| ' + ' | '.join(cells) + ' |')
    cells = ['**all**', str(sum(total.values())), *(str(total[k]) for k in COLUMNS)]
    lines.append('| ' + ' | '.join(cells) + ' |')
    return '\n'.join(lines)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--sample', action='store_true', help="make test's sample only")
    parser.add_argument('--group', action='append', default=[], help='group prefix (repeat)')
    parser.add_argument('--case', action='append', default=[], help='case id prefix (repeat)')
    parser.add_argument('--domain', type=int, help='ROS_DOMAIN_ID (default: a free one)')
    parser.add_argument('--json', type=Path, help='also write one JSON line per case here')
    args = parser.parse_args()
    cases = [
        c
        for c in all_cases()
        if (not args.sample or c.sample)
        and (not args.group or any(c.group.startswith(g) for g in args.group))
        and (not args.case or any(c.id.startswith(k) for k in args.case))
    ]
    rows: list[dict[str, Any]] = []
    out = args.json.open('w') if args.json else None
    with tempfile.TemporaryDirectory(prefix='fuzz-') as scratch:
        for k, case in enumerate(cases):
            tmp = Path(scratch) / case.id
            if args.domain is None:
                from domain_coordinator import domain_id

                with domain_id() as domain:
                    outcome = run(case.build(tmp / 'input'), case.expect, int(domain), tmp / 'log')
            else:
                outcome = run(case.build(tmp / 'input'), case.expect, args.domain, tmp / 'log')
            row = {
                'id': case.id,
                'group': case.group,
                'expect': case.expect,
                'kind': outcome.kind,
                'code': outcome.code,
                'wall_s': round(outcome.wall_s, 2),
                'detail': outcome.detail,
                'last_line': outcome.last_line[:300],
            }
            rows.append(row)
            if out:
                out.write(json.dumps(row) + '\n')
                out.flush()
            print(
                f'[{k + 1}/{len(cases)}] {case.id}: {outcome.kind} ({outcome.wall_s:.1f} s) '
                f'{outcome.detail[:120]}',
                flush=True,
            )
    print(table(rows))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
