"""The simulated DB: MuJoCo physics with the SPEC §2.4 servo in the loop (no ROS here).

Once per physics step (``timestep``, 1 ms by default) the servo computes, per joint,

    τ = k_p (θ_d − θ) + k_v (θ̇_d − θ̇) + τ_ff

and hands it to the joint's actuator, which is what makes the servo lag: the actuator's torque
follows the command through a first-order lag (``actuator_lag``, the hydraulics) and is
clamped to the joint's effort limit; the joint has the URDF's damping and Coulomb friction,
gravity acts on every link, the pelvis is fixed (:func:`humanoid_description.models.mujoco_model`).

**Flow-limited actuators.** A hydraulic joint moves no faster than its valve's flow allows,
an electric one than its motor's back-EMF allows: after every physics step each joint's speed
goes through :func:`saturated_speed` — unchanged up to the joint's speed limit, then bent
smoothly (C¹, a tanh) toward ``1 + FLOW_MARGIN`` times it, never beyond. So the
executed motion stays within 5 % of the speed limit however hard the servo pushes (before,
the servo's overshoot drove the DB's head 2.8× and a wrist 2.5× past its limit), while a
command at the limit is still followed at full speed. The torque the actuator applied is
recorded as it was; what the saturation took away shows as tracking error.

A :class:`db_sim_robot.plant.PlantMismatch` makes the plant differ from the description
(masses, inertias, lag, friction, damping): the learner keeps the nominal model.

The desired trajectory arrives as frames (120 Hz); :meth:`DBSimulation.track` interpolates
between two frames with the cubic Hermite curve of their positions and velocities (C¹, so
the servo sees no velocity steps at frame boundaries) and the feedforward linearly; the
interpolated desired state is clipped into the joints' position and speed limits.
:class:`db_sim_robot.safety.CommandGuard` checks the frames themselves before they get here.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import mujoco
import numpy as np
import numpy.typing as npt

from humanoid_description.collision import MARGIN_M, SelfCollision
from humanoid_description.files import description_path
from humanoid_description.limits import limit_arrays, load_limits, with_joint_limits
from humanoid_description.models import mujoco_joint_addresses, mujoco_model
from humanoid_description.robot_yaml import RobotConfig, load_robot_config

from .plant import PlantMismatch

FloatArray = npt.NDArray[np.float64]

#: A joint's speed saturates toward this fraction above its speed limit.
FLOW_MARGIN = 0.05


def saturated_speed(
    velocity: npt.ArrayLike, limit: npt.ArrayLike, margin: float = FLOW_MARGIN
) -> FloatArray:
    """Joint speeds [rad/s] through flow-limited actuators: ``v`` where ``|v| <= limit``,
    else ``sign(v) (limit + b tanh((|v| - limit) / b))`` with ``b = margin * limit`` — slope 1
    at the limit (C¹), never above ``(1 + margin) * limit``. An infinite limit: unchanged."""
    v = np.asarray(velocity, dtype=np.float64)
    top = np.broadcast_to(np.asarray(limit, dtype=np.float64), v.shape)
    out = v.copy()
    over = np.isfinite(top) & (np.abs(v) > top)
    if over.any():
        band = margin * top[over]
        out[over] = np.sign(v[over]) * (
            top[over] + band * np.tanh((np.abs(v[over]) - top[over]) / band)
        )
    return out


class DBSimulation:
    """The DB in MuJoCo with a PD + feedforward servo at the physics rate.

    Every vector in and out is in the joint order ``names`` (default: the URDF's actuated
    joints). Units: [rad], [rad/s], [N·m], [s].

    Args:
        names: The joints, in the order of every vector of this object.
        urdf_path: The robot URDF (default: the DB's).
        config: Gains, actuator lag, time step and acceleration limits (default: the robot
            YAML).
        plant: How the simulated plant differs from the description (default: not at all).
        flow_limit: Saturate each joint's speed at its limit (:func:`saturated_speed`).
        self_collision_margin: The interpenetration a command may have [m] before the guard
            refuses it (:attr:`self_collision`, for :class:`db_sim_robot.safety.CommandGuard`;
            None: no check).
    """

    def __init__(
        self,
        names: Sequence[str] | None = None,
        urdf_path: str | Path | None = None,
        config: RobotConfig | None = None,
        plant: PlantMismatch | None = None,
        flow_limit: bool = True,
        self_collision_margin: float | None = MARGIN_M,
    ) -> None:
        if config is None:
            config = load_robot_config(urdf_path=urdf_path)
        self.config = config
        self.model = mujoco_model(urdf_path, config)
        self.plant = plant or PlantMismatch()
        self.plant.apply(self.model)
        self.data = mujoco.MjData(self.model)
        self._gravity_data = mujoco.MjData(self.model)
        # the URDF's limits with the config's acceleration limits (the config is the one source)
        urdf = urdf_path if urdf_path is not None else description_path()
        limits = with_joint_limits(load_limits(urdf), config.joint_limits)
        self.names = tuple(names) if names is not None else tuple(limits)
        #: the limits every desired state is clipped into
        self.envelope = limit_arrays(limits, self.names)
        self._qadr, self._dadr, self._act = mujoco_joint_addresses(self.model, self.names)
        self.kp, self.kv = config.gain_vectors(self.names)
        self._speed_limit = self.envelope.max_velocity if flow_limit else None
        #: the self-collision check of the commands (None: off)
        self.self_collision = (
            SelfCollision(self.names, urdf, config, self_collision_margin)
            if self_collision_margin is not None
            else None
        )
        self.dt = float(self.model.opt.timestep)
        self.steps = 0
        #: the servo's torque command of the last step (before the actuator) [N·m]
        self.commanded = np.zeros(len(self.names))

    # --- state ----------------------------------------------------------------------------
    @property
    def time(self) -> float:
        """Simulated time since :meth:`reset` [s]."""
        return self.steps * self.dt

    @property
    def q(self) -> FloatArray:
        """Joint positions [rad] (a copy)."""
        return np.array(self.data.qpos[self._qadr])

    @property
    def qd(self) -> FloatArray:
        """Joint velocities [rad/s] (a copy)."""
        return np.array(self.data.qvel[self._dadr])

    @property
    def applied(self) -> FloatArray:
        """Torque the actuators apply, after lag and effort limit [N·m] (a copy)."""
        return np.array(self.data.actuator_force[self._act])

    def gravity_torque(self, q: npt.ArrayLike) -> FloatArray:
        """Joint torques that hold the robot still at ``q`` against gravity [N·m]."""
        data = self._gravity_data
        data.qpos[:] = self.data.qpos
        data.qpos[self._qadr] = np.asarray(q, dtype=np.float64)
        data.qvel[:] = 0.0
        mujoco.mj_forward(self.model, data)
        return np.array(data.qfrc_bias[self._dadr])

    def reset(self, q: npt.ArrayLike | None = None) -> None:
        """Put the robot at rest at ``q`` (default: all joints 0), its actuators holding it
        up against gravity (the servo's state as if it had been holding ``q`` for a while)."""
        mujoco.mj_resetData(self.model, self.data)
        q0 = np.zeros(len(self.names)) if q is None else np.asarray(q, dtype=np.float64)
        self.data.qpos[self._qadr] = q0
        if self.model.na:
            self.data.act[self._act] = self.gravity_torque(q0)
        mujoco.mj_forward(self.model, self.data)
        self.steps = 0
        self.commanded = np.zeros(len(self.names))

    # --- servo ----------------------------------------------------------------------------
    def step(self, q_des: FloatArray, qd_des: FloatArray, tau_ff: FloatArray) -> None:
        """One servo tick and one physics step toward ``q_des``, ``qd_des`` with ``tau_ff``."""
        data = self.data
        tau = (
            self.kp * (q_des - data.qpos[self._qadr])
            + self.kv * (qd_des - data.qvel[self._dadr])
            + tau_ff
        )
        data.ctrl[self._act] = tau
        self.commanded = tau
        mujoco.mj_step(self.model, data)
        if self._speed_limit is not None:
            v = data.qvel[self._dadr]
            if (np.abs(v) > self._speed_limit).any():  # (infinite limits: never)
                data.qvel[self._dadr] = saturated_speed(v, self._speed_limit)
        self.steps += 1

    def track(
        self,
        start: tuple[FloatArray, FloatArray, FloatArray],
        end: tuple[FloatArray, FloatArray, FloatArray],
        duration: float,
    ) -> int:
        """Track from frame ``start`` to frame ``end`` over ``duration`` [s] of physics.

        Each frame is ``(q, qd, tau_ff)``. The desired state at step ``k`` of ``n`` is the
        cubic Hermite curve of the two frames' positions and velocities at ``k / n``; the
        feedforward is interpolated linearly. The last step reaches ``end`` exactly.

        Returns:
            The number of physics steps taken, ``round(duration / timestep)`` (≥ 0).
        """
        n = int(round(duration / self.dt))
        if n <= 0:
            return 0
        q0, v0, f0 = start
        q1, v1, f1 = end
        s = np.arange(1, n + 1, dtype=np.float64)[:, None] / n
        s2, s3 = s * s, s * s * s
        h = n * self.dt  # segment length [s]: velocities in rad/s scale by it
        q_des = (
            (2 * s3 - 3 * s2 + 1) * q0
            + (s3 - 2 * s2 + s) * (h * v0)
            + (-2 * s3 + 3 * s2) * q1
            + (s3 - s2) * (h * v1)
        )
        qd_des = (
            (6 * s2 - 6 * s) * q0
            + (3 * s2 - 4 * s + 1) * (h * v0)
            + (-6 * s2 + 6 * s) * q1
            + (3 * s2 - 2 * s) * (h * v1)
        ) / h
        q_des = self.envelope.clip(q_des)
        qd_des = self.envelope.clip_velocity(qd_des)
        ff = (1 - s) * f0 + s * f1
        for k in range(n):
            self.step(q_des[k], qd_des[k], ff[k])
        return n

    def hold(self, q: FloatArray, duration: float) -> int:
        """Hold the robot at ``q`` for ``duration`` [s]: the servo at ``q``, zero velocity, the
        gravity torque at ``q`` as feedforward. Returns the number of physics steps."""
        n = int(round(duration / self.dt))
        zero = np.zeros(len(self.names))
        tau_g = self.gravity_torque(q)
        for _ in range(n):
            self.step(q, zero, tau_g)
        return max(n, 0)
