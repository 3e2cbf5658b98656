"""What other software gets from ``robot_description``: every ``package://`` mesh of every
shipped URDF resolves in the installed workspace (the G1's meshes are installed from the
pinned wheel by ``setup.py``), and the model's licence is installed beside them."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from ament_index_python.packages import get_package_share_directory

from humanoid_description.files import robot_names

PACKAGE_URI = re.compile(r'package://([A-Za-z0-9_]+)/([^"\']+)')


@pytest.mark.parametrize('robot', robot_names())
def test_every_mesh_of_the_installed_urdf_resolves(robot: str) -> None:
    share = Path(get_package_share_directory('humanoid_description'))
    urdf = share / 'urdf' / f'{robot}.urdf'
    uris = PACKAGE_URI.findall(urdf.read_text())
    missing = [
        f'package://{pkg}/{rel}'
        for pkg, rel in uris
        if not (Path(get_package_share_directory(pkg)) / rel).is_file()
    ]
    assert not missing, f'{urdf}: {len(missing)} of {len(uris)} meshes missing: {missing[:3]}'
    for folder in {Path(get_package_share_directory(pkg)) / Path(rel).parent for pkg, rel in uris}:
        assert (folder / 'LICENSE').is_file(), f'{folder}: no licence beside the meshes'


def test_the_g1_urdf_draws_from_meshes() -> None:
    text = (Path(get_package_share_directory('humanoid_description')) / 'urdf/g1.urdf').read_text()
    assert len(set(PACKAGE_URI.findall(text))) >= 30  # every link's visual (measured: 35)
