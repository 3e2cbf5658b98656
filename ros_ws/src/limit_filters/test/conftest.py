"""Test set-up: the package, the DB description and the mocap readers importable from a source
checkout; the DB limits and the HDM05 test trajectories loaded once."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

_HERE = Path(__file__).resolve().parent
_SRC = _HERE.parents[1]
for _path in (
    _HERE,
    _HERE.parent,
    _SRC / 'humanoid_description',
    _SRC / 'mocap_bridge',
    _SRC / 'puppet_graph',
):
    if str(_path) not in sys.path:
        sys.path.insert(0, str(_path))

from limit_filters.limits import RobotLimits, load_robot_limits  # noqa: E402
from limit_filters.sample_input import (  # noqa: E402
    ARM_JOINTS,
    hdm05_joint_trajectories,
    hdm05_trials,
)

Trial = tuple[str, tuple[str, ...], object, object]


@pytest.fixture(scope='session')
def robot() -> RobotLimits:
    """The DB: limits of its 20 joints, k_s per joint, its 3-DOF chains."""
    return load_robot_limits()


@pytest.fixture(scope='session')
def arm_trials(robot: RobotLimits) -> list[Trial]:
    """The 40 HDM05 trials as (file name, names, t, q) on the DB arm joints."""
    trials = hdm05_trials()
    assert len(trials) == 40, 'the HDM05 trials are missing from data/mocap/hdm05/amc'
    out: list[Trial] = []
    for path in trials:
        names, t, q = hdm05_joint_trajectories(path, robot.limits, ARM_JOINTS)
        out.append((path.name, names, t, q))
    return out


@pytest.fixture(scope='session')
def shoulder_trials(robot: RobotLimits) -> list[Trial]:
    """The 40 HDM05 trials on both shoulders (SFE, SAA, HR) and elbows: coupled-mode input."""
    names = ('L_SFE', 'L_SAA', 'L_HR', 'L_EB', 'R_SFE', 'R_SAA', 'R_HR', 'R_EB')
    out: list[Trial] = []
    for path in hdm05_trials():
        got, t, q = hdm05_joint_trajectories(path, robot.limits, names)
        out.append((path.name, got, t, q))
    return out
