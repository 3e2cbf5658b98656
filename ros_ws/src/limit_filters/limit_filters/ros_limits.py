"""ROS parameters of the limit filters: robot limits in ros2_control's words, and options.

Shared by the ``joint_limit_scaler`` and ``velocity_limiter`` nodes. The limits come from the
robot description (``robot_description_file``, default the DB's URDF); a parameter file may
set ``joint_limits.<joint>.{has_position_limits, min_position, max_position,
has_velocity_limits, max_velocity, has_acceleration_limits, max_acceleration}`` (ros2_control's
names, rad, rad/s, rad/s²; the acceleration limits default to the robot YAML's) to *tighten*
them — never to widen them: limits are safety, and a wider one is refused at start-up.
"""

from __future__ import annotations

import math

from rclpy.node import Node

from humanoid_description.errors import DescriptionError
from humanoid_description.files import DEFAULT_ROBOT, robot_files
from humanoid_description.limits import LimitArrays, limit_arrays
from humanoid_description.urdf import JointLimits
from puppet_graph import param_spec, ros_io
from puppet_graph.param_spec import Range

from .errors import LimitFiltersError
from .limits import RobotLimits, load_robot_limits

LIMIT_FIELDS = (
    'has_position_limits',
    'min_position',
    'max_position',
    'has_velocity_limits',
    'max_velocity',
    'has_acceleration_limits',
    'max_acceleration',
)
#: What each ``joint_limits.<joint>.<field>`` means: the description's own field text.
LIMIT_DOCS = param_spec.field_docs(JointLimits)
TIGHTEN_ONLY = "May only tighten the robot description's limit."


#: The parameters :func:`declare_robot` declares for the robot's files, in
#: :func:`robot_paths`' order.
ROBOT_PARAMETERS = ('robot', 'robot_description_file', 'robot_config_file')


def robot_paths(robot: str, urdf: str = '', config: str = '') -> tuple[str, str]:
    """The URDF and the robot YAML that the parameters ``robot``, ``robot_description_file``
    and ``robot_config_file`` name ('' = the robot's own files)."""
    try:
        urdf_file, config_file = robot_files(robot)
    except DescriptionError as err:
        raise LimitFiltersError(f'robot: {err}') from None
    return urdf or str(urdf_file), config or str(config_file)


def declare_robot(node: Node) -> tuple[RobotLimits, list[str]]:
    """Declare ``robot``, ``robot_description_file``, ``robot_config_file`` and ``joints``;
    load the robot."""
    name = ros_io.declare_value(
        node, 'robot', DEFAULT_ROBOT, "the robot by name (db, g1: humanoid_description's files)"
    )
    urdf = ros_io.declare_value(
        node, 'robot_description_file', '', "the robot's URDF ('' = the robot's)"
    )
    config = ros_io.declare_value(
        node,
        'robot_config_file',
        '',
        "the robot's YAML: acceleration limits, k_s ('' = the robot's)",
    )
    robot = load_robot_limits(*robot_paths(name, urdf, config))
    joints: tuple[str, ...] = ros_io.declare_value(
        node, 'joints', (), 'the joints this stage filters, in this order ([] = all of the robot)'
    )
    names = list(joints) if joints else list(robot.limits.names)
    robot.limits.select(names)  # refuses a joint the robot does not have
    return robot, names


def declare_limits(node: Node, robot: RobotLimits, names: list[str]) -> LimitArrays:
    """Declare ``joint_limits.<joint>.<field>`` per joint; the limits in force, checked."""
    described = robot.limits.select(names)
    limits: dict[str, JointLimits] = {}
    for j, name in enumerate(names):
        lo, hi = float(described.min_position[j]), float(described.max_position[j])
        vmax = float(described.max_velocity[j])
        amax = float(described.acceleration[j])
        defaults: dict[str, bool | float] = {
            'has_position_limits': math.isfinite(lo) and math.isfinite(hi),
            'min_position': lo,
            'max_position': hi,
            'has_velocity_limits': math.isfinite(vmax),
            'max_velocity': vmax,
            'has_acceleration_limits': math.isfinite(amax),
            'max_acceleration': amax,
        }
        tighter = {  # the ranges a value may only tighten within (checked below, in its words)
            'min_position': Range(lo, hi, high_open=False),
            'max_position': Range(lo, hi, high_open=False),
            'max_velocity': Range(0.0, vmax, low_open=True, high_open=False),
            'max_acceleration': Range(0.0, amax, low_open=True, high_open=False),
        }
        values = {
            key: ros_io.declare_value(
                node,
                f'joint_limits.{name}.{key}',
                default,
                f'{LIMIT_DOCS[key]} {TIGHTEN_ONLY}',
                tighter.get(key),
                enforce=False,
            )
            for key, default in defaults.items()
        }
        try:
            limit = JointLimits(name=name, has_effort_limits=False, max_effort=math.inf, **values)
        except (DescriptionError, TypeError, ValueError) as exc:
            raise LimitFiltersError(f'joint_limits.{name}: {exc}') from None
        keeps = {
            'has_position_limits': limit.has_position_limits
            or not defaults['has_position_limits'],
            'min_position': limit.min_position >= lo,
            'max_position': limit.max_position <= hi,
            'has_velocity_limits': limit.has_velocity_limits
            or not defaults['has_velocity_limits'],
            'max_velocity': limit.max_velocity <= vmax,
            'has_acceleration_limits': limit.has_acceleration_limits
            or not defaults['has_acceleration_limits'],
            'max_acceleration': limit.max_acceleration <= amax,
        }
        wider = [key for key, ok in keeps.items() if not ok]
        if wider:
            raise LimitFiltersError(
                f"joint_limits.{name}.{wider[0]}: may only tighten the robot description's "
                f'limits ([{lo:.6g}, {hi:.6g}] rad, {vmax:.6g} rad/s, {amax:.6g} rad/s²), got '
                f'{values[wider[0]]}'
            )
        limits[name] = limit
    return limit_arrays(limits, names)
