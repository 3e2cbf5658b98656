"""Test set-up: the package importable from a source checkout; the DB's files loaded once."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / 'puppet_graph'))

from humanoid_description.limits import load_limits  # noqa: E402
from humanoid_description.robot_yaml import RobotConfig, load_robot_config  # noqa: E402
from humanoid_description.urdf import JointLimits  # noqa: E402

PACKAGE_ROOT = Path(__file__).resolve().parents[1]
SOURCE_URDF = PACKAGE_ROOT / 'urdf' / 'db.urdf'
SOURCE_CONFIG = PACKAGE_ROOT / 'config' / 'db_robot.yaml'


@pytest.fixture(scope='session')
def config() -> RobotConfig:
    return load_robot_config(SOURCE_CONFIG, SOURCE_URDF)


@pytest.fixture(scope='session')
def limits() -> dict[str, JointLimits]:
    return load_limits(SOURCE_URDF)
