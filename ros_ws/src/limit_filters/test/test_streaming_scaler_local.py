"""The streaming joint-limit scaler stays local scaling when a segment outgrows its buffer
(issue 14, item 2): whatever the window L, every emitted frame

1. moves no further than the input did plus the speed limit allows:
   ``|y_i − y_{i−1}| <= |x_i − x_{i−1}| + max_velocity / f`` (per joint);
2. stays on the input's side of the range — in the input's *side band*
   ``[min(m, x − h), max(m, x + h)]`` (``m`` the middle of the range, ``h`` half its width):
   an input at or beyond the upper limit gives an output in the upper half of the range
   (likewise the lower), an input inside the range is moved by at most half the range;
3. is inside the position limits.

The fallback guarantees 1 and 2 by construction, on every frame it emits. Frames of a segment
planned from a fully visible segment are the offline scaler's arithmetic, which has a few
violations of its own (a merged segment that swings from one limit to the other, e.g. the
R_WR trace of ``HDM_tr_rotateArmsBothBackward1Reps_014``, whose anchors are at opposite
ends): a violation is accepted only on a frame that *is* the offline output and where the
offline output breaks the same property.

Inputs: the HDM05 trials the project carries, retargeted; synthetic long excursions with a
late new extreme; and, when ``../shared/mocap`` is present, the Bandai-Namco
``wave-both-hands`` takes, all joints (the issue's case: L_HR about 50° above its upper limit,
which the old fallback sent to −49° after a 77° step; 7 of the 14 takes fail on the old
fallback). The Bandai data are read in place, never copied.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

import numpy as np
import numpy.typing as npt
import pytest
from limit_test_helpers import assert_inside

from humanoid_description.limits import LimitArrays
from limit_filters.joint_limit_scaling import scale_trajectory
from limit_filters.limits import RobotLimits, ScalerOptions, reorder
from limit_filters.streaming import StreamingJointLimitScaler

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]

_SRC = Path(__file__).resolve().parents[2]
if str(_SRC / 'retarget_core') not in sys.path:
    sys.path.insert(0, str(_SRC / 'retarget_core'))

ROOT = _SRC.parents[1]
HDM05 = ROOT / 'data' / 'mocap' / 'hdm05'
SHARED = ROOT.parent / 'shared' / 'mocap'
#: Lookahead windows [frames].
WINDOWS = (0, 1, 5, 30, 120)
#: Slack of the checks [rad] (floating point).
TOL = 1e-9
SHOULDERS = (('L_SFE', 'L_SAA', 'L_HR'), ('R_SFE', 'R_SAA', 'R_HR'))


# --- running and checking ---------------------------------------------------------------------
def stream_frames(
    limits: LimitArrays, options: ScalerOptions, q: FloatArray
) -> tuple[FloatArray, BoolArray, StreamingJointLimitScaler]:
    """Push ``q`` frame by frame: the output, and the joint-frames the fallback emitted (known
    for the frames emitted by a push; the frames of the final flush count as not)."""
    scaler = StreamingJointLimitScaler(limits, options)
    period = int(round(1e9 / options.rate_hz))
    out: list[FloatArray] = []
    by_fallback: list[BoolArray] = []
    for i, row in enumerate(q):
        count = scaler.fallback.copy()
        for frame in scaler.push(i * period, row):  # at most one
            out.append(frame.q)
            by_fallback.append(scaler.fallback > count)
    for frame in scaler.flush():
        out.append(frame.q)
        by_fallback.append(np.zeros(limits.size, dtype=bool))
    return np.array(out).reshape(q.shape), np.array(by_fallback).reshape(q.shape), scaler


def too_fast(x: FloatArray, y: FloatArray, limits: LimitArrays, rate: float) -> BoolArray:
    """``(N, J)`` frames that break property 1 (frame 0: never)."""
    bad = np.zeros(x.shape, dtype=bool)
    bound = np.abs(np.diff(x, axis=0)) + limits.max_velocity / rate
    bad[1:] = np.abs(np.diff(y, axis=0)) > bound + TOL
    return bad


def off_side(x: FloatArray, y: FloatArray, limits: LimitArrays) -> BoolArray:
    """``(N, J)`` frames outside their input's side band (property 2)."""
    lo, hi = limits.min_position, limits.max_position
    middle, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
    low, high = np.minimum(middle, x - half), np.maximum(middle, x + half)
    return (y < low - TOL) | (y > high + TOL)


def check_properties(
    x: FloatArray,
    y: FloatArray,
    by_fallback: BoolArray,
    limits: LimitArrays,
    rate: float,
    offline: FloatArray | None,
    what: str,
) -> None:
    """Properties 1–3 on every frame, 1 and 2 without exception on the fallback's frames; on
    the others a violation only where the output is offline's (``offline`` given) and the
    offline output breaks the same property."""
    assert_inside(y, limits.min_position, limits.max_position)
    checks = (
        ('moves too fast', lambda out: too_fast(x, out, limits, rate)),
        ('leaves its side band', lambda out: off_side(x, out, limits)),
    )
    for name, find in checks:
        bad = find(y)
        strict = bad & by_fallback
        assert not strict.any(), f'{what}: a fallback frame {name}: {_where(strict, x, y, limits)}'
        if offline is not None:
            bad &= ~((np.abs(y - offline) <= 1e-12) & find(offline))
        assert not bad.any(), f'{what}: a frame {name}: {_where(bad, x, y, limits)}'


def _where(bad: BoolArray, x: FloatArray, y: FloatArray, limits: LimitArrays) -> str:
    i, j = (int(k) for k in np.argwhere(bad)[0])
    previous = f', before {x[i - 1, j]:.4f} → {y[i - 1, j]:.4f}' if i else ''
    return (
        f'frame {i}, {limits.names[j]}: input {x[i, j]:.4f} → {y[i, j]:.4f} rad{previous} '
        f'(limits [{limits.min_position[j]:.4f}, {limits.max_position[j]:.4f}])'
    )


# --- (a) the HDM05 trials the project carries, retargeted -------------------------------------
def retarget(path: Path, names: tuple[str, ...]) -> tuple[float, FloatArray]:
    from mocap_bridge.readers import read_motion
    from retarget_core.retarget import retarget_motion

    motion = read_motion(path)
    result = retarget_motion(motion)
    return float(motion.rate_hz), np.ascontiguousarray(reorder(result.q, result.names, names))


@pytest.fixture(scope='module')
def hdm05_retargeted(robot: RobotLimits) -> list[tuple[str, float, FloatArray]]:
    """Every HDM05 file under data/mocap/hdm05 (ASF/AMC and C3D), retargeted (20 joints)."""
    paths = sorted(p for p in HDM05.rglob('*') if p.suffix.lower() in ('.amc', '.c3d'))
    assert len(paths) >= 40, 'the HDM05 trials are missing from data/mocap/hdm05'
    return [(p.name, *retarget(p, robot.limits.names)) for p in paths]


@pytest.mark.parametrize('window', WINDOWS)
def test_real_trials_stay_local_whatever_the_window(hdm05_retargeted, robot, window) -> None:
    limits = robot.limits
    fallback = 0
    for name, rate, q in hdm05_retargeted:
        options = ScalerOptions(lookahead_s=window / rate, rate_hz=rate)
        y, by_fallback, _ = stream_frames(limits, options, q)
        offline, _ = scale_trajectory(q, limits, options)
        check_properties(q, y, by_fallback, limits, rate, offline, f'{name}, L = {window}')
        fallback += int(by_fallback.sum())
    assert fallback > 0  # the fallback is exercised at every window


@pytest.mark.parametrize('window', (0, 5, 30))
def test_real_trials_coupled_shoulders_share_one_factor(hdm05_retargeted, robot, window) -> None:
    limits = robot.limits
    columns = [[limits.names.index(n) for n in group] for group in SHOULDERS]
    for name, rate, q in hdm05_retargeted[::3]:
        options = ScalerOptions(lookahead_s=window / rate, rate_hz=rate, coupled_groups=SHOULDERS)
        y, by_fallback, scaler = stream_frames(limits, options, q)
        what = f'{name}, coupled, L = {window}'
        assert_inside(y, limits.min_position, limits.max_position)
        assert not (too_fast(q, y, limits, rate) & by_fallback).any(), what
        assert not (off_side(q, y, limits) & by_fallback).any(), what
        for cols in columns:  # one factor per group: its members fall back together
            assert np.all(by_fallback[:, cols] == by_fallback[:, cols[:1]]), what
            assert len(set(scaler.fallback[cols].tolist())) == 1, what


# --- (b) a long excursion whose new extreme arrives late --------------------------------------
def late_extreme(frames: int = 480) -> FloatArray:
    """One joint in [-1, 1]: a slow rise to 1.4 held with a ripple, a sharp new extreme of 2.6
    late in the excursion, then a swing to the lower limit's side and beyond (−1.8)."""
    t = np.arange(frames, dtype=np.float64)
    q = 1.4 * np.clip(t / 60.0, 0.0, 1.0) + 0.05 * np.sin(2 * np.pi * t / 23.0)
    q += 1.2 * np.exp(-0.5 * ((t - 200.0) / 6.0) ** 2)  # the late extreme: +1.2 in ~12 frames
    q -= 3.2 * np.clip((t - 300.0) / 40.0, 0.0, 1.0)  # to −1.8, fast
    return q[:, None]


@pytest.mark.parametrize('window', WINDOWS)
@pytest.mark.parametrize('rate', [120.0, 30.0])
def test_late_new_extreme_does_not_jump_or_change_side(window: int, rate: float) -> None:
    limits = LimitArrays(('j',), [-1.0], [1.0], [3.0])
    q = late_extreme()
    options = ScalerOptions(lookahead_s=window / rate, rate_hz=rate)
    y, by_fallback, scaler = stream_frames(limits, options, q)
    assert scaler.fallback[0] > 100  # the excursion is far longer than every window here
    check_properties(q, y, by_fallback, limits, rate, None, f'L = {window}')
    # The ripple held near the upper limit is kept (scaled), not flattened by a clamp …
    top = slice(100, 180)
    assert np.ptp(y[top, 0]) > 0.005
    # … and the swing below the range ends near the lower limit, as offline.
    assert y[-1, 0] == pytest.approx(-1.0, abs=0.05)
    # Inputs beyond a limit stay in that half of the range.
    assert np.all(y[q[:, 0] > 1.0, 0] >= 0.0) and np.all(y[q[:, 0] < -1.0, 0] <= 0.0)


@pytest.mark.parametrize('window', WINDOWS)
def test_late_new_extreme_coupled_group_falls_back_together(window: int) -> None:
    names = ('a', 'b')
    limits = LimitArrays(names, [-1.0, -1.0], [1.0, 1.0], [3.0, 3.0])
    q = np.concatenate((late_extreme(), 0.3 * late_extreme()), axis=1)
    options = ScalerOptions(lookahead_s=window / 120.0, coupled_groups=(names,))
    y, by_fallback, scaler = stream_frames(limits, options, q)
    check_properties(q, y, by_fallback, limits, 120.0, None, f'coupled, L = {window}')
    assert scaler.fallback[0] == scaler.fallback[1] > 100
    assert np.array_equal(by_fallback[:, 0], by_fallback[:, 1])


# --- (c) Bandai-Namco wave-both-hands (../shared/mocap, when present) -------------------------
def bandai_takes(pattern: str) -> list[Path]:
    manifest = SHARED / 'MANIFEST.tsv'
    if not manifest.is_file():
        return []
    rows = [line.split('\t')[0] for line in manifest.read_text().splitlines()[1:]]
    return [SHARED / r for r in rows if re.search(pattern, r) and (SHARED / r).is_file()]


def check_take(path: Path, robot: RobotLimits, joints: tuple[str, ...]) -> None:
    limits = robot.limits
    rate, q = retarget(path, limits.names)
    cols = [limits.names.index(n) for n in joints]
    chosen = limits.select(joints)
    for window in WINDOWS:
        options = ScalerOptions(lookahead_s=window / rate, rate_hz=rate)
        y, by_fallback, _ = stream_frames(limits, options, q)
        offline, _ = scale_trajectory(q, limits, options)
        check_properties(
            q[:, cols], y[:, cols], by_fallback[:, cols], chosen, rate, offline[:, cols],
            f'{path.name}, L = {window}',
        )  # fmt: skip


WAVES = bandai_takes(r'wave-both-hands_[a-z-]+_\d+\.bvh$')


@pytest.mark.skipif(not WAVES, reason='../shared/mocap (Bandai-Namco) is absent')
@pytest.mark.parametrize('path', WAVES, ids=lambda p: p.name)
def test_bandai_wave_takes_stay_local(path: Path, robot) -> None:
    check_take(path, robot, robot.limits.names)
