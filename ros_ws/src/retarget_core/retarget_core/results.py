"""What the retargeter computes (:mod:`retarget_core.retarget`): the per-frame quantities of a
stretch of frames, before the tracks are chosen (:class:`RawFrames`, step 1), and a trial's
robot joint angles with the human reference data of the assessment (:class:`RetargetResult`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from .euler import wrap
from .glitch import Glitch, turn

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]


@dataclass(frozen=True)
class RawFrames:
    """Per-frame quantities of a stretch of frames, before the tracks are chosen.

    Attributes:
        euler: ``(N, G3, 3)`` solution A of each 3-DOF group, in φ coordinates [rad].
        hinge: ``(N, GH)`` hinge angles in [−π, π] [rad].
        near: ``(N, G3)`` frames near each 3-DOF group's singularity.
        eps: ``(N, G3)`` ±1, which singularity (meaningful where ``near``).
        bones: ``(N, arms, bones, 3)`` unit human bone directions in the robot root frame.
        slots: Per group (robot map order): ``(is_hinge, column in euler or hinge)``.
        rot: ``(N, G3, 3, 3)`` each 3-DOF group's input rotation (canonical frame), the
            matrix ``euler`` splits.
    """

    euler: FloatArray
    hinge: FloatArray
    near: BoolArray
    eps: FloatArray
    bones: FloatArray
    slots: tuple[tuple[bool, int], ...]
    rot: FloatArray

    @property
    def frames(self) -> int:
        return int(self.bones.shape[0])

    def group(self, index: int) -> tuple[FloatArray, BoolArray, FloatArray]:
        """``(angles (N, k), near (N,), eps (N,))`` of group ``index``."""
        is_hinge, k = self.slots[index]
        n = self.frames
        if is_hinge:
            return self.hinge[:, k : k + 1], np.zeros(n, dtype=bool), np.ones(n)
        return self.euler[:, k], self.near[:, k], self.eps[:, k]

    def turns(self) -> tuple[FloatArray, FloatArray]:
        """``(N, G3)``, ``(N, GH)``: how far each group's input turns into each frame [rad]
        (the 3-DOF groups' rotation angle, the hinges' angle change; row 0: 0)."""
        t3 = np.zeros(self.euler.shape[:2])
        th = np.zeros(self.hinge.shape)
        if self.frames > 1:
            t3[1:] = turn(self.rot[:-1], self.rot[1:])
            th[1:] = np.abs(wrap(np.diff(self.hinge, axis=0)))
        return t3, th

    def singular(self) -> BoolArray:
        """``(N, G)`` the near marks of every group (False for hinges)."""
        out = np.zeros((self.frames, len(self.slots)), dtype=bool)
        for index, (is_hinge, k) in enumerate(self.slots):
            if not is_hinge:
                out[:, index] = self.near[:, k]
        return out


@dataclass(frozen=True)
class RetargetResult:
    """Robot joint angles of a trial, and the human reference data of the assessment.

    Attributes:
        names: Robot joint names, shape (J,).
        q: ``(N, J)`` joint angles [rad], limits not applied (the human mapped to robot DOFs).
        group_names: Joint group names, shape (G,).
        singular: ``(N, G)`` frames inside a singular period of each group.
        arm_sides: Arm names (e.g. ``left``, ``right``), shape (A,).
        bone_dirs: ``(N, A, B, 3)`` unit directions of the human's arm bones (B = upper arm,
            forearm, ...) in the robot root frame (calibrated: relative to the human pelvis).
        limited: ``(N, G)`` frames whose angles the step bound changed
            (:mod:`retarget_core.steps`).
        glitches: The source glitches found (and repaired) in the groups' inputs
            (:mod:`retarget_core.glitch`).
    """

    names: tuple[str, ...]
    q: FloatArray
    group_names: tuple[str, ...]
    singular: BoolArray
    arm_sides: tuple[str, ...]
    bone_dirs: FloatArray
    limited: BoolArray | None = None
    glitches: tuple[Glitch, ...] = ()

    @property
    def treated(self) -> BoolArray:
        """``(N, G)`` frames not the exact split: singular periods and limited steps."""
        if self.limited is None:
            return self.singular
        return np.asarray(self.singular | self.limited)

    @property
    def human_upperarm_dir(self) -> FloatArray:
        """``(N, A, 3)`` unit upper-arm directions of the human (robot root frame)."""
        return self.bone_dirs[:, :, 0]

    @property
    def human_forearm_dir(self) -> FloatArray:
        """``(N, A, 3)`` unit forearm directions of the human (robot root frame)."""
        return self.bone_dirs[:, :, 1]
