"""The limits value of a robot: the URDF's position, velocity and effort limits and the robot
YAML's acceleration limits, merged as ros2_control merges them (:func:`load_limits`)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

from .errors import DescriptionError
from .files import CONFIG_FILE, _package_file
from .robot_yaml import _joint_limits_section, _read_yaml
from .urdf import JointLimits, _urdf_limits


def load_limits(
    urdf_path: str | Path | None = None,
    names: Sequence[str] | None = None,
    config_path: str | Path | None = None,
) -> dict[str, JointLimits]:
    """Joint limits of a robot, as ros2_control reads them: the URDF, then ``joint_limits``.

    Revolute and prismatic joints have position limits ``lower``/``upper``; continuous joints
    none. ``velocity`` and ``effort`` of 0 mean "no limit" (flag False, value inf). The URDF
    cannot hold acceleration limits; they come from the ``joint_limits`` section of the robot
    YAML (ros2_control's parameter names ``has_acceleration_limits``, ``max_acceleration``).

    Args:
        urdf_path: The URDF (default :func:`description_path`).
        names: Only these joints (default: every actuated joint). Unknown names raise.
        config_path: The robot YAML whose ``joint_limits`` apply (default: the DB's
            :func:`config_path` when ``urdf_path`` is the default too; for another URDF,
            none unless given: a YAML belongs to its URDF).

    Returns:
        Joint name → limits, ordered as the URDF lists its actuated joints.

    Raises:
        DescriptionError: Malformed URDF, YAML or limits (names the file, joint and key).
    """
    if config_path is None and urdf_path is None:
        config_path = _package_file('config', CONFIG_FILE)
    limits = _urdf_limits(urdf_path, names)
    if config_path is not None:
        yaml_path = Path(config_path)
        extra = _joint_limits_section(_read_yaml(yaml_path).get('joint_limits', {}), yaml_path)
        for joint, (has, value) in extra.items():
            if joint in limits:
                try:
                    limits[joint] = replace(
                        limits[joint], has_acceleration_limits=has, max_acceleration=value
                    )
                except DescriptionError as err:
                    raise DescriptionError(f'{yaml_path}: joint_limits.{joint}: {err}') from None
    return limits
