"""Regenerate ``cmu_style_HDM_bd_rotateArmsBothBackward1Reps_001.bvh`` (see README.md here).

Run from the project root:
``.venv/bin/python ros_ws/src/mocap_bridge/test/data/make_cmu_style_fixture.py``.
"""

from __future__ import annotations

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
PACKAGE = HERE.parents[1]
PROJECT = HERE.parents[4]
AMC = PROJECT / (
    'data/mocap/hdm05/amc/rotateArmsBothBackward1Reps/HDM_bd_rotateArmsBothBackward1Reps_001_120.amc'
)
ASF = PROJECT / 'data/mocap/hdm05/asf/HDM_bd.asf'
FIXTURE = HERE / 'cmu_style_HDM_bd_rotateArmsBothBackward1Reps_001.bvh'
#: The file's length unit: the CMU ASF unit (inch x 0.45), as in the cgspeed CMU conversions.
LENGTH_UNIT_M = 0.0254 / 0.45
DECIMALS = 4


def main() -> None:
    sys.path.insert(0, str(PACKAGE))
    from mocap_bridge.asf_amc import CMU_BVH_NAMES, read_amc
    from mocap_bridge.bvh import write_bvh

    motion = read_amc(AMC, ASF)
    write_bvh(
        motion,
        FIXTURE,
        channel_order='ZYX',
        length_unit=LENGTH_UNIT_M,
        names=CMU_BVH_NAMES,
        decimals=DECIMALS,
    )
    print(f'wrote {FIXTURE} ({FIXTURE.stat().st_size} bytes)')


if __name__ == '__main__':
    main()
