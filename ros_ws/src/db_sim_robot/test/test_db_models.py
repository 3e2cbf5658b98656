"""Pinocchio and MuJoCo of each robot (from its one URDF, or the G1's URDF and its MJCF): same
kinematics, same dynamics, same limits; the servo holds."""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np
import pinocchio as pin
import pytest
from db_sim_test_helpers import SOURCE_URDF

from humanoid_description.files import config_path, description_path, robot_files, robot_names
from humanoid_description.limits import load_limits
from humanoid_description.models import (
    mujoco_joint_addresses,
    mujoco_model,
    pinocchio_joint_addresses,
    pinocchio_model,
)
from humanoid_description.robot_yaml import RobotConfig, load_robot_config
from humanoid_description.urdf import JointLimits, load_dynamics

FK_CONFIGURATIONS = 200
#: Largest motion [rad] of any joint over the last 0.2 s of a hold. MuJoCo's Coulomb friction
#: (frictionloss) is a soft constraint, so a joint held inside its friction band still creeps
#: slowly (~1e-4 rad per 0.2 s after 2 s); a vibration would be far larger.
SETTLED = 5e-4


Robot = tuple[str, RobotConfig, dict[str, JointLimits]]


@pytest.fixture(scope='module', params=robot_names())
def robot(request: pytest.FixtureRequest) -> Robot:
    """Each robot's URDF, YAML and limits."""
    urdf, yaml_path = robot_files(request.param)
    return str(urdf), load_robot_config(yaml_path, urdf), load_limits(urdf, config_path=yaml_path)


@pytest.fixture(scope='module')
def pin_model(robot: Robot) -> pin.Model:
    return pinocchio_model(robot[0], robot[1])


@pytest.fixture(scope='module')
def mj_model(robot: Robot) -> mujoco.MjModel:
    return mujoco_model(robot[0], robot[1])


@pytest.fixture(scope='module')
def db_pin_model() -> pin.Model:
    return pinocchio_model(SOURCE_URDF)


def test_mujoco_model_carries_the_urdf(mj_model: mujoco.MjModel, robot: Robot) -> None:
    urdf, config, limits = robot
    names = list(limits)
    qpos, dof, actuator = mujoco_joint_addresses(mj_model, names)
    assert mj_model.nq == mj_model.nv == mj_model.nu == mj_model.na == len(names)
    assert mj_model.opt.timestep == config.timestep
    assert mj_model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT
    np.testing.assert_allclose(mj_model.opt.gravity, [0, 0, -9.81])
    dynamics = load_dynamics(urdf)
    for i, name in enumerate(names):
        limit = limits[name]
        joint = mj_model.joint(name)
        assert joint.type[0] == mujoco.mjtJoint.mjJNT_HINGE and mj_model.jnt_limited[joint.id]
        np.testing.assert_array_equal(joint.range, [limit.min_position, limit.max_position])
        assert mj_model.dof_damping[dof[i]] == dynamics[name].damping
        assert mj_model.dof_frictionloss[dof[i]] == dynamics[name].friction
        act = mj_model.actuator(name)
        assert act.id == actuator[i] and mj_model.actuator_trnid[act.id, 0] == joint.id
        assert mj_model.actuator_trntype[act.id] == mujoco.mjtTrn.mjTRN_JOINT
        np.testing.assert_array_equal(act.ctrlrange, [-limit.max_effort, limit.max_effort])
        np.testing.assert_array_equal(act.forcerange, [-limit.max_effort, limit.max_effort])
        assert mj_model.actuator_ctrllimited[act.id] and mj_model.actuator_forcelimited[act.id]
        assert mj_model.actuator_dyntype[act.id] == mujoco.mjtDyn.mjDYN_FILTEREXACT
        assert mj_model.actuator_dynprm[act.id, 0] == config.actuator_lag
        assert qpos[i] == mj_model.jnt_qposadr[joint.id]
        assert mj_model.dof_armature[dof[i]] == config.armature.get(name, 0.0)


def test_masses_agree(pin_model: pin.Model, mj_model: mujoco.MjModel, robot: Robot) -> None:
    """The body each joint moves has the mass of Pinocchio's body of that joint."""
    for name in robot[2]:
        body = mj_model.jnt_bodyid[mj_model.joint(name).id]
        mass = pin_model.inertias[pin_model.getJointId(name)].mass
        assert mj_model.body_mass[body] == pytest.approx(mass), name
    assert pin_model.njoints - 1 == len(robot[2])


def test_forward_kinematics_agree(
    pin_model: pin.Model, mj_model: mujoco.MjModel, robot: Robot
) -> None:
    """Every MuJoCo body against the Pinocchio link frame of the same name, joints by name,
    on random configurations within the limits."""
    limits = robot[2]
    names = list(limits)
    rng = np.random.default_rng(7)
    # joints in opposite orders in the two models prove the mapping is by name
    shuffled = list(rng.permutation(names))
    mj_qpos, _, _ = mujoco_joint_addresses(mj_model, names)
    pin_q, _ = pinocchio_joint_addresses(pin_model, shuffled)
    lower = np.array([limits[n].min_position for n in names])
    upper = np.array([limits[n].max_position for n in names])
    bodies = [
        (b, pin_model.getFrameId(mj_model.body(b).name, pin.FrameType.BODY))
        for b in range(1, mj_model.nbody)
    ]
    assert all(frame < pin_model.nframes for _, frame in bodies)
    mj_data, pin_data = mujoco.MjData(mj_model), pin_model.createData()
    worst_position = worst_rotation = 0.0
    for _ in range(FK_CONFIGURATIONS):
        angles = dict(zip(names, rng.uniform(lower, upper), strict=True))
        mj_data.qpos[mj_qpos] = [angles[n] for n in names]
        mujoco.mj_kinematics(mj_model, mj_data)
        q = np.zeros(pin_model.nq)
        q[pin_q] = [angles[n] for n in shuffled]
        pin.framesForwardKinematics(pin_model, pin_data, q)
        for body, frame in bodies:
            pose = pin_data.oMf[frame]
            worst_position = max(
                worst_position, np.abs(pose.translation - mj_data.xpos[body]).max()
            )
            rotation = mj_data.xmat[body].reshape(3, 3)
            worst_rotation = max(worst_rotation, np.abs(pose.rotation - rotation).max())
    assert worst_position < 1e-9 and worst_rotation < 1e-9, (worst_position, worst_rotation)
    # the root link MuJoCo fused into the world is the world frame in Pinocchio too
    pelvis = pin_data.oMf[pin_model.getFrameId('pelvis', pin.FrameType.BODY)]
    assert pelvis.isIdentity()


def test_dynamics_agree(pin_model: pin.Model, mj_model: mujoco.MjModel, robot: Robot) -> None:
    """Mass matrix (with the rotor inertias) and gravity torques from both models agree (the
    gains are designed and the learner's model term computed with Pinocchio, the simulation
    runs MuJoCo)."""
    limits = robot[2]
    names = list(limits)
    mj_qpos, mj_dof, _ = mujoco_joint_addresses(mj_model, names)
    pin_q, pin_v = pinocchio_joint_addresses(pin_model, names)
    rng = np.random.default_rng(8)
    mj_data, pin_data = mujoco.MjData(mj_model), pin_model.createData()
    mass = np.zeros((mj_model.nv, mj_model.nv))
    for _ in range(20):
        angles = rng.uniform(
            [limits[n].min_position for n in names], [limits[n].max_position for n in names]
        )
        mj_data.qpos[mj_qpos] = angles
        mj_data.qvel[:] = 0.0
        mujoco.mj_forward(mj_model, mj_data)
        mujoco.mj_fullM(mj_model, mj_data, mass)
        q = np.zeros(pin_model.nq)
        q[pin_q] = angles
        pin_mass = pin.crba(pin_model, pin_data, q)
        pin_mass = np.triu(pin_mass) + np.triu(pin_mass, 1).T
        np.testing.assert_allclose(
            mass[np.ix_(mj_dof, mj_dof)], pin_mass[np.ix_(pin_v, pin_v)], atol=1e-9
        )
        gravity = pin.computeGeneralizedGravity(pin_model, pin_data, q)
        np.testing.assert_allclose(mj_data.qfrc_bias[mj_dof], gravity[pin_v], atol=1e-9)


def test_zero_pose_is_free_of_self_collision(config: RobotConfig) -> None:
    """The simulation ignores contacts, but the DB's collision geometry (for RViz/planning
    tools) must not already touch itself in the zero pose: every pair of bodies >= 5 mm apart."""
    mj_model = mujoco_model(SOURCE_URDF, config)
    data = mujoco.MjData(mj_model)
    mujoco.mj_forward(mj_model, data)
    for g1 in range(mj_model.ngeom):
        for g2 in range(g1 + 1, mj_model.ngeom):
            if mj_model.geom_bodyid[g1] != mj_model.geom_bodyid[g2]:
                distance = mujoco.mj_geomDistance(mj_model, data, g1, g2, 0.1, None)
                bodies = [mj_model.body(mj_model.geom_bodyid[g]).name for g in (g1, g2)]
                assert distance >= 0.005, (bodies, distance)


def test_models_default_to_the_package_files() -> None:
    assert description_path().is_file()
    assert config_path().is_file()
    assert pinocchio_model().nq == 20
    assert mujoco_model().nu == 20


# --- the servo in MuJoCo --------------------------------------------------------------------
def simulate(
    model: mujoco.MjModel,
    config: RobotConfig,
    q0: np.ndarray,
    q_des: np.ndarray,
    seconds: float,
    step: tuple[int, float] | None = None,
    through_actuators: bool = True,
) -> np.ndarray:
    """PD servo τ = kp (q_des − q) − kv q̇ at every physics step; returns q per step.

    ``through_actuators``: τ is the actuators' ctrl (the lagged, clamped hydraulic model);
    else it is applied directly (qfrc_applied, clamped to the effort limits: no lag).
    ``step``: (joint index, Δ [rad]) added to q_des after the first half.
    """
    names = list(config.joint_names)
    qpos, dof, actuator = mujoco_joint_addresses(model, names)
    kp, kv = config.gain_vectors(names)
    effort = model.actuator_ctrlrange[actuator, 1]
    data = mujoco.MjData(model)
    data.qpos[qpos] = q0
    mujoco.mj_forward(model, data)
    n = round(seconds / model.opt.timestep)
    trace = np.empty((n, len(names)))
    target = q_des.copy()
    for i in range(n):
        if step is not None and i == n // 2:
            target[step[0]] += step[1]
        tau = kp * (target - data.qpos[qpos]) - kv * data.qvel[dof]
        if through_actuators:
            data.ctrl[actuator] = tau
        else:
            data.qfrc_applied[dof] = np.clip(tau, -effort, effort)
        mujoco.mj_step(model, data)
        trace[i] = data.qpos[qpos]
    return trace


def typical_pose(config: RobotConfig) -> np.ndarray:
    names = list(config.joint_names)
    q = np.zeros(len(names))
    for name, degrees in config.design_pose_deg.items():
        q[names.index(name)] = math.radians(degrees)
    return q


def gravity_and_friction_bound(
    pin_model: pin.Model, config: RobotConfig, q_held: np.ndarray
) -> np.ndarray:
    """(|g_i(q)| + friction_i) / kp_i [rad]: at rest kp_i e_i = g_i(q) ± friction_i, so this
    bounds the static error of the PD servo holding the robot at q."""
    names = list(config.joint_names)
    q_index, v_index = pinocchio_joint_addresses(pin_model, names)
    q = np.zeros(pin_model.nq)
    q[q_index] = q_held
    g = pin.computeGeneralizedGravity(pin_model, pin_model.createData(), q)[v_index]
    friction = np.array([d.friction for d in load_dynamics(SOURCE_URDF).values()])
    kp, _ = config.gain_vectors(names)
    return (np.abs(g) + friction) / kp


@pytest.mark.parametrize('lag', [True, False], ids=['actuator-lag', 'ideal-actuator'])
def test_servo_holds_the_zero_pose(
    lag: bool, db_pin_model: pin.Model, config: RobotConfig
) -> None:
    """From 0.05 rad off on every joint, with gravity, the servo returns to zero and stays."""
    model = mujoco_model(
        SOURCE_URDF, config if lag else dataclasses.replace(config, actuator_lag=0.0)
    )
    zero = np.zeros(len(config.joint_names))
    trace = simulate(model, config, zero + 0.05, zero, 2.0, through_actuators=lag)
    assert np.isfinite(trace).all()
    last = trace[-200:]
    assert np.ptp(last, axis=0).max() < SETTLED  # settled: no vibration
    bound = gravity_and_friction_bound(db_pin_model, config, last[-1])
    assert (np.abs(last[-1]) <= 1.05 * bound + 1e-4).all(), np.abs(last[-1]) / bound


@pytest.mark.parametrize('lag', [True, False], ids=['actuator-lag', 'ideal-actuator'])
def test_servo_holds_a_pose_against_gravity(
    lag: bool, db_pin_model: pin.Model, config: RobotConfig
) -> None:
    """Arms forward, elbows bent: the static error is the gravity torque over kp (the sag
    the feedforward learner removes): ≈ 0.12 rad at the elbows, 0.10 rad at SFE."""
    model = mujoco_model(
        SOURCE_URDF, config if lag else dataclasses.replace(config, actuator_lag=0.0)
    )
    q_des = typical_pose(config)
    trace = simulate(model, config, q_des, q_des, 2.0, through_actuators=lag)
    assert np.isfinite(trace).all()
    error = np.abs(q_des - trace[-1])
    bound = gravity_and_friction_bound(db_pin_model, config, trace[-1])
    assert np.ptp(trace[-200:], axis=0).max() < SETTLED
    assert (error <= 1.05 * bound + 1e-4).all(), error / bound
    names = list(config.joint_names)
    assert 0.05 < error[names.index('L_EB')] < 0.2 and error[names.index('L_EB')] == pytest.approx(
        error[names.index('R_EB')], abs=1e-6
    )


@pytest.mark.parametrize('lag', [True, False], ids=['actuator-lag', 'ideal-actuator'])
def test_elbow_step_settles_without_oscillation(lag: bool, config: RobotConfig) -> None:
    """A 0.1 rad step on L_EB from the typical pose: overshoot < 20 %, 2 % settling < 0.5 s,
    no oscillation left (measured: ~1 % overshoot, ~0.25 s settling with the 20 ms lag)."""
    model = mujoco_model(
        SOURCE_URDF, config if lag else dataclasses.replace(config, actuator_lag=0.0)
    )
    names = list(config.joint_names)
    elbow = names.index('L_EB')
    q_des = typical_pose(config)
    seconds = 3.0
    trace = simulate(
        model, config, q_des, q_des, seconds, step=(elbow, 0.1), through_actuators=lag
    )
    assert np.isfinite(trace).all()
    half = len(trace) // 2
    y = trace[:, elbow]
    before, after = y[half - 1], y[-1]
    assert after - before == pytest.approx(0.1, abs=0.01)  # gravity barely changes over 0.1 rad
    response = (y[half:] - before) / (after - before)
    overshoot = response.max() - 1.0
    outside = np.nonzero(np.abs(response - 1.0) > 0.02)[0]
    settling = (outside[-1] + 1) * model.opt.timestep if outside.size else 0.0
    assert overshoot < 0.2 and settling < 0.5, (overshoot, settling)
    assert np.ptp(response[-500:]) < 0.01  # the last 0.5 s: no sustained oscillation
