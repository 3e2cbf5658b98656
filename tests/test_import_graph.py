"""The packages import only the layers below them, and the heavy libraries stay where they
belong — as ``docs/architecture.md`` lists them.

- The package import graph of the code (every ``import`` in every module, function level
  included) equals the list under "Import graph" in ``docs/architecture.md``; in particular
  ``limit_filters`` does not import ``db_sim_robot`` (it did until issue 15: the filter nodes
  loaded MuJoCo and Pinocchio for the limits).
- ``rclpy``/``launch``/``launch_ros`` only in ``*_node.py`` and ``ros_*.py``; ``mujoco``,
  ``pinocchio`` and ``matplotlib`` only in the modules that table lists.
- In a fresh interpreter, the robot description's limits and the two limit filter nodes load
  without MuJoCo, Pinocchio or matplotlib in ``sys.modules``.
"""

from __future__ import annotations

import ast
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / 'ros_ws' / 'src'
ARCHITECTURE = ROOT / 'docs' / 'architecture.md'
PACKAGES = sorted(p.parent.name for p in SRC.glob('*/package.xml'))
ROS = ('rclpy', 'launch', 'launch_ros')
#: library → the modules (package/path) allowed to import it, as docs/architecture.md says
HEAVY = {
    'mujoco': {
        'humanoid_description/models.py',
        'db_sim_robot/simulation.py',
        'humanoid_description/collision.py',
        'puppet_bringup/report/filmstrip.py',
    },
    'pinocchio': {
        'puppet_graph/tf_frames.py',
        'humanoid_description/models.py',
        'retarget_core/robot.py',
        'retarget_core/poses.py',
        'db_sim_robot/gains.py',
        'tracking_learner/robot_model.py',
        'puppet_bringup/report/filmstrip.py',
    },
    'matplotlib': {
        'puppet_bringup/report/figures.py',
        'puppet_bringup/report/compare.py',
        'puppet_bringup/report/filmstrip.py',
    },
}


def module_imports() -> dict[str, set[str]]:
    """``package/relative/path.py`` → the top-level modules it imports."""
    out: dict[str, set[str]] = {}
    for package in PACKAGES:
        for path in sorted((SRC / package / package).rglob('*.py')):
            found: set[str] = set()
            for node in ast.walk(ast.parse(path.read_text())):
                if isinstance(node, ast.Import):
                    found.update(alias.name.split('.')[0] for alias in node.names)
                elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                    found.add(node.module.split('.')[0])
            out[f'{package}/{path.relative_to(SRC / package / package).as_posix()}'] = found
    return out


def documented_graph() -> dict[str, set[str]]:
    """The "Import graph" list of docs/architecture.md: package → the packages it imports."""
    text = ARCHITECTURE.read_text()
    section = text.split('## Import graph', 1)[1].split('\n## ', 1)[0]
    graph: dict[str, set[str]] = {}
    for line in section.splitlines():
        match = re.match(r'- `(\w+)` → (.*)$', line)
        if match:
            graph[match.group(1)] = set(re.findall(r'`(\w+)`', match.group(2)))
    return graph


def test_the_documented_import_graph_is_the_code_s() -> None:
    actual = {package: set() for package in PACKAGES}
    for module, imported in module_imports().items():
        package = module.split('/')[0]
        actual[package] |= (imported & set(PACKAGES)) - {package}
    assert actual == documented_graph(), 'update docs/architecture.md or the imports'
    assert 'db_sim_robot' not in actual['limit_filters']
    # layers: no cycle (a package below never imports one above)
    order = sorted(PACKAGES, key=lambda p: len(actual[p]))
    for i, package in enumerate(order):
        assert not actual[package] & set(order[i:]) - {package}, (package, actual[package])


def test_heavy_libraries_only_where_the_architecture_allows() -> None:
    wrong = []
    for module, imported in module_imports().items():
        name = module.rsplit('/', 1)[-1]
        plumbing = name.endswith('_node.py') or name.startswith('ros_') or '/ros_io/' in module
        if imported & set(ROS) and not plumbing:
            wrong.append(f'{module} imports {sorted(imported & set(ROS))}')
        for library, allowed in HEAVY.items():
            if library in imported and module not in allowed:
                wrong.append(f'{module} imports {library}')
    assert not wrong, wrong
    text = ARCHITECTURE.read_text()
    for allowed in HEAVY.values():  # the table names every allowed module
        for module in allowed:
            assert module.split('/', 1)[1].rsplit('/', 1)[-1] in text, module


@pytest.mark.parametrize(
    'module',
    [
        'humanoid_description.limits',
        'humanoid_description.robot_yaml',
        'limit_filters.velocity_limiter_node',
        'limit_filters.joint_limit_scaler_node',
    ],
)
def test_the_limits_load_without_mujoco_pinocchio_or_matplotlib(module: str) -> None:
    code = (
        f'import importlib, json, sys; importlib.import_module({module!r}); '
        "print(json.dumps(sorted(m for m in ('mujoco', 'pinocchio', 'matplotlib') "
        'if m in sys.modules)))'
    )
    done = subprocess.run(
        [sys.executable, '-c', code], capture_output=True, text=True, timeout=120, check=False
    )
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout.strip().splitlines()[-1]) == []
