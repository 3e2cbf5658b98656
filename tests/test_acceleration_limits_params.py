"""Acceleration limits as node parameters (issue 14, item 3): ros2_control's
``joint_limits.<joint>.{has_acceleration_limits, max_acceleration}``, defaults from the robot
YAML, tightened (never widened) like position and velocity limits."""

from __future__ import annotations

import math
from collections.abc import Iterator

import pytest
import rclpy
from rclpy.parameter import Parameter

from limit_filters.errors import LimitFiltersError
from limit_filters.limits import load_robot_limits
from limit_filters.ros_limits import declare_limits


@pytest.fixture()
def context(ros_domain: int) -> Iterator[rclpy.Context]:
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=ros_domain)
    yield context
    rclpy.shutdown(context=context)


def declared(context: rclpy.Context, **overrides: float | bool) -> object:
    node = rclpy.create_node(
        'velocity_limiter',
        context=context,
        parameter_overrides=[
            Parameter(k.replace('__', '.'), value=v) for k, v in overrides.items()
        ],
    )
    try:
        robot = load_robot_limits()
        return declare_limits(node, robot, list(robot.limits.names))
    finally:
        node.destroy_node()


def test_the_robot_yamls_acceleration_limits_are_the_defaults(context: rclpy.Context) -> None:
    robot = load_robot_limits()
    limits = declared(context)
    assert list(limits.acceleration) == list(robot.limits.acceleration)
    assert all(math.isfinite(a) and a > 0 for a in limits.acceleration)


def test_an_acceleration_limit_can_be_tightened(context: rclpy.Context) -> None:
    robot = load_robot_limits()
    j = robot.limits.names.index('L_SFE')
    limits = declared(context, joint_limits__L_SFE__max_acceleration=50.0)
    assert limits.acceleration[j] == 50.0
    others = [a for k, a in enumerate(limits.acceleration) if k != j]
    assert others == [a for k, a in enumerate(robot.limits.acceleration) if k != j]


@pytest.mark.parametrize(
    ('override', 'field'),
    [
        ({'joint_limits__L_SFE__max_acceleration': 1.0e3}, 'max_acceleration'),
        ({'joint_limits__L_SFE__has_acceleration_limits': False}, 'has_acceleration_limits'),
    ],
)
def test_an_acceleration_limit_cannot_be_widened(
    context: rclpy.Context, override: dict[str, float | bool], field: str
) -> None:
    with pytest.raises(LimitFiltersError, match=f'joint_limits.L_SFE.{field}: may only tighten'):
        declared(context, **override)
