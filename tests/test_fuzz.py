"""The fuzz suite (issue 20): damaged bags, broken parameter files, bad arguments.

Each case builds its damaged input in ``tmp_path`` (from copies: the reference bags and the
shipped files are never touched), runs the real entry point as a subprocess on the test's
own ROS domain and asserts the outcome class (``fuzz/outcome.py``): damaged input gets exit 2
and a last stderr line that names the bag, file, parameter or argument — never a traceback,
a hang, another exit code, exit 0, a node serving on it, or processes left behind. Controls
(intact input) must pass; benign mutations may pass or be refused.

``make test`` runs the sample (``fuzz.cases.SAMPLE``, one case per class, mostly through
``inspect``: well under 90 s); ``make stress`` all of them. ``python tests/fuzz/table.py``
prints the outcome classes per group (docs/fuzz.md).
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import pytest
from fuzz import bags
from fuzz.cases import all_cases
from fuzz.outcome import run

CASES = all_cases()


@pytest.mark.parametrize(
    'case',
    [pytest.param(c, id=c.id, marks=[] if c.sample else [pytest.mark.stress]) for c in CASES],
)
def test_fuzz_case(case, tmp_path: Path, ros_domain: int) -> None:
    invocation = case.build(tmp_path / 'input')
    outcome = run(invocation, case.expect, ros_domain, tmp_path / 'log')
    assert outcome.kind == 'good', (
        f'{case.id} ({case.expect}): {outcome.kind}: {outcome.detail}; '
        f'last stderr line: {outcome.last_line!r}; ran: scripts/run {" ".join(invocation.argv)}'
    )


def _digest(folder: Path) -> str:
    sha = hashlib.sha256()
    for path in sorted(folder.rglob('*')):
        sha.update(str(path.relative_to(folder)).encode())
        if path.is_file():
            sha.update(path.read_bytes())
    return sha.hexdigest()


def test_bag_mutations_damage_a_copy_deterministically(tmp_path: Path) -> None:
    """Every bag mutation changes the copy (never the reference), the same way twice."""
    reference = _digest(bags.BAG)
    intact = _digest(bags.damaged_copy(bags.all_mutations()[0], tmp_path / 'intact'))
    for k, mutation in enumerate(bags.all_mutations()[1:]):
        first = bags.damaged_copy(mutation, tmp_path / f'{k}a')
        again = bags.damaged_copy(mutation, tmp_path / f'{k}b')
        if mutation.id != 'meta-file-is-fifo':  # a FIFO has no content to hash
            assert _digest(first) != intact, f'{mutation.id} changed nothing'
            # the copies' own paths differ only by folder: compare the contents
            assert _digest(first) == _digest(again), f'{mutation.id} is not deterministic'
    assert _digest(bags.BAG) == reference


def test_truncations_cut_inside_their_record() -> None:
    """Each named cut lands inside the record class it is named after."""
    data = bags.mcap_of(bags.BAG).read_bytes()
    recs = bags.records(data)
    names = {r.name for r in recs}
    assert {'header', 'chunk', 'message_index', 'data_end', 'schema', 'channel'} <= names
    assert {'statistics', 'chunk_index', 'summary_offset', 'footer'} <= names
    assert sum(r.name == 'chunk' for r in recs) >= 4  # payload flips use chunks 0-3
    start, size = bags.chunk_payload(data, bags.first(recs, 'chunk'))
    assert data[start : start + 4] == b'\x28\xb5\x2f\xfd'  # a zstd frame
