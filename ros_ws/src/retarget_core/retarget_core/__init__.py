"""retarget_core: the human skeleton mapped onto the robot's joints (SPEC §2.1).

No ROS here: the ``ik_mapper`` node wraps :class:`StreamingRetargeter`; the ``retarget``
command (:mod:`retarget_core.retarget_cli`) wraps :func:`retarget_motion`.
"""

from .config import SkeletonMap, choose_skeleton_map, load_skeleton_map
from .errors import RetargetConfigError, RetargetError, RetargetInputError
from .options import RetargetOptions
from .poses import (
    HumanBody,
    HumanUrdfKinematics,
    SegmentPoses,
    human_body_from_skeleton,
    segment_poses_from_motion,
)
from .results import RetargetResult
from .retarget import Retargeter, retarget_motion
from .robot import RobotKinematics
from .robot_map import RobotMap, load_robot_map
from .streaming import RetargetFrame, StreamingRetargeter

__all__ = [
    'HumanBody',
    'HumanUrdfKinematics',
    'RetargetConfigError',
    'RetargetError',
    'RetargetFrame',
    'RetargetInputError',
    'RetargetOptions',
    'RetargetResult',
    'Retargeter',
    'RobotKinematics',
    'RobotMap',
    'SegmentPoses',
    'SkeletonMap',
    'StreamingRetargeter',
    'choose_skeleton_map',
    'human_body_from_skeleton',
    'load_robot_map',
    'load_skeleton_map',
    'retarget_motion',
    'segment_poses_from_motion',
]
