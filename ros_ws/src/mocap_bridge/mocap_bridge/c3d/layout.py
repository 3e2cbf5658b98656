"""The file structure checked before ezc3d sees it (ezc3d aborts the process on some damaged
files), and the load into raw arrays."""

from __future__ import annotations

import math
import struct
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import ezc3d
import numpy as np
import numpy.typing as npt

from mocap_bridge.errors import MocapParseError
from mocap_bridge.motion import FloatArray

from .markers import UNIT_SCALE

BoolArray = npt.NDArray[np.bool_]

_MODEL_GROUPS = ('ANGLES', 'FORCES', 'MOMENTS', 'POWERS', 'MODELED_MARKERS', 'REACTIONS')
_PROCESSORS = {84: 'intel', 85: 'dec', 86: 'mips'}


@dataclass(frozen=True)
class _Layout:
    """What the C3D header says, read before ezc3d touches the file."""

    processor: str
    points: int  # 3D points per frame
    analog_samples: int  # analog samples per frame, all channels
    first_frame: int  # 1-based, as in the file
    last_frame: int
    file_size: int  # [bytes]

    @property
    def declared_frames(self) -> int:
        return max(0, self.last_frame - self.first_frame + 1)


def _check_layout(source: str) -> _Layout:
    """Check the header and the parameter records' structure; raise MocapParseError if bad.

    Only the structure is checked (record lengths, types, dimensions, group references): the
    values are read by ezc3d. A record structure that would make a reader step outside a
    record is exactly what crashes ezc3d 1.7.2.
    """
    try:
        with open(source, 'rb') as stream:
            header = stream.read(512)
            stream.seek(0, 2)
            size = stream.tell()
            if len(header) < 512:
                raise MocapParseError(
                    source, 'header', f'not a C3D file: {size} bytes, shorter than the header'
                )
            if header[1] != 0x50:
                raise MocapParseError(
                    source, 'header', f'not a C3D file: byte 2 is 0x{header[1]:02x}, expected 0x50'
                )
            block = header[0]
            start = (block - 1) * 512
            if block < 2 or start + 4 > size:
                raise MocapParseError(
                    source, 'header', f'parameter section at block {block} is outside the file'
                )
            stream.seek(start)
            section = stream.read(255 * 512)
    except OSError as exc:
        raise MocapParseError(source, 'file', f'cannot read: {exc.strerror or exc}') from None
    processor = _PROCESSORS.get(section[3])
    if processor is None:
        raise MocapParseError(
            source, 'parameter section', f'unknown processor type {section[3]} (expected 84-86)'
        )
    endian = '>' if processor == 'mips' else '<'
    points, analog_samples, first, last = struct.unpack_from(endian + 'HHHH', header, 2)
    problem = _parameter_problem(section, endian)
    if problem:
        raise MocapParseError(source, 'parameter section', f'corrupt: {problem}')
    return _Layout(processor, points, analog_samples, first, last, size)


def _parameter_problem(section: bytes, endian: str) -> str:
    """Describe the first fault of a parameter section that would trip ezc3d, or '' if none.

    Args:
        section: the parameter section from its first byte (up to 255 blocks).
        endian: ``'<'`` or ``'>'``, the byte order of 16-bit words.

    Checks that every record lies inside the section and inside its own length, that data
    types and dimensions are valid, that group ids and names are unique and every parameter's
    group exists, and that ``ANALOG:SCALE`` and ``ANALOG:OFFSET`` exist when
    ``ANALOG:USED > 0``. Each of these faults crashed ezc3d 1.7.2 (segfault) in fuzzing.
    """
    end = len(section)
    pos = 4
    groups: dict[int, bytes] = {}
    params: list[tuple[int, bytes, int, int, int]] = []  # group id, name, pos, type, data
    while pos + 2 <= end:
        name_len, group_id = struct.unpack_from('bb', section, pos)
        if name_len == 0 or group_id == 0:
            break
        if name_len == -128 or group_id == -128:  # abs() overflows in a signed byte
            return f'record at byte {pos} has name length or group id -128'
        name_len = abs(name_len)
        name = section[pos + 2 : pos + 2 + name_len].upper()
        at = pos + 2 + name_len
        if at + 2 > end:
            return f'record at byte {pos} runs past the section'
        step = struct.unpack_from(endian + 'h', section, at)[0]
        if step < 0 or at + step > end:
            return f'record {name!r} at byte {pos} points outside the section'
        stop = at + step if step else end
        body = at + 2
        if group_id > 0:
            if body + 2 > stop:
                return f'parameter {name!r} at byte {pos} is too short'
            kind = struct.unpack_from('b', section, body)[0]
            ndim = section[body + 1]
            if kind not in (-1, 1, 2, 4):
                return f'parameter {name!r} at byte {pos} has data type {kind}'
            if ndim > 7 or (kind == -1 and ndim == 0) or body + 2 + ndim > stop:
                return f'parameter {name!r} at byte {pos} has bad dimensions'
            count = abs(kind)
            for dim in section[body + 2 : body + 2 + ndim]:
                count *= dim
            data = body + 2 + ndim
            text = data + count
            if text + 1 > stop or text + 1 + section[text] > stop:
                return f'parameter {name!r} at byte {pos} is longer than its record'
            if section[text] > 127:  # ezc3d reads the description length as a signed byte
                return f'parameter {name!r} at byte {pos} has a description length > 127'
            params.append((group_id, name, pos, kind if count else 0, data))
        else:
            if body + 1 > stop or body + 1 + section[body] > stop:
                return f'group {name!r} at byte {pos} is longer than its record'
            if section[body] > 127:
                return f'group {name!r} at byte {pos} has a description length > 127'
            if -group_id in groups or name in groups.values():
                return f'group {name!r} (id {-group_id}) defined twice'
            groups[-group_id] = name
        if step == 0:
            break
        pos = stop
    found: dict[tuple[bytes, bytes], tuple[int, int]] = {}
    for group_id, name, pos, kind, data in params:
        if group_id not in groups:
            return f'parameter {name!r} at byte {pos} belongs to no group (id {group_id})'
        key = (groups[group_id], name)
        if key in found:
            return f'parameter {name!r} defined twice in group {groups[group_id]!r}'
        found[key] = (kind, data)
    if b'POINT' not in groups.values():
        return 'no POINT group'
    kind, data = found.get((b'ANALOG', b'USED'), (0, 0))
    analogs = 0
    if kind == 1:
        analogs = section[data]
    elif kind == 2:
        analogs = struct.unpack_from(endian + 'h', section, data)[0]
    if analogs > 0:
        for name in (b'SCALE', b'OFFSET'):
            if (b'ANALOG', name) not in found:
                return f'ANALOG:USED is {analogs} but ANALOG:{name.decode()} is missing'
    return ''


@dataclass(frozen=True)
class _Raw:
    """The parts of an ezc3d read that the reader uses, checked."""

    points: FloatArray  # (3, P, N) in file units
    residuals: FloatArray  # (P, N), negative = invalid
    labels: tuple[str, ...]
    model_names: set[str]
    frames: int
    rate_hz: float
    units: str
    scale_to_m: float
    analog_channels: int
    analog_rate_hz: float
    actual_start_field: int | None
    actual_end_field: int | None
    notes: tuple[str, ...]


def _load(source: str, layout: _Layout) -> _Raw:
    """Read the file with ezc3d and pull out points, labels, rate and units."""
    try:
        c3d = ezc3d.c3d(source)
        header = c3d['header']
        params = c3d['parameters']
        data = c3d['data']
        points = np.asarray(data['points'], dtype=np.float64)
        residuals = np.asarray(data['meta_points']['residuals'], dtype=np.float64)
        analog_shape = tuple(np.shape(data['analogs']))
        header_rate = float(header['points']['frame_rate'])
        analog_channels = int(header['analogs']['size'])
        analog_rate = float(header['analogs']['frame_rate'])
    except MemoryError:
        raise MocapParseError(source, 'data block', 'ezc3d ran out of memory') from None
    except Exception as exc:  # noqa: BLE001 - ezc3d raises OSError, RuntimeError, ...
        text = str(exc).strip() or type(exc).__name__
        lower = text.lower()
        where = 'data block'
        if 'parameter' in lower:
            where = 'parameter section'
        elif 'header' in lower or 'processor' in lower:
            where = 'header'
        raise MocapParseError(source, where, f'ezc3d cannot read the file: {text}') from None
    notes: list[str] = []
    point_group = params['POINT'] if 'POINT' in params else {}
    if points.ndim != 3 or points.shape[0] < 3:
        raise MocapParseError(source, 'data block', f'unexpected point array shape {points.shape}')
    count, frames = points.shape[1], points.shape[2]
    declared = layout.declared_frames
    if frames == 0 or declared == 0:
        detail = f'; the header declares {declared} ({layout.first_frame}..{layout.last_frame})'
        if declared:
            detail += f': truncated ({layout.file_size} bytes)?'
        raise MocapParseError(source, 'data block', f'the file holds no frames{detail}')
    if frames < declared:
        raise MocapParseError(
            source,
            'data block',
            f'file truncated: the header declares {declared} frames '
            f'({layout.first_frame}..{layout.last_frame}) but the {layout.file_size}-byte '
            f'file holds only {frames} complete frames',
        )
    if count != layout.points:
        raise MocapParseError(
            source,
            'parameter section',
            f'POINT:USED gives {count} points per frame but the header says {layout.points}',
        )
    samples = 0
    if len(analog_shape) == 3 and analog_shape[1] > 0:
        samples = analog_shape[1] * (analog_shape[2] // frames)
        if analog_shape[2] % frames:
            samples = -1
    if samples != layout.analog_samples:
        raise MocapParseError(
            source,
            'parameter section',
            f'ANALOG:USED and ANALOG:RATE give {samples} analog samples per frame but the '
            f'header says {layout.analog_samples}',
        )
    if frames > declared and layout.last_frame < 0xFFFF:
        notes.append(
            f'the data block holds {frames} frames but the header declares {declared}; '
            'the frames after the declared last one are ignored'
        )
        frames = declared
        points = points[:, :, :frames]
    if residuals.shape[:2] != (1, count) or residuals.shape[2] < frames:
        residuals = np.zeros((1, count, frames))
    residuals = residuals[:, :, :frames]
    if not (math.isfinite(header_rate) and header_rate > 0.0):
        raise MocapParseError(source, 'header', f'frame rate must be > 0 [Hz], got {header_rate}')
    param_rate = _number(point_group, 'RATE')
    if param_rate is not None:
        if not (math.isfinite(param_rate) and param_rate > 0.0):
            raise MocapParseError(source, 'POINT:RATE', f'must be > 0 [Hz], got {param_rate}')
        if not math.isclose(param_rate, header_rate, rel_tol=1e-6):
            notes.append(
                f'POINT:RATE {param_rate:g} Hz differs from the header rate {header_rate:g} Hz; '
                'the header rate is used'
            )
    units_value = _strings(point_group, 'UNITS')
    units = units_value[0].strip().lower() if units_value and units_value[0].strip() else ''
    if not units:
        units = 'mm'
        notes.append('POINT:UNITS missing: millimetres assumed')
    if units not in UNIT_SCALE:
        raise MocapParseError(
            source, 'POINT:UNITS', f'unknown length unit {units!r} (expected {sorted(UNIT_SCALE)})'
        )
    labels = list(_strings(point_group, 'LABELS'))
    more = 2
    while f'LABELS{more}' in point_group:
        labels.extend(_strings(point_group, f'LABELS{more}'))
        more += 1
    if len(labels) < count:
        notes.append(f'POINT:LABELS names {len(labels)} of {count} points; the rest are ignored')
    labels = [str(label).strip() for label in labels[:count]]
    model_names: set[str] = set()
    for group in (*_MODEL_GROUPS, *_strings(point_group, 'TYPE_GROUPS')):
        model_names.update(name.strip() for name in _strings(point_group, group.strip()))
    trial = params['TRIAL'] if 'TRIAL' in params else {}
    return _Raw(
        points=points[:3],
        residuals=residuals[0],
        labels=tuple(labels),
        model_names=model_names,
        frames=frames,
        rate_hz=header_rate,
        units=units,
        scale_to_m=UNIT_SCALE[units],
        analog_channels=analog_channels,
        analog_rate_hz=analog_rate if analog_channels else 0.0,
        actual_start_field=_field(trial, 'ACTUAL_START_FIELD'),
        actual_end_field=_field(trial, 'ACTUAL_END_FIELD'),
        notes=tuple(notes),
    )


def _value(group: Mapping[str, Any], name: str) -> Any:
    entry = group.get(name) if isinstance(group, Mapping) else None
    return entry.get('value') if isinstance(entry, Mapping) else None


def _number(group: Mapping[str, Any], name: str) -> float | None:
    """The first element of a numeric parameter, or None if absent or not numeric."""
    value = _value(group, name)
    if isinstance(value, np.ndarray) and value.size and value.dtype.kind in 'iuf':
        return float(value.flat[0])
    return None


def _strings(group: Mapping[str, Any], name: str) -> list[str]:
    """A character parameter as a list of strings ([] if absent or not characters)."""
    value = _value(group, name)
    if isinstance(value, list) and all(isinstance(v, str) for v in value):
        return list(value)
    return []


def _field(group: Mapping[str, Any], name: str) -> int | None:
    """A TRIAL field number stored as two 16-bit words (low, high)."""
    value = _value(group, name)
    if isinstance(value, np.ndarray) and value.size >= 1 and value.dtype.kind in 'iu':
        words = [int(v) & 0xFFFF for v in value.flat[:2]]
        return words[0] + (words[1] << 16 if len(words) > 1 else 0)
    return None
