"""Where a robot's files are: the installed package share, else the source tree."""

from __future__ import annotations

from pathlib import Path

from ament_index_python.packages import get_package_share_directory

PACKAGE = 'humanoid_description'
URDF_FILE = 'db.urdf'
CONFIG_FILE = 'db_robot.yaml'
_SOURCE_ROOT = Path(__file__).resolve().parents[1]


def _package_file(folder: str, name: str) -> Path:
    try:
        share: Path | None = Path(get_package_share_directory(PACKAGE))
    except (LookupError, OSError, ValueError):  # not installed / no AMENT_PREFIX_PATH
        share = None
    if share is not None and (share / folder / name).is_file():
        return share / folder / name
    return _SOURCE_ROOT / folder / name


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
