"""The robot's Pinocchio and MuJoCo models (this module imports both libraries; the rest of
the package imports neither). Pinocchio reads the URDF; MuJoCo compiles the same URDF, or the
robot's own MJCF where its YAML names one (``mujoco_model``: the G1's, from which its URDF is
written), so that both are one rigid-body system."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import mujoco
import numpy as np
import numpy.typing as npt
import pinocchio as pin

from .errors import DescriptionError
from .files import PYTHON_SCHEME, description_path, python_package_file
from .limits import load_limits
from .robot_yaml import RobotConfig, load_robot_config
from .urdf import load_dynamics

IntArray = npt.NDArray[np.int64]


def pinocchio_model(
    urdf_path: str | Path | None = None, config: RobotConfig | None = None
) -> pin.Model:
    """The fixed-base Pinocchio model of the URDF (the root link is the universe).

    Args:
        urdf_path: The URDF (default :func:`description_path`).
        config: Its robot YAML: the rotor inertias (``armature``) go into the model
            (default: none).

    Returns:
        ``pinocchio.Model``; its frames carry the URDF link names.

    Raises:
        DescriptionError: Pinocchio cannot read the file.
    """
    path = Path(urdf_path) if urdf_path is not None else description_path()
    if not path.is_file():
        raise DescriptionError(f'{path}: no such file')
    try:
        model = pin.buildModelFromUrdf(str(path))
    except (RuntimeError, ValueError) as err:
        raise DescriptionError(f'{path}: Pinocchio cannot read it: {err}') from None
    if config is not None and config.armature:
        armature = np.array(model.armature, dtype=np.float64)
        _, v_index = pinocchio_joint_addresses(model, list(config.armature))
        armature[v_index] = list(config.armature.values())
        model.armature = armature
    return model


def _mjcf_spec(uri: str, joints: Sequence[str]) -> mujoco.MjSpec:
    """The robot's own MJCF, as the graph simulates it: its root fixed at the world origin (free
    joints removed; the URDF's root is the world origin too), every joint but ``joints``
    removed (those bodies rigid at the joint's zero: the G1's legs), and its own actuators,
    sensors and keyframes removed (the caller adds torque actuators)."""
    path = python_package_file(uri) if uri.startswith(PYTHON_SCHEME) else Path(uri)
    try:
        spec = mujoco.MjSpec.from_file(str(path))
    except ValueError as err:
        raise DescriptionError(f'{path}: MuJoCo cannot read it: {err}') from None
    keep = set(joints)
    for element in [*spec.actuators, *spec.sensors, *spec.keys]:
        spec.delete(element)
    for joint in list(spec.joints):
        if joint.name not in keep:
            spec.delete(joint)
    for root in spec.worldbody.bodies:
        root.pos, root.quat = [0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]
    return spec


def mujoco_model(
    urdf_path: str | Path | None = None, config: RobotConfig | None = None
) -> mujoco.MjModel:
    """The MuJoCo model of the URDF's robot, with one torque actuator per joint.

    MuJoCo compiles the URDF, or the MJCF ``config.mujoco_model`` names (:func:`_mjcf_spec`:
    root fixed, joints not in the URDF removed, its actuators replaced). MuJoCo fuses the URDF
    root link into the world (the fixed pelvis). This adds, per actuated
    joint and in URDF order, an actuator of the same name: ``ctrl`` is the commanded torque
    [N·m], clamped to ±effort limit (``ctrllimited``); the applied torque follows it through a
    first-order lag ``config.actuator_lag`` (MuJoCo ``filterexact`` dynamics, state ``act``)
    and is clamped to ±effort (``forcelimited``); a joint's rotor inertia is ``config.armature``
    (if listed). Joint ranges stay in radians (from the URDF)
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
    if config.mujoco_model:
        spec = _mjcf_spec(config.mujoco_model, list(limits))
    else:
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
        if name in config.armature:
            joint.armature = config.armature[name]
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
