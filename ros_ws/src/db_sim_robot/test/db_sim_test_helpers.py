"""Helpers shared by the simulation and safety tests."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from db_sim_robot.simulation import DBSimulation

#: the robot's files, in the humanoid_description package's source tree
DESCRIPTION_ROOT = Path(__file__).resolve().parents[2] / 'humanoid_description'
SOURCE_URDF = DESCRIPTION_ROOT / 'urdf' / 'db.urdf'
SOURCE_CONFIG = DESCRIPTION_ROOT / 'config' / 'db_robot.yaml'


def typical_pose(sim: DBSimulation) -> np.ndarray:
    """Both arms SFE 30°, SAA 20°, EB 60°, all else 0 (the pose the YAML's gains are tuned at)."""
    q = np.zeros(len(sim.names))
    for side in 'LR':
        q[sim.names.index(f'{side}_SFE')] = math.radians(30)
        q[sim.names.index(f'{side}_SAA')] = math.radians(20)
        q[sim.names.index(f'{side}_EB')] = math.radians(60)
    return q
