"""Limit arrays with their joint names, the filters' options, and loading a robot's limits.

Arrays travel with their ``names``: the robot's
:class:`~humanoid_description.limits.LimitArrays` holds the per-joint limits in one joint order,
and :func:`reorder` is the one function that moves columns from one joint order to another.
Options are frozen dataclasses that validate themselves on construction and raise
:class:`~limit_filters.errors.LimitFiltersError` naming the parameter.

Units: positions [rad], velocities [rad/s], accelerations [rad/s²], rates [Hz], times [s];
the velocity filter's stiffness ``k_s`` is per frame [1/frame²] as in SPEC §2.3, quoted at the
paper's rate ``k_s_rate_hz`` (120 Hz): that pair is a constant of time (natural frequency
``√k_s · 120`` rad/s; error time constants 31.6 ms and 4.2 ms at k_s = 0.2), and
:func:`filter_gains` gives the per-frame gains that keep it at any frame rate (SPEC §2.6). A
disabled limit is ±inf, as in ros2_control.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Literal, TypeVar, cast, get_args

import numpy as np
import numpy.typing as npt

from humanoid_description.errors import DescriptionError
from humanoid_description.files import config_path as default_config
from humanoid_description.limits import LimitArrays, limit_arrays, load_limits, name_index
from humanoid_description.robot_yaml import MAX_VELOCITY_FILTER_K_S, load_robot_config
from puppet_graph.joint_stream import MAX_ABS_JOINT_ANGLE

from .errors import LimitFiltersError

T = TypeVar('T')

FloatArray = npt.NDArray[np.float64]

#: How a joint is brought inside its position limits (SPEC §2.2).
Mode = Literal['local', 'global', 'clamp', 'coupled']
MODES: tuple[Mode, ...] = get_args(Mode)

#: The SPEC §2.3 filter is stable only for 0 < k_s < (2√2 − 2)² ≈ 0.686 [1/frame²]
#: (Jury test of its linear part: poles of z² − (2 − k − 2√k) z + (1 − 2√k)); the robot YAML's
#: validation holds the number.
MAX_K_S = MAX_VELOCITY_FILTER_K_S

#: Default stiffness of the velocity filter [1/frame²] (the DB configuration's proposal).
DEFAULT_K_S = 0.2

#: The rate at which k_s is quoted [Hz]: the paper's (Vicon, 120 Hz).
REFERENCE_RATE_HZ = 120.0

#: Largest k_s that carries to another frame rate: above 0.25 one pole of the filter is
#: negative (it rings at the Nyquist frequency), which no continuous-time filter does.
MAX_RATE_FREE_K_S = 0.25

#: Sanity range of a joint angle that enters the filters [rad]: |q| <= 8π (four turns either
#: way). Retargeted angles are not wrapped, so they may exceed ±π (the HDM05 and CMU takes the
#: project carries stay within 14.4 rad, a basketball throw), but an angle beyond this is a
#: broken input, not a motion: one such frame would move the whole scaled trajectory. The
#: streams use the same bound: it is defined once, with the streams' other sanity ranges.
MAX_ABS_ANGLE = MAX_ABS_JOINT_ANGLE


def reorder(values: npt.ArrayLike, names: Sequence[str], to_names: Sequence[str]) -> FloatArray:
    """Reorder the last axis of ``values`` from joint order ``names`` to ``to_names``.

    The one place where columns change joint order: by name, never by position.

    Args:
        values: ``(..., len(names))`` per-joint values (e.g. ``(N, J)`` [rad]).
        names: Joint names of the last axis of ``values``.
        to_names: The joint order wanted (a subset of ``names``, any order).

    Returns:
        ``(..., len(to_names))`` float64 copy.

    Raises:
        LimitFiltersError: The last axis does not match ``names``, a name is listed twice, or
            a name of ``to_names`` is not in ``names``.
    """
    array = np.asarray(values, dtype=np.float64)
    if array.ndim == 0 or array.shape[-1] != len(names):
        raise LimitFiltersError(
            f'values: expected a last axis of {len(names)} joints, got shape {array.shape}'
        )
    try:
        index = name_index(names, to_names, 'to_names')
    except DescriptionError as err:
        raise LimitFiltersError(str(err)) from None
    return np.ascontiguousarray(array[..., index])


# --- options ----------------------------------------------------------------------------------
def _number(value: object, key: str, minimum: float, strict: bool) -> float:
    ok = isinstance(value, int | float) and not isinstance(value, bool)
    if ok:
        number = float(cast(float, value))
        ok = math.isfinite(number) and (number > minimum if strict else number >= minimum)
    if not ok:
        bound = f'{">" if strict else ">="} {minimum:g}'
        raise LimitFiltersError(f'{key}: expected a finite number {bound}, got {value!r}')
    return float(cast(float, value))


def _per_joint(
    value: object, key: str, what: str, check: Callable[[object, str], T]
) -> Mapping[str, T]:
    """A read-only joint → value mapping, each value through ``check`` (its key
    ``<key>.<joint>``)."""
    if not isinstance(value, Mapping):
        raise LimitFiltersError(f'{key}: expected a mapping joint → {what}, got {value!r}')
    out: dict[str, T] = {}
    for joint, item in value.items():
        if not isinstance(joint, str):
            raise LimitFiltersError(f'{key}: expected joint names as keys, got {joint!r}')
        out[joint] = check(item, f'{key}.{joint}')
    return MappingProxyType(out)


def _mode(value: object, key: str) -> Mode:
    if value not in MODES:
        raise LimitFiltersError(f'{key}: expected one of {", ".join(MODES)}, got {value!r}')
    return value


def lookahead_frames(lookahead_s: float, rate_hz: float) -> int:
    """Frames of lookahead: the fewest whole frames that cover ``lookahead_s`` [s] at
    ``rate_hz`` [Hz] (``ceil``, with 1e-9 of slack so 0.25 s at 120 Hz is 30 frames)."""
    return max(0, math.ceil(lookahead_s * rate_hz - 1e-9))


@dataclass(frozen=True)
class ScalerOptions:
    """Tunables of the joint-limit scaler (SPEC §2.2), validated on construction.

    Attributes:
        margin: Expansion margin m >= 0 of each excursion, as a fraction of its length
            (SPEC: 0.2). At least one frame is always added on each side.
        default_mode: Mode of a joint not named in ``modes`` (``local``).
        modes: Joint name → mode (``local``, ``global``, ``clamp``, ``coupled``).
        coupled_groups: Groups of joints scaled together with one common factor per frame
            (e.g. a shoulder's SFE, SAA, HR); their members are in mode ``coupled``. A
            ``coupled`` joint in no group is a group of one, which is the same as ``local``.
        lookahead_s: Streaming lookahead [s] (0.25).
        rate_hz: Frame rate f [Hz] (120).
        recovery_s: Streaming fallback: the least time its scale factor takes to rise from 0
            to 1 once the input is back inside the limits [s], > 0 (0.25).

    Raises:
        LimitFiltersError: Naming the parameter (e.g. ``modes.L_EB``, ``coupled_groups[1]``).
    """

    margin: float = 0.2
    default_mode: Mode = 'local'
    modes: Mapping[str, Mode] = field(default_factory=dict)
    coupled_groups: tuple[tuple[str, ...], ...] = ()
    lookahead_s: float = 0.25
    rate_hz: float = 120.0
    recovery_s: float = 0.25

    def __post_init__(self) -> None:
        object.__setattr__(self, 'margin', _number(self.margin, 'margin', 0.0, strict=False))
        _mode(self.default_mode, 'default_mode')
        modes = _per_joint(self.modes, 'modes', 'mode', _mode)
        object.__setattr__(self, 'modes', modes)
        if isinstance(self.coupled_groups, str | bytes) or not isinstance(
            self.coupled_groups, Sequence
        ):
            raise LimitFiltersError(
                f'coupled_groups: expected a list of joint-name lists, got {self.coupled_groups!r}'
            )
        groups: list[tuple[str, ...]] = []
        owner: dict[str, int] = {}
        for g, group in enumerate(self.coupled_groups):
            key = f'coupled_groups[{g}]'
            if isinstance(group, str | bytes) or not isinstance(group, Sequence) or not group:
                raise LimitFiltersError(
                    f'{key}: expected a non-empty list of joints, got {group!r}'
                )
            for joint in group:
                if not isinstance(joint, str):
                    raise LimitFiltersError(f'{key}: expected joint names, got {joint!r}')
                if joint in owner:
                    raise LimitFiltersError(
                        f'{key}: joint {joint!r} is already in coupled_groups[{owner[joint]}]'
                    )
                owner[joint] = g
                if modes.get(joint, 'coupled') != 'coupled':
                    raise LimitFiltersError(
                        f'modes.{joint}: {modes[joint]!r}, but the joint is in {key} (coupled)'
                    )
            groups.append(tuple(group))
        object.__setattr__(self, 'coupled_groups', tuple(groups))
        object.__setattr__(
            self, 'lookahead_s', _number(self.lookahead_s, 'lookahead_s', 0.0, strict=False)
        )
        object.__setattr__(self, 'rate_hz', _number(self.rate_hz, 'rate_hz', 0.0, strict=True))
        object.__setattr__(
            self, 'recovery_s', _number(self.recovery_s, 'recovery_s', 0.0, strict=True)
        )

    @property
    def lookahead_frames(self) -> int:
        """The lookahead L [frames] (see :func:`lookahead_frames`)."""
        return lookahead_frames(self.lookahead_s, self.rate_hz)

    def resolve(
        self, names: Sequence[str]
    ) -> tuple[tuple[Mode, ...], tuple[tuple[int, ...], ...]]:
        """Per-joint modes and the coupled groups as column indices, for joint order ``names``.

        Args:
            names: The joint order of the trajectory.

        Returns:
            ``(modes, groups)``: ``modes[j]`` of column ``j``; each group a tuple of column
            indices (only groups with at least one joint in ``names``; missing members are
            left out).

        Raises:
            LimitFiltersError: ``modes`` names a joint that is not in ``names``.
        """
        position = {name: j for j, name in enumerate(names)}
        unknown = [joint for joint in self.modes if joint not in position]
        if unknown:
            raise LimitFiltersError(f'modes.{unknown[0]}: no such joint in {list(names)}')
        in_group = {joint for group in self.coupled_groups for joint in group}
        modes = tuple(
            'coupled' if name in in_group else self.modes.get(name, self.default_mode)
            for name in names
        )
        groups = tuple(
            tuple(position[joint] for joint in group if joint in position)
            for group in self.coupled_groups
        )
        return modes, tuple(group for group in groups if group)


@dataclass(frozen=True)
class VelocityOptions:
    """Tunables of the velocity limiter (SPEC §2.3), validated on construction.

    Attributes:
        default_k_s: Stiffness of a joint not in ``k_s`` [1/frame²], 0 < k_s < :data:`MAX_K_S`.
        k_s: Joint name → stiffness k_s [1/frame²] (damping 2√k_s: critically damped).
        lookahead_s: Streaming lookahead [s] (0.25).
        rate_hz: Frame rate f [Hz] (120): the speed limit per frame is max_velocity / f, the
            acceleration limit max_acceleration / f².
        k_s_rate_hz: The rate at which ``k_s`` is quoted [Hz] (120, the paper's). At
            ``rate_hz == k_s_rate_hz`` the filter is SPEC §2.3's exactly; at another rate
            its gains are those of :func:`filter_gains` (the same response in seconds), which
            needs k_s <= :data:`MAX_RATE_FREE_K_S`.
        predict_s: Streaming only: how far beyond the buffer's newest frame the backward pass
            of a frame emitted by lookahead starts [s] (0.25; never further than the lookahead
            itself; 0: at the newest frame, SPEC §2.3's streaming form). The frames between
            continue the newest frame's step (constant velocity, clipped into the position
            limits): the pass then starts from where the motion is heading instead of
            assuming it stops at the buffer's end (module docstring of ``streaming``).

    Raises:
        LimitFiltersError: Naming the parameter (e.g. ``k_s.L_SFE``).
    """

    default_k_s: float = DEFAULT_K_S
    k_s: Mapping[str, float] = field(default_factory=dict)
    lookahead_s: float = 0.25
    rate_hz: float = 120.0
    k_s_rate_hz: float = REFERENCE_RATE_HZ
    predict_s: float = 0.25

    def __post_init__(self) -> None:
        object.__setattr__(self, 'default_k_s', _stiffness(self.default_k_s, 'default_k_s'))
        object.__setattr__(self, 'k_s', _per_joint(self.k_s, 'k_s', 'k_s', _stiffness))
        object.__setattr__(
            self, 'lookahead_s', _number(self.lookahead_s, 'lookahead_s', 0.0, strict=False)
        )
        object.__setattr__(self, 'rate_hz', _number(self.rate_hz, 'rate_hz', 0.0, strict=True))
        object.__setattr__(
            self, 'predict_s', _number(self.predict_s, 'predict_s', 0.0, strict=False)
        )
        object.__setattr__(
            self, 'k_s_rate_hz', _number(self.k_s_rate_hz, 'k_s_rate_hz', 0.0, strict=True)
        )
        if self.rate_hz != self.k_s_rate_hz:
            for key, value in (('default_k_s', self.default_k_s), *self._joint_k_s()):
                if value > MAX_RATE_FREE_K_S:
                    raise LimitFiltersError(
                        f'{key}: {value} rings at the Nyquist frequency and cannot carry from '
                        f'{self.k_s_rate_hz:g} Hz to {self.rate_hz:g} Hz, expected <= '
                        f'{MAX_RATE_FREE_K_S}'
                    )

    def _joint_k_s(self) -> list[tuple[str, float]]:
        return [(f'k_s.{joint}', value) for joint, value in self.k_s.items()]

    @property
    def lookahead_frames(self) -> int:
        """The lookahead L [frames] (see :func:`lookahead_frames`)."""
        return lookahead_frames(self.lookahead_s, self.rate_hz)

    @property
    def predict_frames(self) -> int:
        """Frames the backward pass starts beyond the buffer (``predict_s``, at most L)."""
        return min(lookahead_frames(self.predict_s, self.rate_hz), self.lookahead_frames)

    def gains(self, names: Sequence[str]) -> tuple[FloatArray, FloatArray]:
        """``(stiffness, damping)`` per frame at ``rate_hz``, each ``(len(names),)``: the gains
        of the filter's step (:func:`filter_gains` of :meth:`k_s_vector`)."""
        return filter_gains(self.k_s_vector(names), self.rate_hz, self.k_s_rate_hz)

    def k_s_vector(self, names: Sequence[str]) -> FloatArray:
        """``(len(names),)`` stiffness per joint [1/frame²], in the order ``names``.

        Raises:
            LimitFiltersError: ``k_s`` names a joint that is not in ``names``.
        """
        unknown = [joint for joint in self.k_s if joint not in names]
        if unknown:
            raise LimitFiltersError(f'k_s.{unknown[0]}: no such joint in {list(names)}')
        return np.array([self.k_s.get(name, self.default_k_s) for name in names], dtype=np.float64)


def filter_gains(
    k_s: npt.ArrayLike, rate_hz: float, k_s_rate_hz: float = REFERENCE_RATE_HZ
) -> tuple[FloatArray, FloatArray]:
    """Per-frame gains at ``rate_hz`` of the SPEC §2.3 filter whose k_s is quoted at
    ``k_s_rate_hz``: the same response in seconds at any frame rate (SPEC §2.6).

    The filter's step is ``θ̇_F ← θ̇_F + d (θ̇ − θ̇_F) + k (θ − θ_F)`` per frame; the paper's is
    ``k = k_s``, ``d = 2√k_s``. Its error obeys ``z² − (2 − k − d) z + (1 − d)``; for the
    paper's gains the poles ``z₁, z₂`` are real (discriminant ``4 k_s^1.5 + k_s² > 0``) and
    both >= 0 for k_s <= 0.25, so each is ``exp(−Δt/τ)`` for a time constant ``τ`` [s] (at
    k_s = 0.2 and 120 Hz: τ = 31.6 ms and 4.2 ms). At rate ``f`` the same time constants give
    poles ``z^(f_ref/f)``, and the gains with those poles are ``d = 1 − z₁z₂``,
    ``k = (1 − z₁)(1 − z₂)``. A ramp is still followed without lag (the filter keeps its
    two integrators), and at ``f == f_ref`` the gains are the paper's, bit for bit.

    Args:
        k_s: ``(J,)`` stiffness at ``k_s_rate_hz`` [1/frame²], 0 < k_s < :data:`MAX_K_S`
            (<= :data:`MAX_RATE_FREE_K_S` if the rates differ).
        rate_hz: The frame rate f of the trajectory [Hz].
        k_s_rate_hz: The rate f_ref at which ``k_s`` is quoted [Hz].

    Returns:
        ``(k, d)``: stiffness and damping per frame at ``rate_hz``, each ``(J,)``.

    Raises:
        LimitFiltersError: A k_s that cannot carry to another rate.
    """
    k = np.atleast_1d(np.asarray(k_s, dtype=np.float64)).copy()
    if rate_hz == k_s_rate_hz:
        return k, 2.0 * np.sqrt(k)
    if np.any(k > MAX_RATE_FREE_K_S):
        j = int(np.flatnonzero(k > MAX_RATE_FREE_K_S)[0])
        raise LimitFiltersError(
            f'k_s[{j}]: {k[j]} cannot carry from {k_s_rate_hz:g} Hz to {rate_hz:g} Hz, '
            f'expected <= {MAX_RATE_FREE_K_S}'
        )
    root = np.sqrt(k)
    trace, det = 2.0 - k - 2.0 * root, 1.0 - 2.0 * root
    spread = np.sqrt(np.maximum(trace * trace - 4.0 * det, 0.0))
    power = k_s_rate_hz / rate_hz
    slow = (0.5 * (trace + spread)) ** power
    fast = np.maximum(0.5 * (trace - spread), 0.0) ** power
    return (1.0 - slow) * (1.0 - fast), 1.0 - slow * fast


def _stiffness(value: object, key: str) -> float:
    number = _number(value, key, 0.0, strict=True)
    if not number < MAX_K_S:
        raise LimitFiltersError(
            f'{key}: {number} makes the filter unstable, expected 0 < k_s < {MAX_K_S:.4f}'
        )
    return number


# --- a robot ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class RobotLimits:
    """What the filters take from a robot description.

    Attributes:
        limits: Position and velocity limits of the joints, in the URDF's order.
        k_s: Joint name → proposed stiffness of the velocity filter [1/frame²].
        chains: The robot's 3-DOF joints (e.g. each shoulder's SFE, SAA, HR): candidate
            ``coupled_groups``.
    """

    limits: LimitArrays
    k_s: Mapping[str, float]
    chains: tuple[tuple[str, ...], ...]


def load_robot_limits(
    urdf_path: str | Path | None = None, config_path: str | Path | None = None
) -> RobotLimits:
    """Limits, velocity-filter stiffness and 3-DOF chains of a robot (default: the DB).

    Reads the URDF and the robot YAML's ``joint_limits`` (acceleration) with
    ``humanoid_description.limits.load_limits`` and the robot YAML with ``load_robot_config``
    (its ``velocity_filter_k_s`` per joint group and its ``singularities`` chains).

    Args:
        urdf_path: The URDF (default: the DB's).
        config_path: The robot YAML (default: the DB's ``db_robot.yaml``).

    Returns:
        The robot's limits.

    Raises:
        LimitFiltersError: ``<file>: <what>`` if a file is missing or malformed.
    """
    try:  # acceleration limits: the robot YAML's joint_limits (a URDF cannot hold them)
        yaml_path = config_path if config_path is not None else default_config()
        joint_limits = load_limits(urdf_path, config_path=yaml_path)
        config = load_robot_config(config_path, urdf_path)
        limits = limit_arrays(joint_limits)
    except DescriptionError as err:
        raise LimitFiltersError(str(err)) from None
    k_s = {name: float(config.k_s(name)) for name in limits.names}
    chains = tuple(
        tuple(chain) for group in config.singularities.values() for chain in group.chains.values()
    )
    return RobotLimits(limits, MappingProxyType(k_s), chains)
