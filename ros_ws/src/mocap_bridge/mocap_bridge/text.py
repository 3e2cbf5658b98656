"""Reading text motion files (BVH, ASF, AMC): lines and located numbers."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from .errors import MocapParseError
from .motion import FloatArray

#: A decimal number as C parsers (and ``np.loadtxt``) read it, or nan/inf (rejected later).
NUMBER = re.compile(
    r'[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?|[+-]?(?:nan|inf|infinity)', re.I | re.ASCII
)


def read_lines(path: Path) -> list[str]:
    """The file's lines without terminators (LF, CRLF, mixed); latin-1 if not UTF-8."""
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise MocapParseError(path, 'file', f'cannot read the file: {exc.strerror}') from None
    try:
        text = raw.decode('utf-8-sig')
    except UnicodeDecodeError:
        text = raw.decode('latin-1')
    return [line.rstrip('\r') for line in text.split('\n')]


def numbers(path: Path, lineno: int, tokens: list[str], count: int, what: str) -> FloatArray:
    """Exactly ``count`` finite numbers from ``tokens``, or a parse error naming ``what``."""
    got = ' '.join(tokens)
    if len(tokens) != count:
        raise MocapParseError(
            path, f'line {lineno}', f'expected {what} ({count} numbers), got {got!r}'
        )
    if not all(NUMBER.fullmatch(t) for t in tokens):
        raise MocapParseError(path, f'line {lineno}', f'expected {what} (numbers), got {got!r}')
    values = np.array([float(t) for t in tokens], dtype=np.float64)
    if not np.all(np.isfinite(values)):
        raise MocapParseError(path, f'line {lineno}', f'expected finite {what}, got {got!r}')
    return values
