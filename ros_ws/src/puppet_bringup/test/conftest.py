"""Test set-up: the package and the packages it builds on importable from a source checkout."""

from __future__ import annotations

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
SRC = HERE.parents[1]
for _path in (
    SRC / 'retarget_core',
    SRC / 'limit_filters',
    SRC / 'mocap_bridge',
    SRC / 'puppet_graph',
    SRC / 'humanoid_description',
    SRC / 'db_sim_robot',
    SRC / 'tracking_learner',
    HERE.parent,  # puppet_bringup, first
):
    if str(_path) not in sys.path:
        sys.path.insert(0, str(_path))
