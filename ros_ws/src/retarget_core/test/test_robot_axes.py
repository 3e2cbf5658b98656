"""A 3-DOF group whose axes are not mutually orthogonal (the G1's tilted shoulder pitch): the
split with the middle angle offset, and singular angles found from the axes, not assumed."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from humanoid_description.files import config_path, description_path
from humanoid_description.robot_yaml import load_robot_config
from retarget_core.config import robot_map_path
from retarget_core.errors import RetargetConfigError
from retarget_core.euler import wrap
from retarget_core.robot import RobotKinematics
from retarget_core.robot_map import load_robot_map


def _robot(name: str) -> RobotKinematics:
    return RobotKinematics(load_robot_map(robot_map_path(name)), description_path(name))


def test_the_g1_shoulder_axes_are_tilted_and_its_split_offset() -> None:
    robot = _robot('g1')
    group = {g.spec.name: g for g in robot.groups}
    shoulder = group['left_shoulder']
    assert shoulder.axes[0] @ shoulder.axes[2] == pytest.approx(math.sin(0.27931), abs=1e-4)
    assert shoulder.offset[1] == pytest.approx(0.27931, abs=1e-4)
    assert group['right_shoulder'].offset[1] == pytest.approx(-0.27931, abs=1e-4)
    assert not group['trunk'].offset.any() and not group['left_wrist'].offset.any()
    # the split gives back the joint angles of random configurations (within the limits)
    lo, hi = robot.position_limits()
    rng = np.random.default_rng(5)
    q = rng.uniform(lo[shoulder.q_index], hi[shoulder.q_index], (200, 3))
    m = shoulder.frame.T @ shoulder.relative_rotation(q) @ shoulder.split_rotation.T
    phi = Rotation.from_matrix(m @ shoulder.frame).as_euler('XYZ')
    back = shoulder.to_q(phi)
    inside = np.abs(shoulder.to_phi(q)[:, 1]) < math.pi / 2  # solution A's; else B's
    assert inside.sum() > 50
    np.testing.assert_allclose(wrap(back[inside] - q[inside]), 0.0, atol=1e-9)


@pytest.mark.parametrize('robot_name', ['db', 'g1', 'h1'])
def test_the_robot_yaml_singular_angles_are_the_axes(robot_name: str) -> None:
    """humanoid_description's singular joint sets (which the limit filters read) say what the
    axes give: the middle joint's ``δ ± 90°``."""
    robot = _robot(robot_name)
    config = load_robot_config(config_path(robot_name), description_path(robot_name))
    by_joints = {tuple(robot.names[i] for i in g.q_index): g for g in robot.groups}
    checked = 0
    for joint_set in config.singularities.values():
        for chain in joint_set.chains.values():
            group = by_joints[chain]
            found = sorted(group.offset[1] + s * math.pi / 2 for s in (1, -1))
            np.testing.assert_allclose(sorted(joint_set.singular_at), found, atol=1e-4)
            checked += 1
    assert checked >= 2


def test_a_map_whose_singular_angles_the_axes_contradict_is_refused() -> None:
    robot_map = load_robot_map(robot_map_path('db'))
    groups = tuple(
        dataclasses.replace(g, singular_at=(math.radians(80.0),)) if g.name == 'neck' else g
        for g in robot_map.groups
    )
    with pytest.raises(RetargetConfigError, match='singular_at_deg: 80: the axes make the group'):
        RobotKinematics(dataclasses.replace(robot_map, groups=groups), description_path())
