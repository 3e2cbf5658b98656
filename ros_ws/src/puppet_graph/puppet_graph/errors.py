"""Exceptions of the puppet_graph package.

Every error names where it happened (the bag and topic, the parameter file and line, the trial
event) and says what was expected.
"""

from __future__ import annotations

from pathlib import Path


class GraphError(Exception):
    """Base class of every error this package raises on purpose."""


class BagError(GraphError):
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
