"""Test set-up: the package and its neighbours importable from a source checkout; the DB
robot built once; a summary of measured figures printed at the end of the run."""

from __future__ import annotations

import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
SRC = HERE.parents[1]
sys.path.insert(0, str(HERE.parent))  # retarget_core
sys.path.insert(0, str(SRC / 'humanoid_description'))
sys.path.insert(0, str(SRC / 'mocap_bridge'))
sys.path.insert(0, str(SRC / 'puppet_graph'))
sys.path.insert(0, str(HERE))  # test helpers

from humanoid_description.files import description_path  # noqa: E402
from retarget_core.robot import RobotKinematics  # noqa: E402
from retarget_core.robot_map import load_robot_map  # noqa: E402

ROOT = SRC.parents[1]
DATA = ROOT / 'data' / 'mocap'
SHARED = ROOT.parent / 'shared' / 'mocap'
ROBOT_MAP = HERE.parent / 'config' / 'robots' / 'db.yaml'
SKELETON_MAPS = HERE.parent / 'config' / 'skeleton_maps'

#: Figures the tests measured, printed after the run (``pytest_terminal_summary``).
REPORT: list[str] = []


@pytest.fixture(scope='session', params=['db', 'g1', 'h1'])
def each_robot(request: pytest.FixtureRequest) -> RobotKinematics:
    """Each shipped robot: its robot map on humanoid_description's URDF (source tree)."""
    path = HERE.parent / 'config' / 'robots' / f'{request.param}.yaml'
    return RobotKinematics(load_robot_map(path), description_path(request.param))


@pytest.fixture(scope='session')
def robot() -> RobotKinematics:
    """The DB: the shipped robot map on humanoid_description's URDF (source tree)."""
    return RobotKinematics(load_robot_map(ROBOT_MAP), description_path())


@pytest.fixture
def report() -> Iterator[list[str]]:
    """Lines appended here are printed in the test run's summary."""
    yield REPORT


def pytest_terminal_summary(terminalreporter: pytest.TerminalReporter) -> None:
    if REPORT:
        terminalreporter.section('retarget_core figures')
        for line in REPORT:
            terminalreporter.write_line(line)
