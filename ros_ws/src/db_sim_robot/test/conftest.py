"""Test set-up: the package importable from a source checkout; the DB models built once."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / 'humanoid_description'))
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / 'puppet_graph'))
sys.path.insert(0, str(Path(__file__).resolve().parent))  # the test helpers

from db_sim_test_helpers import SOURCE_CONFIG, SOURCE_URDF  # noqa: E402

from db_sim_robot.simulation import DBSimulation  # noqa: E402
from humanoid_description.limits import load_limits  # noqa: E402
from humanoid_description.robot_yaml import RobotConfig, load_robot_config  # noqa: E402
from humanoid_description.urdf import JointLimits  # noqa: E402


@pytest.fixture(scope='session')
def config() -> RobotConfig:
    return load_robot_config(SOURCE_CONFIG, SOURCE_URDF)


@pytest.fixture(scope='session')
def limits() -> dict[str, JointLimits]:
    return load_limits(SOURCE_URDF)


@pytest.fixture(scope='module')
def sim() -> DBSimulation:
    """One simulation of the whole DB per test module; each test resets it."""
    return DBSimulation()
