"""The hinge fit and the hinge rotations."""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial.transform import Rotation

from retarget_core.elbow import hinge_angles, hinge_basis, hinge_rotations

AXIS = np.array([0.0, -1.0, 0.0])  # the DB elbow
BONE = np.array([0.0, 0.0, -1.0])


def test_in_plane_directions_give_the_angle_back_including_straight() -> None:
    angles = np.radians([0.0, 1e-7, 30.0, 90.0, 120.0, 179.0, -5.0])
    v = Rotation.from_rotvec(angles[:, None] * AXIS).apply(BONE)
    p0, side = hinge_basis(AXIS, BONE)
    assert np.abs(hinge_angles(p0, side, v) - angles).max() < 1e-12


def test_out_of_plane_directions_project_onto_the_hinge_plane() -> None:
    p0, side = hinge_basis(AXIS, BONE)
    v = np.array([[math.sin(0.5), 0.3, -math.cos(0.5)]])  # 0.5 rad of flexion plus a swing
    assert abs(hinge_angles(p0, side, v / np.linalg.norm(v))[0] - 0.5) < 1e-12


def test_hinge_rotations_match_scipy() -> None:
    axes = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0]])
    angles = np.array([[0.3, -1.2], [2.0, 0.0]])
    out = hinge_rotations(axes, angles)
    for n in range(2):
        for h in range(2):
            ref = Rotation.from_rotvec(angles[n, h] * axes[h]).as_matrix()
            assert np.abs(out[n, h] - ref).max() < 1e-15
