"""Test set-up: the package importable from a source checkout; the DB models built once."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))  # the test helpers

from db_sim_robot import description  # noqa: E402
from db_sim_robot.simulation import DBSimulation  # noqa: E402

PACKAGE_ROOT = Path(__file__).resolve().parents[1]
SOURCE_URDF = PACKAGE_ROOT / 'urdf' / 'db.urdf'
SOURCE_CONFIG = PACKAGE_ROOT / 'config' / 'db_robot.yaml'


@pytest.fixture(scope='session')
def config() -> description.RobotConfig:
    return description.load_robot_config(SOURCE_CONFIG, SOURCE_URDF)


@pytest.fixture(scope='session')
def limits() -> dict[str, description.JointLimits]:
    return description.load_limits(SOURCE_URDF)


@pytest.fixture(scope='module')
def sim() -> DBSimulation:
    """One simulation of the whole DB per test module; each test resets it."""
    return DBSimulation()
