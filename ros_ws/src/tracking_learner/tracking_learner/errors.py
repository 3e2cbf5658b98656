"""Exceptions of the tracking_learner package.

Every error raised on purpose names the file, option, frame or joint at fault and what was
expected.
"""

from __future__ import annotations


class LearningError(Exception):
    """Bad input or options of learning, orchestration or assessment.

    Base class of every error this package raises on purpose.
    """
