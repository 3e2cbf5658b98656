"""The stream stays on the batch's angle branches: on every real file the project carries
(the HDM05 ASF/AMC trials and the C3D files), at the lookaheads 0, 3 and 15 frames, no joint
of :class:`~retarget_core.streaming.StreamingRetargeter` is more than π/2 from
``Retargeter.retarget`` (another Euler branch, or a 2π winding) on more than
:data:`FAR_SHARE` of a trial's frames.

Measured after the fix (``bench/stream_vs_batch_ik.py``): no such frame on any file but three,
each checked on its own terms below:

* ``HDM_mm_throwBasketball_010``: the upper arm (and with it the wrist) twists 155° in one
  frame (186) and drifts back over half a second, which is no glitch (no return within
  ``glitch_frames``): the stream holds the pre-jump rotation for those 36 frames, as it holds
  every jump that may be a glitch, and then follows on the batch's 2π offsets. Its far frames
  lie in that window (plus the step bound's catch-up).
* CMU ``85_02.c3d``: the right wrist's run after its singular period on frames 574-576 is
  closer to mid-range on solution B for its first 12 frames and on A, by far, over the 220
  after its next pass near the pole: the batch's whole-run choice (A) depends on frames a
  lookahead under 30 does not see. Its far frames are the right wrist's, from frame 574 on.
* ``HDM_tr_rotateArmsBothBackward1Reps_015``: the right shoulder's one run (the whole trial)
  costs 7.68 (A) and 7.66 (B) over the run, 6.2 and 8.4 on its first frame: the batch's B is
  decided by frames 20-65, the stream takes A on what it has seen (the batch's rule on its
  buffer). A tie-break by the first frame in the batch fixes this trial but breaks the
  start-frame invariance (``test_start_frames.py``), so it is not done: the far frames are
  the right shoulder's, on the whole trial.

Before the fix (HEAD at the time) the three HDM05 ``throwBasketball`` takes with unrepaired
hand flips (``HDM_tr_…_012``, ``…_013``, ``HDM_dg_…_008``) wound ``R_WAA`` by 2π for the rest
of the trial: :func:`test_named_takes_stay_on_the_batch_branches` and
:func:`test_no_joint_far_from_the_batch` failed.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from retarget_realdata import Trial, trials

from retarget_core.poses import segment_poses_from_motion
from retarget_core.robot import RobotKinematics
from retarget_core.streaming import StreamingRetargeter

LOOKAHEADS = (0, 3, 15)
#: The share of a trial's frames on which some joint of the stream may be more than π/2 from
#: the batch. Measured after the fix: 0 on every file but the three of :data:`EXPLAINED`; the
#: bound leaves room for one short excursion (a step-bounded catch-up) in a 1,000-frame take.
FAR_SHARE = 0.01
#: Files whose far frames are explained (see the module docstring): name → (joint names the
#: far frames are on, first far frame at the earliest, last far frame at the latest).
EXPLAINED = {
    'HDM_mm_throwBasketball_010_120.amc': (
        {'R_SFE', 'R_SAA', 'R_HR', 'R_WR', 'R_WFE', 'R_WAA'},
        186,
        186 + 36 + 15 + 20,
    ),
    '85_02.c3d': ({'R_WR', 'R_WFE', 'R_WAA'}, 574, 10**9),
    'HDM_tr_rotateArmsBothBackward1Reps_015_120.amc': ({'R_SFE', 'R_SAA', 'R_HR'}, 0, 10**9),
}
NAMED = (
    'HDM_tr_throwBasketball_012_120.amc',
    'HDM_tr_throwBasketball_013_120.amc',
    'HDM_dg_throwBasketball_008_120.amc',
)


def _files(robot: RobotKinematics) -> list[Trial]:
    return list(trials('hdm05_amc', robot)) + list(trials('c3d', robot))


def _stream(trial: Trial, lookahead: int) -> np.ndarray:
    poses = segment_poses_from_motion(trial.motion)
    stream = StreamingRetargeter(trial.retargeter, lookahead)
    out = []
    for i in range(poses.frames):
        out += stream.push(poses.frames_slice(i, i + 1))
    out += stream.flush()
    return np.array([f.q for f in out])


def _far(trial: Trial, lookahead: int) -> np.ndarray:
    """``(N, J)`` joint-frames of the stream more than π/2 from the batch."""
    return np.abs(_stream(trial, lookahead) - trial.result.q) > math.pi / 2


@pytest.mark.parametrize('lookahead', LOOKAHEADS)
def test_no_joint_far_from_the_batch(
    robot: RobotKinematics, lookahead: int, report: list[str]
) -> None:
    found = _files(robot)
    assert len(found) >= 40
    worst = 0.0
    for trial in found:
        far = _far(trial, lookahead)
        rows = np.flatnonzero(far.any(axis=1))
        name = trial.path.name
        if name in EXPLAINED:
            joints, first, last = EXPLAINED[name]
            names = {trial.result.names[j] for j in np.flatnonzero(far.any(axis=0))}
            assert names <= joints, (name, lookahead, names)
            if rows.size:
                assert first <= rows[0] and rows[-1] <= last, (name, lookahead, rows)
            continue
        share = rows.size / far.shape[0]
        worst = max(worst, share)
        assert share <= FAR_SHARE, (name, lookahead, share, rows[:10])
    report.append(
        f'stream vs batch, lookahead {lookahead}: {len(found)} files; largest share of frames '
        f'with a joint > pi/2 off {100 * worst:.2f} % (bound {100 * FAR_SHARE:.0f} %; '
        f'{len(EXPLAINED)} files explained)'
    )


@pytest.mark.parametrize('lookahead', LOOKAHEADS)
def test_named_takes_stay_on_the_batch_branches(robot: RobotKinematics, lookahead: int) -> None:
    """The takes the defect was found on: no frame far from the batch at all, and after each
    unrepaired glitch the wrist is back within 0.5 rad of the batch."""
    by_name = {t.path.name: t for t in _files(robot)}
    for name in NAMED:
        trial = by_name[name]
        q = _stream(trial, lookahead)
        diff = np.abs(q - trial.result.q)
        assert not (diff > math.pi / 2).any(), (name, lookahead, float(diff.max()))
        for glitch in trial.result.glitches:
            after = diff[glitch.stop + lookahead + 10 :]
            if after.size:
                assert after.max() < 0.5, (name, lookahead, glitch)


def test_a_held_flip_keeps_the_step_bound(robot: RobotKinematics) -> None:
    """Holding a flip and bridging to its return keeps every step within 0.45 rad."""
    name = 'HDM_tr_throwBasketball_013_120.amc'
    trial = next(t for t in trials('hdm05_amc', robot) if t.path.name == name)
    for lookahead in (0, 3):
        q = _stream(trial, lookahead)
        assert np.abs(np.diff(q, axis=0)).max() <= 0.45 + 1e-12
