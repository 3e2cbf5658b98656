"""Exceptions of the retarget_core package.

Every error raised on purpose says where the fault is (file and key, frame or segment) and what
was expected, e.g. ``asf_cmu_hdm05.yaml: links.head: segment 'head' is not in the skeleton``.
"""

from __future__ import annotations


class RetargetError(Exception):
    """Base class of every error this package raises on purpose."""


class RetargetConfigError(RetargetError):
    """A skeleton map, robot map, option or robot description is malformed or inconsistent.

    The message is ``<source>: <key>: <what was expected>``.
    """


class RetargetInputError(RetargetError):
    """Human poses that cannot be retargeted (missing segment, non-finite pose, wrong shape).

    The message names the frame or segment and what was expected.
    """
