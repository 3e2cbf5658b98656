"""Test set-up: the package and the packages it builds on importable from a source checkout."""

from __future__ import annotations

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
SRC = HERE.parents[1]
for _path in (
    SRC / 'puppet_graph',
    SRC / 'humanoid_description',
    HERE.parent,  # tracking_learner, first
):
    if str(_path) not in sys.path:
        sys.path.insert(0, str(_path))
