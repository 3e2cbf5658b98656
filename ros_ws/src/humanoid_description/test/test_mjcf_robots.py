"""A robot that ships as MJCF (the Unitree G1): its URDF is the same rigid-body system.

The URDF is written from the MJCF by ``scripts/urdf_from_mjcf.py``; Pinocchio reads the URDF
(with the robot YAML's rotor inertias), MuJoCo simulates the MJCF. These check that the
committed URDF is what its recipe gives today and that the YAML's rotor inertias are the MJCF's;
``db_sim_robot/test/test_db_models.py`` checks, for every robot, that the two models agree on
link poses, masses, the mass matrix and gravity.
"""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import mujoco
import pytest

from humanoid_description.files import python_package_file, robot_files, robot_names
from humanoid_description.limits import load_limits
from humanoid_description.robot_yaml import robot_config

PACKAGE_ROOT = Path(__file__).resolve().parents[1]


MJCF_ROBOTS = [robot for robot in robot_names() if robot_config(robot).mujoco_model]


def _script():
    spec = importlib.util.spec_from_file_location(
        'urdf_from_mjcf', PACKAGE_ROOT / 'scripts' / 'urdf_from_mjcf.py'
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_g1_is_a_robot_from_its_wheel() -> None:
    assert 'g1' in MJCF_ROBOTS
    licence = (PACKAGE_ROOT / 'urdf' / 'LICENSE.g1').read_text(encoding='utf-8')
    assert licence.startswith('Copyright (c) 2016-2023 HangZhou YuShu')


@pytest.mark.parametrize('robot', MJCF_ROBOTS)
def test_the_committed_urdf_is_what_its_recipe_writes(robot: str) -> None:
    text = _script().make_urdf(robot)
    assert (PACKAGE_ROOT / 'urdf' / f'{robot}.urdf').read_text(encoding='utf-8') == text


@pytest.mark.parametrize('robot', MJCF_ROBOTS)
def test_the_yaml_armature_is_the_mjcf_armature(robot: str) -> None:
    urdf = robot_files(robot)[0]
    config = robot_config(robot)
    source = mujoco.MjSpec.from_file(str(python_package_file(config.mujoco_model))).compile()
    for name, value in config.armature.items():
        dof = source.jnt_dofadr[source.joint(name).id]
        assert math.isclose(value, float(source.dof_armature[dof])), name
    assert set(config.armature) == set(load_limits(urdf))
