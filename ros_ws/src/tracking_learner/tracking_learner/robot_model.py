"""What the learning rule needs of the robot: its mass matrix and joint damping (the model
term), its servo's gains (the lag's identification), and the one learning step that uses them
(:func:`learned_feedforward`, for the ``learn`` command and the ``learner`` node alike).

Pinocchio's composite-rigid-body algorithm on the robot's URDF (the one description the
simulator also loads), joints selected by name.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from humanoid_description.models import pinocchio_joint_addresses, pinocchio_model
from humanoid_description.robot_yaml import RobotConfig, load_robot_config
from humanoid_description.urdf import load_dynamics

from .errors import LearningError
from .learning import LearningOptions, identify_lag, next_feedforward

FloatArray = npt.NDArray[np.float64]


class RobotDynamics:
    """Mass matrices and damping of the joints ``names`` of a fixed-base robot.

    Joints of the URDF not in ``names`` stay at 0; the robot YAML ``config``'s rotor inertias
    are in the mass matrix (the G1's; the DB lists none), its gains are :attr:`kp`, :attr:`kv`.
    """

    def __init__(
        self,
        names: Sequence[str],
        urdf_path: str | Path | None = None,
        config: RobotConfig | None = None,
    ) -> None:
        self.names = tuple(names)
        self.model = pinocchio_model(urdf_path, config)
        self.data = self.model.createData()
        self._q_idx, self._v_idx = pinocchio_joint_addresses(self.model, self.names)
        dynamics = load_dynamics(urdf_path)
        self.damping = np.array([dynamics[name].damping for name in self.names])
        if config is None:
            config = load_robot_config(urdf_path=urdf_path)
        self.kp, self.kv = config.gain_vectors(self.names)

    def mass(self, q: npt.ArrayLike) -> FloatArray:
        """``(N, J, J)`` mass matrices [kg·m²] at the poses ``q`` ``(N, J)`` [rad]."""
        poses = np.atleast_2d(np.asarray(q, dtype=np.float64))
        full = pin.neutral(self.model)
        out = np.empty((len(poses), len(self.names), len(self.names)))
        rows = np.ix_(self._v_idx, self._v_idx)
        for i, pose in enumerate(poses):
            full[self._q_idx] = pose
            m = pin.crba(self.model, self.data, full)
            out[i] = (np.triu(m) + np.triu(m, 1).T)[rows]  # crba fills the upper triangle
        return out


def learned_feedforward(
    options: LearningOptions,
    dynamics: RobotDynamics | None,
    feedforward: npt.ArrayLike,
    applied: npt.ArrayLike,
    desired: npt.ArrayLike,
    executed: npt.ArrayLike,
    rate_hz: float,
) -> tuple[FloatArray, float]:
    """The next trial's feedforward learned from one trial (``(N, J)`` arrays: the feedforward
    it ran with, the torque applied, the desired and the executed joint angles), and the
    actuator lag the step used [s] — identified from the trial (``options.identify_lag``) or
    ``options.actuator_lag_s``.

    Raises:
        LearningError: as :func:`tracking_learner.learning.next_feedforward`; the rule needs
            the robot and ``dynamics`` is None.
    """
    if options.uses_model and dynamics is None:
        raise LearningError("the rule's model term or lag identification needs the robot")
    error = np.asarray(desired, dtype=np.float64) - np.asarray(executed, dtype=np.float64)
    if options.identify_lag and dynamics is not None:
        lag = identify_lag(error, feedforward, applied, dynamics.kp, dynamics.kv, rate_hz)
        options = dataclasses.replace(options, actuator_lag_s=lag)
    model: dict[str, FloatArray] = {}
    if options.model_gain and dynamics is not None:
        model = {'error': error, 'mass': dynamics.mass(executed), 'damping': dynamics.damping}
    ff = next_feedforward(feedforward, applied, rate_hz, options, **model)
    return ff, options.actuator_lag_s
