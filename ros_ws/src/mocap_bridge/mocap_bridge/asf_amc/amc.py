"""AMC motions: the header keywords, the frames (in bulk, else line by line) and
:func:`read_amc`."""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from itertools import chain
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from mocap_bridge.errors import MocapParseError
from mocap_bridge.motion import (
    ROTATIONS,
    TRANSLATIONS,
    FloatArray,
    Motion,
    motion_from_values,
)
from mocap_bridge.text import read_lines

from .asf import AsfSkeleton, read_asf
from .file_names import _rate_from_name, find_asf


@dataclass
class _Layout:
    """Where each AMC bone's values go in the flat per-frame row."""

    bones: list[int]  # skeleton index of each bone with dofs (row order)
    counts: list[int]  # values per bone
    index: dict[str, int]  # bone name -> position in ``bones``


def _layout(asf: AsfSkeleton) -> _Layout:
    bones = [i for i, b in enumerate(asf.bones) if b.dofs]
    return _Layout(
        bones=bones,
        counts=[len(asf.bones[i].dofs) for i in bones],
        index={asf.bones[i].name: k for k, i in enumerate(bones)},
    )


@dataclass
class _AmcHeader:
    """The AMC keywords before the first frame, and where the frames start."""

    angle_unit: str  # 'deg', 'rad' or '' (no keyword)
    fully_specified: bool
    start: int  # index in the lines of the first frame-number line


def _is_frame_number(tokens: list[str]) -> bool:
    return len(tokens) == 1 and tokens[0].isdigit() and tokens[0].isascii()


def _amc_header(path: Path, lines: list[str]) -> _AmcHeader:
    angle_unit = ''
    fully_specified = False
    for index, line in enumerate(lines):
        tokens = line.split()
        if not tokens or tokens[0].startswith('#'):
            continue
        if _is_frame_number(tokens):
            return _AmcHeader(angle_unit, fully_specified, index)
        head = tokens[0]
        if head.startswith(':') and len(tokens) == 1:
            keyword = head.upper()
            if keyword == ':FULLY-SPECIFIED':
                fully_specified = True
            elif keyword in (':DEGREES', ':RADIANS'):
                if angle_unit:
                    raise MocapParseError(
                        path, f'line {index + 1}', f'expected one angle unit keyword, got {head}'
                    )
                angle_unit = 'deg' if keyword == ':DEGREES' else 'rad'
            continue
        raise MocapParseError(
            path, f'line {index + 1}', f'expected a frame number, got {line.strip()[:40]!r}'
        )
    raise MocapParseError(path, f'line {len(lines)}', 'expected frames, got none')


def _fast_frames(
    lines: list[str], start: int, asf: AsfSkeleton, layout: _Layout
) -> tuple[FloatArray, int] | None:
    """Bulk-parse frames that all have the first frame's layout; ``None`` if any differs.

    Returns:
        ``(raw, first frame number)``: ``raw`` is ``(N, V)``, the bones' values in layout order.
    """
    width = len(layout.bones)
    body = lines[start:]
    while body and not body[-1].strip():
        body.pop()
    period = width + 1
    if width == 0 or not body or len(body) % period:
        return None
    frames = len(body) // period
    numbers = [s.strip() for s in body[0::period]]
    if not numbers[0].isdigit() or not numbers[0].isascii():
        return None
    first = int(numbers[0])
    if numbers != [str(first + f) for f in range(frames)]:
        return None
    blocks: list[FloatArray | None] = [None] * width
    for b in range(width):
        column = body[1 + b :: period]
        name = column[0].split(None, 1)[0] if column[0].strip() else ''
        k = layout.index.get(name)
        if k is None or blocks[k] is not None:
            return None
        text = '\n' + '\n'.join(column)
        prefix = '\n' + name
        if text.count(prefix + ' ') + text.count(prefix + '\t') != frames:
            return None
        text = text.replace(prefix + ' ', '\n').replace(prefix + '\t', '\n')
        try:
            with warnings.catch_warnings():
                warnings.simplefilter('ignore')
                block = np.loadtxt(text.split('\n')[1:], dtype=np.float64, comments=None, ndmin=2)
        except ValueError:
            return None
        if block.shape != (frames, layout.counts[k]) or not np.all(np.isfinite(block)):
            return None
        blocks[k] = block
    return np.concatenate([b for b in blocks if b is not None], axis=1), first


def _checked_frames(
    path: Path, lines: list[str], start: int, asf: AsfSkeleton, layout: _Layout
) -> tuple[FloatArray, int]:
    """Line-by-line parse of the frames, raising the first fault; as :func:`_fast_frames`."""
    width = len(layout.bones)
    slots: list[list[str] | None] = []
    slot_lines: list[int] = []
    frame_lines: list[int] = []
    first_frame = 0
    current = -1
    filled = 0

    def where(lineno: int) -> str:
        return f'line {lineno}, frame {first_frame + current}'

    def close_frame(ending: str) -> None:
        if current >= 0 and filled != width:
            row = slots[current * width : (current + 1) * width]
            absent = [asf.bones[layout.bones[k]].name for k, s in enumerate(row) if s is None]
            raise MocapParseError(
                path,
                f'line {frame_lines[current]}, frame {first_frame + current}',
                f'expected a line for every bone with dofs, {ending} without {", ".join(absent)}',
            )

    for index in range(start, len(lines)):
        tokens = lines[index].split()
        if not tokens:
            continue
        lineno = index + 1
        head = tokens[0]
        if _is_frame_number(tokens):
            number = int(head)
            if current < 0:
                first_frame = number
            elif number != first_frame + current + 1:
                raise MocapParseError(
                    path,
                    f'line {lineno}, frame {first_frame + current + 1}',
                    f'expected frame number {first_frame + current + 1}, got {number}',
                )
            close_frame(f'frame {number} starts')
            current += 1
            filled = 0
            frame_lines.append(lineno)
            slots.extend([None] * width)
            slot_lines.extend([0] * width)
            continue
        k = layout.index.get(head)
        if k is None:
            known = head in asf.skeleton.names
            if known and len(tokens) == 1:
                continue  # a bone without dofs, listed with no values
            detail = 'has no dofs in the ASF' if known else 'is not in the ASF'
            raise MocapParseError(
                path,
                where(lineno),
                f'expected a bone with dofs or a frame number, got {head[:40]!r}, which {detail} '
                f'({asf.path})',
            )
        slot = current * width + k
        if slots[slot] is not None:
            raise MocapParseError(
                path,
                where(lineno),
                f'expected bone {head!r} once per frame, got it again '
                f'(first at line {slot_lines[slot]})',
            )
        given = tokens[1:]
        if len(given) != layout.counts[k]:
            dofs = ' '.join(asf.bones[layout.bones[k]].dofs)
            raise MocapParseError(
                path,
                where(lineno),
                f'expected {layout.counts[k]} values for bone {head!r} ({dofs}), got {len(given)}',
            )
        for token in given:
            try:
                bad = not np.isfinite(float(token))
            except ValueError:
                bad = True
            if bad:
                raise MocapParseError(
                    path,
                    where(lineno),
                    f'expected finite numbers for bone {head!r}, got {token!r}',
                )
        slots[slot] = given
        slot_lines[slot] = lineno
        filled += 1
    close_frame('the file ends')
    flat = list(chain.from_iterable(s for s in slots if s is not None))
    raw = np.array([float(t) for t in flat], dtype=np.float64).reshape(current + 1, -1)
    return raw, first_frame


def read_amc(
    path: str | Path,
    asf: str | Path | AsfSkeleton | None = None,
    *,
    rate_hz: float | None = None,
) -> Motion:
    """Read an AMC motion file.

    Frames are parsed in bulk when every frame lists the bones in the first frame's order
    (as Vicon writes them); otherwise, or on any fault, line by line, naming the faulty line.

    Args:
        path: the ``.amc`` file.
        asf: its skeleton: an ASF file, an already read :class:`AsfSkeleton`, or ``None`` to
            look for it with :func:`find_asf`.
        rate_hz: frame rate [Hz]; when ``None``, from the file name (see module docstring).

    Returns:
        The motion (format ``'amc'``): values ``(N, D)`` [m, rad] in ``skeleton.channel_names``
        order, poses in the z-up world [m]. ``info`` holds ``asf``, ``rate_source``,
        ``angle_unit``, ``length_unit_m``, ``first_frame`` and ``ignored_dofs``.

    Raises:
        MocapParseError: the file (or its ASF) is malformed; the error names the line and,
            inside the frames, the frame number.
    """
    path = Path(path)
    skeleton_file = asf if isinstance(asf, AsfSkeleton) else read_asf(asf or find_asf(path))
    lines = read_lines(path)
    layout = _layout(skeleton_file)
    header = _amc_header(path, lines)
    fast = _fast_frames(lines, header.start, skeleton_file, layout)
    if fast is None:
        raw, first_frame = _checked_frames(path, lines, header.start, skeleton_file, layout)
    else:
        raw, first_frame = fast
    frames = raw.shape[0]
    angle_unit, fully_specified = header.angle_unit, header.fully_specified

    if not angle_unit:
        angle_unit_used, unit_source = 'rad', 'no :DEGREES keyword: radians'
    elif angle_unit == 'deg':
        angle_unit_used, unit_source = 'deg', 'the :DEGREES keyword'
    else:
        angle_unit_used, unit_source = 'rad', 'the :RADIANS keyword'
    to_rad = np.pi / 180.0 if angle_unit_used == 'deg' else 1.0
    unit_m = skeleton_file.length_unit_m

    skeleton = skeleton_file.skeleton
    starts = np.cumsum([0] + [len(c) for c in skeleton.channels])
    values = np.zeros((frames, int(starts[-1])))
    raw_starts = np.cumsum([0] + layout.counts)
    ignored: list[str] = []
    for k, i in enumerate(layout.bones):
        bone = skeleton_file.bones[i]
        block = raw[:, raw_starts[k] : raw_starts[k + 1]]
        chans = skeleton.channels[i]
        col = {c: int(starts[i]) + n for n, c in enumerate(chans)}
        if skeleton.parents[i] < 0 and any(d in TRANSLATIONS for d in bone.dofs):
            # Root: absolute position in ASF world → translation in the rest frame.
            t = np.tile(skeleton_file.root_position, (frames, 1))
            for n, dof in enumerate(bone.dofs):
                if dof in TRANSLATIONS:
                    t[:, 'xyz'.index(dof[1])] = block[:, n] * unit_m
            local = Rotation.from_quat(bone.axis).inv().apply(t - skeleton_file.root_position)
            for c in chans:
                if c in TRANSLATIONS:
                    values[:, col[c]] = local[:, 'xyz'.index(c[1])]
        for n, dof in enumerate(bone.dofs):
            if dof == 'l':
                ignored.append(f'{bone.name}.l')
            elif dof in ROTATIONS:
                values[:, col[dof]] = block[:, n] * to_rad
            elif skeleton.parents[i] >= 0:
                values[:, col[dof]] = block[:, n] * unit_m
    if rate_hz is None:
        rate, rate_source = _rate_from_name(path)
    else:
        if not (np.isfinite(rate_hz) and rate_hz > 0):
            raise ValueError(f'rate_hz must be positive, got {rate_hz}')
        rate, rate_source = float(rate_hz), 'given'
    info: dict[str, object] = {
        'asf': skeleton_file.path,
        'rate_source': rate_source,
        'angle_unit': angle_unit_used,
        'angle_unit_source': unit_source,
        'length_unit_m': unit_m,
        'fully_specified': fully_specified,
        'first_frame': first_frame,
        'ignored_dofs': ignored,
        'up_axis': 'y',
    }
    return motion_from_values(str(path), 'amc', rate, skeleton, values, info)
