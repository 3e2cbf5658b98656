"""Read a C3D marker file into the motion model: markers, gaps, segment frames, joint angles.

The file format is read by `ezc3d <https://github.com/pyomeca/ezc3d>`_; this module adds what
a marker file does not hold: which points are markers, where markers are missing, segment
frames built from the markers, a skeleton fitted to them and joint-angle channel values.

Markers
    Labels ``Subject:NAME`` lose their subject prefix (``Bastian:LFHD`` -> ``LFHD``). Points
    labelled ``*12`` (unlabelled) and model outputs stored as points (the names listed in
    ``POINT:ANGLES``, ``FORCES``, ``MOMENTS``, ``POWERS``, ``MODELED_MARKERS`` or any group named
    in ``POINT:TYPE_GROUPS``, and Plug-in Gait segment axes ``PELO PELA PELL PELP`` ... i.e. any
    4-letter stem with all of ``O A L P``) are ignored; every other labelled point is kept in
    ``Motion.markers`` [m]. Two marker sets are recognised (:data:`MARKER_SETS`): the Vicon/CMU
    41-marker set of HDM05 and CMU (pelvis ``LFWT RFWT LBWT RBWT``) and Vicon Plug-in Gait
    (pelvis ``LASI RASI LPSI RPSI``); their upper-body markers are the same.

Gaps
    A marker is missing on a frame when its residual is negative (C3D's "invalid"), its
    coordinates are all exactly zero, or any is NaN/inf. Gaps of at most
    ``round(max_gap_s · rate)`` frames with valid frames on both sides are filled by a cubic
    spline through the valid samples around the gap (on the markers here, C2 splines fill a
    6-frame gap with a median error of 0.3 mm, 2.5 times smaller than PCHIP's). Longer gaps,
    and gaps touching the first or last frame (there is nothing to interpolate from on one
    side; holding the nearest sample would invent a standing-still marker), are left NaN and
    reported ``filled=False``. Every gap is in ``Motion.gaps``.

Segment frames
    Built per frame from the (filled) markers, in the z-up world frame of the file [m]. Every
    segment frame has **x forward, y left, z up in the anatomical standing pose** (arms hanging,
    palms forward), like ROS's base frames, so all joint angles are zero in that pose; the limb
    segments therefore point along their **-z** axis, from the proximal to the distal joint::

        every segment, standing           left arm from the front: x towards you, and the
                                          subject's left (y) on your right
              z (up)
              |   y (left)                   z        o xSHO  upper-arm origin
              |  /                           ^        |
              | /                            |        o xELB  forearm origin, upper-arm tip
              |/                             +--> y   |
              +------> x (forward)                    o W     hand origin, forearm tip
                                                      |       W = (xWRA + xWRB)/2
                                                      o xFIN  hand tip

    * **pelvis** (root): origin = centroid of the four pelvis markers (``LFWT RFWT LBWT RBWT``
      or ``LASI RASI LPSI RPSI``); y = left pair mean - right pair mean; x = front pair mean -
      back pair mean, made orthogonal to y; z = x × y. Tip: the thorax origin.
    * **thorax**: origin = (T10 + STRN)/2 (lower thorax); z = (C7 + CLAV)/2 - origin (up);
      x = (CLAV + STRN)/2 - (C7 + T10)/2 (back to front) orthogonal to z; y = z × x.
      Tip: the neck, (C7 + CLAV)/2.
    * **head**: origin = centroid of LFHD RFHD LBHD RBHD; y = left - right markers; x = front -
      back markers orthogonal to y; z = x × y. Tip: the forehead, (LFHD + RFHD)/2.
    * **upper arm**: origin = shoulder ~ xSHO; z = xSHO - xELB (elbow to shoulder); y = normal
      of the plane shoulder-elbow-wrist (z × forearm direction: the elbow flexion axis, pointing
      left for both arms). That plane is undefined when the elbow is straight, so below 15
      degrees of elbow angle (:data:`ELBOW_PLANE_BLEND`) y turns smoothly towards the
      forearm's wrist-bar axis (see below), reaching it at 5 degrees: then the upper arm's roll
      about its length follows the forearm's pronation. x = y × z. Tip: the elbow.
    * **forearm**: origin = elbow ~ xELB; z = xELB - W (wrist centre to elbow) with
      W = (xWRA + xWRB)/2; y = the wrist bar, ulnar to radial (``LWRA - LWRB`` on the left,
      ``RWRB - RWRA`` on the right: lateral in the anatomical pose, i.e. left), orthogonal to z;
      x = y × z. Tip: the wrist centre W.
    * **hand**: origin = W; z = W - xFIN; y = the wrist bar as for the forearm, orthogonal to z;
      x = y × z. Tip: xFIN.

    Joint centres are **estimates from surface markers**: the shoulder is the acromion marker
    (the glenohumeral centre is some 5 cm below it), the elbow is the lateral epicondyle marker
    and the wrist is the middle of the wrist bar; no subject measurements are used.

Skeleton and values
    Segments ``pelvis -> thorax -> head`` and ``thorax -> x_upperarm -> x_forearm -> x_hand``.
    Rest rotations are identity; ``offsets`` are the medians over valid frames of each child's
    origin in its parent's frame (the root's offset is zero: its translation channels hold its
    world position); ``ends`` are the medians of the tips in the segment frame. Channels: the
    pelvis ``tx ty tz rz ry rx``, every other segment ``rz ry rx`` (intrinsic Z-Y'-X'', scipy
    ``'ZYX'``), the rotation relative to the parent. Angles are made continuous over time
    (unwrapped, and through the Z-Y-X singularity by switching to the equivalent triple
    ``(a + pi, pi - b, c + pi)`` when that one is nearer the previous frame). So
    :func:`~mocap_bridge.motion.forward_kinematics` of ``values`` reproduces ``rotations``
    exactly and ``positions`` approximately (the joint centres move a little in the parent frame).

    A segment whose markers are missing (in an unfilled gap) on a frame has NaN pose there; its
    channel values are NaN on frames where it or its parent has no pose (give
    ``forward_kinematics`` the rows without NaN: scipy refuses NaN rotations).

Errors
    :class:`~mocap_bridge.errors.MocapParseError` (``<file>:<where>: <what>``) for a file that is
    not C3D, truncated, corrupt, has no frames, a non-positive rate or unknown units; its
    subclass :class:`~mocap_bridge.errors.MarkerGapError` when a marker that a segment needs is
    absent or missing on every frame. ezc3d 1.7.2 crashes the process (segfault) on some corrupt
    parameter sections, and on a truncated file it silently returns the complete frames and
    rewrites its header fields to match. So before ezc3d sees the file, the header and the
    parameter records' structure are checked here (:func:`_parameter_problem`); afterwards the
    frame, point and analog-sample counts ezc3d found are checked against the file's header.
"""

from __future__ import annotations

import math
import struct
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import ezc3d
import numpy as np
import numpy.typing as npt
from scipy.interpolate import CubicSpline
from scipy.spatial.transform import Rotation

from .errors import MarkerGapError, MocapParseError
from .motion import FloatArray, Gap, Motion, Skeleton

BoolArray = npt.NDArray[np.bool_]


@dataclass(frozen=True)
class MarkerSet:
    """A known marker placement protocol.

    Attributes:
        name: short name (the ``marker_set`` argument of :func:`read_c3d`).
        title: human-readable name.
        pelvis: the pelvis markers: left front, right front, left back, right back.
        markers: every marker of the protocol.
    """

    name: str
    title: str
    pelvis: tuple[str, str, str, str]
    markers: tuple[str, ...]


_HEAD = ('LFHD', 'RFHD', 'LBHD', 'RBHD')
_THORAX = ('C7', 'T10', 'CLAV', 'STRN')

#: The marker sets :func:`read_c3d` recognises, by name.
MARKER_SETS: dict[str, MarkerSet] = {
    'cmu41': MarkerSet(
        name='cmu41',
        title='Vicon/CMU 41-marker set (HDM05, CMU)',
        pelvis=('LFWT', 'RFWT', 'LBWT', 'RBWT'),
        markers=tuple(
            'LFHD RFHD LBHD RBHD C7 T10 CLAV STRN RBAC '
            'LSHO LUPA LELB LFRM LWRA LWRB LFIN RSHO RUPA RELB RFRM RWRA RWRB RFIN '
            'LFWT RFWT LBWT RBWT LTHI LKNE LSHN LANK LHEE LTOE LMT5 '
            'RTHI RKNE RSHN RANK RHEE RTOE RMT5'.split()
        ),
    ),
    'plugin_gait': MarkerSet(
        name='plugin_gait',
        title='Vicon Plug-in Gait full body',
        pelvis=('LASI', 'RASI', 'LPSI', 'RPSI'),
        markers=tuple(
            'LFHD RFHD LBHD RBHD C7 T10 CLAV STRN RBAK '
            'LSHO LUPA LELB LFRM LWRA LWRB LFIN RSHO RUPA RELB RFRM RWRA RWRB RFIN '
            'LASI RASI LPSI RPSI LTHI LKNE LTIB LANK LHEE LTOE '
            'RTHI RKNE RTIB RANK RHEE RTOE'.split()
        ),
    ),
}

#: Segment names, parents before children.
SEGMENTS = (
    'pelvis',
    'thorax',
    'head',
    'l_upperarm',
    'l_forearm',
    'l_hand',
    'r_upperarm',
    'r_forearm',
    'r_hand',
)
#: Parent index of each segment in :data:`SEGMENTS`.
PARENTS = (-1, 0, 1, 1, 3, 4, 1, 6, 7)
ROOT_CHANNELS = ('tx', 'ty', 'tz', 'rz', 'ry', 'rx')
JOINT_CHANNELS = ('rz', 'ry', 'rx')
EULER_SEQUENCE = 'ZYX'

#: Elbow angles [rad] between which the upper-arm y axis turns from the wrist bar (below) to
#: the shoulder-elbow-wrist plane normal (above).
ELBOW_PLANE_BLEND = (math.radians(5.0), math.radians(15.0))

UNIT_SCALE = {'mm': 1e-3, 'cm': 1e-2, 'dm': 1e-1, 'm': 1.0, 'in': 0.0254}
_MODEL_GROUPS = ('ANGLES', 'FORCES', 'MOMENTS', 'POWERS', 'MODELED_MARKERS', 'REACTIONS')
_MIN_LENGTH = 1e-6  # [m] shorter vectors do not define a direction
_MIN_SINE = 1e-3  # a secondary axis this close to parallel to the primary defines no frame
_PROCESSORS = {84: 'intel', 85: 'dec', 86: 'mips'}


def segment_markers(marker_set: MarkerSet) -> dict[str, tuple[str, ...]]:
    """The markers each segment frame is built from, by segment name."""
    needs: dict[str, tuple[str, ...]] = {
        'pelvis': marker_set.pelvis,
        'thorax': _THORAX,
        'head': _HEAD,
    }
    for side, s in (('l', 'L'), ('r', 'R')):
        needs[f'{side}_upperarm'] = (f'{s}SHO', f'{s}ELB', f'{s}WRA', f'{s}WRB')
        needs[f'{side}_forearm'] = (f'{s}ELB', f'{s}WRA', f'{s}WRB')
        needs[f'{side}_hand'] = (f'{s}WRA', f'{s}WRB', f'{s}FIN')
    return needs


def read_c3d(path: str | Path, *, max_gap_s: float = 0.1, marker_set: str | None = None) -> Motion:
    """Read a C3D marker file.

    Args:
        path: the ``.c3d`` file.
        max_gap_s: longest marker gap filled by interpolation [s]; 0 fills nothing,
            ``math.inf`` every interior gap.
        marker_set: a key of :data:`MARKER_SETS`, or None to recognise it from the labels.

    Returns:
        The motion (format ``'c3d'``): segment poses built from the markers, a skeleton fitted
        to them, channel values, markers [m, z up] after gap filling, every gap, and ``info``
        (units, rate, header frame fields, marker set, subject prefix, analog channels, notes).

    Raises:
        MocapParseError: not a C3D file, truncated or corrupt, no frames, rate not positive,
            unknown units.
        MarkerGapError: a marker a segment needs is absent or missing on every frame, or a
            segment has no frame with all its markers.
        ValueError: ``max_gap_s`` negative or ``marker_set`` unknown.
    """
    if not max_gap_s >= 0.0:
        raise ValueError(f'max_gap_s must be >= 0 [s], got {max_gap_s}')
    if marker_set is not None and marker_set not in MARKER_SETS:
        raise ValueError(
            f'marker_set must be one of {sorted(MARKER_SETS)} or None, got {marker_set!r}'
        )
    source = str(path)
    layout = _check_layout(source)
    raw = _load(source, layout)
    notes = list(raw.notes)
    pool = _classify_points(raw.labels, raw.model_names)
    if not pool.markers:
        raise MarkerGapError(source, 'marker set', 'the file has no labelled markers')
    chosen = _choose_marker_set(source, pool, marker_set)
    needs = segment_markers(chosen)
    scale = raw.scale_to_m
    max_frames = round(min(max_gap_s * raw.rate_hz, float(raw.frames)))  # max_gap_s may be inf
    markers: dict[str, FloatArray] = {}
    gaps: list[Gap] = []
    for name, index in pool.markers.items():
        xyz = raw.points[:, index, :].T * scale
        missing = ~np.all(np.isfinite(xyz), axis=1) | np.all(xyz == 0.0, axis=1)
        missing |= raw.residuals[index] < 0.0
        filled, found = _fill_gaps(name, xyz, missing, max_frames)
        markers[name] = filled
        gaps.extend(found)
    _check_needed(source, needs, pool, markers)
    frames = _build_frames(markers, chosen)
    for seg, frame in frames.items():
        if not frame.valid.any():
            raise MarkerGapError(
                source,
                f'segment {seg}',
                f'no frame has all of {", ".join(needs[seg])} present (or they are degenerate)',
            )
    skeleton, values, positions, rotations = _fit_skeleton(frames)
    info: dict[str, object] = {
        'units': raw.units,
        'rate_hz': raw.rate_hz,
        'frames': raw.frames,
        'first_frame': layout.first_frame,
        'last_frame': layout.last_frame,
        'header_frames': layout.declared_frames,
    }
    if raw.actual_end_field is not None:
        info['actual_end_field'] = raw.actual_end_field
        if raw.actual_start_field is not None:
            span = raw.actual_end_field - raw.actual_start_field + 1
            if span != raw.frames:
                notes.append(
                    f'TRIAL:ACTUAL_START_FIELD..ACTUAL_END_FIELD = {raw.actual_start_field}..'
                    f'{raw.actual_end_field} ({span} frames) disagrees with the data, which '
                    f'hold {raw.frames} frames (header {layout.first_frame}..'
                    f'{layout.last_frame}); frames are counted from the data'
                )
    unfilled = [g for g in gaps if not g.filled]
    info.update(
        {
            'marker_set': chosen.name,
            'marker_set_title': chosen.title,
            'subject_prefix': pool.prefix,
            'markers': len(markers),
            'unlabelled_points': len(pool.unlabelled),
            'model_output_points': len(pool.model_outputs),
            'analog_channels': raw.analog_channels,
            'analog_rate_hz': raw.analog_rate_hz,
            'max_gap_frames': max_frames,
            'gaps_filled': len(gaps) - len(unfilled),
            'gaps_unfilled': len(unfilled),
            'joint_centres': 'estimated from surface markers: shoulder = xSHO, elbow = xELB, '
            'wrist = (xWRA + xWRB)/2',
        }
    )
    absent = [m for m in chosen.markers if m not in markers]
    if absent:
        info['absent_set_markers'] = absent
    if pool.other_subjects:
        info['other_subjects'] = list(pool.other_subjects)
    notes.extend(pool.notes)
    if notes:
        info['notes'] = notes
    return Motion(
        source=source,
        format='c3d',
        rate_hz=raw.rate_hz,
        skeleton=skeleton,
        values=values,
        positions=positions,
        rotations=rotations,
        markers=markers,
        gaps=tuple(sorted(gaps, key=lambda g: (g.marker, g.first))),
        info=info,
    )


# --------------------------------------------------------------------------------------------
# File structure checks (before ezc3d) and loading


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


# --------------------------------------------------------------------------------------------
# Labels


@dataclass(frozen=True)
class _Pool:
    """The points of a file sorted by kind; ``markers`` maps marker name to point index."""

    markers: dict[str, int]
    prefix: str
    unlabelled: tuple[int, ...]
    model_outputs: tuple[int, ...]
    other_subjects: tuple[str, ...]
    notes: tuple[str, ...]


def _classify_points(labels: Sequence[str], model_names: set[str]) -> _Pool:
    """Split point labels into markers (prefix stripped), unlabelled points and model outputs.

    Args:
        labels: the point labels, in point order.
        model_names: labels the file lists as model outputs (``POINT:ANGLES`` ...).
    """
    unlabelled: list[int] = []
    named: list[tuple[int, str, str]] = []  # (index, prefix, name)
    for index, label in enumerate(labels):
        prefix, _, name = label.rpartition(':')
        if not name or name.startswith('*'):
            unlabelled.append(index)
        else:
            named.append((index, prefix, name))
    names = {name for _, _, name in named}
    stems = {n[:3] for n in names if len(n) == 4 and n[3] in 'OALP'}
    axes = {s + k for s in stems if all(s + k in names for k in 'OALP') for k in 'OALP'}
    model: list[tuple[int, str, str]] = []
    kept: list[tuple[int, str, str]] = []
    for index, prefix, name in named:
        is_model = name in axes or name in model_names or labels[index] in model_names
        (model if is_model else kept).append((index, prefix, name))
    known = {m for ms in MARKER_SETS.values() for m in ms.markers}
    scores: dict[str, int] = {}
    for _, prefix, name in kept:
        scores[prefix] = scores.get(prefix, 0) + (2 if name in known else 1)
    main = max(scores, key=lambda p: scores[p]) if scores else ''
    markers: dict[str, int] = {}
    notes: list[str] = []
    ordered = [k for k in kept if k[1] == main] + [k for k in kept if k[1] != main]
    for index, prefix, name in ordered:
        key = name if prefix == main else (f'{prefix}:{name}' if prefix else name)
        if key in markers:
            notes.append(f'point {index} repeats the label {labels[index]!r}; ignored')
            continue
        markers[key] = index
    others = tuple(sorted({p for _, p, _ in kept if p != main}))
    return _Pool(
        markers, main, tuple(unlabelled), tuple(i for i, _, _ in model), others, tuple(notes)
    )


def _choose_marker_set(source: str, pool: _Pool, wanted: str | None) -> MarkerSet:
    """The marker set named ``wanted``, or the one whose segment markers the file has most of."""
    if wanted is not None:
        return MARKER_SETS[wanted]
    best = max(
        MARKER_SETS.values(),
        key=lambda ms: (
            sum(m in pool.markers for m in ms.pelvis),
            sum(m in pool.markers for m in ms.markers),
        ),
    )
    if not any(m in pool.markers for m in best.pelvis):
        options = '; '.join(f'{ms.title}: {" ".join(ms.pelvis)}' for ms in MARKER_SETS.values())
        raise MarkerGapError(
            source, 'marker set', f'no known pelvis markers ({options}) among the labels'
        )
    return best


def _check_needed(
    source: str,
    needs: Mapping[str, tuple[str, ...]],
    pool: _Pool,
    markers: Mapping[str, FloatArray],
) -> None:
    """Raise MarkerGapError for a needed marker that is absent or missing on every frame."""
    for seg, names in needs.items():
        for name in names:
            if name not in markers:
                where = f' (prefix {pool.prefix!r})' if pool.prefix else ''
                raise MarkerGapError(
                    source,
                    f'marker {name}',
                    f'segment {seg} needs it but the file has no such marker{where}',
                )
            if not np.isfinite(markers[name]).any():
                raise MarkerGapError(
                    source,
                    f'marker {name}',
                    f'segment {seg} needs it but it is missing on all {len(markers[name])} frames',
                )


# --------------------------------------------------------------------------------------------
# Gaps


def _runs(mask: BoolArray) -> list[tuple[int, int]]:
    """Inclusive ``(first, last)`` of each run of True in ``mask``."""
    edges = np.diff(np.concatenate(([0], mask.astype(np.int8), [0])))
    starts = np.flatnonzero(edges == 1)
    stops = np.flatnonzero(edges == -1) - 1
    return [(int(a), int(b)) for a, b in zip(starts, stops, strict=True)]


def _fill_gaps(
    name: str, xyz: FloatArray, missing: BoolArray, max_frames: int
) -> tuple[FloatArray, list[Gap]]:
    """Fill short interior gaps of one marker by a cubic spline; NaN the rest.

    The spline (scipy ``CubicSpline``, not-a-knot) runs through the valid samples within
    ``max(8, gap length)`` frames either side of the gap.

    Args:
        name: marker name (for the gap records).
        xyz: ``(N, 3)`` trajectory [m].
        missing: ``(N,)`` True where the marker is missing.
        max_frames: longest gap filled [frames].

    Returns:
        The filled ``(N, 3)`` trajectory (NaN on unfilled gaps) and the gaps found.
    """
    out = np.where(missing[:, None], np.nan, xyz)
    frames = len(out)
    gaps: list[Gap] = []
    for first, last in _runs(missing):
        length = last - first + 1
        fill = first > 0 and last < frames - 1 and length <= max_frames
        if fill:
            span = max(8, length)
            lo, hi = max(0, first - span), min(frames, last + 1 + span)
            near = np.flatnonzero(~missing[lo:hi]) + lo
            spline = CubicSpline(near.astype(np.float64), xyz[near], axis=0)
            out[first : last + 1] = spline(np.arange(first, last + 1, dtype=np.float64))
        gaps.append(Gap(marker=name, first=first, last=last, filled=fill))
    return out, gaps


# --------------------------------------------------------------------------------------------
# Segment frames


@dataclass(frozen=True)
class _Frames:
    """One segment's frame over time: origin ``(N, 3)``, axes ``(N, 3, 3)`` (columns x, y, z),
    tip ``(N, 3)`` [m], and where it is defined ``(N,)``."""

    origin: FloatArray
    axes: FloatArray
    tip: FloatArray
    valid: BoolArray


def _unit(v: FloatArray) -> tuple[FloatArray, BoolArray]:
    """Unit vectors of ``(N, 3)`` rows and which rows were long enough to have a direction."""
    with np.errstate(invalid='ignore', divide='ignore', over='ignore'):
        norm = np.linalg.norm(v, axis=1)
        ok = np.isfinite(norm) & (norm > _MIN_LENGTH)
        unit = v / np.where(ok, norm, 1.0)[:, None]
    return np.where(ok[:, None], unit, np.nan), ok


def _orthonormal(
    primary: int, p: FloatArray, secondary: int, s: FloatArray
) -> tuple[FloatArray, BoolArray]:
    """Right-handed axes with axis ``primary`` along ``p`` and ``secondary`` in the p-s plane.

    Args:
        primary: index (0 x, 1 y, 2 z) of the axis along ``p``.
        p: ``(N, 3)`` primary directions.
        secondary: index of the axis taken from ``s`` made orthogonal to ``p``.
        s: ``(N, 3)`` secondary directions.

    Returns:
        ``(N, 3, 3)`` matrices whose columns are the x, y, z axes, and ``(N,)`` validity.
    """
    a, ok_a = _unit(p)
    with np.errstate(invalid='ignore', over='ignore'):
        s_norm = np.linalg.norm(s, axis=1)
        b_raw = s - np.sum(s * a, axis=1, keepdims=True) * a
        sine = np.linalg.norm(b_raw, axis=1) / np.where(s_norm > 0, s_norm, 1.0)
    b, ok_b = _unit(b_raw)
    ok = ok_a & ok_b & (sine > _MIN_SINE)
    third = 3 - primary - secondary
    cols: list[FloatArray] = [a, a, a]
    cols[primary] = a
    cols[secondary] = b
    cols[third] = np.cross(cols[(third + 1) % 3], cols[(third + 2) % 3])
    axes = np.stack(cols, axis=2)
    axes[~ok] = np.nan
    return axes, ok


def _build_frames(markers: Mapping[str, FloatArray], marker_set: MarkerSet) -> dict[str, _Frames]:
    """Every segment's frame from the markers (see the module docstring)."""
    m = markers
    out: dict[str, _Frames] = {}
    lf, rf, lb, rb = (m[name] for name in marker_set.pelvis)
    thorax_origin = (m['T10'] + m['STRN']) / 2
    axes, ok = _orthonormal(1, (lf + lb - rf - rb) / 2, 0, (lf + rf - lb - rb) / 2)
    out['pelvis'] = _frames((lf + rf + lb + rb) / 4, axes, ok, thorax_origin)
    neck = (m['C7'] + m['CLAV']) / 2
    front, back = (m['CLAV'] + m['STRN']) / 2, (m['C7'] + m['T10']) / 2
    axes, ok = _orthonormal(2, neck - thorax_origin, 0, front - back)
    out['thorax'] = _frames(thorax_origin, axes, ok, neck)
    lfhd, rfhd, lbhd, rbhd = (m[name] for name in _HEAD)
    axes, ok = _orthonormal(1, (lfhd + lbhd - rfhd - rbhd) / 2, 0, (lfhd + rfhd - lbhd - rbhd) / 2)
    out['head'] = _frames((lfhd + rfhd + lbhd + rbhd) / 4, axes, ok, (lfhd + rfhd) / 2)
    for side, s, sign in (('l', 'L', 1.0), ('r', 'R', -1.0)):
        shoulder, elbow, fin = m[f'{s}SHO'], m[f'{s}ELB'], m[f'{s}FIN']
        radial, ulnar = m[f'{s}WRA'], m[f'{s}WRB']
        wrist = (radial + ulnar) / 2
        bar = sign * (radial - ulnar)  # points left in the anatomical pose
        axes, ok = _upper_arm_axes(shoulder, elbow, wrist, bar)
        out[f'{side}_upperarm'] = _frames(shoulder, axes, ok, elbow)
        axes, ok = _orthonormal(2, elbow - wrist, 1, bar)
        out[f'{side}_forearm'] = _frames(elbow, axes, ok, wrist)
        axes, ok = _orthonormal(2, wrist - fin, 1, bar)
        out[f'{side}_hand'] = _frames(wrist, axes, ok, fin)
    return out


def _frames(origin: FloatArray, axes: FloatArray, ok: BoolArray, tip: FloatArray) -> _Frames:
    valid = ok & np.all(np.isfinite(origin), axis=1)
    return _Frames(
        origin=np.where(valid[:, None], origin, np.nan),
        axes=np.where(valid[:, None, None], axes, np.nan),
        tip=np.where(valid[:, None], tip, np.nan),
        valid=valid,
    )


def _upper_arm_axes(
    shoulder: FloatArray, elbow: FloatArray, wrist: FloatArray, bar: FloatArray
) -> tuple[FloatArray, BoolArray]:
    """Upper-arm axes: z elbow->shoulder, y the elbow flexion axis (plane normal), see module doc.

    Args:
        shoulder, elbow, wrist: ``(N, 3)`` joint centre estimates [m].
        bar: ``(N, 3)`` wrist-bar direction pointing left in the anatomical pose.
    """
    z, ok_z = _unit(shoulder - elbow)
    forearm, ok_f = _unit(wrist - elbow)
    with np.errstate(invalid='ignore'):
        cosine = np.clip(np.sum(-z * forearm, axis=1), -1.0, 1.0)
        angle = np.arccos(cosine)  # elbow angle, 0 = straight
        normal, ok_n = _unit(np.cross(z, forearm))
        bar_perp, ok_b = _unit(bar - np.sum(bar * z, axis=1, keepdims=True) * z)
        lo, hi = ELBOW_PLANE_BLEND
        weight = np.clip((angle - lo) / (hi - lo), 0.0, 1.0)
        turn = np.arctan2(
            np.sum(np.cross(bar_perp, normal) * z, axis=1), np.sum(bar_perp * normal, axis=1)
        )
        turn = np.where(ok_n, turn, 0.0) * weight
        y = np.cos(turn)[:, None] * bar_perp + np.sin(turn)[:, None] * np.cross(z, bar_perp)
    ok = ok_z & ok_f & ok_b & (ok_n | (weight == 0.0))
    axes, ok_axes = _orthonormal(2, z, 1, y)
    return axes, ok_axes & ok


# --------------------------------------------------------------------------------------------
# Skeleton and channel values


def _continuous_euler(rotation: Rotation) -> FloatArray:
    """``(M, 3)`` Z-Y-X intrinsic angles [rad] of consecutive rotations, continuous in time.

    Each frame takes whichever of the two equivalent triples ``(a, b, c)`` and
    ``(a + pi, pi - b, c + pi)``, shifted by whole turns, is nearest the previous frame's.
    """
    with warnings.catch_warnings():
        warnings.simplefilter('ignore', UserWarning)  # gimbal lock: angles still exact
        principal = rotation.as_euler(EULER_SEQUENCE)
    if len(principal) == 0:
        return np.zeros((0, 3))
    out: FloatArray = np.empty((len(principal), 3))
    prev = [float(v) for v in principal[0]]
    out[0] = prev
    tau = 2.0 * math.pi
    for k in range(1, len(principal)):
        a, b, c = (float(v) for v in principal[k])
        best: list[float] = []
        best_cost = math.inf
        for cand in ((a, b, c), (a + math.pi, math.pi - b, c + math.pi)):
            shifted = [v + tau * round((p - v) / tau) for v, p in zip(cand, prev, strict=True)]
            cost = sum((v - p) ** 2 for v, p in zip(shifted, prev, strict=True))
            if cost < best_cost:
                best, best_cost = shifted, cost
        out[k] = best
        prev = best
    return out


def _fit_skeleton(
    frames: Mapping[str, _Frames],
) -> tuple[Skeleton, FloatArray, FloatArray, FloatArray]:
    """Skeleton, values ``(N, D)``, positions ``(N, J, 3)`` and quaternions ``(N, J, 4)``."""
    segs = [frames[name] for name in SEGMENTS]
    n = len(segs[0].valid)
    count = len(SEGMENTS)
    positions = np.stack([s.origin for s in segs], axis=1)
    quats = np.full((n, count, 4), np.nan)
    rots: list[Rotation | None] = []
    for j, seg in enumerate(segs):
        if seg.valid.any():
            rot = Rotation.from_matrix(seg.axes[seg.valid])
            quats[seg.valid, j] = rot.as_quat()
            rots.append(rot)
        else:
            rots.append(None)
    offsets = np.zeros((count, 3))
    ends = np.zeros((count, 3))
    channels: list[tuple[str, ...]] = []
    columns: list[FloatArray] = []
    for j, seg in enumerate(segs):
        parent = PARENTS[j]
        ends[j] = _median_local(seg, seg.tip)
        if parent < 0:
            channels.append(ROOT_CHANNELS)
            vals = np.full((n, 6), np.nan)
            vals[seg.valid, :3] = seg.origin[seg.valid]
            if seg.valid.any():
                vals[seg.valid, 3:] = _continuous_euler(Rotation.from_quat(quats[seg.valid, j]))
            columns.append(vals)
            continue
        channels.append(JOINT_CHANNELS)
        both = seg.valid & segs[parent].valid
        offsets[j] = _median_local(segs[parent], np.where(both[:, None], seg.origin, np.nan))
        vals = np.full((n, 3), np.nan)
        if both.any():
            rel = Rotation.from_quat(quats[both, parent]).inv() * Rotation.from_quat(
                quats[both, j]
            )
            vals[both] = _continuous_euler(rel)
        columns.append(vals)
    offsets[0] = 0.0
    skeleton = Skeleton(
        names=SEGMENTS,
        parents=PARENTS,
        offsets=offsets,
        rest_rotations=np.tile([0.0, 0.0, 0.0, 1.0], (count, 1)),
        channels=tuple(channels),
        ends=ends,
    )
    return skeleton, np.concatenate(columns, axis=1), positions, quats


def _median_local(frame: _Frames, point: FloatArray) -> FloatArray:
    """Median over frames of ``point`` ``(N, 3)`` expressed in ``frame`` [m]; zeros if never."""
    use = frame.valid & np.all(np.isfinite(point), axis=1)
    if not use.any():
        return np.zeros(3)
    local = np.einsum('nji,nj->ni', frame.axes[use], point[use] - frame.origin[use])
    return np.asarray(np.median(local, axis=0), dtype=np.float64)
