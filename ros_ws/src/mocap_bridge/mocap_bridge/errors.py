"""Exceptions of the mocap_bridge package.

Every error raised while reading a motion file or a bag names the file and the place in it
(line, frame, marker or topic) and says what was expected, so a user can find the fault.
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


class BagError(MocapBridgeError):
    """A bag could not be written or read (names the bag path and topic)."""


class BagCheckError(BagError):
    """A bag does not agree with itself (counts, file list, times, types, contents).

    The message is one line: the bag folder, then the first findings (each naming the file and
    topic where it applies), and how many more there are.

    Attributes:
        bag: the bag folder.
        findings: every finding, one located sentence each.
    """

    def __init__(self, bag: str | Path, findings: list[str] | tuple[str, ...]) -> None:
        self.bag = str(bag)
        self.findings = tuple(findings)
        shown = '; '.join(self.findings[:2])
        more = len(self.findings) - 2
        tail = f' (+{more} more)' if more > 0 else ''
        super().__init__(f'{self.bag}: {shown}{tail}')


class BagWarning(UserWarning):
    """A salvaged bag's findings (see :class:`BagCheckError`), with the messages kept."""
