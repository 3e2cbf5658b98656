"""Exceptions of the mocap_bridge package.

Every error raised while reading a motion file names the file and the place in it (line, frame
or marker) and says what was expected, so a user can find the fault.
"""

from __future__ import annotations

from pathlib import Path


class MocapBridgeError(Exception):
    """Base class of every error this package raises on purpose."""


class MocapParseError(MocapBridgeError):
    """A motion file could not be read.

    The message is ``<file>:<where>: <what was expected>``, e.g.
    ``walk.bvh:line 12: expected 'OFFSET x y z', got 'OFFSET 1.0 2.0'``.
    """

    def __init__(self, path: str | Path, where: str, message: str) -> None:
        self.path = str(path)
        self.where = where
        self.detail = message
        super().__init__(f'{self.path}:{where}: {message}')


class MarkerGapError(MocapParseError):
    """A marker that a segment frame needs is missing for longer than can be filled."""
