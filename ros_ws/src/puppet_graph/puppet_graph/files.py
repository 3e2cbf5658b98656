"""A package's files: where the installed ones are, and reading a YAML one.

Parameter files, URDFs, robot maps and DDS profiles are installed to
``share/<package>/...`` by ``colcon build``; run from a source checkout (the tests, the
benchmarks) the same file is ``ros_ws/src/<package>/...``. One lookup for every package
(:func:`package_file`), and one YAML reader whose refusals name the file and line
(:func:`read_yaml`).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import yaml

#: The workspace's ``ros_ws/src`` (this file is ``ros_ws/src/puppet_graph/puppet_graph/``).
SOURCE = Path(__file__).resolve().parents[2]


def package_file(package: str, relative: str | Path) -> Path:
    """``relative`` under ``package``'s installed share folder if it is there, else under its
    source folder ``ros_ws/src/<package>/`` (which may not hold it either: the caller says
    what is missing)."""
    try:
        from ament_index_python.packages import get_package_share_directory

        installed = Path(get_package_share_directory(package)) / relative
    except (ImportError, LookupError, OSError, ValueError):  # not installed, no ament index
        installed = None
    if installed is not None and installed.exists():
        return installed
    return SOURCE / package / relative


def read_yaml(path: str | Path, error: Callable[[str], Exception], expected: str = 'YAML') -> Any:
    """The parsed YAML file; else ``error(message)``, one line naming the file (and for a parse
    error the line) and what was wrong: ``<path>: no such file``, ``<path>: not a text file
    (<expected> expected)``, ``<path>: cannot read it (<why>)``, ``<path>:<line>: not valid
    YAML (<what the parser found>)``."""
    path = Path(path)
    try:
        with path.open(encoding='utf-8') as stream:
            return yaml.safe_load(stream)
    except FileNotFoundError:
        raise error(f'{path}: no such file') from None
    except UnicodeDecodeError:
        raise error(f'{path}: not a text file ({expected} expected)') from None
    except OSError as err:
        raise error(f'{path}: cannot read it ({err.strerror or err})') from None
    except yaml.YAMLError as err:  # one line: where, and what the parser found
        mark = getattr(err, 'problem_mark', None)
        where = f':{mark.line + 1}' if mark is not None else ''
        problem = ' '.join(str(getattr(err, 'problem', None) or err).split())
        raise error(f'{path}{where}: not valid YAML ({problem})') from None
