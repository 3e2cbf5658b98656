"""Helpers shared by the simulation and safety tests."""

from __future__ import annotations

import math

import numpy as np

from db_sim_robot.simulation import DBSimulation


def typical_pose(sim: DBSimulation) -> np.ndarray:
    """Both arms SFE 30°, SAA 20°, EB 60°, all else 0 (the pose the YAML's gains are tuned at)."""
    q = np.zeros(len(sim.names))
    for side in 'LR':
        q[sim.names.index(f'{side}_SFE')] = math.radians(30)
        q[sim.names.index(f'{side}_SAA')] = math.radians(20)
        q[sim.names.index(f'{side}_EB')] = math.radians(60)
    return q
