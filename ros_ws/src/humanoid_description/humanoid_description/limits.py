"""The limits value of a robot: the URDF's position, velocity and effort limits and the robot
YAML's acceleration limits, merged as ros2_control merges them (:func:`load_limits`), per joint
(:class:`~humanoid_description.urdf.JointLimits`) or as arrays in one joint order
(:class:`LimitArrays`, :func:`limit_arrays`) — the one value the limit filters, the command
guard and the simulator all use. A disabled limit is ±inf, as in ros2_control."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import numpy.typing as npt

from .errors import DescriptionError
from .files import config_path as default_config_path
from .robot_yaml import _joint_limits_section, _read_yaml
from .urdf import JointLimits, _urdf_limits

FloatArray = npt.NDArray[np.float64]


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
        config_path = default_config_path()
    limits = _urdf_limits(urdf_path, names)
    if config_path is not None:
        yaml_path = Path(config_path)
        extra = _joint_limits_section(_read_yaml(yaml_path).get('joint_limits', {}), yaml_path)
        limits = with_joint_limits(limits, extra, str(yaml_path))
    return limits


def with_joint_limits(
    limits: Mapping[str, JointLimits],
    joint_limits: Mapping[str, tuple[bool, float]],
    source: str = 'the robot YAML',
) -> dict[str, JointLimits]:
    """``limits`` with a robot YAML's ``joint_limits`` (``RobotConfig.joint_limits``: joint →
    (has_acceleration_limits, max_acceleration)) applied, as ros2_control merges them.

    Raises:
        DescriptionError: ``<source>: joint_limits.<joint>: <what>``.
    """
    out = dict(limits)
    for joint, (has, value) in joint_limits.items():
        if joint in out:
            try:
                out[joint] = replace(
                    out[joint], has_acceleration_limits=has, max_acceleration=value
                )
            except DescriptionError as err:
                raise DescriptionError(f'{source}: joint_limits.{joint}: {err}') from None
    return out


def _frozen(values: Sequence[float] | FloatArray, size: int, key: str) -> FloatArray:
    array = np.array(values, dtype=np.float64)
    if array.shape != (size,):
        raise DescriptionError(f'{key}: expected shape ({size},), got {array.shape}')
    if np.isnan(array).any():
        raise DescriptionError(
            f'{key}: NaN at joint index {int(np.flatnonzero(np.isnan(array))[0])}'
        )
    array.setflags(write=False)
    return array


@dataclass(frozen=True)
class LimitArrays:
    """Per-joint limits in one joint order, validated on construction.

    Attributes:
        names: Joint names, unique; column ``j`` of every array of this joint order is
            ``names[j]``.
        min_position: ``(J,)`` lower position limits [rad] (−inf: none).
        max_position: ``(J,)`` upper position limits [rad] (+inf: none).
        max_velocity: ``(J,)`` speed limits, > 0 [rad/s] (+inf: none).
        max_acceleration: ``(J,)`` acceleration limits, > 0 [rad/s²] (+inf: none; default
            none for every joint).
        max_effort: ``(J,)`` effort limits, > 0 [N·m] (+inf: none; default none).

    Raises:
        DescriptionError: Duplicate names, a wrong shape, NaN, an inverted range or a speed,
            acceleration or effort limit that is not > 0 (names the joint).
    """

    names: tuple[str, ...]
    min_position: FloatArray
    max_position: FloatArray
    max_velocity: FloatArray
    max_acceleration: FloatArray | None = None
    max_effort: FloatArray | None = None

    def __post_init__(self) -> None:
        names = tuple(self.names)
        object.__setattr__(self, 'names', names)
        for name in names:
            if not isinstance(name, str) or not name:
                raise DescriptionError(f'names: expected non-empty strings, got {name!r}')
        if len(set(names)) != len(names):
            twice = sorted({n for n in names if names.count(n) > 1})
            raise DescriptionError(f'names: joint {twice[0]!r} is listed twice')
        size = len(names)
        for key in ('max_acceleration', 'max_effort'):
            if getattr(self, key) is None:
                object.__setattr__(self, key, np.full(size, math.inf))
        for key in (
            'min_position',
            'max_position',
            'max_velocity',
            'max_acceleration',
            'max_effort',
        ):
            object.__setattr__(self, key, _frozen(getattr(self, key), size, key))
        for j, name in enumerate(names):
            lo, hi, vmax = self.min_position[j], self.max_position[j], self.max_velocity[j]
            if lo > hi:
                raise DescriptionError(
                    f'joint {name!r}: min_position ({lo}) > max_position ({hi})'
                )
            if lo == math.inf or hi == -math.inf:
                raise DescriptionError(f'joint {name!r}: position limits [{lo}, {hi}] are empty')
            if not vmax > 0:
                raise DescriptionError(f'joint {name!r}: max_velocity: expected > 0, got {vmax}')
            amax = self.acceleration[j]
            if not amax > 0:
                raise DescriptionError(
                    f'joint {name!r}: max_acceleration: expected > 0, got {amax}'
                )
            if not self.effort[j] > 0:
                raise DescriptionError(
                    f'joint {name!r}: max_effort: expected > 0, got {self.effort[j]}'
                )

    @property
    def acceleration(self) -> FloatArray:
        """``(J,)`` acceleration limits [rad/s²] (+inf: none)."""
        assert self.max_acceleration is not None  # set in __post_init__
        return self.max_acceleration

    @property
    def effort(self) -> FloatArray:
        """``(J,)`` effort limits [N·m] (+inf: none)."""
        assert self.max_effort is not None  # set in __post_init__
        return self.max_effort

    def clip(self, q: npt.ArrayLike) -> FloatArray:
        """``q`` [rad] clipped into the position limits (any leading shape)."""
        return np.clip(q, self.min_position, self.max_position)

    def clip_velocity(self, qd: npt.ArrayLike) -> FloatArray:
        """``qd`` [rad/s] clipped to the speed limits (any leading shape)."""
        return np.clip(qd, -self.max_velocity, self.max_velocity)

    @property
    def size(self) -> int:
        """Number of joints J."""
        return len(self.names)

    def select(self, names: Sequence[str]) -> LimitArrays:
        """The limits of ``names``, in that order.

        Raises:
            DescriptionError: A name this set has no limits for, or a name listed twice.
        """
        index = name_index(self.names, names, 'names')
        return LimitArrays(
            tuple(names),
            self.min_position[index],
            self.max_position[index],
            self.max_velocity[index],
            self.acceleration[index],
            self.effort[index],
        )


def name_index(
    available: Sequence[str], wanted: Sequence[str], key: str = 'names'
) -> npt.NDArray[np.intp]:
    """Column indices into ``available`` of each of ``wanted``.

    Args:
        available: Joint names of the source order.
        wanted: Joint names of the target order (unique, each in ``available``).
        key: The parameter named in errors.

    Returns:
        ``(len(wanted),)`` indices: ``available[index[k]] == wanted[k]``.

    Raises:
        DescriptionError: ``available`` or ``wanted`` lists a name twice, or a wanted name is
            missing.
    """
    position = {name: k for k, name in enumerate(available)}
    if len(position) != len(available):
        twice = sorted({n for n in available if list(available).count(n) > 1})
        raise DescriptionError(f'{key}: joint {twice[0]!r} is listed twice in the source')
    if len(set(wanted)) != len(wanted):
        twice = sorted({n for n in wanted if list(wanted).count(n) > 1})
        raise DescriptionError(f'{key}: joint {twice[0]!r} is listed twice')
    missing = [name for name in wanted if name not in position]
    if missing:
        raise DescriptionError(f'{key}: no joint named {", ".join(map(repr, missing))}')
    return np.array([position[name] for name in wanted], dtype=np.intp)


def limit_arrays(
    limits: Mapping[str, JointLimits], names: Sequence[str] | None = None
) -> LimitArrays:
    """:class:`LimitArrays` from per-joint limits in ros2_control's words.

    Args:
        limits: Joint name → limits; a disabled limit becomes ±inf whatever its value.
        names: The joint order wanted (default: the mapping's order).

    Returns:
        The limits of ``names``, in that order.

    Raises:
        DescriptionError: A name without limits, or invalid limits.
    """
    order = tuple(limits) if names is None else tuple(names)
    missing = [name for name in order if name not in limits]
    if missing:
        raise DescriptionError(f'names: no limits for joint {", ".join(map(repr, missing))}')
    lo, hi, vmax, amax, effort = [], [], [], [], []
    for name in order:
        limit = limits[name]
        lo.append(float(limit.min_position) if limit.has_position_limits else -math.inf)
        hi.append(float(limit.max_position) if limit.has_position_limits else math.inf)
        vmax.append(float(limit.max_velocity) if limit.has_velocity_limits else math.inf)
        amax.append(float(limit.max_acceleration) if limit.has_acceleration_limits else math.inf)
        effort.append(float(limit.max_effort) if limit.has_effort_limits else math.inf)
    return LimitArrays(
        order, np.array(lo), np.array(hi), np.array(vmax), np.array(amax), np.array(effort)
    )
