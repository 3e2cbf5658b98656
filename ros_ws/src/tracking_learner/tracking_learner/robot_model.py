"""What the learning rule's model term needs of the robot: its mass matrix and joint damping.

Pinocchio's composite-rigid-body algorithm on the robot's URDF (the one description the
simulator also loads), joints selected by name.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from humanoid_description.models import pinocchio_joint_addresses, pinocchio_model
from humanoid_description.robot_yaml import RobotConfig
from humanoid_description.urdf import load_dynamics

FloatArray = npt.NDArray[np.float64]


class RobotDynamics:
    """Mass matrices and damping of the joints ``names`` of a fixed-base robot.

    Joints of the URDF not in ``names`` stay at 0; the robot YAML ``config``'s rotor inertias
    are in the mass matrix (the G1's; the DB lists none).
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
