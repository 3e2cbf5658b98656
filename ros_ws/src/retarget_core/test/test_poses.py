"""Segment poses: from a Motion, from the performer's URDF with Pinocchio (what the node
uses), the virtual reference pose; bad poses are refused with the frame and segment."""

from __future__ import annotations

import time

import numpy as np
import pytest
from retarget_paths import DATA, SKELETON_MAPS
from retarget_realdata import CMU_BVH
from scipy.spatial.transform import Rotation

from mocap_bridge.readers import read_motion
from mocap_bridge.urdf import skeleton_to_urdf
from retarget_core.calibration import axes_rotation, virtual_pose
from retarget_core.config import load_skeleton_map
from retarget_core.errors import RetargetInputError
from retarget_core.poses import (
    HumanUrdfKinematics,
    SegmentPoses,
    human_body_from_skeleton,
    segment_poses_from_motion,
)
from retarget_core.retarget import Retargeter
from retarget_core.robot import RobotKinematics
from retarget_core.streaming import StreamingRetargeter

AMC = DATA / 'hdm05/amc/grabHighR/HDM_bd_grabHighR_001_120.amc'


def _same_rotation(a: np.ndarray, b: np.ndarray) -> float:
    return float(
        (Rotation.from_quat(a.reshape(-1, 4)).inv() * Rotation.from_quat(b.reshape(-1, 4)))
        .magnitude()
        .max()
    )


@pytest.mark.parametrize(
    ('path', 'position_tol'), [(AMC, 1e-9), (DATA / 'cmu_c3d/85_02.c3d', None), (CMU_BVH, 1e-9)]
)
def test_urdf_kinematics_equal_the_motion(
    path: object, position_tol: float | None, report: list[str]
) -> None:
    """Rotations to 1e-9; positions too, except for C3D, whose segment origins come from the
    markers and move in their parent frames (up to 10 cm on 85_02), while the URDF is a rigid
    skeleton of the median offsets."""
    motion = read_motion(path)  # type: ignore[arg-type]
    kin = HumanUrdfKinematics(skeleton_to_urdf(motion.skeleton))
    assert set(kin.segment_names) == set(motion.skeleton.names)
    names = motion.skeleton.channel_names
    shuffled = list(reversed(names))  # joint states by name, in any order
    frames = range(0, motion.frames, max(1, motion.frames // 20))
    for n in frames:
        values = motion.values[n]
        q = kin.q_from_joint_states(shuffled, [values[names.index(j)] for j in shuffled])
        poses = kin.poses(q)
        ref = segment_poses_from_motion(motion).frames_slice(n, n + 1).select(poses.names)
        if position_tol is not None:
            assert np.abs(poses.positions - ref.positions).max() < position_tol
        assert _same_rotation(poses.rotations, ref.rotations) < 1e-9
    body = kin.body()
    expected = human_body_from_skeleton(motion.skeleton)
    assert dict(body.parents) == dict(expected.parents)
    rest = expected.rest.select(body.rest.names)
    assert np.abs(body.rest.positions - rest.positions).max() < (position_tol or 1e-9)
    if path == AMC:  # what one frame costs the node, reading only the segments it needs
        smap = load_skeleton_map(SKELETON_MAPS / 'asf_cmu_hdm05.yaml')
        kin_few = HumanUrdfKinematics(skeleton_to_urdf(motion.skeleton), segments=smap.segments)
        q = np.zeros(kin.model.nq)
        start = time.perf_counter()
        for _ in range(500):
            kin_few.poses(q)
        cost = (time.perf_counter() - start) / 500 * 1e3
        report.append(
            f'human URDF forward kinematics (Pinocchio, {len(smap.segments)} segments): '
            f'{cost:.3f} ms per frame'
        )


def test_joint_states_checked_by_name() -> None:
    motion = read_motion(AMC)
    kin = HumanUrdfKinematics(skeleton_to_urdf(motion.skeleton))
    names = motion.skeleton.channel_names
    with pytest.raises(RetargetInputError, match='unknown joints'):
        kin.joint_order(names[:-1] + ['elbow_x'])
    with pytest.raises(RetargetInputError, match='missing joints'):
        kin.joint_order(names[:-1])
    with pytest.raises(RetargetInputError, match='non-finite'):
        kin.poses(np.full(kin.model.nq, np.nan))
    with pytest.raises(RetargetInputError, match='cannot be read'):
        HumanUrdfKinematics('<robot name="x"><link name="a"></robot>')


def test_non_finite_pose_names_frame_and_segment(robot: RobotKinematics) -> None:
    motion = read_motion(AMC)
    retargeter = Retargeter(
        robot,
        load_skeleton_map(SKELETON_MAPS / 'asf_cmu_hdm05.yaml'),
        human_body_from_skeleton(motion.skeleton),
    )
    poses = segment_poses_from_motion(motion)
    rotations = poses.rotations.copy()
    rotations[7, poses.index('lradius')] = np.nan
    bad = SegmentPoses(poses.names, rotations, poses.positions)
    with pytest.raises(
        RetargetInputError, match=r'frame 7: no finite pose for segment\(s\) lradius'
    ):
        retargeter.retarget(bad)
    stream = StreamingRetargeter(retargeter, lookahead=3)
    stream.push(poses.frames_slice(0, 1))
    with pytest.raises(RetargetInputError, match='frame 0: no finite pose'):
        stream.push(bad.frames_slice(7, 8))
    assert stream.buffered == 1  # the bad frame was not buffered
    with pytest.raises(RetargetInputError, match='missing segments'):
        retargeter.retarget(poses.select(['root', 'head']))


def test_axes_rotation() -> None:
    r = axes_rotation({'x': (0.0, 1.0, 0.0), 'y': (0.0, 0.0, 1.0)})
    assert np.allclose(r, [[0, 0, 1], [1, 0, 0], [0, 1, 0]])
    r = axes_rotation({'z': (0.0, 0.0, 2.0), 'x': (1.0, 0.0, 0.0)})
    assert np.allclose(r, np.eye(3))
    for table in ({'y': (1.0, 0, 0), 'z': (0, 0, 1.0)}, {'x': (0, 0, 1.0), 'z': (0, -1.0, 0)}):
        r = axes_rotation(table)
        assert abs(np.linalg.det(r) - 1) < 1e-12


def test_virtual_pose_follows_the_axes() -> None:
    """A two-bone chain whose rest pose points along x; the axes put it upright."""
    names = ('a', 'b')
    rest = SegmentPoses(
        names, np.tile([0.0, 0.0, 0.0, 1.0], (1, 2, 1)), np.array([[[0, 0, 0], [1.0, 0, 0]]])
    )
    from retarget_core.poses import HumanBody

    body = HumanBody(rest, {'a': None, 'b': 'a'})
    pose = virtual_pose(body, {'a': {'x': (0, 0, 1.0), 'y': (1.0, 0, 0)}})
    assert np.allclose(pose.positions[0, 1], [0, 0, 1])  # b's origin follows a's x axis, now up
    assert _same_rotation(pose.rotations[:, 1], pose.rotations[:, 0]) < 1e-12
