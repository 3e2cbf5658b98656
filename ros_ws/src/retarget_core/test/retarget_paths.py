"""Paths the retarget_core tests use (a helper module with a name no other package's tests
use, so it is never confused with theirs when the whole workspace is tested at once)."""

from __future__ import annotations

from pathlib import Path

HERE = Path(__file__).resolve().parent
PACKAGE = HERE.parent
SRC = HERE.parents[1]
ROOT = SRC.parents[1]
DATA = ROOT / 'data' / 'mocap'
SHARED = ROOT.parent / 'shared' / 'mocap'
ROBOT_MAP = PACKAGE / 'config' / 'robots' / 'db.yaml'
SKELETON_MAPS = PACKAGE / 'config' / 'skeleton_maps'
CMU_BVH = SRC / 'mocap_bridge/test/data/cmu_style_HDM_bd_rotateArmsBothBackward1Reps_001.bvh'
BANDAI = SHARED / 'bandai_namco'
