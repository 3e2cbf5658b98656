"""A faster :func:`mocap_bridge.motion.forward_kinematics` for the file readers.

Same semantics and results (up to the sign of the quaternions); it composes rotation
matrices with numpy instead of multiplying scipy ``Rotation`` objects, which in scipy 1.17
costs about 0.5 µs per rotation and dominated the readers' time. Elementary rotations and the
final conversion to quaternions still come from scipy.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from .motion import AXES, TRANSLATIONS, FloatArray, Motion, Skeleton

_AXIS_INDEX = {'x': 0, 'y': 1, 'z': 2}


def forward_kinematics(skeleton: Skeleton, values: FloatArray) -> tuple[FloatArray, FloatArray]:
    """World poses of every segment from channel values.

    Args:
        skeleton: the segment tree.
        values: ``(N, D)`` channel values in ``skeleton.channel_names`` order [m, rad].

    Returns:
        ``(positions, rotations)``: ``(N, J, 3)`` [m] and ``(N, J, 4)`` quaternions (x, y, z, w),
        in the z-up world frame.
    """
    n = values.shape[0]
    count = len(skeleton.names)
    world = Rotation.from_quat(skeleton.world_rotation).as_matrix()
    rests = Rotation.from_quat(skeleton.rest_rotations).as_matrix().reshape(count, 3, 3)
    # Every elementary rotation of every frame in one scipy call, as (D, N, 3, 3) contiguous.
    kinds = [kind for chans in skeleton.channels for kind in chans]
    axes = np.array([AXES[kind[1]] for kind in kinds]).reshape(-1, 3)
    rotvecs = values.T[:, :, None] * axes[:, None, :]
    steps = Rotation.from_rotvec(rotvecs.reshape(-1, 3)).as_matrix().reshape(-1, n, 3, 3)
    positions = np.empty((count, n, 3))
    matrices = np.empty((count, n, 3, 3))
    col = 0
    for j, chans in enumerate(skeleton.channels):
        parent = skeleton.parents[j]
        if parent < 0:
            base: FloatArray = np.broadcast_to(world @ rests[j], (n, 3, 3)).copy()
            pos: FloatArray = np.broadcast_to(world @ skeleton.offsets[j], (n, 3)).copy()
        else:
            base = matrices[parent] @ rests[j]
            pos = positions[parent] + matrices[parent] @ skeleton.offsets[j]
        frame = base
        for kind in chans:
            if kind in TRANSLATIONS:
                pos += frame[:, :, _AXIS_INDEX[kind[1]]] * values[:, col, None]
            else:
                frame = frame @ steps[col]
            col += 1
        positions[j] = pos
        matrices[j] = frame
    quats = Rotation.from_matrix(matrices.reshape(-1, 3, 3), assume_valid=True).as_quat()
    quats /= np.linalg.norm(quats, axis=1, keepdims=True)
    return (
        np.ascontiguousarray(positions.transpose(1, 0, 2)),
        np.ascontiguousarray(quats.reshape(count, n, 4).transpose(1, 0, 2)),
    )


def motion_from_values(
    source: str,
    fmt: str,
    rate_hz: float,
    skeleton: Skeleton,
    values: FloatArray,
    info: dict[str, object] | None = None,
) -> Motion:
    """As :func:`mocap_bridge.motion.motion_from_values`, with the faster kinematics."""
    positions, rotations = forward_kinematics(skeleton, values)
    return Motion(
        source=source,
        format=fmt,
        rate_hz=rate_hz,
        skeleton=skeleton,
        values=values,
        positions=positions,
        rotations=rotations,
        info=dict(info or {}),
    )
