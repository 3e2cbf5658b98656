"""Velocity limiting (SPEC §2.3): the passes as written, and the limits they guarantee."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from limit_test_helpers import (
    PROPERTY,
    assert_inside,
    assert_speed,
    random_limits,
    random_trajectory,
)

from limit_filters.errors import LimitFiltersError
from limit_filters.joint_limit_scaling import scale_trajectory
from limit_filters.limits import MAX_K_S, VelocityOptions
from limit_filters.velocity_limiting import (
    frame_velocity,
    limit_trajectory_velocity,
    limit_velocity,
    tracking_pass,
)


def spec_pass(theta, k, v_lo, v_hi):
    """SPEC §2.3's forward pass for one joint, literally, with scalar Python floats."""
    n = len(theta)

    def desired(i):  # θ̇_i = θ_i − θ_{i−1}; out-of-range indices read as zero velocity
        return theta[i] - theta[i - 1] if i >= 1 else 0.0

    pos, vel = [theta[0]], [0.0]  # at rest on the first frame
    for i in range(n - 1):
        acc = 2.0 * math.sqrt(k) * (desired(i) - vel[i]) + k * (theta[i] - pos[i])
        vel.append(max(v_lo, min(v_hi, vel[i] + acc)))
        pos.append(pos[i] + vel[i + 1])
    return np.array(pos)


def spec_limit(theta, lo, hi, vmax_frame, k):
    forward = spec_pass(list(theta), k, -vmax_frame, vmax_frame)
    backward = spec_pass(list(theta[::-1]), k, -vmax_frame, vmax_frame)[::-1]
    return np.clip(0.5 * (forward + backward), lo, hi)


@given(seed=st.integers(0, 2**31), frames=st.integers(1, 120), joints=st.integers(1, 4))
@PROPERTY
def test_matches_the_spec_equations(seed: int, frames: int, joints: int) -> None:
    lo, hi, vmax = random_limits(seed, joints)
    theta = random_trajectory(seed, frames, lo, hi)
    rng = np.random.default_rng(seed)
    k = rng.uniform(0.01, MAX_K_S * 0.99, joints)
    out, _ = limit_velocity(theta, lo, hi, vmax, 120.0, k)
    for j in range(joints):
        expected = spec_limit(theta[:, j], lo[j], hi[j], vmax[j] / 120.0, k[j])
        np.testing.assert_allclose(out[:, j], expected, rtol=0, atol=1e-12)


def test_tracking_pass_starts_at_rest_and_lags_one_frame() -> None:
    x = np.array([0.0, 0.0, 1.0, 1.0, 1.0])[:, None]
    inf = np.array([np.inf])
    out = tracking_pass(x, np.array([0.2]), 2.0 * np.sqrt([0.2]), inf, inf, -inf, inf, inf)
    assert out[0, 0] == 0.0 and out[1, 0] == 0.0 and out[2, 0] == 0.0  # θ_F,i+1 sees θ_i
    assert out[3, 0] > 0.0


@given(
    seed=st.integers(0, 2**31),
    frames=st.integers(1, 200),
    joints=st.integers(1, 4),
    k=st.sampled_from([0.02, 0.2, 0.6]),
)
@PROPERTY
def test_every_step_within_the_speed_limit_and_every_frame_inside(
    seed: int, frames: int, joints: int, k: float
) -> None:
    lo, hi, vmax = random_limits(seed, joints)
    theta = random_trajectory(seed, frames, lo, hi)
    out, report = limit_velocity(theta, lo, hi, vmax, 120.0, k)
    assert_speed(out, vmax / 120.0)
    assert_inside(out, lo, hi)
    assert report.saturated.shape == (joints,) and report.clamped.shape == (joints,)


@given(seed=st.integers(0, 2**31), frames=st.integers(1, 200), joints=st.integers(1, 3))
@PROPERTY
def test_symmetric_in_time(seed: int, frames: int, joints: int) -> None:
    lo, hi, vmax = random_limits(seed, joints)
    theta = random_trajectory(seed, frames, lo, hi)
    out, _ = limit_velocity(theta, lo, hi, vmax, 120.0, 0.2)
    back, _ = limit_velocity(theta[::-1], lo, hi, vmax, 120.0, 0.2)
    np.testing.assert_allclose(back[::-1], out, rtol=0, atol=1e-12)


def test_real_trajectories_after_both_stages(arm_trials, robot) -> None:
    saturated = 0
    for name, names, _, q in arm_trials:
        limits = robot.limits.select(names)
        options = VelocityOptions(k_s={n: robot.k_s[n] for n in names})
        position, _ = scale_trajectory(q, limits)
        out, report = limit_trajectory_velocity(position, limits, options)
        assert_speed(out, limits.max_velocity / 120.0)
        assert_inside(out, limits.min_position, limits.max_position)
        saturated += int(report.saturated.sum())
        raw_speed = np.abs(np.diff(position, axis=0)).max(axis=0) * 120.0
        assert name and raw_speed.shape == (len(names),)
    assert saturated > 1000  # the human motion is far faster than the DB


def test_a_slow_trajectory_inside_the_limits_is_barely_changed() -> None:
    t = np.arange(600) / 120.0
    theta = 0.3 * np.sin(2 * np.pi * 0.2 * t)[:, None]  # 0.38 rad/s peak, limit 2 rad/s
    out, report = limit_velocity(theta, [-1.0], [1.0], [2.0], 120.0, 0.2)
    assert report.saturated.tolist() == [0]
    # zero phase (forward lag and backward lead cancel); the amplitude drops by about
    # (ω / ω_n)² with ω_n = √k_s · f = 54 rad/s; the ends start at rest
    assert np.abs(out - theta)[12:-12].max() < 2e-4
    assert np.abs(out - theta).max() < 2e-3


def test_constant_trajectory_unchanged() -> None:
    theta = np.full((50, 2), 0.4)
    out, _ = limit_velocity(theta, [-1.0, -1.0], [1.0, 1.0], [1.0, 1.0], 120.0, 0.2)
    assert np.array_equal(out, theta)


def test_a_step_becomes_a_ramp_at_the_speed_limit() -> None:
    theta = np.concatenate((np.zeros(100), np.ones(100)))[:, None]
    out, _ = limit_velocity(theta, [-2.0], [2.0], [12.0], 120.0, 0.2)  # 0.1 rad/frame
    steps = np.diff(out[:, 0])
    # Each pass ramps at 0.1 rad/frame, the forward one after the step and the backward one
    # before it: their average climbs at 0.05 rad/frame over twice the time.
    assert steps.max() == pytest.approx(0.05, abs=1e-12)
    assert out[0, 0] == pytest.approx(0.0, abs=1e-9) and out[-1, 0] == pytest.approx(1.0)
    np.testing.assert_allclose(out[:, 0] + out[::-1, 0], 1.0, atol=1e-12)  # symmetric


def test_frame_velocity_is_the_backward_difference() -> None:
    q = np.array([[0.0], [0.1], [0.3]])
    np.testing.assert_allclose(frame_velocity(q, 100.0), [[0.0], [10.0], [20.0]])


@pytest.mark.parametrize(
    ('kwargs', 'match'),
    [
        ({'k_s': MAX_K_S}, 'k_s\\[0\\].*unstable'),
        ({'k_s': 0.0}, 'k_s\\[0\\]'),
        ({'rate_hz': 0.0}, 'rate_hz'),
        ({'max_velocity': [0.0]}, 'max_velocity\\[0\\]'),
        ({'q': np.array([[0.0], [np.inf]])}, 'not finite at frame 1'),
        ({'q_min': [2.0]}, 'q_min <= q_max'),
    ],
)
def test_bad_arguments_name_the_parameter(kwargs, match) -> None:
    args = {
        'q': np.zeros((3, 1)),
        'q_min': [-1.0],
        'q_max': [1.0],
        'max_velocity': [1.0],
        'rate_hz': 120.0,
        'k_s': 0.2,
    }
    args.update(kwargs)
    with pytest.raises(LimitFiltersError, match=match):
        limit_velocity(**args)
