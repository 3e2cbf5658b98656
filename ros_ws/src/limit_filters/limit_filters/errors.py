"""Exceptions of the limit_filters package.

Every error raised on purpose names the value at fault (an option, a joint, a frame, a file)
and says what was expected.
"""

from __future__ import annotations


class LimitFiltersError(ValueError):
    """Base class of every error this package raises on purpose.

    A ``ValueError`` subclass, so callers that only expect bad values still catch it. The
    message starts with the parameter, joint or file at fault, e.g.
    ``margin: expected a finite number >= 0, got -1``.
    """
