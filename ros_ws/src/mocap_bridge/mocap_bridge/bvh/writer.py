"""``write_bvh``: any motion written as a CMU-style BVH file (y up)."""

from __future__ import annotations

import re
import warnings
from collections.abc import Mapping
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from mocap_bridge.motion import Y_UP_TO_Z_UP, FloatArray, Motion, forward_kinematics


def _bvh_name(name: str) -> str:
    """A BVH-safe joint name (no whitespace or braces)."""
    cleaned = re.sub(r'[\s{}]+', '_', name.strip())
    return cleaned or '_'


def write_bvh(
    motion: Motion,
    path: str | Path,
    *,
    channel_order: str = 'ZYX',
    length_unit: float = 0.01,
    names: Mapping[str, str] | None = None,
    decimals: int = 6,
) -> None:
    """Write a motion as a CMU-style BVH file (y up).

    Every segment becomes a joint whose frame is world-aligned at rest (the CMU convention:
    offsets are rest displacements in world axes): at frame ``n`` the BVH frame of segment
    ``j`` is ``Y⁻¹ · R_j[n] · R_j_rest⁻¹ · Y``, where ``R_j`` is the segment's world orientation,
    ``R_j_rest`` its rest orientation (all values zero) and ``Y`` =
    :data:`~mocap_bridge.motion.Y_UP_TO_Z_UP`. So the written file's zero pose is the motion's
    rest pose. The root gets 6 channels (positions, then rotations); other joints get 3
    rotation channels, unless their position in the parent frame changes over the motion
    (translation channels), in which case they get 6 too; a constant displacement is folded
    into the OFFSET. Rotations are decomposed with scipy ``Rotation.as_euler`` and unwrapped
    over time, so channels do not jump by 360°. Leaf segments get an ``End Site`` at their tip;
    the tips of other segments are implied by their children (see :func:`read_bvh`).

    Args:
        motion: any motion; its world poses (``positions``, ``rotations``) are written.
        path: the output file.
        channel_order: rotation axis order, intrinsic, e.g. ``'ZYX'`` (CMU), ``'ZXY'``.
        length_unit: metres per file unit [m] (0.01: centimetres).
        names: optional segment-name → BVH-joint-name map (others keep their names).
        decimals: digits after the decimal point of the frame values.

    Raises:
        ValueError: bad ``channel_order``/``length_unit``, duplicate joint names, or
            non-finite poses.
    """
    order = channel_order.upper()
    if sorted(order) != ['X', 'Y', 'Z']:
        raise ValueError(f"channel_order must be a permutation of 'XYZ', got {channel_order!r}")
    if not (np.isfinite(length_unit) and length_unit > 0):
        raise ValueError(f'length_unit must be a positive number, got {length_unit}')
    skeleton = motion.skeleton
    count, n = len(skeleton.names), motion.frames
    if n == 0:
        raise ValueError('cannot write a motion without frames')
    if not (np.all(np.isfinite(motion.positions)) and np.all(np.isfinite(motion.rotations))):
        raise ValueError('cannot write non-finite poses (fill the gaps first)')
    mapping = dict(names or {})
    joint_names = [_bvh_name(mapping.get(name, name)) for name in skeleton.names]
    if len(set(joint_names)) != count:
        raise ValueError(f'BVH joint names must be unique, got {joint_names}')

    y_up = Y_UP_TO_Z_UP
    rest_pos, rest_quat = forward_kinematics(skeleton, np.zeros((1, len(skeleton.channel_names))))
    rest_rot = Rotation.from_quat(rest_quat[0])
    rest_bvh = y_up.inv().apply(rest_pos[0]) / length_unit  # (J, 3) world-aligned rest origins
    frames_rot: list[Rotation] = []
    for j in range(count):
        world = Rotation.from_quat(motion.rotations[:, j])
        frames_rot.append(y_up.inv() * world * rest_rot[j].inv() * y_up)
    pos_bvh = y_up.inv().apply(motion.positions.reshape(-1, 3)).reshape(n, count, 3)
    pos_bvh /= length_unit

    columns: list[FloatArray] = []
    joint_channels: list[list[str]] = []
    offsets = np.zeros((count, 3))
    rot_names = [f'{axis}rotation' for axis in order]
    with warnings.catch_warnings():
        warnings.simplefilter('ignore')  # gimbal lock: the rotation is still represented
        for j in range(count):
            parent = skeleton.parents[j]
            if parent < 0:
                local = frames_rot[j]
                offsets[j] = rest_bvh[j]
                columns.append(pos_bvh[:, j])
                joint_channels.append(['Xposition', 'Yposition', 'Zposition', *rot_names])
            else:
                local = frames_rot[parent].inv() * frames_rot[j]
                rel = frames_rot[parent].inv().apply(pos_bvh[:, j] - pos_bvh[:, parent])
                tolerance = 1e-7 / length_unit
                if np.max(np.abs(rel - rel.mean(axis=0))) <= tolerance:
                    offsets[j] = rel.mean(axis=0)
                    joint_channels.append(list(rot_names))
                else:
                    offsets[j] = rest_bvh[j] - rest_bvh[parent]
                    columns.append(rel)
                    joint_channels.append(['Xposition', 'Yposition', 'Zposition', *rot_names])
            # Unwrapped over time: continuous channels (±360° leaves the rotation unchanged).
            angles = local.as_euler(order, degrees=True).reshape(n, 3)
            columns.append(np.unwrap(angles, period=360.0, axis=0))
    data = np.concatenate(columns, axis=1)

    children: list[list[int]] = [[] for _ in range(count)]
    for j, parent in enumerate(skeleton.parents):
        if parent >= 0:
            children[parent].append(j)
    ends = rest_rot.apply(skeleton.ends)
    ends = y_up.inv().apply(ends) / length_unit

    digits = max(decimals, 6)

    def vec(v: FloatArray) -> str:
        v = np.where(np.abs(v) < 0.5 * 10.0**-digits, 0.0, v)
        return ' '.join(f'{x:.{digits}f}' for x in v)

    out = ['HIERARCHY']
    # Depth-first in segment order; children listed in segment order.
    todo: list[tuple[int, int, bool]] = [(0, 0, False)]
    visit: list[int] = []
    while todo:
        j, depth, closing = todo.pop()
        pad = '\t' * depth
        if closing:
            out.append(f'{pad}}}')
            continue
        visit.append(j)
        out.append(f'{pad}{"ROOT" if j == 0 else "JOINT"} {joint_names[j]}')
        out.append(f'{pad}{{')
        out.append(f'{pad}\tOFFSET {vec(offsets[j])}')
        chans = joint_channels[j]
        out.append(f'{pad}\tCHANNELS {len(chans)} {" ".join(chans)}')
        if not children[j]:
            out.append(f'{pad}\tEnd Site')
            out.append(f'{pad}\t{{')
            out.append(f'{pad}\t\tOFFSET {vec(ends[j])}')
            out.append(f'{pad}\t}}')
        todo.append((j, depth, True))
        for k in reversed(children[j]):
            todo.append((k, depth + 1, False))
    # Reorder the data columns to the depth-first joint order of the file.
    starts = np.cumsum([0] + [len(c) for c in joint_channels])
    order_cols = np.concatenate([np.arange(starts[j], starts[j + 1]) for j in visit])
    data = data[:, order_cols]
    out.append('MOTION')
    out.append(f'Frames: {n}')
    out.append(f'Frame Time: {1.0 / motion.rate_hz:.9g}')
    data = np.where(np.abs(data) < 0.5 * 10.0**-decimals, 0.0, data)
    body = [' '.join(f'{x:.{decimals}f}' for x in row) for row in data]
    Path(path).write_text('\n'.join(out + body) + '\n', encoding='utf-8')
