"""Exceptions of the puppet_bringup package.

Every error names what is at fault (the argument, the file, the bag and topic) and what was
expected.
"""

from __future__ import annotations


class BringupError(Exception):
    """Base class of every error this package raises on purpose."""
