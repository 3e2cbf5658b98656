"""Retargeting that stays continuous (issue 14 item 5): the step bound near the shoulder's
singularity, the repair of source glitches, and per-frame joint steps <= 0.5 rad on every
real file the project and ``../shared/mocap`` carry — offline and streaming."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from retarget_paths import DATA, SHARED
from retarget_roundtrip import fake_human
from retarget_streams import release_matches_push
from scipy.spatial.transform import Rotation

from mocap_bridge.readers import read_motion
from retarget_core.config import choose_skeleton_map
from retarget_core.errors import RetargetConfigError
from retarget_core.options import RetargetOptions
from retarget_core.poses import SegmentPoses, human_body_from_skeleton, segment_poses_from_motion
from retarget_core.retarget import Retargeter
from retarget_core.robot import RobotKinematics
from retarget_core.streaming import RetargetFrame, StreamingRetargeter

#: The bar of issue 14 on every real file [rad per frame].
STEP_BAR = 0.5
#: The ik_mapper's lookahead [s].
LOOKAHEAD_S = 0.25
#: The files a plain test run sweeps (the worst of the carried data before the change);
#: ``-m stress`` sweeps every file.
SAMPLE = (
    'hdm05/amc/throwBasketball/HDM_tr_throwBasketball_012_120.amc',  # 4 hand flips
    'hdm05/amc/rotateArmsBothBackward1Reps/HDM_tr_rotateArmsBothBackward1Reps_015_120.amc',
    'cmu_c3d/85_02.c3d',  # wrist singularity
    'bandai_namco/dataset-2/data/dataset-2_wave-both-hands_active_002.bvh',  # 1.77 rad
)
FORMATS = ('.bvh', '.amc', '.c3d')


def _all_files() -> list[Path]:
    roots = [DATA, SHARED]
    return sorted(
        p for r in roots if r.is_dir() for p in r.rglob('*') if p.suffix.lower() in FORMATS
    )


def _sample() -> list[Path]:
    out = []
    for rel in SAMPLE:
        for root in (DATA, SHARED):
            if (root / rel).is_file():
                out.append(root / rel)
                break
    return out


def _take(
    path: Path, robot: RobotKinematics, options: RetargetOptions | None = None
) -> tuple[Retargeter, SegmentPoses, float]:
    motion = read_motion(path)
    smap = choose_skeleton_map(motion.format, motion.skeleton.names)
    body = human_body_from_skeleton(motion.skeleton)
    return (
        Retargeter(robot, smap, body, options=options),
        segment_poses_from_motion(motion),
        motion.rate_hz,
    )


def _stream(retargeter: Retargeter, poses: SegmentPoses, lookahead: int) -> StreamingRetargeter:
    stream = StreamingRetargeter(retargeter, lookahead)
    out: list[RetargetFrame] = []
    for i in range(poses.frames):
        out += stream.release()
        out += stream.push(poses.frames_slice(i, i + 1), tag=i)
    out += stream.flush()
    assert [f.tag for f in out] == list(range(poses.frames))
    stream.q = np.array([f.q for f in out])  # type: ignore[attr-defined]
    return stream


def _largest_step(q: np.ndarray) -> float:
    return float(np.abs(np.diff(q, axis=0)).max())


def _sweep(files: list[Path], robot: RobotKinematics, report: list[str], label: str) -> None:
    worst: dict[str, tuple[float, str]] = {'offline': (0.0, ''), 'streaming': (0.0, '')}
    over = {'offline': 0, 'streaming': 0}
    for path in files:
        retargeter, poses, rate = _take(path, robot)
        lookahead = math.ceil(LOOKAHEAD_S * rate - 1e-9)
        steps = {
            'offline': _largest_step(retargeter.retarget(poses).q),
            'streaming': _largest_step(_stream(retargeter, poses, lookahead).q),
        }
        for kind, step in steps.items():
            over[kind] += step > STEP_BAR
            if step > worst[kind][0]:
                worst[kind] = (step, path.name)
    report.append(
        f'{label}: {len(files)} files; files with a joint step > {STEP_BAR} rad: offline '
        f'{over["offline"]}, streaming ({LOOKAHEAD_S} s lookahead) {over["streaming"]}; '
        f'largest {worst["offline"][0]:.3f} rad ({worst["offline"][1]}) and '
        f'{worst["streaming"][0]:.3f} rad ({worst["streaming"][1]})'
    )
    assert over == {'offline': 0, 'streaming': 0}, worst


def test_sampled_files_step_at_most_half_a_radian(
    robot: RobotKinematics, report: list[str]
) -> None:
    files = _sample()
    assert len(files) >= 3
    _sweep(files, robot, report, 'continuity sample')


@pytest.mark.stress
def test_every_carried_file_steps_at_most_half_a_radian(
    robot: RobotKinematics, report: list[str]
) -> None:
    files = _all_files()
    assert len(files) >= 90
    _sweep(files, robot, report, 'continuity, every carried file')


# --- a source glitch on a real take -----------------------------------------------------------
GLITCH_TAKE = DATA / 'hdm05/amc/throwBasketball/HDM_dg_throwBasketball_007_120.amc'


def test_a_hand_flip_is_found_repaired_and_counted(
    robot: RobotKinematics, report: list[str]
) -> None:
    """HDM05 ``HDM_dg_throwBasketball_007``: the right hand turns 180° on frames 152-153 and
    back on 154; the wrist followed it (``R_WAA`` and ``R_WR`` stepped π) before."""
    retargeter, poses, _ = _take(GLITCH_TAKE, robot)
    result = retargeter.retarget(poses)
    assert [(g.group, g.start, g.stop, g.repaired) for g in result.glitches] == [
        ('right_wrist', 152, 154, True)
    ]
    assert result.glitches[0].angle > math.radians(170)
    wrist = robot.q_index(['R_WR', 'R_WFE', 'R_WAA'])
    step = np.abs(np.diff(result.q[:, wrist], axis=0)).max(axis=1)  # step[k]: k -> k + 1
    around = max(step[141:151].max(), step[154:164].max())
    assert step[151:154].max() <= around  # the bridge moves like the frames around it
    raw = retargeter.raw(poses)
    repaired, found = retargeter.repair(raw)
    assert len(found) == 1 and not np.array_equal(raw.euler[152], repaired.euler[152])
    assert np.array_equal(raw.euler[:152], repaired.euler[:152])
    assert np.array_equal(raw.euler[154:], repaired.euler[154:])

    stream = _stream(retargeter, poses, 30)
    assert [(g.group, g.start, g.stop, g.repaired) for g in stream.glitches] == [
        ('right_wrist', 152, 154, True)
    ]
    q_stream = stream.q  # type: ignore[attr-defined]
    assert np.abs(q_stream - result.q)[:, wrist].max() < 1e-9
    late = _stream(retargeter, poses, 1)  # the return comes after the frames are out
    assert [(g.start, g.repaired) for g in late.glitches] == [(152, False)]
    assert _largest_step(late.q) <= 0.45 + 1e-12  # type: ignore[attr-defined]
    report.append(
        f'glitch repair, {GLITCH_TAKE.name}: right wrist steps through the glitch '
        f'{step[151:154].max():.3f} rad (was pi; {around:.3f} around it); stream (30 frames) '
        'the same'
    )


def test_release_before_push_with_a_glitch(robot: RobotKinematics) -> None:
    retargeter, poses, _ = _take(GLITCH_TAKE, robot)
    early = release_matches_push(retargeter, poses.frames_slice(120, 200), 30)
    assert early > 0


def test_without_the_repair_the_flip_passes_through(robot: RobotKinematics) -> None:
    options = RetargetOptions(glitch_frames=0, limit_steps=False)
    retargeter, poses, _ = _take(GLITCH_TAKE, robot, options)
    result = retargeter.retarget(poses)
    assert result.glitches == ()
    assert _largest_step(result.q) > 3.0


# --- the bound on a synthetic pass through the singularity ----------------------------------
def _pass(
    robot: RobotKinematics, retargeter: Retargeter, speed_deg: float, miss_deg: float
) -> np.ndarray:
    """``(N, J)``: the right upper arm turns at ``speed_deg`` per frame about a fixed axis, its
    bone sweeping a great circle that passes ``miss_deg`` from the shoulder's singular
    direction (SAA = 90°), 40° either side; elbow bent, everything else still."""
    g = retargeter.group_names.index('right_shoulder')
    grp = robot.groups[g]
    b = math.radians(miss_deg)
    axis = np.array([math.sin(b), math.cos(b), 0.0])  # canonical frame; the pole is +x
    middle = Rotation.from_euler('XYZ', [math.pi / 2, math.pi / 2 - b, 0.0])
    s = np.radians(np.arange(-40.0, 40.0 + 1e-9, speed_deg) + 0.37 * speed_deg)
    turn = Rotation.from_rotvec(s[:, None] * axis) * middle
    phi = turn.as_euler('XYZ')
    q = np.broadcast_to(robot.hold_q, (s.size, len(robot.names))).copy()
    q[:, grp.q_index] = phi * grp.signs
    q[:, robot.q_index(['R_EB'])[0]] = 0.5
    return q


@pytest.mark.parametrize(
    ('speed_deg', 'miss_deg', 'beyond'),
    [(0.5, 3.0, False), (2.0, 6.0, False), (3.0, 12.0, False), (7.0, 12.0, True)],
)
def test_joint_speed_near_the_singularity_is_a_bounded_multiple(
    robot: RobotKinematics, report: list[str], speed_deg: float, miss_deg: float, beyond: bool
) -> None:
    """Past the pole the exact split's SFE and HR swing by about π while the upper arm turns
    ``speed_deg`` per frame: every joint step stays within ``5·Δθ + 0.01 rad`` (Δθ the upper
    arm's own rotation in the frame, and 0.45 rad), offline and streaming. (Through the core
    band the paper's treatment with the track switch is already smooth; ``beyond``: the
    paper's alone steps beyond the bound.)"""
    shape = Retargeter(robot, *fake_human(robot, robot.hold_q[None], 3)[:2])
    q_true = _pass(robot, shape, speed_deg, miss_deg)
    smap, body, poses = fake_human(robot, q_true, 3)
    retargeter = Retargeter(robot, smap, body)
    opts = retargeter.options
    raw, _ = retargeter.repair(retargeter.raw(poses))
    t3, _ = raw.turns()
    g = retargeter.group_names.index('right_shoulder')
    grp = robot.groups[g]
    dtheta = t3[1:, retargeter.slots[g][1]]
    assert np.allclose(dtheta, math.radians(speed_deg), atol=1e-6)
    bound = np.minimum(opts.max_step, opts.step_gain * dtheta + opts.step_floor)
    exact = np.abs(np.diff(retargeter.solve(raw)[:, grp.q_index], axis=0)).max(axis=1)
    assert (exact > bound).any() == beyond
    result = retargeter.retarget(poses)
    assert result.limited is not None and result.limited[:, g].any() == beyond
    ratios = []
    for lookahead in (None, 0, 5, 30, poses.frames):
        stream = None if lookahead is None else _stream(retargeter, poses, lookahead)
        q = result.q if stream is None else stream.q  # type: ignore[attr-defined]
        step = np.abs(np.diff(q[:, grp.q_index], axis=0)).max(axis=1)
        assert (step <= bound + 1e-12).all(), lookahead
        ratios.append(float((step / (dtheta + opts.step_floor)).max()))
        if lookahead == poses.frames:  # the whole trial in view: the batch's output
            assert np.abs(q - result.q).max() < 1e-9
    paper = float((exact / (dtheta + opts.step_floor)).max())
    report.append(
        f'pass {miss_deg:g} deg from the shoulder singularity at {speed_deg:g} deg/frame: '
        f'largest shoulder step {max(ratios):.2f} x (the upper arm turn + 0.01 rad), bound '
        f'{opts.step_gain:g} x; the singular-period treatment alone {paper:.1f} x'
    )


BANDAI_PASSES = (
    'dataset-2/data/dataset-2_wave-both-hands_active_002.bvh',  # frame 4: 19° and 1.77 rad
    'dataset-2/data/dataset-2_wave-both-hands_masculine_001.bvh',  # the arm circles the pole
)


@pytest.mark.parametrize('name', BANDAI_PASSES)
def test_bandai_passes_of_the_pole_are_bounded(
    robot: RobotKinematics, report: list[str], name: str
) -> None:
    """Real fast passes of the shoulder's singularity at 30 Hz: every shoulder step within
    ``5·Δθ + 0.01 rad`` and 0.45 rad (before: up to 1.77 rad, 9 x the upper arm's turn)."""
    path = SHARED / 'bandai_namco' / name
    if not path.is_file():
        pytest.skip(f'{path} is absent')
    retargeter, poses, rate = _take(path, robot)
    opts = retargeter.options
    raw, _ = retargeter.repair(retargeter.raw(poses))
    t3, _ = raw.turns()
    result = retargeter.retarget(poses)
    stream = _stream(retargeter, poses, math.ceil(LOOKAHEAD_S * rate - 1e-9))
    worst = 0.0
    beyond = False
    for side in ('left', 'right'):
        g = retargeter.group_names.index(f'{side}_shoulder')
        grp = robot.groups[g]
        dtheta = t3[1:, retargeter.slots[g][1]]
        bound = np.minimum(opts.max_step, opts.step_gain * dtheta + opts.step_floor)
        exact = np.abs(np.diff(retargeter.solve(raw)[:, grp.q_index], axis=0)).max(axis=1)
        beyond |= bool((exact > bound).any())
        for q in (result.q, stream.q):  # type: ignore[attr-defined]
            step = np.abs(np.diff(q[:, grp.q_index], axis=0)).max(axis=1)
            assert (step <= bound + 1e-12).all(), side
            worst = max(worst, float((step / (dtheta + opts.step_floor)).max()))
    assert beyond  # the paper's treatment alone steps beyond the bound
    report.append(f'{name}: largest shoulder step {worst:.2f} x (the upper arm turn + 0.01 rad)')


def test_options_are_checked() -> None:
    for bad in (
        {'glitch_angle': 0.0},
        {'glitch_angle': 4.0},
        {'glitch_frames': -1},
        {'glitch_frames': 2.5},
        {'limit_steps': 1},
        {'step_gain': 0.5},
        {'step_floor': -0.1},
        {'max_step': 0.0},
        {'max_step': math.inf},
    ):
        with pytest.raises(RetargetConfigError, match=next(iter(bad))):
            RetargetOptions(**bad)  # type: ignore[arg-type]
