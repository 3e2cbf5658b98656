"""No solution flip at the start: the same motion started at frames 0, 10 and 37 gives the
same angles on the common frames (away from singular periods; 2π apart at most, where a
joint's first value sits on the other side of mid-range ± π)."""

from __future__ import annotations

import numpy as np
import pytest
from retarget_realdata import BANDAI, Trial, trials
from retarget_roundtrip import fake_human, robot_motion

from retarget_core.euler import wrap
from retarget_core.poses import segment_poses_from_motion
from retarget_core.results import RetargetResult
from retarget_core.retarget import Retargeter
from retarget_core.robot import RobotKinematics

STARTS = (10, 37)


def _compare(
    robot: RobotKinematics, full: RetargetResult, late: RetargetResult, start: int
) -> tuple[float, float]:
    """(max difference mod 2π, max difference) on the common frames away from singular
    periods of either run [rad]."""
    a, b = full.q[start:], late.q
    mask = np.ones(a.shape, dtype=bool)
    for g, grp in enumerate(robot.groups):
        near = full.singular[start:, g] | late.singular[:, g]
        mask[np.ix_(near, grp.q_index)] = False
    return float(np.abs(wrap(a - b))[mask].max()), float(np.abs(a - b)[mask].max())


@pytest.mark.parametrize('family', ['hdm05_amc', 'c3d'])
def test_real_trials(family: str, robot: RobotKinematics, report: list[str]) -> None:
    shifted = 0
    count = 0
    for trial in trials(family, robot):
        poses = segment_poses_from_motion(trial.motion)
        for start in STARTS:
            late = trial.retargeter.retarget(poses.frames_slice(start))
            mod, exact = _compare(robot, trial.result, late, start)
            assert mod < 1e-6, (trial.path.name, start)
            shifted += exact > 1e-6
            count += 1
    report.append(
        f'start frames {STARTS} vs 0, {family}: equal on {count} cuts (mod 2π, 1e-6); '
        f'{shifted} of them with a joint 2π apart'
    )


def test_round_trip_motion(robot: RobotKinematics) -> None:
    q = robot_motion(robot, 600, 11)
    smap, body, poses = fake_human(robot, q, 11)
    retargeter = Retargeter(robot, smap, body)
    full = retargeter.retarget(poses)
    for start in STARTS:
        late = retargeter.retarget(poses.frames_slice(start))
        _, exact = _compare(robot, full, late, start)
        assert exact < 1e-6


def test_bandai_flips_are_counted(robot: RobotKinematics, report: list[str]) -> None:
    """Bandai's waving arms (30 Hz) dart in and out of the shoulder's singular band: runs of a
    few frames, where the two solutions are about as far from mid-range, so cutting a run
    can change its solution. Counted, not asserted."""
    if not BANDAI.is_dir():
        pytest.skip(f'{BANDAI} is absent')
    flips = 0
    count = 0
    found: tuple[Trial, ...] = trials('bandai_bvh', robot)
    for trial in found:
        poses = segment_poses_from_motion(trial.motion)
        for start in STARTS:
            late = trial.retargeter.retarget(poses.frames_slice(start))
            mod, _ = _compare(robot, trial.result, late, start)
            flips += mod > 1e-6
            count += 1
    report.append(f'start frames {STARTS} vs 0, bandai_bvh: {flips} of {count} cuts flip a run')
