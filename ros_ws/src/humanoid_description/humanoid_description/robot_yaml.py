"""A robot's YAML: what its URDF cannot hold (servo gains, actuator lag, physics step,
assessment joints, singular 3-DOF joints, velocity-filter stiffness, acceleration limits),
validated against the URDF's actuated joints (:func:`load_robot_config`). Every error names the
file, the key and what was expected."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np
import numpy.typing as npt

from puppet_graph.files import read_yaml

from .errors import DescriptionError
from .files import PYTHON_SCHEME, config_path, description_path, robot_files
from .urdf import _urdf_limits

FloatArray = npt.NDArray[np.float64]

#: Chain keys of a singular joint set in the YAML.
CHAIN_SIDES = ('left', 'right', 'center')

#: The report's figures a robot YAML may choose joints for (``report_joints``).
REPORT_FIGURES = ('stages', 'tracking')

#: The SPEC §2.3 filter (error e, rate ė per frame) is stable only for k_s < (2√2 − 2)².
MAX_VELOCITY_FILTER_K_S = (2.0 * math.sqrt(2.0) - 2.0) ** 2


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
        armature: Joint name → rotor inertia reflected to the joint [kg·m²] (MJCF
            ``armature``; a URDF has no field for it), added to the diagonal of the mass
            matrix by both models (optional; 0 where absent).
        mujoco_model: The MuJoCo model to simulate, when the robot ships one (MJCF): a path
            (relative to the YAML) or ``python://<package>/<path>`` inside a pinned wheel;
            '' = MuJoCo compiles the URDF (optional).
        design_pose_deg: Joint → angle [deg] of the pose the servo gains are designed at
            (``db_sim_robot.gains``; unlisted joints 0; optional).
        report_joints: Figure → the joints the report plots: ``stages`` (IK, scaled, limited:
            the paper's Figure 3) and ``tracking`` (desired vs executed: Figure 4); optional,
            default the first four and three assessment joints.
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
    armature: Mapping[str, float] = dataclasses.field(default_factory=dict)
    mujoco_model: str = ''
    design_pose_deg: Mapping[str, float] = dataclasses.field(default_factory=dict)
    report_joints: Mapping[str, tuple[str, ...]] = dataclasses.field(default_factory=dict)

    def __post_init__(self) -> None:
        names = (
            'gains',
            'singularities',
            'joint_groups',
            'velocity_filter_k_s',
            'joint_limits',
            'armature',
            'design_pose_deg',
            'report_joints',
        )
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

        for figure, joints in self.report_joints.items():
            if figure not in REPORT_FIGURES:
                expected = ', '.join(REPORT_FIGURES)
                raise DescriptionError(
                    f'report_joints.{figure}: unknown figure (expected {expected})'
                )
            self._check_known(f'report_joints.{figure}', joints)
        for section in ('joint_limits', 'armature', 'design_pose_deg'):
            for joint in getattr(self, section):
                if joint not in self.gains:
                    raise DescriptionError(f'{section}.{joint}: unknown joint (not in gains)')
        for joint, value in self.armature.items():
            _require(value, f'armature.{joint}', minimum=0.0, strict=False)

    def figure_joints(self, figure: str) -> tuple[str, ...]:
        """The joints the report's ``figure`` (``stages`` or ``tracking``) plots."""
        default = self.assessment_joints[: 4 if figure == 'stages' else 3]
        return tuple(self.report_joints.get(figure, default))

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


def _text(value: object, key: str) -> str:
    if not isinstance(value, str):
        raise DescriptionError(f'{key}: expected a string, got {value!r}')
    return value


def _read_yaml(path: Path) -> Any:
    """The parsed YAML file, or :class:`DescriptionError` naming the file (and line)."""
    return read_yaml(path, DescriptionError, 'a YAML robot description')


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
    _keys(
        top,
        '',
        _TOP_KEYS,
        ('joint_limits', 'armature', 'mujoco_model', 'design_pose_deg', 'report_joints'),
    )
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
        armature={
            joint: _number(value, f'armature.{joint}')
            for joint, value in _mapping(top.get('armature', {}), 'armature').items()
        },
        mujoco_model=_text(top.get('mujoco_model', ''), 'mujoco_model'),
        design_pose_deg={
            joint: _number(value, f'design_pose_deg.{joint}')
            for joint, value in _mapping(top.get('design_pose_deg', {}), 'design_pose_deg').items()
        },
        report_joints={
            figure: _names(joints, f'report_joints.{figure}')
            for figure, joints in _mapping(top.get('report_joints', {}), 'report_joints').items()
        },
    )


def load_robot_config(
    path: str | Path | None = None, urdf_path: str | Path | None = None
) -> RobotConfig:
    """Read and validate a robot YAML against its URDF's actuated joints.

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
    model = config.mujoco_model
    if model and not model.startswith(PYTHON_SCHEME):  # a path is relative to the YAML
        config = dataclasses.replace(config, mujoco_model=str((path.parent / model).resolve()))
    return config


def robot_config(robot: str) -> RobotConfig:
    """The robot YAML of the robot named ``robot``, validated against its URDF
    (:func:`humanoid_description.files.robot_files`).

    Raises:
        DescriptionError: No such robot, or as :func:`load_robot_config`.
    """
    urdf, path = robot_files(robot)
    return load_robot_config(path, urdf)
