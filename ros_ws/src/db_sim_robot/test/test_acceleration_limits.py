"""Acceleration limits of the DB (robot YAML ``joint_limits``) and the guard's check of them."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from db_sim_robot.safety import CommandGuard
from humanoid_description.errors import DescriptionError
from humanoid_description.files import config_path, description_path
from humanoid_description.limits import limit_arrays, load_limits
from humanoid_description.models import pinocchio_joint_addresses, pinocchio_model
from humanoid_description.robot_yaml import load_robot_config


def test_the_description_holds_acceleration_limits_in_ros2_control_words() -> None:
    limits = load_limits()
    assert all(limit.has_acceleration_limits for limit in limits.values())
    assert limits['L_EB'].max_acceleration == 290.0 and limits['B_TFE'].max_acceleration == 11.0
    urdf_only = load_limits(description_path())  # a URDF has none
    assert not urdf_only['L_EB'].has_acceleration_limits
    assert load_robot_config().max_acceleration('R_SAA') == 110.0


def test_the_limits_are_half_of_what_the_torque_limits_give_on_the_model() -> None:
    """Rule of db_robot.yaml: half the smallest acceleration a joint reaches with the torque
    left after gravity, other joints holding against the coupling; the same on both sides."""
    model = pinocchio_model()
    data = model.createData()
    limits = load_limits()
    names = list(limits)
    qi, vi = pinocchio_joint_addresses(model, names)
    lo = np.array([limits[n].min_position for n in names])
    hi = np.array([limits[n].max_position for n in names])
    effort = np.array([limits[n].max_effort for n in names])
    amax = np.array([limits[n].max_acceleration for n in names])
    rng = np.random.default_rng(7)
    smallest = np.full(len(names), np.inf)
    for _ in range(300):
        q = pin.neutral(model)
        q[qi] = rng.uniform(lo, hi)
        mass = pin.crba(model, data, q)
        mass = np.triu(mass) + np.triu(mass, 1).T
        m = mass[np.ix_(vi, vi)]
        room = effort - np.abs(pin.computeGeneralizedGravity(model, data, q)[vi])
        coupled = np.min(room[:, None] / np.maximum(np.abs(m), 1e-12), axis=0)
        smallest = np.minimum(smallest, np.minimum(room / np.diag(m), coupled))
    ratio = dict(zip(names, (amax / smallest).round(3), strict=True))
    # never more than the rule allows (5 % for poses the YAML's 3000 found and these did not)
    assert np.all(amax <= 0.5 * 1.05 * smallest), ratio
    assert np.all(amax >= 0.4 * smallest), ratio
    for j, name in enumerate(names):
        if name.startswith('L_'):
            assert amax[names.index('R_' + name[2:])] == amax[j]


def test_a_bad_joint_limits_entry_names_the_key(tmp_path) -> None:
    text = config_path().read_text()
    bad = text.replace(
        'L_EB:  {has_acceleration_limits: true, max_acceleration: 290.0}',
        'L_EB:  {has_acceleration_limits: true, max_acceleration: -1.0}',
    )
    path = tmp_path / 'db_robot.yaml'
    path.write_text(bad)
    with pytest.raises(DescriptionError, match='joint_limits.L_EB.max_acceleration'):
        load_limits(config_path=path)


def test_the_guard_counts_commands_beyond_the_acceleration_limit() -> None:
    limits = load_limits()
    envelope = limit_arrays(limits, ['L_EB'])
    dt = 1.0 / 120.0
    guard = CommandGuard(envelope, [1.0])
    q, v = 1.0, 0.0
    guard.apply(np.array([q]), np.array([v]), dt)  # a stream's first frame: its velocity
    for accel in (100.0, -150.0, 200.0, -250.0, 300.0):  # [rad/s²]; the limit is 290
        v += accel * dt
        q += v * dt
        guard.apply(np.array([q]), np.array([v]), dt)
    assert guard.exceeded == {'acceleration:L_EB': 1}
    assert guard.acceleration_ratio[0] == pytest.approx(300.0 / 290.0)
    assert not guard.clamped  # checked, not changed
