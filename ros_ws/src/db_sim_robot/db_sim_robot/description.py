"""The Sarcos DB description: one URDF, and a YAML of what a URDF cannot hold.

``urdf/db.urdf`` is the robot: the ROS ``robot_description``, and the file Pinocchio and
MuJoCo both load (:func:`pinocchio_model`, :func:`mujoco_model`); no other model file exists.
``config/db_robot.yaml`` holds the servo gains, the actuator lag, the physics step, the
assessment joints, the singular 3-DOF joints, the velocity-filter stiffness and the joints'
acceleration limits (:func:`load_robot_config`). Joint limits use ros2_control's names
(:class:`JointLimits`), SI units throughout: [rad], [rad/s], [rad/s²], [N·m], [s]. As in
ros2_control, position, velocity and effort limits come from the URDF's ``<limit>`` (which
has no acceleration attribute) and acceleration limits from a ``joint_limits`` parameter
section (``has_acceleration_limits``, ``max_acceleration``); :func:`load_limits` merges both.

Another robot comes in the same way: its URDF and a YAML of the same schema.
"""

from __future__ import annotations

import dataclasses
import math
import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from types import MappingProxyType
from typing import Any

import mujoco
import numpy as np
import numpy.typing as npt
import pinocchio as pin
import yaml
from ament_index_python.packages import get_package_share_directory

from .errors import DescriptionError

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

PACKAGE = 'db_sim_robot'
URDF_FILE = 'db.urdf'
CONFIG_FILE = 'db_robot.yaml'
_SOURCE_ROOT = Path(__file__).resolve().parents[1]

#: URDF joint types that a servo drives (one DOF each).
ACTUATED_TYPES = ('revolute', 'continuous', 'prismatic')
_OTHER_TYPES = ('fixed', 'floating', 'planar')

#: Chain keys of a singular joint set in the YAML.
CHAIN_SIDES = ('left', 'right', 'center')

#: The SPEC §2.3 filter (error e, rate ė per frame) is stable only for k_s < (2√2 − 2)².
MAX_VELOCITY_FILTER_K_S = (2.0 * math.sqrt(2.0) - 2.0) ** 2


# --- files ----------------------------------------------------------------------------------
def _package_file(folder: str, name: str) -> Path:
    try:
        share: Path | None = Path(get_package_share_directory(PACKAGE))
    except (LookupError, OSError, ValueError):  # not installed / no AMENT_PREFIX_PATH
        share = None
    if share is not None and (share / folder / name).is_file():
        return share / folder / name
    return _SOURCE_ROOT / folder / name


def description_path() -> Path:
    """The DB URDF: the installed ``share/db_sim_robot/urdf/db.urdf``, else the source file.

    Returns:
        Path of ``db.urdf``.
    """
    return _package_file('urdf', URDF_FILE)


def config_path() -> Path:
    """The DB configuration: the installed ``share/db_sim_robot/config/db_robot.yaml``, else
    the source file.

    Returns:
        Path of ``db_robot.yaml``.
    """
    return _package_file('config', CONFIG_FILE)


# --- URDF: limits and joint dynamics --------------------------------------------------------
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


def load_limits(
    urdf_path: str | Path | None = None,
    names: Sequence[str] | None = None,
    config_path: str | Path | None = None,
) -> dict[str, JointLimits]:
    """Joint limits of a robot, as ros2_control reads them: the URDF, then ``joint_limits``.

    Revolute and prismatic joints have position limits ``lower``/``upper``; continuous joints
    none. ``velocity`` and ``effort`` of 0 mean "no limit" (flag False, value inf). The URDF
    cannot hold acceleration limits; they come from the ``joint_limits`` section of the robot
    YAML (ros2_control's parameter names ``has_acceleration_limits``, ``max_acceleration``).

    Args:
        urdf_path: The URDF (default :func:`description_path`).
        names: Only these joints (default: every actuated joint). Unknown names raise.
        config_path: The robot YAML whose ``joint_limits`` apply (default: the DB's
            :func:`config_path` when ``urdf_path`` is the default too; for another URDF,
            none unless given: a YAML belongs to its URDF).

    Returns:
        Joint name → limits, ordered as the URDF lists its actuated joints.

    Raises:
        DescriptionError: Malformed URDF, YAML or limits (names the file, joint and key).
    """
    if config_path is None and urdf_path is None:
        config_path = _package_file('config', CONFIG_FILE)
    limits = _urdf_limits(urdf_path, names)
    if config_path is not None:
        yaml_path = Path(config_path)
        extra = _joint_limits_section(_read_yaml(yaml_path).get('joint_limits', {}), yaml_path)
        for joint, (has, value) in extra.items():
            if joint in limits:
                try:
                    limits[joint] = replace(
                        limits[joint], has_acceleration_limits=has, max_acceleration=value
                    )
                except DescriptionError as err:
                    raise DescriptionError(f'{yaml_path}: joint_limits.{joint}: {err}') from None
    return limits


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


# --- YAML: gains and the rest ---------------------------------------------------------------
@dataclass(frozen=True)
class JointGains:
    """PD gains of one joint's servo: τ = kp (q_des − q) + kv (qd_des − qd) + τ_ff.

    Attributes:
        name: Joint name.
        kp: Position gain, > 0 [N·m/rad].
        kv: Velocity gain, >= 0 [N·m·s/rad].
    """

    name: str
    kp: float
    kv: float

    def __post_init__(self) -> None:
        _require(self.kp, f'gains.{self.name}.kp', minimum=0.0, strict=True)
        _require(self.kv, f'gains.{self.name}.kv', minimum=0.0, strict=False)


@dataclass(frozen=True)
class SingularJointSet:
    """3-DOF joints (one chain per side) that lose a DOF where their outer axes align.

    At ``chain[singular_index] = v`` for v in ``singular_at`` the axes of the other two joints
    are parallel (SPEC §2.1: the DB shoulder at SAA = ±90°); only their sum or difference is
    then defined.

    Attributes:
        name: Group name, e.g. ``shoulders``.
        chains: Side (``left``, ``right``, ``center``) → the three joint names, in chain order.
        singular_index: Which joint of the chain is singular (0, 1 or 2).
        singular_at: That joint's singular angles [rad].
    """

    name: str
    chains: Mapping[str, tuple[str, str, str]]
    singular_index: int
    singular_at: tuple[float, ...]

    def __post_init__(self) -> None:
        key = f'singularities.{self.name}'
        object.__setattr__(self, 'chains', MappingProxyType(dict(self.chains)))
        object.__setattr__(self, 'singular_at', tuple(self.singular_at))
        if not self.chains:
            raise DescriptionError(f'{key}: expected at least one of {", ".join(CHAIN_SIDES)}')
        for side, chain in self.chains.items():
            if side not in CHAIN_SIDES:
                raise DescriptionError(f'{key}.{side}: unknown side, expected {CHAIN_SIDES}')
            if len(chain) != 3 or len(set(chain)) != 3:
                raise DescriptionError(f'{key}.{side}: expected 3 distinct joints, got {chain}')
        if isinstance(self.singular_index, bool) or self.singular_index not in (0, 1, 2):
            raise DescriptionError(
                f'{key}.singular_index: expected 0, 1 or 2, got {self.singular_index!r}'
            )
        if not self.singular_at:
            raise DescriptionError(f'{key}.singular_at: expected at least one angle [rad]')
        for value in self.singular_at:
            _require(value, f'{key}.singular_at', minimum=None, strict=False)

    def singular_joints(self) -> dict[str, str]:
        """Side → the name of that side's singular joint (e.g. ``left`` → ``L_SAA``)."""
        return {side: chain[self.singular_index] for side, chain in self.chains.items()}


@dataclass(frozen=True)
class RobotConfig:
    """What the URDF cannot hold, validated on construction (see ``config/db_robot.yaml``).

    Attributes:
        timestep: Physics step and servo period [s].
        actuator_lag: First-order time constant of every actuator's torque [s] (0: none).
        pelvis_height: Pelvis origin above the floor [m] (the URDF root is the world origin).
        gains: Joint name → PD gains, one per actuated joint.
        assessment_joints: The joints SPEC §2.5's error matrix sums over.
        singularities: Group name → singular 3-DOF joint set.
        joint_groups: Group name → joints; every joint is in exactly one group.
        velocity_filter_k_s: Group name → stiffness k_s of the SPEC §2.3 velocity filter
            [1/frame²], quoted at the paper's 120 Hz (a proposal for limit_filters, which
            keeps the filter's response in seconds the same at other rates).
        joint_limits: Joint name → (has_acceleration_limits, max_acceleration [rad/s²]):
            what the URDF cannot hold, in ros2_control's words (optional section).
    """

    timestep: float
    actuator_lag: float
    pelvis_height: float
    gains: Mapping[str, JointGains]
    assessment_joints: tuple[str, ...]
    singularities: Mapping[str, SingularJointSet]
    joint_groups: Mapping[str, tuple[str, ...]]
    velocity_filter_k_s: Mapping[str, float]
    joint_limits: Mapping[str, tuple[bool, float]] = dataclasses.field(default_factory=dict)

    def __post_init__(self) -> None:
        names = ('gains', 'singularities', 'joint_groups', 'velocity_filter_k_s', 'joint_limits')
        for name in names:
            object.__setattr__(self, name, MappingProxyType(dict(getattr(self, name))))
        object.__setattr__(self, 'assessment_joints', tuple(self.assessment_joints))
        _require(self.timestep, 'timestep', minimum=0.0, strict=True)
        _require(self.actuator_lag, 'actuator_lag', minimum=0.0, strict=False)
        _require(self.pelvis_height, 'pelvis_height', minimum=0.0, strict=False)
        if not self.gains:
            raise DescriptionError('gains: expected one entry per joint')
        for name, gains in self.gains.items():
            if not isinstance(gains, JointGains) or gains.name != name:
                raise DescriptionError(f'gains.{name}: expected JointGains named {name!r}')
        self._check_known('assessment_joints', self.assessment_joints)
        if not self.assessment_joints:
            raise DescriptionError('assessment_joints: expected at least one joint')
        for group_name, group in self.singularities.items():
            if not isinstance(group, SingularJointSet) or group.name != group_name:
                raise DescriptionError(f'singularities.{group_name}: expected a SingularJointSet')
            for side, chain in group.chains.items():
                self._check_known(f'singularities.{group_name}.{side}', chain)
        owner: dict[str, str] = {}
        for group_name, members in self.joint_groups.items():
            self._check_known(f'joint_groups.{group_name}', members)
            for joint in members:
                if joint in owner:
                    raise DescriptionError(
                        f'joint_groups.{group_name}: {joint} is already in group {owner[joint]}'
                    )
                owner[joint] = group_name
        for joint in self.gains:
            if joint not in owner:
                raise DescriptionError(f'joint_groups: joint {joint} is in no group')
        for group_name in self.joint_groups:
            if group_name not in self.velocity_filter_k_s:
                raise DescriptionError(f'velocity_filter_k_s.{group_name}: missing')
        for group_name, k_s in self.velocity_filter_k_s.items():
            if group_name not in self.joint_groups:
                raise DescriptionError(f'velocity_filter_k_s.{group_name}: no such joint group')
            _require(k_s, f'velocity_filter_k_s.{group_name}', minimum=0.0, strict=True)
            if not k_s < MAX_VELOCITY_FILTER_K_S:
                raise DescriptionError(
                    f'velocity_filter_k_s.{group_name}: {k_s} makes the filter unstable, '
                    f'expected < {MAX_VELOCITY_FILTER_K_S:.4f}'
                )

        for joint in self.joint_limits:
            if joint not in self.gains:
                raise DescriptionError(f'joint_limits.{joint}: unknown joint (not in gains)')

    def max_acceleration(self, joint: str) -> float:
        """Acceleration limit [rad/s²] of ``joint`` (inf: none)."""
        return self.joint_limits.get(joint, (False, math.inf))[1]

    def _check_known(self, key: str, joints: Sequence[str]) -> None:
        if len(set(joints)) != len(joints):
            raise DescriptionError(f'{key}: a joint is listed twice in {list(joints)}')
        for joint in joints:
            if joint not in self.gains:
                raise DescriptionError(f'{key}: unknown joint {joint!r} (not in gains)')

    @property
    def joint_names(self) -> tuple[str, ...]:
        """The joints that have gains, in the YAML's order."""
        return tuple(self.gains)

    def gain_vectors(self, names: Sequence[str]) -> tuple[FloatArray, FloatArray]:
        """kp [N·m/rad] and kv [N·m·s/rad] for ``names``, in that order, shapes (len(names),).

        Raises:
            DescriptionError: A name without gains.
        """
        missing = [name for name in names if name not in self.gains]
        if missing:
            raise DescriptionError(f'gains: no entry for {", ".join(missing)}')
        kp = np.array([self.gains[name].kp for name in names], dtype=np.float64)
        kv = np.array([self.gains[name].kv for name in names], dtype=np.float64)
        return kp, kv

    def group_of(self, joint: str) -> str:
        """The joint group ``joint`` belongs to."""
        for group_name, members in self.joint_groups.items():
            if joint in members:
                return group_name
        raise DescriptionError(f'joint_groups: no group holds joint {joint!r}')

    def k_s(self, joint: str) -> float:
        """Velocity-filter stiffness k_s [1/frame²] of ``joint`` (from its group)."""
        return self.velocity_filter_k_s[self.group_of(joint)]

    def check_joints(self, names: Sequence[str], source: str = 'the URDF') -> None:
        """Check the gains cover exactly the joints ``names`` (the robot's actuated joints).

        Raises:
            DescriptionError: Naming the first missing or extra joint.
        """
        _check_gain_joints(self.gains, names, source)


def _check_gain_joints(gains: Mapping[str, object], names: Sequence[str], source: str) -> None:
    for name in names:
        if name not in gains:
            raise DescriptionError(f'gains.{name}: missing (joint {name} of {source})')
    for name in gains:
        if name not in names:
            raise DescriptionError(f'gains.{name}: no such joint in {source}')


def _require(value: object, key: str, minimum: float | None, strict: bool) -> None:
    """A finite number (``> minimum`` if strict, else ``>= minimum``), or raise naming key."""
    ok = False
    if isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value):
        ok = minimum is None or (value > minimum if strict else value >= minimum)
    if not ok:
        bound = '' if minimum is None else f' {">" if strict else ">="} {minimum:g}'
        raise DescriptionError(f'{key}: expected a finite number{bound}, got {value!r}')


_TOP_KEYS = (
    'timestep',
    'actuator_lag',
    'pelvis_height',
    'gains',
    'assessment_joints',
    'singularities',
    'joint_groups',
    'velocity_filter_k_s',
)


def _mapping(value: object, key: str) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise DescriptionError(f'{key}: expected a mapping, got {type(value).__name__}')
    for k in value:
        if not isinstance(k, str):
            raise DescriptionError(f'{key}: expected string keys, got {k!r}')
    return value


def _keys(
    mapping: Mapping[str, Any], key: str, required: Sequence[str], optional: Sequence[str] = ()
) -> None:
    for k in mapping:
        if k not in required and k not in optional:
            expected = ', '.join([*required, *optional])
            raise DescriptionError(f'{key}.{k}: unknown key (expected {expected})'.lstrip('.'))
    for k in required:
        if k not in mapping:
            raise DescriptionError(f'{key}.{k}: missing'.lstrip('.'))


def _names(value: object, key: str) -> tuple[str, ...]:
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise DescriptionError(f'{key}: expected a list of joint names, got {value!r}')
    return tuple(value)


def _number(value: object, key: str) -> float:
    if not isinstance(value, int | float) or isinstance(value, bool):
        raise DescriptionError(f'{key}: expected a number, got {value!r}')
    return float(value)


def _read_yaml(path: Path) -> Any:
    """The parsed YAML file, or :class:`DescriptionError` naming the file (and line)."""
    try:
        with path.open(encoding='utf-8') as stream:
            return yaml.safe_load(stream)
    except FileNotFoundError:
        raise DescriptionError(f'{path}: no such file') from None
    except UnicodeDecodeError:
        raise DescriptionError(
            f'{path}: not a text file (a YAML robot description expected)'
        ) from None
    except OSError as err:
        raise DescriptionError(f'{path}: cannot read: {err.strerror}') from None
    except yaml.YAMLError as err:
        mark = getattr(err, 'problem_mark', None)
        where = f':{mark.line + 1}' if mark is not None else ''
        raise DescriptionError(f'{path}{where}: not valid YAML: {err}') from None


#: Keys of a joint's entry in the YAML's ``joint_limits`` (ros2_control's parameter names).
JOINT_LIMIT_KEYS = ('has_acceleration_limits', 'max_acceleration')


def _joint_limits_section(
    value: object, source: Path | str | None = None
) -> dict[str, tuple[bool, float]]:
    """Joint → (has_acceleration_limits, max_acceleration [rad/s²]) from ``joint_limits``.

    A disabled limit is (False, inf) whatever its value, as in ros2_control.
    """
    where = f'{source}: ' if source is not None else ''
    try:
        section = _mapping({} if value is None else value, 'joint_limits')
        out: dict[str, tuple[bool, float]] = {}
        for joint, entry in section.items():
            key = f'joint_limits.{joint}'
            fields = _mapping(entry, key)
            _keys(fields, key, JOINT_LIMIT_KEYS)
            has = fields['has_acceleration_limits']
            if not isinstance(has, bool):
                raise DescriptionError(
                    f'{key}.has_acceleration_limits: expected a bool, got {has!r}'
                )
            amax = fields['max_acceleration']
            if has:
                _require(amax, f'{key}.max_acceleration', minimum=0.0, strict=True)
            out[joint] = (has, float(amax) if has else math.inf)
    except DescriptionError as err:
        raise DescriptionError(f'{where}{err}') from None
    return out


def robot_config_from_dict(
    data: object, joint_names: Sequence[str] | None = None, source: str = 'the URDF'
) -> RobotConfig:
    """A :class:`RobotConfig` from the parsed YAML (a mapping with the keys of the file).

    Args:
        data: The parsed YAML.
        joint_names: If given, the robot's actuated joints: the gains must cover exactly these.
        source: Where ``joint_names`` come from, for messages.

    Raises:
        DescriptionError: An unknown or missing key, a wrong type or value, a joint without
            gains (names the key).
    """
    top = _mapping(data, 'the configuration')
    _keys(top, '', _TOP_KEYS, ('joint_limits',))
    gains: dict[str, JointGains] = {}
    for joint, entry in _mapping(top['gains'], 'gains').items():
        fields = _mapping(entry, f'gains.{joint}')
        _keys(fields, f'gains.{joint}', ('kp', 'kv'))
        gains[joint] = JointGains(
            joint,
            _number(fields['kp'], f'gains.{joint}.kp'),
            _number(fields['kv'], f'gains.{joint}.kv'),
        )
    if joint_names is not None:
        _check_gain_joints(gains, joint_names, source)
    singularities: dict[str, SingularJointSet] = {}
    for group, entry in _mapping(top['singularities'], 'singularities').items():
        key = f'singularities.{group}'
        fields = _mapping(entry, key)
        _keys(fields, key, ('singular_index', 'singular_at'), CHAIN_SIDES)
        chains = {}
        for side in CHAIN_SIDES:
            if side in fields:
                chain = _names(fields[side], f'{key}.{side}')
                if len(chain) != 3:
                    raise DescriptionError(f'{key}.{side}: expected 3 joints, got {list(chain)}')
                chains[side] = (chain[0], chain[1], chain[2])
        index = fields['singular_index']
        if not isinstance(index, int) or isinstance(index, bool):
            raise DescriptionError(f'{key}.singular_index: expected 0, 1 or 2, got {index!r}')
        at = fields['singular_at']
        if not isinstance(at, list):
            raise DescriptionError(f'{key}.singular_at: expected a list of angles [rad]')
        singularities[group] = SingularJointSet(
            group, chains, index, tuple(_number(v, f'{key}.singular_at') for v in at)
        )
    groups = {
        name: _names(members, f'joint_groups.{name}')
        for name, members in _mapping(top['joint_groups'], 'joint_groups').items()
    }
    k_s = {
        name: _number(value, f'velocity_filter_k_s.{name}')
        for name, value in _mapping(top['velocity_filter_k_s'], 'velocity_filter_k_s').items()
    }
    return RobotConfig(
        timestep=_number(top['timestep'], 'timestep'),
        actuator_lag=_number(top['actuator_lag'], 'actuator_lag'),
        pelvis_height=_number(top['pelvis_height'], 'pelvis_height'),
        gains=gains,
        assessment_joints=_names(top['assessment_joints'], 'assessment_joints'),
        singularities=singularities,
        joint_groups=groups,
        velocity_filter_k_s=k_s,
        joint_limits=_joint_limits_section(top.get('joint_limits')),
    )


def load_robot_config(
    path: str | Path | None = None, urdf_path: str | Path | None = None
) -> RobotConfig:
    """Read and validate ``db_robot.yaml`` against the URDF's actuated joints.

    Args:
        path: The YAML (default :func:`config_path`).
        urdf_path: The URDF whose actuated joints the gains must cover exactly (default
            :func:`description_path`).

    Returns:
        The validated configuration.

    Raises:
        DescriptionError: ``<file>: <key>: <what was expected>`` for an unknown or missing key,
            a wrong type, a bad value, or a joint without gains.
    """
    path = Path(path) if path is not None else config_path()
    data = _read_yaml(path)
    urdf = Path(urdf_path) if urdf_path is not None else description_path()
    joints = list(_urdf_limits(urdf, None))
    try:
        config = robot_config_from_dict(data, joints, f'the URDF {urdf.name}')
    except DescriptionError as err:
        raise DescriptionError(f'{path}: {err}') from None
    return config


# --- models ---------------------------------------------------------------------------------
def pinocchio_model(urdf_path: str | Path | None = None) -> pin.Model:
    """The fixed-base Pinocchio model of the URDF (the root link is the universe).

    Args:
        urdf_path: The URDF (default :func:`description_path`).

    Returns:
        ``pinocchio.Model``; its frames carry the URDF link names.

    Raises:
        DescriptionError: Pinocchio cannot read the file.
    """
    path = Path(urdf_path) if urdf_path is not None else description_path()
    if not path.is_file():
        raise DescriptionError(f'{path}: no such file')
    try:
        return pin.buildModelFromUrdf(str(path))
    except (RuntimeError, ValueError) as err:
        raise DescriptionError(f'{path}: Pinocchio cannot read it: {err}') from None


def mujoco_model(
    urdf_path: str | Path | None = None, config: RobotConfig | None = None
) -> mujoco.MjModel:
    """The MuJoCo model compiled from the same URDF, with one torque actuator per joint.

    MuJoCo fuses the URDF root link into the world (the fixed pelvis). This adds, per actuated
    joint and in URDF order, an actuator of the same name: ``ctrl`` is the commanded torque
    [N·m], clamped to ±effort limit (``ctrllimited``); the applied torque follows it through a
    first-order lag ``config.actuator_lag`` (MuJoCo ``filterexact`` dynamics, state ``act``)
    and is clamped to ±effort (``forcelimited``). Joint ranges stay in radians (from the URDF)
    and act as hard stops (limit constraint time constant two physics steps);
    damping and Coulomb friction (``frictionloss``) are set from the URDF ``<dynamics>``. The
    time step is ``config.timestep``. Contacts are disabled (``mjDSBL_CONTACT``): the DB
    simulation tracks joint trajectories and does not model self-collision; the collision
    geometry stays in the model for rendering.

    Args:
        urdf_path: The URDF (default :func:`description_path`).
        config: Gains, lag and time step (default :func:`load_robot_config`).

    Returns:
        The compiled ``mujoco.MjModel``.

    Raises:
        DescriptionError: MuJoCo cannot read the URDF, or ``config`` does not match its joints.
    """
    path = Path(urdf_path) if urdf_path is not None else description_path()
    if config is None:
        config = load_robot_config(urdf_path=path)
    limits = load_limits(path)
    dynamics = load_dynamics(path)
    config.check_joints(list(limits), source=str(path))
    try:
        spec = mujoco.MjSpec.from_file(str(path))
    except ValueError as err:
        raise DescriptionError(f'{path}: MuJoCo cannot read it: {err}') from None
    spec.option.timestep = config.timestep
    spec.option.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    for name, limit in limits.items():
        joint = spec.joint(name)
        if joint is None:
            raise DescriptionError(f'{path}: MuJoCo has no joint {name!r} after import')
        damping = np.zeros_like(np.asarray(joint.damping, dtype=np.float64))
        damping.flat[0] = dynamics[name].damping
        joint.damping = damping if damping.size > 1 else float(damping.flat[0])
        joint.frictionloss = dynamics[name].friction
        # the joint's limits are hard stops: the stiffest limit constraint the step resolves
        joint.solref_limit = [2.0 * config.timestep, 1.0]
        joint.solimp_limit = [0.99, 0.999, 0.001, 0.5, 2.0]
        actuator = spec.add_actuator()
        actuator.name = name
        actuator.target = name
        actuator.trntype = mujoco.mjtTrn.mjTRN_JOINT
        actuator.gaintype = mujoco.mjtGain.mjGAIN_FIXED
        actuator.biastype = mujoco.mjtBias.mjBIAS_NONE
        gain = np.zeros_like(np.asarray(actuator.gainprm, dtype=np.float64))
        gain[0] = 1.0
        actuator.gainprm = gain
        if config.actuator_lag > 0:
            actuator.dyntype = mujoco.mjtDyn.mjDYN_FILTEREXACT
            dynprm = np.zeros_like(np.asarray(actuator.dynprm, dtype=np.float64))
            dynprm[0] = config.actuator_lag
            actuator.dynprm = dynprm
        else:
            actuator.dyntype = mujoco.mjtDyn.mjDYN_NONE
        if limit.has_effort_limits:
            bounds = [-limit.max_effort, limit.max_effort]
            actuator.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
            actuator.ctrlrange = bounds
            actuator.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
            actuator.forcerange = bounds
        else:
            actuator.ctrllimited = mujoco.mjtLimited.mjLIMITED_FALSE
            actuator.forcelimited = mujoco.mjtLimited.mjLIMITED_FALSE
    try:
        return spec.compile()
    except ValueError as err:
        raise DescriptionError(f'{path}: MuJoCo cannot compile it: {err}') from None


# --- joint order by name --------------------------------------------------------------------
def mujoco_joint_addresses(
    model: mujoco.MjModel, names: Sequence[str]
) -> tuple[IntArray, IntArray, IntArray]:
    """Where each named joint lives in a MuJoCo model, so arrays are ordered by name.

    Args:
        model: A model from :func:`mujoco_model` (1-DOF joints, actuators named as joints).
        names: Joint names.

    Returns:
        (qpos addresses, dof addresses, actuator ids), each shape (len(names),):
        ``data.qpos[qpos]`` are the angles [rad] of ``names`` in that order.

    Raises:
        DescriptionError: A name that is not a joint (or has no actuator) of the model.
    """
    qpos, dof, actuator = [], [], []
    for name in names:
        joint_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
        actuator_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, name)
        if joint_id < 0 or actuator_id < 0:
            raise DescriptionError(f'the MuJoCo model has no joint and actuator named {name!r}')
        qpos.append(int(model.jnt_qposadr[joint_id]))
        dof.append(int(model.jnt_dofadr[joint_id]))
        actuator.append(actuator_id)
    as_array = [np.array(x, dtype=np.int64) for x in (qpos, dof, actuator)]
    return as_array[0], as_array[1], as_array[2]


def pinocchio_joint_addresses(model: pin.Model, names: Sequence[str]) -> tuple[IntArray, IntArray]:
    """Where each named 1-DOF joint lives in a Pinocchio model's q and v.

    Args:
        model: A Pinocchio model.
        names: Joint names.

    Returns:
        (q indices, v indices), each shape (len(names),).

    Raises:
        DescriptionError: A name that is not a joint of the model.
    """
    q_index, v_index = [], []
    for name in names:
        if not model.existJointName(name):
            raise DescriptionError(f'the Pinocchio model has no joint named {name!r}')
        joint = model.joints[model.getJointId(name)]
        q_index.append(int(joint.idx_q))
        v_index.append(int(joint.idx_v))
    return np.array(q_index, dtype=np.int64), np.array(v_index, dtype=np.int64)
