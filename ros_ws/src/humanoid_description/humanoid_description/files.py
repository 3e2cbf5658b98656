"""Where a robot's files are: the installed package share, else the source tree."""

from __future__ import annotations

from pathlib import Path

from puppet_graph.files import package_file

PACKAGE = 'humanoid_description'
URDF_FILE = 'db.urdf'
CONFIG_FILE = 'db_robot.yaml'


def _package_file(folder: str, name: str) -> Path:
    return package_file(PACKAGE, Path(folder) / name)


def description_path() -> Path:
    """The DB URDF: the installed ``share/humanoid_description/urdf/db.urdf``, else the source
    file.

    Returns:
        Path of ``db.urdf``.
    """
    return _package_file('urdf', URDF_FILE)


def config_path() -> Path:
    """The DB configuration: the installed ``share/humanoid_description/config/db_robot.yaml``,
    else the source file.

    Returns:
        Path of ``db_robot.yaml``.
    """
    return _package_file('config', CONFIG_FILE)
