"""Exceptions of the humanoid_description package.

Every error raised on purpose names the file, the key or joint at fault and what was
expected, e.g. ``db_robot.yaml: gains.L_EB.kp: expected a finite number > 0, got -1.0``.
"""

from __future__ import annotations


class DescriptionError(Exception):
    """The robot description (URDF) or its configuration (YAML) is malformed or inconsistent.

    Base class of every error this package raises on purpose.
    """
