"""A robot's URDF: its actuated joints' limits and dynamics (:class:`JointLimits`,
:class:`JointDynamics`), in ros2_control's words and SI units: [rad], [rad/s], [rad/s²], [N·m].
The URDF's ``<limit>`` has no acceleration attribute: :func:`.limits.load_limits` adds those
from the robot YAML."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from .errors import DescriptionError
from .files import description_path

#: URDF joint types that a servo drives (one DOF each).
ACTUATED_TYPES = ('revolute', 'continuous', 'prismatic')
_OTHER_TYPES = ('fixed', 'floating', 'planar')


def _is_number(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


@dataclass(frozen=True)
class JointLimits:
    """One joint's limits, in ros2_control's words (``joint_limits::JointLimits``).

    A disabled limit has its flag False and ±inf as value. Raises :class:`DescriptionError`
    naming the joint and the field if a value is NaN, a range is inverted or a maximum is not
    positive.

    Attributes:
        name: Joint name.
        has_position_limits: Whether ``min_position``/``max_position`` apply.
        min_position: Lower position limit [rad] (prismatic: [m]).
        max_position: Upper position limit [rad] (prismatic: [m]).
        has_velocity_limits: Whether ``max_velocity`` applies.
        max_velocity: Speed limit, > 0 [rad/s] (prismatic: [m/s]).
        has_effort_limits: Whether ``max_effort`` applies.
        max_effort: Torque limit, > 0 [N·m] (prismatic: [N]).
        has_acceleration_limits: Whether ``max_acceleration`` applies (default False: the
            URDF has none; the robot YAML's ``joint_limits`` section sets it).
        max_acceleration: Acceleration limit, > 0 [rad/s²] (prismatic: [m/s²]); inf: none.
    """

    name: str
    has_position_limits: bool
    min_position: float
    max_position: float
    has_velocity_limits: bool
    max_velocity: float
    has_effort_limits: bool
    max_effort: float
    has_acceleration_limits: bool = False
    max_acceleration: float = math.inf

    def __post_init__(self) -> None:
        where = f'joint {self.name!r}'
        for flag in (
            'has_position_limits',
            'has_velocity_limits',
            'has_effort_limits',
            'has_acceleration_limits',
        ):
            if not isinstance(getattr(self, flag), bool):
                raise DescriptionError(f'{where}: {flag}: expected a bool')
        for field in (
            'min_position',
            'max_position',
            'max_velocity',
            'max_effort',
            'max_acceleration',
        ):
            value = getattr(self, field)
            if not _is_number(value) or math.isnan(value):
                raise DescriptionError(f'{where}: {field}: expected a number, got {value!r}')
        if self.min_position > self.max_position:
            raise DescriptionError(
                f'{where}: min_position ({self.min_position}) > max_position ({self.max_position})'
            )
        if self.has_position_limits and not (
            math.isfinite(self.min_position) and math.isfinite(self.max_position)
        ):
            raise DescriptionError(f'{where}: min_position/max_position: expected finite limits')
        for field, flag in (
            ('max_velocity', 'has_velocity_limits'),
            ('max_effort', 'has_effort_limits'),
            ('max_acceleration', 'has_acceleration_limits'),
        ):
            value = getattr(self, field)
            if not value > 0 or (getattr(self, flag) and not math.isfinite(value)):
                raise DescriptionError(
                    f'{where}: {field}: expected a finite number > 0, got {value}'
                )

    def contains(self, position: float) -> bool:
        """Whether ``position`` [rad] is inside [min_position, max_position] (always if none)."""
        return not self.has_position_limits or self.min_position <= position <= self.max_position


@dataclass(frozen=True)
class JointDynamics:
    """URDF ``<dynamics>`` of a joint (0 where absent).

    Attributes:
        name: Joint name.
        damping: Viscous damping [N·m·s/rad].
        friction: Coulomb friction [N·m] (MuJoCo's ``frictionloss``).
    """

    name: str
    damping: float
    friction: float

    def __post_init__(self) -> None:
        for field in ('damping', 'friction'):
            value = getattr(self, field)
            if not _is_number(value) or not math.isfinite(value) or value < 0:
                raise DescriptionError(
                    f'joint {self.name!r}: {field}: expected a finite number >= 0, got {value!r}'
                )


def _read_urdf(path: Path) -> ET.Element:
    try:
        root = ET.parse(path).getroot()
    except FileNotFoundError:
        raise DescriptionError(f'{path}: no such file') from None
    except ET.ParseError as err:
        raise DescriptionError(f'{path}:{err.position[0]}: not well-formed XML: {err}') from None
    if root.tag != 'robot':
        raise DescriptionError(f'{path}: expected a <robot> root element, got <{root.tag}>')
    return root


def _actuated_joints(path: Path, root: ET.Element) -> list[tuple[str, str, ET.Element]]:
    """(name, type, element) of every actuated joint, in the order the file lists them."""
    joints: list[tuple[str, str, ET.Element]] = []
    seen: set[str] = set()
    for element in root.findall('joint'):
        name, kind = element.get('name'), element.get('type')
        if not name:
            raise DescriptionError(f'{path}: a <joint> without a name')
        if name in seen:
            raise DescriptionError(f'{path}: joint {name!r}: defined twice')
        seen.add(name)
        if kind in ACTUATED_TYPES:
            joints.append((name, kind, element))
        elif kind not in _OTHER_TYPES:
            raise DescriptionError(
                f'{path}: joint {name!r}: type {kind!r}, expected one of '
                f'{", ".join(ACTUATED_TYPES + _OTHER_TYPES)}'
            )
    return joints


def _float_attr(
    path: Path, joint: str, element: ET.Element, attr: str, default: float | None
) -> float:
    text = element.get(attr)
    if text is None:
        if default is None:
            raise DescriptionError(
                f'{path}: joint {joint!r}: <{element.tag}> needs the attribute {attr!r}'
            )
        return default
    try:
        return float(text)
    except ValueError:
        raise DescriptionError(
            f'{path}: joint {joint!r}: <{element.tag} {attr}="{text}">: expected a number'
        ) from None


def _select(path: Path, available: Sequence[str], names: Sequence[str] | None) -> list[str]:
    if names is None:
        return list(available)
    unknown = [name for name in names if name not in available]
    if unknown:
        raise DescriptionError(f'{path}: no actuated joint named {", ".join(map(repr, unknown))}')
    wanted = set(names)
    return [name for name in available if name in wanted]


def _chosen_joints(
    urdf_path: str | Path | None, names: Sequence[str] | None
) -> tuple[Path, list[tuple[str, str, ET.Element]]]:
    """The URDF's path and its actuated joints ``(name, type, element)`` among ``names``."""
    path = Path(urdf_path) if urdf_path is not None else description_path()
    joints = _actuated_joints(path, _read_urdf(path))
    chosen = set(_select(path, [name for name, _, _ in joints], names))
    return path, [joint for joint in joints if joint[0] in chosen]


def _urdf_limits(
    urdf_path: str | Path | None, names: Sequence[str] | None
) -> dict[str, JointLimits]:
    """Position, velocity and effort limits from the URDF's ``<limit>`` elements."""
    path, joints = _chosen_joints(urdf_path, names)
    limits: dict[str, JointLimits] = {}
    for name, kind, element in joints:
        limit = element.find('limit')
        if limit is None:
            if kind != 'continuous':
                raise DescriptionError(f'{path}: joint {name!r}: a {kind} joint needs <limit>')
            limit = ET.Element('limit', velocity='0', effort='0')
        velocity = _float_attr(path, name, limit, 'velocity', None)
        effort = _float_attr(path, name, limit, 'effort', None)
        bounded = kind != 'continuous'
        try:
            limits[name] = JointLimits(
                name=name,
                has_position_limits=bounded,
                min_position=_float_attr(path, name, limit, 'lower', 0.0)
                if bounded
                else -math.inf,
                max_position=_float_attr(path, name, limit, 'upper', 0.0) if bounded else math.inf,
                has_velocity_limits=velocity != 0,
                max_velocity=velocity if velocity != 0 else math.inf,
                has_effort_limits=effort != 0,
                max_effort=effort if effort != 0 else math.inf,
            )
        except DescriptionError as err:
            raise DescriptionError(f'{path}: {err}') from None
    return limits


def load_dynamics(
    urdf_path: str | Path | None = None, names: Sequence[str] | None = None
) -> dict[str, JointDynamics]:
    """Joint damping and friction from the URDF's ``<dynamics>`` (0 where absent).

    Args:
        urdf_path: The URDF (default :func:`description_path`).
        names: Only these joints (default: every actuated joint).

    Returns:
        Joint name → dynamics, in URDF order.

    Raises:
        DescriptionError: Malformed values (names the file, joint and attribute).
    """
    path, joints = _chosen_joints(urdf_path, names)
    out: dict[str, JointDynamics] = {}
    for name, _, element in joints:
        dynamics = element.find('dynamics')
        if dynamics is None:
            dynamics = ET.Element('dynamics')
        try:
            out[name] = JointDynamics(
                name=name,
                damping=_float_attr(path, name, dynamics, 'damping', 0.0),
                friction=_float_attr(path, name, dynamics, 'friction', 0.0),
            )
        except DescriptionError as err:
            raise DescriptionError(f'{path}: {err}') from None
    return out
