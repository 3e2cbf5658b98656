"""What every part of the report shares: array and alignment types, the performer regex's default,
and :class:`ReportError`.
"""

from __future__ import annotations

import os
from typing import Literal

import numpy as np
import numpy.typing as npt

from puppet_bringup.errors import BringupError

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
UInt8Array = npt.NDArray[np.uint8]
Align = Literal['common', 'dtw']

ALIGNS: tuple[Align, ...] = ('common', 'dtw')
#: Performer = group 1 (else the whole match) of this regex on the trial label, else the label.
DEFAULT_PERFORMER_REGEX = r'^HDM_([A-Za-z]+)_'


class ReportError(BringupError):
    """The run cannot be reported: no bags, a bag without a needed topic, a bad option."""


def _offscreen_gl() -> None:
    """Offscreen MuJoCo rendering on the CPU unless the environment chose otherwise (must run
    before mujoco is first imported)."""
    os.environ.setdefault('MUJOCO_GL', 'osmesa')
    os.environ.setdefault('PYOPENGL_PLATFORM', 'osmesa')
