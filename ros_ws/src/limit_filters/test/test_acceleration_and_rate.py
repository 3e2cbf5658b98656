"""Acceleration limits in both passes (SPEC §2.6) and filter constants in seconds."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from limit_test_helpers import PROPERTY, random_limits, random_trajectory
from scipy.signal import butter, sosfiltfilt

from humanoid_description.limits import LimitArrays
from limit_filters.joint_limit_scaling import scale_joint_limits, scale_trajectory
from limit_filters.limits import VelocityOptions, filter_gains
from limit_filters.streaming import StreamingVelocityLimiter
from limit_filters.velocity_limiting import limit_trajectory_velocity, limit_velocity

RATE = 120.0


@given(seed=st.integers(0, 2**31), frames=st.integers(2, 150), joints=st.integers(1, 3))
@PROPERTY
def test_the_paper_s_output_where_the_acceleration_limit_does_not_bind(
    seed: int, frames: int, joints: int
) -> None:
    lo, hi, vmax = random_limits(seed, joints)
    theta = random_trajectory(seed, frames, lo, hi)
    paper, _ = limit_velocity(theta, lo - 50.0, hi + 50.0, vmax, RATE, 0.2)
    both = np.concatenate((theta, theta[::-1]), axis=1)
    # the passes' own largest change of step: a limit just above it never binds
    from limit_filters.velocity_limiting import tracking_pass

    inf = np.full(2 * joints, np.inf)
    k = np.full(2 * joints, 0.2)
    passes = tracking_pass(both, k, 2.0 * np.sqrt(k), np.tile(vmax / RATE, 2), inf, -inf, inf, inf)
    steps = np.diff(np.concatenate((np.zeros((1, 2 * joints)), np.diff(passes, axis=0))), axis=0)
    peak = np.abs(steps).max(axis=0)
    amax = 1.01 * np.maximum(peak[:joints], peak[joints:]) * RATE**2 + 1e-9
    out, report = limit_velocity(theta, lo - 50.0, hi + 50.0, vmax, RATE, 0.2, amax)
    assert np.array_equal(out, paper)  # bit for bit
    assert report.accelerated.sum() == 0


@given(seed=st.integers(0, 2**31), frames=st.integers(2, 200), joints=st.integers(1, 3))
@PROPERTY
def test_the_output_keeps_position_velocity_and_acceleration_limits(
    seed: int, frames: int, joints: int
) -> None:
    lo, hi, vmax = random_limits(seed, joints)
    amax = np.random.default_rng(seed).uniform(5.0, 200.0, joints)  # [rad/s²]
    theta, _ = scale_joint_limits(random_trajectory(seed, frames, lo, hi), lo, hi)
    out, report = limit_velocity(theta, lo, hi, vmax, RATE, 0.2, amax)
    assert np.all(out >= lo) and np.all(out <= hi)
    # the robot holds the first frame before the trial (the forward pass ends moving: the
    # robot holds the last command after it, not bounded here)
    steps = np.diff(np.vstack((out[:1], out)), axis=0)
    assert np.all(np.abs(steps) <= vmax / RATE + 1e-12)
    assert np.all(np.abs(np.diff(steps, axis=0)) <= amax / RATE**2 * (1 + 1e-9) + 1e-15)
    assert report.clamp_excess.max(initial=0.0) < 1e-12  # the passes brake for the limits


def test_streamed_commands_stay_within_the_db_acceleration_limits(arm_trials, robot) -> None:
    """Before: the streamed arm commands peaked at 622 rad/s² (the elbow's limit is 290);
    then, counting the start from rest, at the speed limit in one frame."""
    worst = 0.0
    for _, names, _, q in arm_trials[::4]:
        limits = robot.limits.select(names)
        position, _ = scale_trajectory(q, limits)
        options = VelocityOptions(k_s={n: robot.k_s[n] for n in names}, lookahead_s=0.25)
        stream = StreamingVelocityLimiter(limits, options)
        out = [f.q for i, row in enumerate(position) for f in stream.push(i + 1, row)]
        out = np.array(out[:1] + out + [f.q for f in stream.flush()])  # at rest before it
        accel = np.abs(np.diff(out, 2, axis=0)) * RATE**2
        worst = max(worst, float((accel / limits.acceleration).max()))
        assert np.all(out >= limits.min_position) and np.all(out <= limits.max_position)
        assert stream.clamped.sum() == 0
    assert worst <= 1.0 + 1e-9


def test_filter_gains_are_the_paper_s_at_120_hz_and_keep_the_poles_in_seconds() -> None:
    k = np.array([0.05, 0.2, 0.25])
    stiffness, damping = filter_gains(k, 120.0)
    assert np.array_equal(stiffness, k) and np.array_equal(damping, 2.0 * np.sqrt(k))

    def poles(stiff, damp):
        return np.sort(np.roots([1.0, -(2.0 - stiff - damp), 1.0 - damp]).real)

    for rate in (30.0, 60.0, 1000.0):
        s, d = filter_gains(k, rate)
        for j in range(k.size):
            expected = poles(k[j], 2.0 * np.sqrt(k[j])) ** (120.0 / rate)
            np.testing.assert_allclose(poles(s[j], d[j]), np.sort(expected), atol=1e-9)


def test_the_same_take_at_30_and_120_hz_gives_the_same_motion(arm_trials, robot) -> None:
    """An HDM05 take low-passed at 6 Hz (so that 30 Hz holds it), at 120 Hz and every 4th
    frame (30 Hz), through the DB's limits; compared at the 30 Hz frames, 8 frames (0.27 s)
    from each end (both passes start at rest there). Mean RMS over the takes: 0.0157 rad
    with the constants in seconds, 0.0298 rad with k_s per frame (the code before); bound
    0.022 rad."""
    sos = butter(4, 6.0, fs=RATE, output='sos')
    rms = []
    for _, names, _, q in arm_trials[::2]:
        limits = robot.limits.select(names)
        position, _ = scale_trajectory(sosfiltfilt(sos, q, axis=0), limits)
        k_s = {n: robot.k_s[n] for n in names}
        fast, _ = limit_trajectory_velocity(position, limits, VelocityOptions(k_s=k_s))
        slow, _ = limit_trajectory_velocity(
            position[::4], limits, VelocityOptions(k_s=k_s, rate_hz=30.0)
        )
        diff = (slow - fast[::4])[8:-8]
        rms.append(float(np.sqrt(np.mean(diff**2))))
    assert np.mean(rms) < 0.022, rms


def test_limit_arrays_carry_acceleration_limits(robot) -> None:
    arrays = robot.limits.select(['L_EB', 'B_TFE'])
    assert arrays.acceleration.tolist() == [290.0, 11.0]
    free = LimitArrays(('a',), [-1.0], [1.0], [1.0])
    assert free.acceleration.tolist() == [np.inf]
