"""The arm circles on every robot against each robot's feasible bound (issue 16).

``rotateArmsBothBackward1Reps`` (5 performers × 2 takes): on the DB even the best
trajectories its limits allow (``scripts/feasible_bound.py``: position, speed and acceleration
limits, from rest) keep the diagonal of the style matrix smallest in only 8 of 10 rows; the G1's
and the H1's arms are rated far faster, so their bounds should keep every row. Measured on this
machine (mean diagonal, tenths of rad²): DB bound 8/10 at 72.0, commands 4/10 at 105.4; G1 bound
10/10 at 32.9, commands 3/10 at 88.3; H1 bound 10/10 at 31.4, commands 1/10 at 99.1.
"""

from __future__ import annotations

import sys
from functools import cache
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / 'scripts'))

from feasible_bound import feasible_bound  # noqa: E402

TAKES = str(ROOT / 'data/mocap/hdm05/amc/rotateArmsBothBackward1Reps/*.amc')


@cache
def _bound(robot: str) -> dict[str, Any]:
    return feasible_bound([TAKES], robot_name=robot)


class _Bounds(dict[str, dict[str, Any]]):
    """Each robot's bound, computed when first asked for (about 25 s a robot)."""

    def __missing__(self, robot: str) -> dict[str, Any]:
        return _bound(robot)


@pytest.fixture(scope='module')
def bounds() -> dict[str, dict[str, Any]]:
    return _Bounds()


#: the H1 (data only, like the G1) in ``make stress``: its bound costs 25 s of ``make test``
FAST_ROBOTS = ['g1', pytest.param('h1', marks=pytest.mark.stress)]


@pytest.mark.parametrize('robot', FAST_ROBOTS)
def test_a_faster_robot_s_limits_keep_every_performer_s_arm_circles(
    bounds: dict[str, dict[str, Any]], robot: str
) -> None:
    db, fast = bounds['db']['best'], bounds[robot]['best']
    assert fast['diagonal_smallest_rows'] == fast['rows'] == 10
    assert db['diagonal_smallest_rows'] < db['rows']
    assert fast['mean_diagonal'] < 0.6 * db['mean_diagonal']


@pytest.mark.parametrize('robot', FAST_ROBOTS)
def test_a_faster_robot_s_commands_are_nearer_the_performers_than_the_db_s(
    bounds: dict[str, dict[str, Any]], robot: str
) -> None:
    assert bounds[robot]['commands']['mean_diagonal'] < bounds['db']['commands']['mean_diagonal']


@pytest.mark.xfail(
    strict=True,
    reason='measured: the G1 commands miss 7 of the rows its bound keeps, the DB 4. The '
    "paper's joint-limit scaler holds a full arm circle at the shoulder's limit; the bound "
    'turns the shoulder back (a wrapped angle), which no filter of the pipeline does',
)
def test_the_g1_s_commands_are_nearer_its_bound_than_the_db_s(
    bounds: dict[str, dict[str, Any]],
) -> None:
    def rows_short(robot: str) -> int:
        b = bounds[robot]
        return int(b['best']['diagonal_smallest_rows'] - b['commands']['diagonal_smallest_rows'])

    assert rows_short('g1') <= rows_short('db')
