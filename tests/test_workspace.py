"""The workspace is five real ament_python packages, each installed as `ros2 run` expects."""

from __future__ import annotations

import ast
import configparser
import os
import re
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / 'ros_ws' / 'src'
INSTALL = ROOT / 'ros_ws' / 'install'
PACKAGES = [
    'puppet_graph',
    'mocap_bridge',
    'humanoid_description',
    'retarget_core',
    'limit_filters',
    'db_sim_robot',
    'tracking_learner',
    'puppet_bringup',
]

#: Python module → the package.xml key that provides it.
DEPENDENCY_KEYS = {
    'rclpy': 'rclpy',
    'sensor_msgs': 'sensor_msgs',
    'std_msgs': 'std_msgs',
    'tf2_msgs': 'tf2_msgs',  # interfaces/tf2_msgs here; ROS 2's own on a full install
    'builtin_interfaces': 'builtin_interfaces',
    'rcl_interfaces': 'rcl_interfaces',
    'ament_index_python': 'ament_index_python',
    'numpy': 'python3-numpy',
    'scipy': 'python3-scipy',
    'numba': 'python3-numba',
    'yaml': 'python3-yaml',
    'ezc3d': 'python3-ezc3d-pip',
    'mcap': 'python3-mcap-pip',
    'mcap_ros2': 'python3-mcap-pip',
    'rosbags': 'python3-rosbags-pip',
    'foxglove': 'python3-foxglove-sdk-pip',
    'pinocchio': 'python3-pinocchio',
    'mujoco': 'python3-mujoco-pip',
    'matplotlib': 'python3-matplotlib',
    'launch': 'launch',
    'launch_ros': 'launch_ros',
    'OpenGL': 'python3-opengl',
}


def imported_modules(package: str) -> set[str]:
    found = set()
    for path in (SRC / package / package).rglob('*.py'):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                found.update(alias.name.split('.')[0] for alias in node.names)
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                found.add(node.module.split('.')[0])
    return found


@pytest.mark.parametrize('package', PACKAGES)
def test_package_layout(package: str) -> None:
    root = SRC / package
    manifest = ET.parse(root / 'package.xml').getroot()
    assert manifest.get('format') == '3'
    assert manifest.findtext('name') == package
    assert manifest.findtext('export/build_type') == 'ament_python'
    assert (root / 'resource' / package).is_file()
    assert (root / package / '__init__.py').is_file()
    assert (root / 'test').is_dir()
    setup = (root / 'setup.py').read_text()
    assert re.search(r"package_name = '(\w+)'", setup).group(1) == package
    assert f"version='{manifest.findtext('version')}'" in setup
    if (root / 'config').is_dir():  # parameter files are installed
        assert "'/config'" in setup
    cfg = configparser.ConfigParser()
    cfg.read(root / 'setup.cfg')
    assert cfg['develop']['script_dir'] == f'$base/lib/{package}'
    assert cfg['install']['install_scripts'] == f'$base/lib/{package}'


@pytest.mark.parametrize('package', PACKAGES)
def test_package_xml_declares_what_the_code_imports(package: str) -> None:
    manifest = ET.parse(SRC / package / 'package.xml').getroot()
    declared = {e.text for e in manifest if e.tag in ('depend', 'exec_depend')}
    local = set(PACKAGES)
    for module in sorted(imported_modules(package) - local):
        if module in sys.stdlib_module_names or module == '__future__':
            continue
        assert module in DEPENDENCY_KEYS, f'{package}: add a dependency key for {module!r}'
        assert DEPENDENCY_KEYS[module] in declared, f'{package}/package.xml lacks {module}'
    for dependency in sorted(local & imported_modules(package) - {package}):
        assert dependency in declared, f'{package}/package.xml lacks {dependency}'


@pytest.mark.parametrize('package', PACKAGES)
def test_entry_points_installed_where_ros2_run_looks(package: str) -> None:
    text = (SRC / package / 'setup.py').read_text()
    for name, target in re.findall(r"'(\w+) = ([\w.]+:main)'", text):
        exe = INSTALL / package / 'lib' / package / name
        assert exe.is_file() and os.access(exe, os.X_OK), f'{exe} (for {target})'
