"""The YAML's servo gains are stiff without vibration for the URDF's inertias and the lag."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from db_sim_test_helpers import SOURCE_URDF

from db_sim_robot import gains
from humanoid_description.limits import load_limits
from humanoid_description.models import pinocchio_joint_addresses, pinocchio_model
from humanoid_description.robot_yaml import RobotConfig
from humanoid_description.urdf import load_dynamics


@pytest.fixture(scope='module')
def model() -> pin.Model:
    return pinocchio_model(SOURCE_URDF)


def test_servo_poles_match_the_textbook() -> None:
    # lag-free: I s² + kv s + kp, ω_n = sqrt(kp/I), ζ = kv / (2 sqrt(kp I))
    poles = gains.servo_poles(kp=100.0, kv=12.0, inertia=1.0, lag=0.0)
    np.testing.assert_allclose(sorted(abs(poles)), [10.0, 10.0])
    assert gains.damping_ratio(poles) == pytest.approx(0.6)
    assert gains.second_order(100.0, 12.0, 1.0) == pytest.approx((10.0, 0.6))
    # the lag: I T s³ + I s² + kv s + kp is stable iff kv > T kp (Routh)
    assert gains.damping_ratio(gains.servo_poles(100.0, 2.01, 1.0, 0.02)) > 0
    assert gains.damping_ratio(gains.servo_poles(100.0, 1.99, 1.0, 0.02)) < 0
    # an upright pendulum (k_g < 0) needs kp > -k_g
    assert gains.damping_ratio(gains.servo_poles(10.0, 5.0, 1.0, 0.0, gravity_stiffness=-11.0)) < 0


def test_joint_tools_map_by_name(model: pin.Model) -> None:
    q = gains.joint_configuration(model, {'L_EB': 0.5})
    index, _ = pinocchio_joint_addresses(model, ['L_EB'])
    assert q[index[0]] == 0.5 and np.count_nonzero(q) == 1
    inertia = gains.effective_inertia(model, q)
    assert list(inertia) == list(load_limits(SOURCE_URDF))
    assert inertia['L_EB'] == pytest.approx(inertia['R_EB'])
    assert gains.gravity_stiffness(model, np.zeros(model.nq))['B_TFE'] < 0  # upright trunk


def test_yaml_gains_are_well_damped_at_every_pose(model: pin.Model, config: RobotConfig) -> None:
    """Every joint: all poles with the lag damped (ζ >= 0.55) at the typical pose and
    ζ >= 0.28 at 200 random poses within the limits (the design rule: 0.6 and 0.3 before
    the gains were rounded); the loops close at 15-40 rad/s (wrists up to ~100 rad/s)."""
    dynamics = load_dynamics(SOURCE_URDF)
    typical = gains.design_configuration(model, config)
    rng = np.random.default_rng(11)
    poses = [typical] + [
        rng.uniform(model.lowerPositionLimit, model.upperPositionLimit) for _ in range(200)
    ]
    worst = dict.fromkeys(config.joint_names, math.inf)
    for k, q in enumerate(poses):
        inertia = gains.effective_inertia(model, q)
        k_g = gains.gravity_stiffness(model, q)
        for name, g in config.gains.items():
            poles = gains.servo_poles(
                g.kp, g.kv, inertia[name], config.actuator_lag, dynamics[name].damping, k_g[name]
            )
            zeta = gains.damping_ratio(poles)
            if k == 0:
                assert zeta >= 0.55, (name, zeta)
                assert 15.0 <= gains.natural_frequency(poles) <= 110.0, name
                # and a discrete 1 kHz servo resolves the fastest pole easily
                assert max(abs(poles)) * config.timestep < 0.2, name
            worst[name] = min(worst[name], zeta)
    assert min(worst.values()) >= 0.28, worst


def test_stiffness_is_what_the_lag_allows(model: pin.Model, config: RobotConfig) -> None:
    """Doubling kp (kv scaled to keep the lag-free ζ) would leave the typical pose badly
    damped: the YAML gains sit near the stiffest well-damped ones, not far below. (SFE is
    softer than its typical pose allows: its worst case is the gimbal-lock pose.)"""
    dynamics = load_dynamics(SOURCE_URDF)
    typical = gains.design_configuration(model, config)
    inertia = gains.effective_inertia(model, typical)
    k_g = gains.gravity_stiffness(model, typical)
    for name in ('B_TR', 'B_TFE', 'L_SAA', 'L_HR', 'L_EB', 'B_HN', 'L_WFE'):
        g = config.gains[name]
        stiffer = gains.servo_poles(
            2 * g.kp,
            math.sqrt(2) * g.kv,
            inertia[name],
            config.actuator_lag,
            dynamics[name].damping,
            k_g[name],
        )
        assert gains.damping_ratio(stiffer) < 0.45, name
