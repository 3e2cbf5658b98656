"""3-DOF split: the group formula against Pinocchio, the two solutions, the sum/difference at
the singularity (the SPEC's XYZ example and the DB's shoulders), tracks."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from retarget_core.euler import (
    choose_track,
    continue_track,
    second_solution,
    singular_frames,
    split_xyz,
    sum_or_difference,
    wrap,
)
from retarget_core.robot import GroupKinematics, RobotKinematics

RNG = np.random.default_rng(7)


def _group(robot: RobotKinematics, name: str) -> GroupKinematics:
    return next(g for g in robot.groups if g.spec.name == name)


def _canonical(grp: GroupKinematics, rel: np.ndarray) -> np.ndarray:
    return np.asarray(grp.frame.T @ rel @ grp.zero_rotation.T @ grp.frame)


def test_split_returns_the_joint_angles(robot: RobotKinematics) -> None:
    """Random configurations inside the limits: Pinocchio FK → relative rotation → split
    → the joint angles (one of the two solutions is within the limits: it is q)."""
    lo, hi = robot.position_limits()
    q = RNG.uniform(lo, hi, (400, len(robot.names)))
    roles = sorted({r for g in robot.groups for r in (g.spec.parent, g.spec.child)})
    rot, _ = robot.link_poses(q, roles)
    for grp in robot.groups:
        if grp.spec.is_hinge:
            continue
        rel = np.einsum('nji,njk->nik', rot[grp.spec.parent], rot[grp.spec.child])
        a = split_xyz(_canonical(grp, rel))
        phi_true = q[:, grp.q_index] * grp.signs
        err_a = np.abs(wrap(a - phi_true)).max(axis=1)
        err_b = np.abs(wrap(second_solution(a) - phi_true)).max(axis=1)
        assert np.minimum(err_a, err_b).max() < 1e-9, grp.spec.name
        # and the robot's own kinematics of the split angles give the rotation back
        back = grp.relative_rotation(a * grp.signs)
        assert np.abs(back - rel).max() < 1e-12


def test_the_second_solution_is_the_same_rotation() -> None:
    a = RNG.uniform([-math.pi, -math.pi / 2, -math.pi], [math.pi, math.pi / 2, math.pi], (200, 3))
    ra = Rotation.from_euler('XYZ', a).as_matrix()
    rb = Rotation.from_euler('XYZ', second_solution(a)).as_matrix()
    assert np.abs(ra - rb).max() < 1e-12


def test_spec_xyz_example_at_the_singularity() -> None:
    """SPEC §2.1: M = Rx(α)·Ry(β)·Rz(γ); β = +90°: α + γ = atan2(M[1,0], M[1,1]);
    β = −90°: α − γ = atan2(M[2,1], M[2,0]); and sum_or_difference agrees."""
    for beta, eps in ((math.pi / 2, 1.0), (-math.pi / 2, -1.0)):
        for alpha, gamma in RNG.uniform(-math.pi, math.pi, (50, 2)):
            m = Rotation.from_euler('XYZ', [alpha, beta, gamma]).as_matrix()
            if eps > 0:
                formula = math.atan2(m[1, 0], m[1, 1])
            else:
                formula = math.atan2(m[2, 1], m[2, 0])
            assert abs(wrap(np.asarray(formula - (alpha + eps * gamma)))) < 1e-9
            ours = sum_or_difference(split_xyz(m[None]), eps)[0]
            assert abs(wrap(np.asarray(ours - formula))) < 1e-9


@pytest.mark.parametrize('side', ['L', 'R'])
@pytest.mark.parametrize('saa_deg', [90.0, -90.0])
def test_db_shoulder_constraint(robot: RobotKinematics, side: str, saa_deg: float) -> None:
    """The DB's shoulder SFE(−y) → SAA(±x) → HR(∓z), R = R_thorax→upper arm (Pinocchio):

    at SAA = +90°:  L: SFE − HR = atan2(−R[0,1], R[0,0]);   R: SFE − HR = atan2(R[0,1], R[0,0])
    at SAA = −90°:  L: SFE + HR = atan2(R[2,0], −R[2,1]);   R: SFE + HR = atan2(R[2,0], R[2,1])

    (the canonical XYZ example with φ = (SFE, SAA, −HR)).
    """
    grp = _group(robot, f'{"left" if side == "L" else "right"}_shoulder')
    assert grp.signs.tolist() == [1.0, 1.0, -1.0]
    q = np.zeros((60, len(robot.names)))
    sfe, saa, hr = robot.q_index([f'{side}_SFE', f'{side}_SAA', f'{side}_HR'])
    q[:, sfe], q[:, hr] = RNG.uniform(-math.pi, math.pi, (2, 60))
    q[:, saa] = math.radians(saa_deg)
    rot, _ = robot.link_poses(q, ['thorax', grp.spec.child])
    r = np.einsum('nji,njk->nik', rot['thorax'], rot[grp.spec.child])
    sign = 1.0 if side == 'L' else -1.0
    if saa_deg > 0:
        combo = q[:, sfe] - q[:, hr]
        formula = np.arctan2(-sign * r[:, 0, 1], r[:, 0, 0])
    else:
        combo = q[:, sfe] + q[:, hr]
        formula = np.arctan2(r[:, 2, 0], -sign * r[:, 2, 1])
    assert np.abs(wrap(formula - combo)).max() < 1e-9
    eps = 1.0 if saa_deg > 0 else -1.0
    sigma = sum_or_difference(split_xyz(_canonical(grp, r)), eps)
    assert np.abs(wrap(sigma - combo)).max() < 1e-9


def test_sum_is_the_same_for_both_solutions_near_the_singularity() -> None:
    a = np.column_stack(
        [RNG.uniform(-3, 3, 100), RNG.uniform(1.4, math.pi / 2, 100), RNG.uniform(-3, 3, 100)]
    )
    b = second_solution(a)
    assert np.abs(wrap(sum_or_difference(a, 1.0) - sum_or_difference(b, 1.0))).max() < 1e-12
    assert np.abs(wrap(sum_or_difference(-a, -1.0) - sum_or_difference(-b, -1.0))).max() < 1e-12


def test_singular_band() -> None:
    a = np.zeros((5, 3))
    a[:, 1] = np.radians([0.0, 79.0, 81.0, -85.0, 90.0])
    near, eps = singular_frames(a, (math.pi / 2, -math.pi / 2), math.radians(10))
    assert near.tolist() == [False, False, True, True, True]
    assert eps[2:].tolist() == [1.0, -1.0, 1.0]
    near, _ = singular_frames(a, (math.pi / 2,), math.radians(10))
    assert near.tolist() == [False, False, True, False, True]


def test_continue_track_unwraps_and_matches_a_frame_by_frame_fold() -> None:
    t = np.linspace(0, 10, 500)
    true = np.column_stack([3 * t, -2 * t, np.sin(t)])
    raw = wrap(true)
    out = continue_track(true[0], raw)
    assert np.abs(out - true).max() < 1e-12
    fold = [true[0]]
    for i in range(1, len(raw)):
        fold.append(fold[-1] + wrap(raw[i] - raw[i - 1]))
    assert np.array_equal(out, np.array(fold))


def test_track_closest_to_mid_range(robot: RobotKinematics) -> None:
    grp = _group(robot, 'left_shoulder')
    true = np.radians([[20.0, 40.0, -10.0], [25.0, 45.0, -12.0]]) * grp.signs
    assert choose_track(true, grp.mid, grp.half) == 0
    assert choose_track(second_solution(true), grp.mid, grp.half) == 1
