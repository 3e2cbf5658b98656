"""The BVH ``MOTION`` section: the ``Frames:`` and ``Frame Time:`` lines, the frame rate and
the frame values (in bulk, the first bad value named on a fault)."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from mocap_bridge.errors import MocapParseError
from mocap_bridge.motion import FloatArray
from mocap_bridge.text import NUMBER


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
