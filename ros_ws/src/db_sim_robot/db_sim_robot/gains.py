"""How stiff a joint servo can be: closed-loop poles of PD control through a lagging actuator.

One joint, linearised, the others locked:

    I q̈ = u − d q̇ − k_g q          (I = M_ii [kg·m²], d = joint damping [N·m·s/rad],
                                     k_g = ∂g_i/∂q_i [N·m/rad], > 0 where gravity restores)
    T u̇ = τ − u                     (the hydraulic actuator's first-order lag T [s])
    τ = −kp q − kv q̇                (the PD servo, SPEC §2.4)

gives the characteristic polynomial

    I T s³ + (I + d T) s² + (kv + d + k_g T) s + (kp + k_g) = 0

(``I s² + (kv + d) s + kp + k_g`` when T = 0). The lag bounds the stiffness: with T = 0.02 s a
well-damped loop cannot close much above 25 rad/s, so kp ≈ 300 I. ``scripts/check_db_gains.py``
uses these functions to design and print the gains of ``config/db_robot.yaml``; the tests use
them to check the YAML.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from humanoid_description.robot_yaml import RobotConfig

from .errors import SimulationError

FloatArray = npt.NDArray[np.float64]
ComplexArray = npt.NDArray[np.complex128]


def servo_poles(
    kp: float,
    kv: float,
    inertia: float,
    lag: float,
    damping: float = 0.0,
    gravity_stiffness: float = 0.0,
) -> ComplexArray:
    """Closed-loop poles of one PD-servoed joint with a first-order actuator lag.

    Args:
        kp: Position gain [N·m/rad].
        kv: Velocity gain [N·m·s/rad].
        inertia: Effective inertia the joint drives, M_ii [kg·m²], > 0.
        lag: Actuator time constant T [s], >= 0 (0: an ideal actuator).
        damping: Viscous joint damping d [N·m·s/rad].
        gravity_stiffness: k_g = ∂g_i/∂q_i [N·m/rad]: > 0 when gravity pulls the joint back
            (a hanging arm), < 0 when it pushes it away (the upright trunk).

    Returns:
        The 3 poles (2 when ``lag`` is 0) [rad/s], complex.
    """
    if not inertia > 0 or not lag >= 0:
        raise SimulationError(
            f'servo_poles: expected inertia > 0 and lag >= 0, got {inertia}, {lag}'
        )
    if lag == 0:
        coefficients = [inertia, kv + damping, kp + gravity_stiffness]
    else:
        coefficients = [
            inertia * lag,
            inertia + damping * lag,
            kv + damping + gravity_stiffness * lag,
            kp + gravity_stiffness,
        ]
    return np.asarray(np.roots(coefficients), dtype=np.complex128)


def damping_ratio(poles: ComplexArray) -> float:
    """The smallest damping ratio −Re(p)/|p| among the poles (< 0: unstable; 1: all real).

    Args:
        poles: Closed-loop poles [rad/s].

    Returns:
        The worst damping ratio [-].
    """
    ratios = [-p.real / abs(p) if abs(p) > 0 else -1.0 for p in poles]
    return float(min(ratios))


def dominant_pole(poles: ComplexArray) -> complex:
    """The slowest pole (smallest |Re|): it sets the settling time ≈ 4 / |Re| [s].

    Args:
        poles: Closed-loop poles [rad/s].

    Returns:
        That pole [rad/s].
    """
    return complex(min(poles, key=lambda p: abs(p.real)))


def joint_configuration(model: pin.Model, angles: Mapping[str, float]) -> FloatArray:
    """A Pinocchio configuration from joint angles by name (unnamed joints at 0).

    Args:
        model: A Pinocchio model of revolute joints.
        angles: Joint name → angle [rad].

    Returns:
        q, shape (model.nq,) [rad].
    """
    q = np.asarray(pin.neutral(model), dtype=np.float64)
    for name, value in angles.items():
        if not model.existJointName(name):
            raise SimulationError(f'no joint {name!r} in the model')
        q[model.joints[model.getJointId(name)].idx_q] = value
    return q


def design_configuration(model: pin.Model, config: RobotConfig) -> FloatArray:
    """The configuration the gains are designed at: the robot YAML's ``design_pose_deg``."""
    return joint_configuration(
        model, {name: math.radians(deg) for name, deg in config.design_pose_deg.items()}
    )


def effective_inertia(model: pin.Model, q: FloatArray) -> dict[str, float]:
    """Each joint's inertia with the other joints locked: the diagonal of M(q).

    Args:
        model: A Pinocchio model of 1-DOF joints.
        q: Configuration, shape (model.nq,) [rad].

    Returns:
        Joint name → M_ii [kg·m²], in model order.
    """
    data = model.createData()
    mass = pin.crba(model, data, q)
    return {name: float(mass[v, v]) for name, v in _velocity_indices(model)}


def gravity_stiffness(model: pin.Model, q: FloatArray) -> dict[str, float]:
    """Each joint's gravity stiffness ∂g_i/∂q_i at q (> 0: gravity restores).

    Args:
        model: A Pinocchio model of 1-DOF joints.
        q: Configuration, shape (model.nq,) [rad].

    Returns:
        Joint name → k_g [N·m/rad], in model order.
    """
    data = model.createData()
    dg = pin.computeGeneralizedGravityDerivatives(model, data, q)
    return {name: float(dg[v, v]) for name, v in _velocity_indices(model)}


def _velocity_indices(model: pin.Model) -> Sequence[tuple[str, int]]:
    out = []
    for joint_id in range(1, model.njoints):
        if model.joints[joint_id].nv != 1:
            raise SimulationError(f'joint {model.names[joint_id]!r} is not a 1-DOF joint')
        out.append((str(model.names[joint_id]), int(model.joints[joint_id].idx_v)))
    return out


def natural_frequency(poles: ComplexArray) -> float:
    """|p| of the dominant pole [rad/s] (the loop's bandwidth, roughly).

    Args:
        poles: Closed-loop poles [rad/s].

    Returns:
        The natural frequency of the slowest pole [rad/s].
    """
    return abs(dominant_pole(poles))


def second_order(
    kp: float, kv: float, inertia: float, damping: float = 0.0, gravity_stiffness: float = 0.0
) -> tuple[float, float]:
    """Natural frequency and damping ratio of the lag-free loop I s² + (kv + d) s + kp + k_g.

    Args:
        kp: Position gain [N·m/rad].
        kv: Velocity gain [N·m·s/rad].
        inertia: M_ii [kg·m²].
        damping: Viscous joint damping [N·m·s/rad].
        gravity_stiffness: k_g = ∂g_i/∂q_i [N·m/rad].

    Returns:
        (ω_n [rad/s], ζ [-]).
    """
    stiffness = kp + gravity_stiffness
    if not stiffness > 0 or not inertia > 0:
        raise SimulationError(f'second_order: expected kp + k_g > 0, inertia > 0, got {stiffness}')
    omega = math.sqrt(stiffness / inertia)
    return omega, (kv + damping) / (2.0 * math.sqrt(stiffness * inertia))
