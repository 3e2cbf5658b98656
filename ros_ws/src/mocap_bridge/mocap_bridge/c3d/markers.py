"""The marker sets the reader knows (Plug-in Gait and its kin), the skeleton segments they
define, and the channels and units of the motion it builds."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

BoolArray = npt.NDArray[np.bool_]


@dataclass(frozen=True)
class MarkerSet:
    """A known marker placement protocol.

    Attributes:
        name: short name (the ``marker_set`` argument of :func:`read_c3d`).
        title: human-readable name.
        pelvis: the pelvis markers: left front, right front, left back, right back.
        markers: every marker of the protocol.
    """

    name: str
    title: str
    pelvis: tuple[str, str, str, str]
    markers: tuple[str, ...]


_HEAD = ('LFHD', 'RFHD', 'LBHD', 'RBHD')
_THORAX = ('C7', 'T10', 'CLAV', 'STRN')

#: The marker sets :func:`read_c3d` recognises, by name.
MARKER_SETS: dict[str, MarkerSet] = {
    'cmu41': MarkerSet(
        name='cmu41',
        title='Vicon/CMU 41-marker set (HDM05, CMU)',
        pelvis=('LFWT', 'RFWT', 'LBWT', 'RBWT'),
        markers=tuple(
            'LFHD RFHD LBHD RBHD C7 T10 CLAV STRN RBAC '
            'LSHO LUPA LELB LFRM LWRA LWRB LFIN RSHO RUPA RELB RFRM RWRA RWRB RFIN '
            'LFWT RFWT LBWT RBWT LTHI LKNE LSHN LANK LHEE LTOE LMT5 '
            'RTHI RKNE RSHN RANK RHEE RTOE RMT5'.split()
        ),
    ),
    'plugin_gait': MarkerSet(
        name='plugin_gait',
        title='Vicon Plug-in Gait full body',
        pelvis=('LASI', 'RASI', 'LPSI', 'RPSI'),
        markers=tuple(
            'LFHD RFHD LBHD RBHD C7 T10 CLAV STRN RBAK '
            'LSHO LUPA LELB LFRM LWRA LWRB LFIN RSHO RUPA RELB RFRM RWRA RWRB RFIN '
            'LASI RASI LPSI RPSI LTHI LKNE LTIB LANK LHEE LTOE '
            'RTHI RKNE RTIB RANK RHEE RTOE'.split()
        ),
    ),
}

#: Segment names, parents before children.
SEGMENTS = (
    'pelvis',
    'thorax',
    'head',
    'l_upperarm',
    'l_forearm',
    'l_hand',
    'r_upperarm',
    'r_forearm',
    'r_hand',
)
#: Parent index of each segment in :data:`SEGMENTS`.
PARENTS = (-1, 0, 1, 1, 3, 4, 1, 6, 7)
ROOT_CHANNELS = ('tx', 'ty', 'tz', 'rz', 'ry', 'rx')
JOINT_CHANNELS = ('rz', 'ry', 'rx')
EULER_SEQUENCE = 'ZYX'

#: Elbow angles [rad] between which the upper-arm y axis turns from the wrist bar (below) to
#: the shoulder-elbow-wrist plane normal (above).
ELBOW_PLANE_BLEND = (math.radians(5.0), math.radians(15.0))

UNIT_SCALE = {'mm': 1e-3, 'cm': 1e-2, 'dm': 1e-1, 'm': 1.0, 'in': 0.0254}


def segment_markers(marker_set: MarkerSet) -> dict[str, tuple[str, ...]]:
    """The markers each segment frame is built from, by segment name."""
    needs: dict[str, tuple[str, ...]] = {
        'pelvis': marker_set.pelvis,
        'thorax': _THORAX,
        'head': _HEAD,
    }
    for side, s in (('l', 'L'), ('r', 'R')):
        needs[f'{side}_upperarm'] = (f'{s}SHO', f'{s}ELB', f'{s}WRA', f'{s}WRB')
        needs[f'{side}_forearm'] = (f'{s}ELB', f'{s}WRA', f'{s}WRB')
        needs[f'{side}_hand'] = (f'{s}WRA', f'{s}WRB', f'{s}FIN')
    return needs
