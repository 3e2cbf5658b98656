"""The skeleton URDF moves exactly as the motion model's forward kinematics."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from scipy.spatial.transform import Rotation

from mocap_bridge.motion import Y_UP_TO_Z_UP, Skeleton, forward_kinematics
from mocap_bridge.urdf import skeleton_to_urdf


def random_skeleton(rng: np.random.Generator, count: int = 12) -> Skeleton:
    parents = [-1] + [int(rng.integers(0, j)) for j in range(1, count)]
    kinds = ['rx', 'ry', 'rz']
    channels: list[tuple[str, ...]] = [('tx', 'ty', 'tz', 'rz', 'rx', 'ry')]
    for j in range(1, count):
        order = tuple(rng.permutation(kinds)[: int(rng.integers(0, 4))])
        if j % 5 == 0:
            order = ('tx', 'ty', 'tz') + order  # BVH-style 6-channel joints
        channels.append(order)
    return Skeleton(
        names=tuple(f'seg{j}' for j in range(count)),
        parents=tuple(parents),
        offsets=rng.normal(0.0, 0.2, (count, 3)),
        # random rest rotations, one exactly at URDF's rpy singularity (pitch 90°)
        rest_rotations=np.vstack(
            [
                Rotation.from_euler('xyz', [0.3, np.pi / 2, -0.7]).as_quat(),
                Rotation.random(count - 1, random_state=1).as_quat(),
            ]
        )[rng.permutation(count)],
        channels=tuple(channels),
        ends=rng.normal(0.0, 0.2, (count, 3)),
        world_rotation=Y_UP_TO_Z_UP.as_quat(),
    )


def pinocchio_poses(urdf: str, skeleton: Skeleton, values: np.ndarray) -> np.ndarray:
    model = pin.buildModelFromXML(urdf)
    data = model.createData()
    q_index = {model.names[i]: model.idx_qs[i] for i in range(1, model.njoints)}
    out = np.empty((values.shape[0], len(skeleton.names), 3, 4))
    frame_ids = [model.getFrameId(name) for name in skeleton.names]
    for n, row in enumerate(values):
        q = pin.neutral(model)
        for name, value in zip(skeleton.channel_names, row, strict=True):
            q[q_index[name]] = value
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)
        for j, fid in enumerate(frame_ids):
            placement = data.oMf[fid]
            out[n, j, :, :3] = placement.rotation
            out[n, j, :, 3] = placement.translation
    return out


@pytest.mark.parametrize('seed', [0, 1, 2])
def test_urdf_matches_forward_kinematics(seed: int) -> None:
    rng = np.random.default_rng(seed)
    skeleton = random_skeleton(rng)
    values = rng.uniform(-3.0, 3.0, (20, len(skeleton.channel_names)))
    positions, quats = forward_kinematics(skeleton, values)
    poses = pinocchio_poses(skeleton_to_urdf(skeleton), skeleton, values)
    np.testing.assert_allclose(poses[..., 3], positions, atol=1e-9)
    rotations = Rotation.from_quat(quats.reshape(-1, 4)).as_matrix().reshape(poses[..., :3].shape)
    np.testing.assert_allclose(poses[..., :3], rotations, atol=1e-9)


def test_urdf_names_joints_by_segment_and_channel() -> None:
    skeleton = random_skeleton(np.random.default_rng(3))
    model = pin.buildModelFromXML(skeleton_to_urdf(skeleton))
    assert sorted(model.names[1:]) == sorted(skeleton.channel_names)


def test_forward_kinematics_of_a_non_finite_frame_is_nan() -> None:
    skeleton = random_skeleton(np.random.default_rng(4))
    values = np.zeros((3, len(skeleton.channel_names)))
    values[1, 2] = np.nan
    positions, quats = forward_kinematics(skeleton, values)
    assert np.isnan(positions[1]).all() and np.isnan(quats[1]).all()
    good_positions, _ = forward_kinematics(skeleton, values[[0, 2]])
    np.testing.assert_array_equal(positions[[0, 2]], good_positions)
