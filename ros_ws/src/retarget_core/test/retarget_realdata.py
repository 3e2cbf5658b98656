"""The real captures the real-data tests retarget, by family, computed once (test helper)."""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path

from retarget_paths import BANDAI, CMU_BVH, DATA

from mocap_bridge.motion import Motion
from mocap_bridge.readers import read_motion
from retarget_core.config import choose_skeleton_map
from retarget_core.poses import human_body_from_skeleton, segment_poses_from_motion
from retarget_core.results import RawFrames, RetargetResult
from retarget_core.retarget import Retargeter
from retarget_core.robot import RobotKinematics

__all__ = ['BANDAI', 'CMU_BVH', 'FAMILIES', 'Trial', 'family_files', 'trials']


def family_files(family: str) -> list[Path]:
    if family == 'hdm05_amc':
        return sorted((DATA / 'hdm05' / 'amc').glob('*/*.amc'))
    if family == 'c3d':
        return [
            DATA / 'cmu_c3d' / '85_02.c3d',
            DATA / 'hdm05' / 'c3d' / 'HDM_bd_rotateArmsBothBackward1Reps_001_120.C3D',
            DATA / 'hdm05' / 'parser_sample' / 'HDM_dg_06-03_03_120.c3d',
        ]
    if family == 'cmu_bvh':
        return [CMU_BVH]
    if family == 'bandai_bvh':
        return sorted(BANDAI.rglob('*.bvh'))
    raise KeyError(family)


FAMILIES = ('hdm05_amc', 'c3d', 'cmu_bvh', 'bandai_bvh')


@dataclass(frozen=True)
class Trial:
    path: Path
    motion: Motion
    retargeter: Retargeter
    raw: RawFrames  # as computed, glitches included
    repaired: RawFrames  # what the solver worked on
    result: RetargetResult


@functools.cache
def trials(family: str, robot: RobotKinematics) -> tuple[Trial, ...]:
    out = []
    for path in family_files(family):
        motion = read_motion(path)
        smap = choose_skeleton_map(motion.format, motion.skeleton.names)
        retargeter = Retargeter(robot, smap, human_body_from_skeleton(motion.skeleton))
        poses = segment_poses_from_motion(motion)
        raw = retargeter.raw(poses)
        repaired, _ = retargeter.repair(raw)
        out.append(Trial(path, motion, retargeter, raw, repaired, retargeter.retarget(poses)))
    return tuple(out)
