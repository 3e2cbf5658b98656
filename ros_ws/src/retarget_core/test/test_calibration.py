"""The shipped skeleton maps' reference poses: the human elbow hinge, as the real captures
show it, lines up with the robot's elbow axis (so the hinge fit loses nothing); a plain T-pose
for the Acclaim skeletons would leave it 30° off."""

from __future__ import annotations

import math

import numpy as np
import pytest
from retarget_realdata import BANDAI, FAMILIES, trials
from scipy.spatial.transform import Rotation

from retarget_core.calibration import calibrate, human_reference_pose
from retarget_core.poses import human_body_from_skeleton
from retarget_core.robot import RobotKinematics


def _hinge_misalignment(
    family: str, robot: RobotKinematics, robot_pose: str | None = None
) -> float:
    """Largest angle [deg], over both arms, between the robot's elbow axis and the normal of
    the plane the human forearm sweeps in the calibrated upper-arm frame."""
    worst = 0.0
    found = trials(family, robot)
    for side in ('left', 'right'):
        dirs = []
        for trial in found:
            smap = trial.retargeter.skeleton_map
            cal = trial.retargeter.calibration
            if robot_pose is not None:
                from dataclasses import replace

                smap = replace(smap, robot_reference=robot_pose)
                body = human_body_from_skeleton(trial.motion.skeleton)
                cal = calibrate(smap, robot, human_reference_pose(smap, body))
            assert cal is not None
            sk = trial.motion.skeleton
            upper = Rotation.from_quat(
                trial.motion.rotations[:, sk.index(smap.links[f'{side}_upper_arm'])]
            )
            a, b = smap.bones[f'{side}_forearm']
            d = trial.motion.positions[:, sk.index(b)] - trial.motion.positions[:, sk.index(a)]
            d = upper.inv().apply(d / np.linalg.norm(d, axis=1, keepdims=True))
            dirs.append(d @ cal.segments[f'{side}_upper_arm'])
        _, _, vt = np.linalg.svd(np.concatenate(dirs), full_matrices=False)
        axis = next(g for g in robot.groups if g.spec.name == f'{side}_elbow').axes[0]
        worst = max(worst, math.degrees(math.acos(min(1.0, abs(float(vt[2] @ axis))))))
    return worst


@pytest.mark.parametrize('family', FAMILIES)
def test_reference_pose_lines_up_the_elbow(
    family: str, robot: RobotKinematics, report: list[str]
) -> None:
    if family == 'bandai_bvh' and not BANDAI.is_dir():
        pytest.skip(f'{BANDAI} is absent')
    angle = _hinge_misalignment(family, robot)
    report.append(f'{family}: human elbow plane normal vs the robot elbow axis {angle:.2f} deg')
    assert angle < 1.0


def test_acclaim_needs_the_humerus_roll(robot: RobotKinematics) -> None:
    assert abs(_hinge_misalignment('hdm05_amc', robot, 't_pose') - 30.0) < 1.0
