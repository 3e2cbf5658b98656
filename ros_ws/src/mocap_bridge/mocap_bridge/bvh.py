"""BVH (Biovision hierarchy) motion files: read into the motion model, and write.

Mapping onto :mod:`mocap_bridge.motion`:

* Segments are the ``ROOT`` and ``JOINT`` entries, in file order (parents first); their names
  are the BVH joint names. ``End Site`` entries are not segments: they give the tip
  (``Skeleton.ends``) of the joint that holds them.
* BVH joint frames are aligned with their parent at rest, so every rest rotation is the
  identity and ``offsets`` is the ``OFFSET`` line (scaled to metres).
* Rotation channels keep the file's order: ``Zrotation Xrotation Yrotation`` becomes the
  intrinsic chain ``rz, rx, ry`` (degrees in the file, radians in the model).
* Position channels *replace* the ``OFFSET`` (this is how every BVH exporter that writes
  6-channel joints means them, e.g. Bandai-Namco, and it is the usual reading of the root's
  position). They are stored as translations relative to the ``OFFSET``: value =
  (position channel − OFFSET component) [m], so that all-zero values are the rest pose,
  for the root as for any other joint. Position channels are put first in the segment's
  chain (in the file's order among themselves), whatever their place on the ``CHANNELS`` line:
  a BVH position is a translation in the parent's frame, never in the rotated frame.
* The tip of a joint is its ``End Site`` offset if it has one. Otherwise, with one child
  joint, it is that child's offset; with several children, it is the offset of the first
  child whose name has no left/right marker (``Left``/``Right`` words, ``L``/``R`` before a
  capital as in ``LHipJoint``, or ``_L``/``.R``-style suffixes and prefixes) — the child that
  continues the chain, such as ``Spine`` among ``Spine``, ``UpperLeg_L``, ``UpperLeg_R`` —
  else the first child. A joint without children or end site has its tip at its origin.
* The world is y up: ``Skeleton.world_rotation`` is :data:`~mocap_bridge.motion.Y_UP_TO_Z_UP`.

Units: BVH does not state a length unit. Unless ``length_unit`` is given, it is inferred from
the size of the rest skeleton: the largest extent of its rest pose (the joint origins other
than the root's own, which is often a ground-level reference node, and the end sites; for a
T-pose this is the height or the arm span). The unit is the one of metre, centimetre,
millimetre, inch, and CMU ASF unit (inch × 0.45, used by the cgspeed CMU conversions) that
makes this size closest (by ratio) to 1.7 m. ``Motion.info`` records ``length_unit_m`` and, in
``units``, how it was decided.

Frame rate: ``rate_hz = 1 / Frame Time``, rounded to the nearest integer when within 1e-3
(relative) of it, since files store the frame time to a few digits only (Bandai-Namco's
``0.0333333`` gives 30.0 Hz).
"""

from __future__ import annotations

import re
import warnings
from collections import Counter
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from .errors import MocapParseError
from .motion import (
    ROTATIONS,
    TRANSLATIONS,
    Y_UP_TO_Z_UP,
    FloatArray,
    Motion,
    Skeleton,
    forward_kinematics,
    motion_from_values,
)
from .text import NUMBER, numbers, read_lines

__all__ = ['infer_length_unit', 'read_bvh', 'write_bvh']

#: BVH channel names (lower case) → motion-model channel kinds.
_CHANNEL_KINDS = {
    'xposition': 'tx',
    'yposition': 'ty',
    'zposition': 'tz',
    'xrotation': 'rx',
    'yrotation': 'ry',
    'zrotation': 'rz',
}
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


@dataclass
class _Joint:
    """A ROOT or JOINT entry while parsing (lengths in file units)."""

    name: str
    parent: int
    line: int
    offset: FloatArray | None = None
    channels: tuple[str, ...] | None = None
    end: FloatArray | None = None
    children: list[int] = field(default_factory=list)


def _parse_hierarchy(path: Path, lines: list[str]) -> tuple[list[_Joint], int]:
    """Parse the HIERARCHY section.

    Returns:
        The joints in file order and the index of the ``MOTION`` line in ``lines``.
    """
    joints: list[_Joint] = []
    # Open blocks: (kind, joint index, line of the block's keyword); kind 'joint' or 'end'.
    stack: list[tuple[str, int, int]] = []
    pending: tuple[str, int, int] | None = None
    seen_header = False
    names: dict[str, int] = {}

    def fail(lineno: int, message: str) -> MocapParseError:
        return MocapParseError(path, f'line {lineno}', message)

    def opener(block: tuple[str, int, int]) -> str:
        kind, j, opened = block
        what = f'JOINT {joints[j].name}' if kind == 'joint' else 'End Site'
        return f'{what} (line {opened})'

    for index, line in enumerate(lines):
        lineno = index + 1
        tokens = line.split()
        if not tokens:
            continue
        keyword = tokens[0].upper()
        if not seen_header:
            if keyword != 'HIERARCHY' or len(tokens) != 1:
                raise fail(lineno, f"expected 'HIERARCHY', got {line.strip()!r}")
            seen_header = True
            continue
        if keyword == 'MOTION':
            if pending is not None:
                raise fail(lineno, f"expected '{{' after {opener(pending)}, got 'MOTION'")
            if stack:
                kind, j, opened = stack[-1]
                what = f'JOINT {joints[j].name}' if kind == 'joint' else 'End Site'
                raise fail(
                    lineno, f"expected '}}' closing {what} (opened at line {opened}), got 'MOTION'"
                )
            if not joints:
                raise fail(lineno, "expected 'ROOT <name>' before 'MOTION'")
            if len(tokens) != 1:
                raise fail(lineno, f"expected 'MOTION', got {line.strip()!r}")
            return joints, index
        opens_inline = (
            len(tokens) > 1 and tokens[-1] == '{' and keyword in ('ROOT', 'JOINT', 'END')
        )
        if opens_inline:
            tokens = tokens[:-1]
        if pending is not None and keyword != '{':
            raise fail(lineno, f"expected '{{' after {opener(pending)}, got {line.strip()!r}")
        if keyword in ('ROOT', 'JOINT'):
            if len(tokens) < 2:
                raise fail(lineno, f"expected '{tokens[0]} <name>', got {line.strip()!r}")
            name = ' '.join(tokens[1:])
            if keyword == 'ROOT':
                if joints:
                    raise fail(lineno, 'expected one ROOT per file, got a second ROOT')
                parent = -1
            else:
                if not stack or stack[-1][0] != 'joint':
                    raise fail(lineno, "expected 'JOINT' inside a ROOT or JOINT block")
                parent = stack[-1][1]
            if name in names:
                raise fail(
                    lineno,
                    f'expected unique joint names, {name!r} is also at line '
                    f'{joints[names[name]].line}',
                )
            names[name] = len(joints)
            joints.append(_Joint(name=name, parent=parent, line=lineno))
            if parent >= 0:
                joints[parent].children.append(len(joints) - 1)
            pending = ('joint', len(joints) - 1, lineno)
        elif keyword == 'END':
            if len(tokens) != 2 or tokens[1].upper() != 'SITE':
                raise fail(lineno, f"expected 'End Site', got {line.strip()!r}")
            if not stack or stack[-1][0] != 'joint':
                raise fail(lineno, "expected 'End Site' inside a JOINT block")
            pending = ('end', stack[-1][1], lineno)
        elif keyword == '{':
            if len(tokens) != 1:
                raise fail(lineno, f"expected '{{' alone on its line, got {line.strip()!r}")
            if pending is None:
                raise fail(lineno, "expected ROOT, JOINT or End Site before '{', got '{'")
            stack.append(pending)
            pending = None
        elif keyword == '}':
            if len(tokens) != 1:
                raise fail(lineno, f"expected '}}' alone on its line, got {line.strip()!r}")
            if not stack:
                raise fail(
                    lineno, "expected 'MOTION' after the hierarchy, got '}' (no open block)"
                )
            kind, j, opened = stack.pop()
            joint = joints[j]
            if kind == 'joint':
                if joint.offset is None:
                    raise fail(lineno, f'expected an OFFSET in JOINT {joint.name} (line {opened})')
                if joint.channels is None:
                    raise fail(lineno, f'expected CHANNELS in JOINT {joint.name} (line {opened})')
            elif joint.end is None:
                raise fail(lineno, f'expected an OFFSET in the End Site at line {opened}')
        elif keyword == 'OFFSET':
            if not stack:
                raise fail(lineno, 'expected OFFSET inside a block')
            offset = numbers(path, lineno, tokens[1:], 3, "'OFFSET x y z'")
            kind, j, _ = stack[-1]
            joint = joints[j]
            if kind == 'joint':
                if joint.offset is not None:
                    raise fail(lineno, f'expected one OFFSET in JOINT {joint.name}, got a second')
                joint.offset = offset
            elif joint.end is None:
                joint.end = offset
            else:
                raise fail(lineno, 'expected one OFFSET in an End Site, got a second')
        elif keyword == 'CHANNELS':
            if not stack or stack[-1][0] != 'joint':
                raise fail(lineno, 'expected CHANNELS inside a ROOT or JOINT block')
            joint = joints[stack[-1][1]]
            if joint.channels is not None:
                raise fail(lineno, f'expected one CHANNELS line in JOINT {joint.name}')
            if len(tokens) < 2 or not (tokens[1].isascii() and tokens[1].isdigit()):
                raise fail(lineno, f"expected 'CHANNELS <count> <names>', got {line.strip()!r}")
            count = int(tokens[1])
            given = tokens[2:]
            if len(given) != count:
                raise fail(
                    lineno,
                    f'expected {count} channel names after CHANNELS {count}, '
                    f'got {len(given)}: {" ".join(given)!r}',
                )
            kinds = []
            for name in given:
                kind_name = _CHANNEL_KINDS.get(name.lower())
                if kind_name is None:
                    raise fail(
                        lineno, f'expected a channel name (Xposition ... Zrotation), got {name!r}'
                    )
                kinds.append(kind_name)
            if len(set(kinds)) != len(kinds):
                raise fail(lineno, f'expected each channel once, got {" ".join(given)!r}')
            joint.channels = tuple(kinds)
        else:
            raise fail(
                lineno,
                'expected ROOT, JOINT, End Site, OFFSET, CHANNELS, braces or MOTION, '
                f'got {line.strip()!r}',
            )
        if opens_inline:
            assert pending is not None
            stack.append(pending)
            pending = None
    if not seen_header:
        raise MocapParseError(path, f'line {len(lines)}', "expected 'HIERARCHY', got end of file")
    if stack or pending is not None:
        raise MocapParseError(
            path, f'line {len(lines)}', "expected '}' closing the hierarchy, got end of file"
        )
    raise MocapParseError(path, f'line {len(lines)}', "expected 'MOTION', got end of file")


def _header_value(path: Path, lines: list[str], start: int, key: str) -> tuple[str, int]:
    """The value of the ``<key>: value`` line at or after ``start`` (skipping blank lines)."""
    index = start
    while index < len(lines) and not lines[index].strip():
        index += 1
    if index == len(lines):
        raise MocapParseError(path, f'line {len(lines)}', f"expected '{key}:', got end of file")
    line = lines[index]
    name, colon, value = line.partition(':')
    if not colon or ' '.join(name.split()).lower() != key.lower():
        raise MocapParseError(
            path, f'line {index + 1}', f"expected '{key}:', got {line.strip()!r}"
        )
    return value.strip(), index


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


def _frame_rate(frame_time: float) -> tuple[float, bool]:
    """``1 / frame_time`` [Hz], rounded to an integer when within 1e-3 (relative) of it."""
    rate = 1.0 / frame_time
    nearest = round(rate)
    if nearest > 0 and abs(rate - nearest) <= 1e-3 * rate:
        return float(nearest), True
    return rate, False


def _bad_value(path: Path, lines: list[str], data_rows: list[int], width: int) -> None:
    """Raise the error for the first frame line that is not ``width`` finite numbers."""
    for frame, index in enumerate(data_rows):
        tokens = lines[index].split()
        where = f'line {index + 1}'
        if len(tokens) != width:
            raise MocapParseError(
                path, where, f'expected {width} values on frame {frame + 1}, got {len(tokens)}'
            )
        for column, token in enumerate(tokens):
            if not NUMBER.fullmatch(token):
                raise MocapParseError(
                    path,
                    where,
                    f'expected a number as value {column + 1} of frame {frame + 1}, got {token!r}',
                )
            if not np.isfinite(float(token)):
                raise MocapParseError(
                    path,
                    where,
                    f'expected a finite number as value {column + 1} of frame '
                    f'{frame + 1}, got {token!r}',
                )


def _read_frames(
    path: Path, lines: list[str], start: int, frames: int, frames_line: int, width: int
) -> FloatArray:
    """The ``(frames, width)`` frame values of the lines from ``start`` on (bulk parse)."""
    data_rows = [i for i in range(start, len(lines)) if lines[i] and not lines[i].isspace()]
    if width == 0:
        data_rows = []
    if len(data_rows) > frames:
        extra = data_rows[frames]
        raise MocapParseError(
            path,
            f'line {extra + 1}',
            f'expected {frames} frame lines (Frames: at line '
            f'{frames_line}), got more: {lines[extra].strip()[:40]!r}',
        )
    block = [lines[i] for i in data_rows]
    values: FloatArray | None = None
    if width == 0:
        values = np.zeros((frames, 0))
    elif not block:
        values = np.zeros((0, width))
    else:
        try:
            with warnings.catch_warnings():
                warnings.simplefilter('ignore')
                loaded = np.loadtxt(block, dtype=np.float64, comments=None, ndmin=2)
            if loaded.shape == (len(block), width) and np.all(np.isfinite(loaded)):
                values = loaded
        except ValueError:
            pass
        if values is None:
            _bad_value(path, lines, data_rows, width)
            raise MocapParseError(
                path, f'line {start + 1}', f'expected {width} numbers per frame line'
            )
    if len(values) < frames:
        last = data_rows[-1] + 1 if data_rows else start
        raise MocapParseError(
            path,
            f'line {last + 1}',
            f'expected {frames} frames (Frames: at line {frames_line}), '
            f'got {len(values)}: the file is truncated',
        )
    return values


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
