"""``read_bvh``: the hierarchy and frames read, the length unit inferred, the joint tips
found, and the motion built (the package docstring gives the mapping)."""

from __future__ import annotations

import re
from collections import Counter
from pathlib import Path

import numpy as np

from mocap_bridge.errors import MocapParseError
from mocap_bridge.motion import (
    ROTATIONS,
    TRANSLATIONS,
    Y_UP_TO_Z_UP,
    FloatArray,
    Motion,
    Skeleton,
    motion_from_values,
)
from mocap_bridge.text import NUMBER, read_lines

from .frames import _frame_rate, _header_value, _read_frames
from .hierarchy import _Joint, _parse_hierarchy

_AXIS_INDEX = {'x': 0, 'y': 1, 'z': 2}

#: Candidate length units [m per file unit], tried by :func:`infer_length_unit`.
LENGTH_UNITS: tuple[tuple[str, float], ...] = (
    ('m', 1.0),
    ('cm', 0.01),
    ('mm', 0.001),
    ('in', 0.0254),
    ('CMU ASF unit (in x 0.45)', 0.0254 / 0.45),
)
#: The human size [m] the inferred unit aims for.
TYPICAL_SIZE_M = 1.7

_SIDE_MARKER = re.compile(
    r'(Left|Right|LEFT|RIGHT|left|right)|^[LRlr](?=[A-Z_.:\-])|[_.:\-][LRlr]$'
)


def _tip_child(joints: list[_Joint], j: int) -> int | None:
    """The child that defines the tip of a joint without end site (see module docstring)."""
    children = joints[j].children
    if not children:
        return None
    for k in children:
        if not _SIDE_MARKER.search(joints[k].name):
            return k
    return children[0]


def _rest_points(joints: list[_Joint]) -> FloatArray:
    """Rest positions [file units] of the joint origins (except the root's) and end sites."""
    origin = np.zeros((len(joints), 3))
    points = []
    for j, joint in enumerate(joints):
        assert joint.offset is not None
        origin[j] = joint.offset + (origin[joint.parent] if joint.parent >= 0 else 0.0)
        if j > 0:
            points.append(origin[j])
        if joint.end is not None:
            points.append(origin[j] + joint.end)
    return np.array(points, dtype=np.float64).reshape(-1, 3)


def infer_length_unit(points: FloatArray) -> tuple[float, str]:
    """Guess the length unit of a rest skeleton from its size.

    Args:
        points: ``(K, 3)`` rest positions of joints and end sites [file units].

    Returns:
        ``(metres per file unit, explanation)``: the unit of :data:`LENGTH_UNITS` that makes the
        largest extent of ``points`` closest (by ratio) to :data:`TYPICAL_SIZE_M`; centimetres
        if the skeleton has no size.
    """
    size = float(np.max(np.ptp(points, axis=0))) if len(points) else 0.0
    if not np.isfinite(size) or size <= 0:
        return 0.01, 'assumed cm: the rest skeleton has no size to infer the unit from'
    name, unit = min(LENGTH_UNITS, key=lambda u: abs(np.log(size * u[1] / TYPICAL_SIZE_M)))
    return unit, (
        f'inferred {name}: rest skeleton size {size:.4g} file units = {size * unit:.3g} m, '
        f'the unit closest to a {TYPICAL_SIZE_M} m human'
    )


def read_bvh(path: str | Path, *, length_unit: float | None = None) -> Motion:
    """Read a BVH file.

    Args:
        path: the ``.bvh`` file.
        length_unit: metres per file unit (0.01 for cm); inferred from the skeleton when
            ``None`` (see the module docstring).

    Returns:
        The motion (format ``'bvh'``): segments named as the BVH joints, values ``(N, D)``
        [m, rad], poses in the z-up world [m]. ``info`` holds ``length_unit_m``, ``units``,
        ``frame_time_s``, ``rate_rounded``, ``frames_declared`` and ``channel_orders`` (how
        many joints have each ``CHANNELS`` order of the file, as model kinds in file order,
        e.g. ``{'rz ry rx': 30}``).

    Raises:
        MocapParseError: the file is not a well-formed BVH file (the error names the line).
    """
    path = Path(path)
    lines = read_lines(path)
    joints, motion_index = _parse_hierarchy(path, lines)
    frames_text, frames_index = _header_value(path, lines, motion_index + 1, 'Frames')
    if not (frames_text.isascii() and frames_text.isdigit()):
        raise MocapParseError(
            path, f'line {frames_index + 1}', f'expected a frame count, got {frames_text!r}'
        )
    frames = int(frames_text)
    if frames == 0:
        raise MocapParseError(
            path, f'line {frames_index + 1}', 'expected at least one frame, got Frames: 0'
        )
    time_text, time_index = _header_value(path, lines, frames_index + 1, 'Frame Time')
    time_values = time_text.split()
    frame_time = 0.0
    if len(time_values) == 1 and NUMBER.fullmatch(time_values[0]):
        frame_time = float(time_values[0])
    if not (np.isfinite(frame_time) and frame_time > 0):
        raise MocapParseError(
            path,
            f'line {time_index + 1}',
            f'expected a positive frame time [s], got {time_text!r}',
        )
    file_channels = [joint.channels or () for joint in joints]
    width = sum(len(c) for c in file_channels)
    raw = _read_frames(path, lines, time_index + 1, frames, frames_index + 1, width)

    if length_unit is None:
        unit, units_note = infer_length_unit(_rest_points(joints))
    else:
        if not (np.isfinite(length_unit) and length_unit > 0):
            raise ValueError(f'length_unit must be a positive number, got {length_unit}')
        unit, units_note = float(length_unit), f'given: {length_unit} m per file unit'

    # Model channel order per joint: positions (file order), then rotations (file order).
    columns: list[int] = []
    scales: list[float] = []
    shifts: list[float] = []
    channels: list[tuple[str, ...]] = []
    col = 0
    for joint, kinds in zip(joints, file_channels, strict=True):
        assert joint.offset is not None
        order = [k for k, c in enumerate(kinds) if c in TRANSLATIONS]
        order += [k for k, c in enumerate(kinds) if c in ROTATIONS]
        channels.append(tuple(kinds[k] for k in order))
        for k in order:
            columns.append(col + k)
            if kinds[k] in TRANSLATIONS:
                scales.append(unit)
                shifts.append(float(joint.offset[_AXIS_INDEX[kinds[k][1]]]))
            else:
                scales.append(np.pi / 180.0)
                shifts.append(0.0)
        col += len(kinds)
    values = (raw[:, columns] - np.array(shifts)) * np.array(scales)

    ends = np.zeros((len(joints), 3))
    for j, joint in enumerate(joints):
        if joint.end is not None:
            ends[j] = joint.end
        else:
            child = _tip_child(joints, j)
            if child is not None:
                offset = joints[child].offset
                assert offset is not None
                ends[j] = offset
    skeleton = Skeleton(
        names=tuple(joint.name for joint in joints),
        parents=tuple(joint.parent for joint in joints),
        offsets=np.array([joint.offset for joint in joints], dtype=np.float64) * unit,
        rest_rotations=np.tile([0.0, 0.0, 0.0, 1.0], (len(joints), 1)),
        channels=tuple(channels),
        ends=ends * unit,
        world_rotation=Y_UP_TO_Z_UP.as_quat(),
    )
    rate, rounded = _frame_rate(frame_time)
    info: dict[str, object] = {
        'length_unit_m': unit,
        'units': units_note,
        'frame_time_s': frame_time,
        'rate_rounded': rounded,
        'frames_declared': frames,
        'channel_orders': dict(Counter(' '.join(kinds) for kinds in file_channels)),
        'up_axis': 'y',
    }
    return motion_from_values(str(path), 'bvh', rate, skeleton, values, info)
