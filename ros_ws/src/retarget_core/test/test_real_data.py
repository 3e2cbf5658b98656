"""Real captures: every HDM05 AMC trial, the C3D files, the CMU-style BVH fixture and (when
../shared/mocap is there) the Bandai Namco BVH files give finite joint angles that move only
as much as the performer does, and robot bones pointing where the human's do."""

from __future__ import annotations

import math

import numpy as np
import pytest
from retarget_realdata import BANDAI, FAMILIES, Trial, trials
from retarget_streams import release_matches_push
from scipy.spatial.transform import Rotation

from retarget_core.euler import wrap
from retarget_core.robot import RobotKinematics

#: Where no singular period is involved, the angle [deg] between the robot's bone (Pinocchio
#: FK of the output) and the human's, at most: upper arm (a 3-DOF match) and forearm (the
#: hinge fit: the human forearm's distance from the elbow plane).
BOUNDS = {
    'hdm05_amc': (0.01, 1.5),
    'c3d': (0.01, 5.0),
    'cmu_bvh': (0.01, 0.5),
    'bandai_bvh': (0.01, 2.0),
}
#: Inside the shoulder's singular periods the shoulder is the interpolated, constrained
#: solution; its bones stay within this of the human's [deg].
SINGULAR_BOUND = 20.0
#: Where the step bound acted (a joint would have moved more than 5 times the segment, or
#: more than 0.45 rad in a frame: at least 54 rad/s at 120 Hz, 13.5 at 30 Hz, beyond any
#: robot's velocity limit) the bones stay within this of the human's [deg].
LIMITED_BOUND = 60.0


def _family(family: str, robot: RobotKinematics) -> tuple[Trial, ...]:
    if family == 'bandai_bvh' and not BANDAI.is_dir():
        pytest.skip(f'{BANDAI} is absent')
    found = trials(family, robot)
    assert found, family
    return found


def _canonical_steps(trial: Trial, g: int) -> np.ndarray:
    """Frame-to-frame rotation angle [rad] of group g's input (its relative rotation), after
    the glitch repair."""
    a, _, _ = trial.repaired.group(g)
    if a.shape[1] == 1:
        return np.abs(wrap(np.diff(a[:, 0])))
    r = Rotation.from_euler('XYZ', a)
    return np.asarray((r[1:] * r[:-1].inv()).magnitude())


@pytest.mark.parametrize('family', FAMILIES)
def test_finite_and_moving_only_as_the_performer_does(
    family: str, robot: RobotKinematics, report: list[str]
) -> None:
    """No 2π (or any) jump the human does not make. Per group and pair of frames:

    * always: every joint step within ``min(max_step, gain·Δθ + floor)``, Δθ the rotation
      between the group's (repaired) input on the two frames;
    * both frames the exact split (outside singular periods, the step bound not acting):
      ``|Δφ| <= Δθ / sin(threshold)`` (1 % slack) (the XYZ Euler rates are at most
      ``|ω| / |cos φ2|``, and ``|cos φ2| >= sin(threshold)`` there); hinges: ``|Δφ| = Δθ``;
    * through a singular period the bound left alone: σ moves at most ``1.01 Δθ`` per frame
      and τ = φ1 − ε φ3 is the straight line between the exact frames around the period.
    """
    found = _family(family, robot)
    largest = 0.0  # per 1/120 s
    largest_frame = 0.0  # per frame
    largest_ratio = 0.0  # step / (Δθ + floor)
    limited = glitches = frames = 0
    for trial in found:
        q = trial.result.q
        assert np.isfinite(q).all(), trial.path.name
        scale = trial.motion.rate_hz / 120.0  # per frame -> per 1/120 s
        frames += trial.motion.frames
        opts = trial.retargeter.options
        thr = opts.singular_threshold
        glitches += len(trial.result.glitches)
        assert trial.result.limited is not None
        limited += int(trial.result.limited.sum())
        for g, grp in enumerate(robot.groups):
            phi = q[:, grp.q_index] * grp.signs
            step = np.abs(np.diff(phi, axis=0)).max(axis=1)
            dtheta = _canonical_steps(trial, g)
            bound = np.minimum(opts.max_step, opts.step_gain * dtheta + opts.step_floor)
            assert (step <= bound + 1e-12).all(), (trial.path.name, grp.spec.name)
            largest = max(largest, float(step.max()) * scale)
            largest_frame = max(largest_frame, float(step.max()))
            largest_ratio = max(largest_ratio, float((step / (dtheta + opts.step_floor)).max()))
            treated = trial.result.treated[:, g]
            calm = ~(treated[1:] | treated[:-1])
            if grp.spec.is_hinge:
                assert np.allclose(step[calm], dtheta[calm], atol=1e-9), (
                    trial.path.name,
                    grp.spec.name,
                )
                continue
            limit = 1.01 * dtheta / math.sin(thr) + 1e-9
            assert (step[calm] <= limit[calm]).all(), (trial.path.name, grp.spec.name)
            near = trial.result.singular[:, g]
            _check_periods(trial, grp.q_index, grp.signs, near, trial.result.limited[:, g], dtheta)
    report.append(
        f'{family}: {len(found)} files, {frames} frames: finite; largest joint step '
        f'{math.degrees(largest_frame):.1f} deg per frame ({math.degrees(largest):.1f} deg per '
        f'1/120 s), at most {largest_ratio:.2f} x (the input rotation + floor); {glitches} '
        f'source glitches repaired; {limited} group-frames changed by the step bound'
    )


def _check_periods(
    trial: Trial,
    cols: np.ndarray,
    signs: np.ndarray,
    near: np.ndarray,
    limited: np.ndarray,
    dtheta: np.ndarray,
) -> None:
    phi = trial.result.q[:, cols] * signs
    idx = np.flatnonzero(near)
    if not idx.size:
        return
    starts = idx[np.r_[True, np.diff(idx) > 1]]
    stops = idx[np.r_[np.diff(idx) > 1, True]] + 1
    for s, e in zip(starts, stops, strict=True):
        if s == 0 or e >= len(near) or limited[s - 1 : e + 1].any():
            continue
        seg = phi[s - 1 : e + 1]
        eps = 1.0 if math.sin(seg[1, 1]) > 0 else -1.0
        sigma = seg[:, 0] + eps * seg[:, 2]
        assert (np.abs(np.diff(sigma)) <= 1.01 * dtheta[s - 1 : e] + 1e-9).all()
        tau = seg[:, 0] - eps * seg[:, 2]
        assert np.abs(np.diff(tau, 2)).max(initial=0.0) < 1e-9


@pytest.mark.parametrize('family', FAMILIES)
def test_robot_bones_point_like_the_human(
    family: str, each_robot: RobotKinematics, report: list[str]
) -> None:
    """Where the arm's groups are the exact split, each robot's bones point the human's way
    (the G1's shoulder through the offset split); in singular periods within
    :data:`SINGULAR_BOUND`, where the step bound acted within :data:`LIMITED_BOUND`."""
    robot = each_robot
    found = _family(family, robot)
    calm: dict[str, list[np.ndarray]] = {'upper arm': [], 'forearm': []}
    treated: dict[str, list[np.ndarray]] = {'singular': [], 'limited': []}
    for trial in found:
        result = trial.result
        arms = robot.arm_bones()
        roles = sorted({role for bones in arms.values() for role, _, _ in bones})
        rot, _ = robot.link_poses(result.q, roles)
        for i, side in enumerate(result.arm_sides):
            assert result.limited is not None
            g_s = result.group_names.index(f'{side}_shoulder')
            g_e = result.group_names.index(f'{side}_elbow')
            shoulder, elbow = result.treated[:, g_s], result.treated[:, g_e]
            bounded = result.limited[:, g_s] | result.limited[:, g_e]
            for j, (role, _, bone) in enumerate(arms[side][:2]):
                cos = np.sum((rot[role] @ bone) * result.bone_dirs[:, i, j], axis=1)
                angle = np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))
                off = shoulder if j == 0 else shoulder | elbow
                calm['upper arm' if j == 0 else 'forearm'].append(angle[~off])
                lim = bounded if j else result.limited[:, g_s]
                treated['singular'].append(angle[off & ~lim])
                treated['limited'].append(angle[lim])
    # the robot's own geometry: its forearm bone may leave the elbow's plane (the G1's by 1.1°),
    # so no hinge angle matches a human forearm better than that
    elbows = [g for g in robot.groups if g.spec.is_hinge]
    out_of_plane = max(math.degrees(math.asin(min(1.0, abs(g.bone @ g.axes[0])))) for g in elbows)
    bounds = (BOUNDS[family][0], BOUNDS[family][1] + out_of_plane)
    for (kind, parts), bound in zip(calm.items(), bounds, strict=True):
        err = np.concatenate(parts)
        report.append(
            f'{robot.robot_map.name} {family}: {kind} direction error where the arm is the '
            f'exact split [deg]: median '
            f'{np.median(err):.2f}, p95 {np.percentile(err, 95):.2f}, max {err.max():.2f} '
            f'(bound {bound:.3g})'
        )
        # the upper arm is the exact split: its error is the robot's constant offset of the bone
        # from the upper-arm frame (the G1's elbow sits 16 mm ahead of the humeral axis: 11°)
        assert (np.ptp(err) if kind == 'upper arm' else err.max()) <= bound, (family, kind)
    offset = float(np.median(np.concatenate(calm['upper arm'])))  # the robot's bone offset
    treated_bounds = (SINGULAR_BOUND + offset, LIMITED_BOUND + offset)
    for (kind, parts), bound in zip(treated.items(), treated_bounds, strict=True):
        err = np.concatenate(parts)
        if err.size:
            report.append(
                f'{family}: arm direction error, {kind} frames [deg] ({err.size} bone-frames): '
                f'median {np.median(err):.2f}, p95 {np.percentile(err, 95):.2f}, '
                f'max {err.max():.2f} (bound {bound:.3g})'
            )
            assert err.max() <= bound, (family, kind)


def test_streaming_equals_a_windowed_batch(robot: RobotKinematics) -> None:
    """With ``track_window = lookahead + 1`` the batch judges each run on what the stream's
    buffer shows, and both agree (no singular period here is longer than the buffer); with
    whole-run judging they differ on this trial (the humerus spins at a straight elbow)."""
    from dataclasses import replace

    from retarget_core.poses import segment_poses_from_motion
    from retarget_core.retarget import Retargeter
    from retarget_core.streaming import StreamingRetargeter

    lookahead = 30
    trial = next(
        t
        for t in trials('hdm05_amc', robot)
        if t.path.name.startswith('HDM_tr_rotateArms') and t.path.name.endswith('015_120.amc')
    )
    poses = segment_poses_from_motion(trial.motion)
    base = trial.retargeter
    windowed = Retargeter(
        robot,
        base.skeleton_map,
        base.body,
        options=replace(base.options, track_window=lookahead + 1),
    )
    for retargeter, equal in ((windowed, True), (base, False)):
        stream = StreamingRetargeter(retargeter, lookahead)
        out = []
        for i in range(poses.frames):
            out += stream.push(poses.frames_slice(i, i + 1))
        out += stream.flush()
        q = np.array([f.q for f in out])
        same = np.abs(q - retargeter.retarget(poses).q).max() < 1e-12
        assert same == equal


@pytest.mark.parametrize('lookahead', [1, 30])
def test_release_before_push_gives_the_same_frames(robot: RobotKinematics, lookahead: int) -> None:
    """Releasing the due frame before computing the new one (as the ik_mapper does) gives
    the frames push alone gives, bitwise, on every HDM05 AMC trial, and it does release
    early on most frames. (No frame of these trials is near a shoulder singularity at the
    default threshold; ``test_roundtrip.py`` covers the singular periods.)"""
    from retarget_core.poses import segment_poses_from_motion

    early = total = 0
    for trial in trials('hdm05_amc', robot):
        poses = segment_poses_from_motion(trial.motion)
        early += release_matches_push(trial.retargeter, poses, lookahead)
        total += poses.frames
    print(f'lookahead {lookahead}: {early} of {total} frames released before their push')
    assert early > 0.5 * total, (early, total)
