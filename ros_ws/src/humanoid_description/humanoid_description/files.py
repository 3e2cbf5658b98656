"""Where a robot's files are: the installed package share, else the source tree."""

from __future__ import annotations

import importlib.util
from pathlib import Path

from puppet_graph.files import SOURCE, package_file

from .errors import DescriptionError

PACKAGE = 'humanoid_description'

#: The robot every loader and node takes when none is named.
DEFAULT_ROBOT = 'db'


def _package_file(folder: str, name: str) -> Path:
    return package_file(PACKAGE, Path(folder) / name)


def description_path(robot: str = DEFAULT_ROBOT) -> Path:
    """A robot's URDF by name: the installed ``share/humanoid_description/urdf/<robot>.urdf``,
    else the source file.

    Raises:
        DescriptionError: No robot of that name (the known ones are listed).
    """
    return robot_files(robot)[0]


def config_path(robot: str = DEFAULT_ROBOT) -> Path:
    """A robot's YAML by name: ``config/<robot>_robot.yaml`` (installed share, else source).

    Raises:
        DescriptionError: No robot of that name (the known ones are listed).
    """
    return robot_files(robot)[1]


def robot_names() -> tuple[str, ...]:
    """The robots this package describes: every ``urdf/<name>.urdf`` with a
    ``config/<name>_robot.yaml`` beside it, sorted."""
    folders = {_package_file('urdf', DEFAULT_ROBOT + '.urdf').parent, SOURCE / PACKAGE / 'urdf'}
    names = {p.stem for folder in folders for p in folder.glob('*.urdf')}
    return tuple(sorted(n for n in names if _package_file('config', n + '_robot.yaml').is_file()))


def robot_files(robot: str) -> tuple[Path, Path]:
    """``(URDF, robot YAML)`` of the robot named ``robot`` (a robot is these two files).

    Raises:
        DescriptionError: No robot of that name (the known ones are listed).
    """
    urdf = _package_file('urdf', f'{robot}.urdf')
    config = _package_file('config', f'{robot}_robot.yaml')
    if not robot or not urdf.is_file() or not config.is_file():
        known = ', '.join(robot_names())
        raise DescriptionError(f'robot {robot!r}: no such robot (known: {known})')
    return urdf, config


#: The URI scheme of a file inside an installed Python package (a pinned model wheel).
PYTHON_SCHEME = 'python://'


def python_package_file(uri: str) -> Path:
    """The file ``python://<package>/<path>`` names: ``<path>`` inside the installed Python
    package ``<package>`` (e.g. MuJoCo Menagerie's models in a pinned wheel).

    Raises:
        DescriptionError: Not such a URI, the package is not installed, or no such file.
    """
    if not uri.startswith(PYTHON_SCHEME):
        raise DescriptionError(f'{uri}: expected python://<package>/<path>')
    package, _, relative = uri[len(PYTHON_SCHEME) :].partition('/')
    spec = importlib.util.find_spec(package) if package.isidentifier() else None
    if spec is None or not spec.submodule_search_locations:
        raise DescriptionError(
            f'{uri}: the Python package {package!r} is not installed (requirements.txt pins it)'
        )
    path = Path(next(iter(spec.submodule_search_locations))) / relative
    if not path.is_file():
        raise DescriptionError(f'{uri}: no such file ({path})')
    return path
