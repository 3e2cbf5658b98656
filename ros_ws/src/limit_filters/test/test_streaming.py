"""Streaming forms: latency, equality with offline when the trial fits, safety when it doesn't."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from limit_test_helpers import (
    FEW,
    PROPERTY,
    assert_inside,
    assert_speed,
    random_limits,
    random_trajectory,
)

from humanoid_description.limits import LimitArrays
from limit_filters.errors import LimitFiltersError
from limit_filters.joint_limit_scaling import scale_trajectory
from limit_filters.limits import ScalerOptions, VelocityOptions
from limit_filters.streaming import (
    StreamingJointLimitScaler,
    StreamingVelocityLimiter,
    run_stream,
)
from limit_filters.velocity_limiting import frame_velocity, limit_trajectory_velocity

RATE = 120.0
NS = 8_333_333  # frame period [ns]


def make_limits(seed: int, joints: int) -> LimitArrays:
    lo, hi, vmax = random_limits(seed, joints)
    return LimitArrays(tuple(f'j{k}' for k in range(joints)), lo, hi, vmax)


def stamps(frames: int, start: int = 0) -> np.ndarray:
    return start + NS * np.arange(frames, dtype=np.int64)


def chain(q, limits, scaler_options, velocity_options):
    scaler = StreamingJointLimitScaler(limits, scaler_options)
    limiter = StreamingVelocityLimiter(limits, velocity_options)
    out = []
    for stamp, row in zip(stamps(len(q)), q, strict=True):
        for frame in scaler.push(int(stamp), row):
            out.extend(limiter.push(frame.stamp, frame.q))
    for frame in scaler.flush():
        out.extend(limiter.push(frame.stamp, frame.q))
    out.extend(limiter.flush())
    return np.array([f.stamp for f in out]), np.array([f.q for f in out])


# --- L >= N: streaming is offline -------------------------------------------------------------
@given(
    seed=st.integers(0, 2**31),
    frames=st.integers(1, 150),
    joints=st.integers(1, 4),
    mode=st.sampled_from(['local', 'global', 'clamp', 'coupled']),
)
@PROPERTY
def test_whole_trial_buffered_equals_offline(seed: int, frames: int, joints: int, mode) -> None:
    limits = make_limits(seed, joints)
    q = random_trajectory(seed, frames, limits.min_position, limits.max_position)
    groups = (limits.names,) if mode == 'coupled' else ()
    lookahead = (frames + 3) / RATE
    s_options = ScalerOptions(default_mode=mode, coupled_groups=groups, lookahead_s=lookahead)
    v_options = VelocityOptions(lookahead_s=lookahead, k_s={'j0': 0.05})
    position, _ = scale_trajectory(q, limits, s_options)
    velocity, _ = limit_trajectory_velocity(position, limits, v_options)
    _, q_pos, _ = run_stream(StreamingJointLimitScaler(limits, s_options), stamps(frames), q)
    np.testing.assert_allclose(q_pos, position, rtol=0, atol=1e-12)
    limiter = StreamingVelocityLimiter(limits, v_options)
    _, q_vel, qd = run_stream(limiter, stamps(frames), position)
    np.testing.assert_allclose(q_vel, velocity, rtol=0, atol=1e-12)
    assert qd is not None
    np.testing.assert_allclose(qd, frame_velocity(velocity, RATE), rtol=0, atol=1e-9)
    both_stamps, both = chain(q, limits, s_options, v_options)
    np.testing.assert_allclose(both, velocity, rtol=0, atol=1e-12)
    assert np.array_equal(both_stamps, stamps(frames))


def test_real_trials_whole_trial_buffered_equal_offline(arm_trials, robot) -> None:
    for name, names, _, q in arm_trials[::4]:
        limits = robot.limits.select(names)
        lookahead = (q.shape[0] + 1) / RATE
        s_options = ScalerOptions(lookahead_s=lookahead)
        v_options = VelocityOptions(lookahead_s=lookahead, k_s={n: robot.k_s[n] for n in names})
        position, _ = scale_trajectory(q, limits, s_options)
        velocity, _ = limit_trajectory_velocity(position, limits, v_options)
        _, both = chain(q, limits, s_options, v_options)
        np.testing.assert_allclose(both, velocity, rtol=0, atol=1e-12, err_msg=name)


# --- latency ----------------------------------------------------------------------------------
@pytest.mark.parametrize('lookahead', [0, 1, 7, 30])
@pytest.mark.parametrize('kind', ['scaler', 'velocity'])
def test_exactly_l_frames_of_latency(lookahead: int, kind: str) -> None:
    limits = make_limits(4, 3)
    q = random_trajectory(4, 60, limits.min_position, limits.max_position)
    stream: StreamingJointLimitScaler | StreamingVelocityLimiter
    if kind == 'scaler':
        stream = StreamingJointLimitScaler(limits, ScalerOptions(lookahead_s=lookahead / RATE))
    else:
        stream = StreamingVelocityLimiter(limits, VelocityOptions(lookahead_s=lookahead / RATE))
    assert stream.lookahead_frames == lookahead
    times = stamps(60, start=10**18)
    for i, (stamp, row) in enumerate(zip(times, q, strict=True)):
        out = stream.push(int(stamp), row)
        if i < lookahead:
            assert out == []
        else:
            assert [f.stamp for f in out] == [int(times[i - lookahead])]
        assert stream.pending == min(i + 1, lookahead)
    rest = stream.flush()
    assert [f.stamp for f in rest] == [int(s) for s in times[60 - lookahead :]]
    assert stream.pending == 0 and stream.frames_in == stream.frames_out == 60


def test_lookahead_rounds_up_to_whole_frames() -> None:
    assert ScalerOptions(lookahead_s=0.25, rate_hz=120).lookahead_frames == 30
    assert VelocityOptions(lookahead_s=0.251, rate_hz=120).lookahead_frames == 31
    assert VelocityOptions(lookahead_s=0.0).lookahead_frames == 0


# --- finite L: always inside the limits --------------------------------------------------------
@given(
    seed=st.integers(0, 2**31),
    frames=st.integers(1, 150),
    joints=st.integers(1, 4),
    lookahead=st.sampled_from([0, 1, 3, 10, 30]),
    coupled=st.booleans(),
)
@PROPERTY
def test_finite_lookahead_stays_inside_every_limit(
    seed: int, frames: int, joints: int, lookahead: int, coupled: bool
) -> None:
    limits = make_limits(seed, joints)
    q = random_trajectory(seed, frames, limits.min_position, limits.max_position)
    groups = (limits.names,) if coupled else ()
    s_options = ScalerOptions(coupled_groups=groups, lookahead_s=lookahead / RATE)
    v_options = VelocityOptions(lookahead_s=lookahead / RATE)
    _, position, _ = run_stream(StreamingJointLimitScaler(limits, s_options), stamps(frames), q)
    assert_inside(position, limits.min_position, limits.max_position)
    # Two trials through one limiter: the output stays within the limits across the flush.
    limiter = StreamingVelocityLimiter(limits, v_options)
    _, first, _ = run_stream(limiter, stamps(frames), position)
    _, second, qd = run_stream(limiter, stamps(frames), position[::-1])
    both = np.concatenate((first, second))
    assert_inside(both, limits.min_position, limits.max_position)
    assert_speed(both, limits.max_velocity / RATE)
    assert qd is not None and np.all(np.abs(qd) <= limits.max_velocity * (1 + 1e-9))


def test_real_trials_finite_lookahead_inside_every_limit(arm_trials, robot) -> None:
    rate_limited = 0
    for name, names, _, q in arm_trials:
        limits = robot.limits.select(names)
        for lookahead in (0, 5, 30):
            s_options = ScalerOptions(lookahead_s=lookahead / RATE)
            v_options = VelocityOptions(
                lookahead_s=lookahead / RATE, k_s={n: robot.k_s[n] for n in names}
            )
            scaler = StreamingJointLimitScaler(limits, s_options)
            _, position, _ = run_stream(scaler, stamps(len(q)), q)
            assert_inside(position, limits.min_position, limits.max_position)
            limiter = StreamingVelocityLimiter(limits, v_options)
            _, out, _ = run_stream(limiter, stamps(len(q)), position)
            assert_inside(out, limits.min_position, limits.max_position)
            assert_speed(out, limits.max_velocity / RATE)
            rate_limited += int(limiter.rate_limited.sum())
        assert name
    # The recomputed backward pass does break the speed limit between emitted frames: the
    # safety rate limiter is needed, and acts.
    assert rate_limited > 0


# --- the scaler's plans and fallback -----------------------------------------------------------
def bumps(frames: int, where: list[tuple[int, int, float]]) -> np.ndarray:
    q = np.zeros((frames, 1))
    for start, length, height in where:
        q[start : start + length, 0] = height * np.sin(np.linspace(0, np.pi, length + 2)[1:-1])
    return q


@given(seed=st.integers(0, 2**31), coupled=st.booleans())
@FEW
def test_segments_that_fit_the_buffer_equal_offline(seed: int, coupled: bool) -> None:
    rng = np.random.default_rng(seed)
    names = ('a', 'b')
    limits = LimitArrays(names, [-1.0, -0.8], [1.0, 1.2], [10.0, 10.0])
    where = [
        (int(s), int(rng.integers(1, 14)), float(rng.choice([-1, 1]) * rng.uniform(1.1, 4)))
        for s in rng.choice(np.arange(5, 380, 25), 8, replace=False)
    ]
    q = np.concatenate((bumps(400, where[:4]), bumps(400, where[4:])), axis=1)
    options = ScalerOptions(coupled_groups=(names,) if coupled else ())
    offline, report = scale_trajectory(q, limits, options)
    # A merged segment [a, b] is planned exactly once the buffer holds it all when frame
    # a + 1 is emitted: b - a <= L + 1.
    need = max(b - a for spans in report.bounds for a, b in spans) - 1
    fits = StreamingJointLimitScaler(limits, replace(options, lookahead_s=need / RATE))
    _, out, _ = run_stream(fits, stamps(400), q)
    np.testing.assert_allclose(out, offline, rtol=0, atol=1e-12)
    assert fits.fallback.sum() == 0 and fits.late.sum() == 0
    short = StreamingJointLimitScaler(limits, replace(options, lookahead_s=(need - 1) / RATE))
    _, out, _ = run_stream(short, stamps(400), q)
    assert short.fallback.sum() + short.late.sum() > 0  # one frame less and it does not fit
    assert_inside(out, limits.min_position, limits.max_position)


def test_an_excursion_longer_than_the_buffer_falls_back_safely() -> None:
    limits = LimitArrays(('j',), [-1.0], [1.0], [10.0])
    t = np.arange(600)
    q = (1.8 * np.sin(2 * np.pi * t / 300.0) + 0.1 * np.sin(2 * np.pi * t / 17.0))[:, None]
    stream = StreamingJointLimitScaler(limits, ScalerOptions(lookahead_s=10 / RATE))
    _, out, _ = run_stream(stream, stamps(600), q)
    assert stream.fallback[0] > 100  # the excursions last ~100 frames, the buffer 10
    assert_inside(out, -1.0, 1.0)
    # Continuous: no step much larger than the input's own.
    assert np.abs(np.diff(out[:, 0])).max() <= 1.5 * np.abs(np.diff(q[:, 0])).max()
    # The small oscillation is kept (scaled) while the joint is held near its limit.
    top = slice(60, 90)
    assert np.ptp(out[top, 0]) > 0.01 and out[top, 0].max() <= 1.0
    # And it recovers: frames inside the limits more than the recovery time (0.25 s: S from 0
    # to 1) plus the lookahead after an input outside them, and not within the lookahead of
    # the next one's margin, are untouched.
    outside = np.flatnonzero(np.abs(q[:, 0]) > 1.0)
    at = np.searchsorted(outside, t)
    since = t - outside[np.maximum(at - 1, 0)]
    until = outside[np.minimum(at, outside.size - 1)] - t
    calm = (np.abs(q[:, 0]) <= 1.0) & (since > 30 + 10) & (until > 10 + 1)
    assert calm.sum() > 10
    assert np.array_equal(out[calm, 0], q[calm, 0])


def test_coupled_group_shares_one_factor_in_the_fallback() -> None:
    names = ('a', 'b')
    limits = LimitArrays(names, [-1.0, -1.0], [1.0, 1.0], [10.0, 10.0])
    t = np.arange(300)
    q = np.stack((1.6 * np.sin(2 * np.pi * t / 200.0), 0.5 * np.sin(2 * np.pi * t / 200.0)), 1)
    options = ScalerOptions(coupled_groups=(names,), lookahead_s=5 / RATE)
    stream = StreamingJointLimitScaler(limits, options)
    _, out, _ = run_stream(stream, stamps(300), q)
    assert stream.fallback.tolist()[0] == stream.fallback.tolist()[1] > 0
    assert_inside(out, -1.0, 1.0)
    # In the first fallback episode both members keep their ratio about their pivots (the
    # values of the frame before it started), while every input is within half the range of
    # its pivot (beyond, the pivot follows the input's side band) and no member is held at its
    # limit by the final clip (the shared factor may fall only at a bounded rate).
    moved = np.any(out != q, axis=1)
    start = int(np.argmax(moved))
    end = start + int(np.argmin(moved[start:]))
    pivot = q[start - 1]
    assert np.array_equal(out[start - 1], pivot)
    away = np.all(np.abs(q[start:end] - pivot) > 1e-6, axis=1)  # θ = c: 0/0
    away &= np.all(np.abs(q[start:end] - pivot) <= 1.0, axis=1)  # pivots unmoved
    away &= np.all(np.abs(out[start:end]) < 1.0, axis=1)  # not clipped
    ratio = (out[start:end] - pivot)[away] / (q[start:end] - pivot)[away]
    assert ratio.shape[0] > 20
    np.testing.assert_allclose(ratio[:, 0], ratio[:, 1], rtol=0, atol=1e-9)
    assert ratio.max() < 1.0  # the member inside its limits moves with the group


@given(seed=st.integers(0, 2**31), frames=st.integers(2, 150), lookahead=st.integers(0, 12))
@FEW
def test_global_mode_streams_inside_the_limits(seed: int, frames: int, lookahead: int) -> None:
    limits = make_limits(seed, 3)
    q = random_trajectory(seed, frames, limits.min_position, limits.max_position)
    options = ScalerOptions(default_mode='global', lookahead_s=lookahead / RATE)
    _, out, _ = run_stream(StreamingJointLimitScaler(limits, options), stamps(frames), q)
    assert_inside(out, limits.min_position, limits.max_position)


# --- bad input and the trial lifecycle -------------------------------------------------------
@pytest.mark.parametrize('kind', ['scaler', 'velocity'])
def test_bad_frames_are_refused_without_changing_the_state(kind: str) -> None:
    limits = make_limits(9, 3)
    q = random_trajectory(9, 80, limits.min_position, limits.max_position)

    def make() -> StreamingJointLimitScaler | StreamingVelocityLimiter:
        if kind == 'scaler':
            return StreamingJointLimitScaler(limits, ScalerOptions(lookahead_s=5 / RATE))
        return StreamingVelocityLimiter(limits, VelocityOptions(lookahead_s=5 / RATE))

    clean, dirty = make(), make()
    expected, got = [], []
    times = stamps(80)
    for i, (stamp, row) in enumerate(zip(times, q, strict=True)):
        expected.extend(clean.push(int(stamp), row))
        if i == 20:
            bad = row.copy()
            bad[1] = np.nan
            with pytest.raises(LimitFiltersError, match="joint 'j1' is not finite"):
                dirty.push(int(stamp), bad)
            with pytest.raises(LimitFiltersError, match='expected 3 positions'):
                dirty.push(int(stamp), row[:2])
            with pytest.raises(LimitFiltersError, match='stamp'):
                dirty.push(True, row)  # type: ignore[arg-type]
        if i == 30:
            with pytest.raises(LimitFiltersError, match='not after the previous frame'):
                dirty.push(int(times[i - 1]), row)
        got.extend(dirty.push(int(stamp), row))
    expected.extend(clean.flush())
    got.extend(dirty.flush())
    assert [f.stamp for f in got] == [f.stamp for f in expected]
    assert all(np.array_equal(a.q, b.q) for a, b in zip(got, expected, strict=True))


def test_flush_ends_the_trial_and_reset_forgets_the_last_frame() -> None:
    limits = LimitArrays(('j',), [-1.0], [1.0], [1.2])  # 0.01 rad/frame
    limiter = StreamingVelocityLimiter(limits, VelocityOptions(lookahead_s=3 / RATE))
    run_stream(limiter, stamps(20), np.full((20, 1), -0.5))
    assert limiter.pending == 0
    # The next trial starts elsewhere: its first frames are rate-limited from -0.5.
    _, out, qd = run_stream(limiter, stamps(20), np.full((20, 1), 0.5))
    assert out[0, 0] == pytest.approx(-0.49)
    assert qd is not None and qd[0, 0] == pytest.approx(1.2)
    assert limiter.rate_limited[0] > 0
    last = limiter.last_output
    limiter.reset()
    assert limiter.last_output is None
    _, out, qd = run_stream(limiter, stamps(5), np.full((5, 1), 0.0))
    assert out[0, 0] == 0.0 and qd is not None and qd[0, 0] == 0.0
    # A replacement limiter (another rate) can carry on from where the old one left the robot.
    other = StreamingVelocityLimiter(limits, VelocityOptions(lookahead_s=0.0, rate_hz=60.0))
    assert last is not None
    other.continue_from(last)
    (frame,) = other.push(0, [-0.5])
    assert frame.q[0] == pytest.approx(last[0] - 0.02)  # 1.2 rad/s at 60 Hz
    with pytest.raises(LimitFiltersError, match='continue_from'):
        other.continue_from([np.nan])


def test_zero_lookahead_emits_each_frame_as_it_arrives() -> None:
    limits = make_limits(2, 2)
    q = random_trajectory(2, 30, limits.min_position, limits.max_position)
    limiter = StreamingVelocityLimiter(limits, VelocityOptions(lookahead_s=0.0))
    for stamp, row in zip(stamps(30), q, strict=True):
        (frame,) = limiter.push(int(stamp), row)
        assert frame.stamp == stamp and frame.qd is not None
    assert limiter.flush() == []


# --- the predicted start of the backward pass ---------------------------------------------------
def test_without_prediction_each_frame_is_the_paper_streaming_form() -> None:
    """predict_s = 0: frame i is ½ (forward pass, backward pass from frame i + L at rest on
    it), SPEC §2.3's streaming form, on a slow trajectory (no rate-limiter correction); the
    default continues the newest step and gives other frames."""
    from limit_filters.velocity_limiting import tracking_pass

    limits = LimitArrays(
        ('a', 'b'), np.array([-2.0, -2.0]), np.array([2.0, 2.0]), np.array([9.0, 9.0])
    )
    t = np.arange(240)[:, None] / RATE
    q = np.hstack((np.sin(2 * t), 0.5 * np.cos(3 * t)))
    lookahead = 10
    options = VelocityOptions(lookahead_s=lookahead / RATE, predict_s=0.0)
    limiter = StreamingVelocityLimiter(limits, options)
    _, out, _ = run_stream(limiter, stamps(len(q)), q)
    assert limiter.rate_limited.sum() == 0
    k, damping = options.gains(limits.names)
    vmax, inf = limits.max_velocity / RATE, np.full(2, np.inf)
    lo, hi = limits.min_position.copy(), limits.max_position.copy()
    forward = tracking_pass(q.copy(), k, damping, vmax, inf, lo, hi, inf)
    for i in range(len(q) - lookahead):
        window = q[i : i + lookahead + 1][::-1].copy()
        backward = tracking_pass(window, k, damping, vmax, inf, lo, hi, inf)[-1]
        assert np.allclose(out[i], 0.5 * (forward[i] + backward), rtol=0, atol=1e-12), i
    predicted = StreamingVelocityLimiter(limits, replace(options, predict_s=0.25))
    assert predicted.options.predict_frames == lookahead  # never further than L
    assert not np.allclose(run_stream(predicted, stamps(len(q)), q)[1], out)


def test_prediction_brings_real_trials_closer_to_offline(arm_trials, robot) -> None:
    """On the HDM05 arm trials at the live profile's 15 frames, starting the backward pass on
    the continued motion is closer to offline than starting it at rest on the newest frame
    (bench_live.py: 7 % on the whole chain), and stays inside every limit."""
    errors: dict[float, list[np.ndarray]] = {0.0: [], 0.25: []}
    for _, names, _, q in arm_trials:
        limits = robot.limits.select(names)
        position, _ = scale_trajectory(q, limits)
        k_s = {n: robot.k_s[n] for n in names}
        offline, _ = limit_trajectory_velocity(position, limits, VelocityOptions(k_s=k_s))
        for predict_s, found in errors.items():
            options = VelocityOptions(k_s=k_s, lookahead_s=15 / RATE, predict_s=predict_s)
            _, out, _ = run_stream(
                StreamingVelocityLimiter(limits, options), stamps(len(q)), position
            )
            assert_inside(out, limits.min_position, limits.max_position)
            assert_speed(out, limits.max_velocity / RATE)
            found.append((out - offline).ravel())
    rms = {p: float(np.sqrt(np.mean(np.concatenate(e) ** 2))) for p, e in errors.items()}
    assert rms[0.25] < 0.97 * rms[0.0], rms
