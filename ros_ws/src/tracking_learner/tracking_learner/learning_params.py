"""The learning parameters from a ROS parameter file (``config/learner.yaml``), without ROS.

The ``learn`` command and the ``learner`` node take their defaults from the same file.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from puppet_graph.files import package_file, read_yaml

from .errors import LearningError
from .learning import LearningOptions

PACKAGE = 'tracking_learner'
LEARNING_KEYS = ('gain', 'lowpass_hz', 'actuator_lag_s', 'model_gain', 'identify_lag')


def config_file(name: str) -> Path:
    """A parameter file of this package: installed ``share/tracking_learner/config``, else
    the source tree's ``config``."""
    return package_file(PACKAGE, Path('config') / name)


def learning_options(path: str | Path | None = None, node: str = 'learner') -> LearningOptions:
    """The learning options in ``node.ros__parameters`` of a parameter file.

    Raises:
        LearningError: ``<file>: <key>: <what>`` for a missing file, key or a bad value.
    """
    file = Path(path) if path is not None else config_file('learner.yaml')
    document: Any = read_yaml(file, LearningError, 'a YAML parameter file')
    section = document.get(node) if isinstance(document, dict) else None
    params = section.get('ros__parameters') if isinstance(section, dict) else None
    if not isinstance(params, dict):
        raise LearningError(f'{file}: expected {node}.ros__parameters')
    values: dict[str, float | bool] = {}
    for key in LEARNING_KEYS:
        if key == 'identify_lag' and key not in params:
            continue  # (an older file: the lag as stated)
        if key not in params:
            raise LearningError(f'{file}: {node}.ros__parameters.{key}: missing')
        value = params[key]
        if key == 'identify_lag':
            if not isinstance(value, bool):
                raise LearningError(f'{file}: {key}: expected true or false, got {value!r}')
            values[key] = value
        elif isinstance(value, bool) or not isinstance(value, int | float):
            raise LearningError(f'{file}: {key}: expected a number, got {value!r}')
        else:
            values[key] = float(value)
    try:
        return LearningOptions(**values)  # type: ignore[arg-type]
    except LearningError as err:
        raise LearningError(f'{file}: {err}') from None
