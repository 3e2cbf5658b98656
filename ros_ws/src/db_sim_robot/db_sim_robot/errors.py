"""Exceptions of the db_sim_robot package.

Every error raised on purpose names the parameter, key or joint at fault and what was
expected, e.g. ``settle_s: expected a finite number >= 0, got -1.0``.
"""

from __future__ import annotations

from humanoid_description.errors import DescriptionError


class SimulationError(DescriptionError):
    """A simulator parameter or a model the simulator cannot use.

    Base class of every error this package raises on purpose; a
    :class:`~humanoid_description.errors.DescriptionError`, as the robot's own files' errors
    are, so one ``except`` covers a bad parameter file and a bad robot description.
    """
