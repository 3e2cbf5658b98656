"""Joint-limit scaling (SPEC §2.2): the formula, every open case, every mode's invariant."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from limit_test_helpers import PROPERTY, assert_inside, random_limits, random_trajectory

from limit_filters.errors import LimitFiltersError
from limit_filters.joint_limit_scaling import (
    excursions,
    margin_frames,
    merge_segments,
    scale_joint_limits,
    scale_trajectory,
)
from limit_filters.limits import ScalerOptions


# --- a plain reference: one joint (or group), one segment at a time, Python loops ------------
def reference(theta, lo, hi, margin=0.2, coupled=False):
    """SPEC §2.2 as the module docstring decides it, written the slow and obvious way."""
    n, members = theta.shape
    spans = []
    for k in range(members):
        i = 0
        while i < n:
            side = 1 if theta[i, k] > hi[k] else -1 if theta[i, k] < lo[k] else 0
            if side == 0:
                i += 1
                continue
            i0 = i
            while i + 1 < n and (
                (side == 1 and theta[i + 1, k] > hi[k]) or (side == -1 and theta[i + 1, k] < lo[k])
            ):
                i += 1
            pad = max(1, math.ceil(margin * (i - i0) - 1e-9))
            spans.append([max(0, i0 - pad), min(n - 1, i + pad)])
            i += 1
    spans.sort()
    merged = []
    for a, b in spans:
        if merged and a < merged[-1][1]:
            merged[-1][1] = max(merged[-1][1], b)
        else:
            merged.append([a, b])
    out = theta.copy()
    for a, b in merged:
        seg = theta[a : b + 1]
        c0 = np.clip(theta[a], lo, hi)
        c1 = np.clip(theta[b], lo, hi)
        factors = []
        for c in (c0, c1):
            s = np.ones(members)
            for k in range(members):
                peak, trough = seg[:, k].max(), seg[:, k].min()
                if peak > hi[k]:
                    s[k] = min(s[k], (hi[k] - c[k]) / (peak - c[k]))
                if trough < lo[k]:
                    s[k] = min(s[k], (c[k] - lo[k]) / (c[k] - trough))
            factors.append(s)
        for i in range(a, b + 1):
            w = (i - a) / (b - a) if b > a else 0.0
            s = (1 - w) * factors[0] + w * factors[1]
            if coupled:
                s = np.full(members, s.min())
            delta = (1 - w) * c0 + w * c1
            out[i] = s * (theta[i] - delta) + delta
    return np.clip(out, lo, hi), merged


def outside_segments(report, frames, j):
    mask = np.ones(frames, dtype=bool)
    for a, b in report.bounds[j]:
        mask[a : b + 1] = False
    return mask


# --- the formula --------------------------------------------------------------------------------
def test_single_excursion_by_hand() -> None:
    theta = np.array([0, 0, 0, 1, 2, 3, 2, 1, 0, 0, 0], dtype=float)[:, None]
    out, report = scale_joint_limits(theta, [-5.0], [1.5])
    # run [4, 6], i1 - i0 = 2, margin ceil(0.4) = 1 -> [3, 7]; pivots 1, 1; S = 0.5 / 2
    assert report.bounds == (((3, 7),),)
    expected = theta.copy()
    expected[3:8, 0] = [1.0, 1.25, 1.5, 1.25, 1.0]
    np.testing.assert_allclose(out, expected, rtol=0, atol=1e-15)
    assert out[5, 0] == 1.5  # the peak lands on the limit
    assert report.runs_above.tolist() == [1] and report.clamped.tolist() == [0]


def test_spec_anchor_factors_differ_and_blend() -> None:
    theta = np.array([0.0, 0.2, 0.4, 0.9, 1.4, 2.0, 0.5, 0.3, 0.3])[:, None]
    out, report = scale_joint_limits(theta, [-1.0], [1.0])
    ((a, b),) = report.bounds[0]
    assert (a, b) == (3, 6)  # run [4, 5], span 1 -> margin 1
    s0 = abs((1.0 - 0.9) / (2.0 - 0.9))  # SPEC: |(θ_U − θ[i0']) / (θ_SU − θ[i0'])|
    s1 = abs((1.0 - 0.5) / (2.0 - 0.5))
    for i in range(a, b + 1):
        w = (i - a) / (b - a)
        s, d = (1 - w) * s0 + w * s1, (1 - w) * 0.9 + w * 0.5
        assert out[i, 0] == pytest.approx(min(1.0, s * (theta[i, 0] - d) + d), abs=1e-15)
    assert out[a, 0] == theta[a, 0] and out[b, 0] == theta[b, 0]


@pytest.mark.parametrize(
    ('span', 'margin', 'frames'),
    [(0, 0.2, 1), (4, 0.2, 1), (5, 0.2, 1), (6, 0.2, 2), (15, 0.2, 3), (16, 0.2, 4), (9, 0.0, 1)],
)
def test_margin_rounds_up_with_at_least_one_frame(span: int, margin: float, frames: int) -> None:
    assert int(margin_frames(span, margin)) == frames


def test_excursions_every_column_at_once() -> None:
    theta = np.array([[0, 2], [2, 2], [2, 0], [-2, 0], [0, -2]], dtype=float)
    col, i0, i1 = excursions(theta, np.array([-1.0, -1.0]), np.array([1.0, 1.0]))
    assert list(zip(col.tolist(), i0.tolist(), i1.tolist(), strict=True)) == [
        (0, 1, 2),
        (0, 3, 3),
        (1, 0, 1),
        (1, 4, 4),
    ]


def test_merge_only_segments_sharing_more_than_one_frame() -> None:
    domain = np.array([0, 0, 0, 1])
    a, b = np.array([0, 4, 6, 5]), np.array([4, 7, 9, 6])
    d, ma, mb, runs = merge_segments(domain, a, b, 20)
    # [0,4] and [4,7] only touch at frame 4; [4,7] and [6,9] overlap; domain 1 apart.
    assert list(zip(d.tolist(), ma.tolist(), mb.tolist(), runs.tolist(), strict=True)) == [
        (0, 0, 4, 1),
        (0, 4, 9, 2),
        (1, 5, 6, 1),
    ]


# --- open cases ---------------------------------------------------------------------------------
def test_overlapping_segments_are_merged() -> None:
    theta = np.zeros((40, 1))
    theta[10:20, 0] = 2.0  # run [10, 19], span 9 -> margin 2 -> [8, 21]
    theta[21:24, 0] = 1.5  # run [21, 23], span 2 -> margin 1 -> [20, 24]
    # Unmerged, the first segment's end anchor (frame 21) would be outside the limits.
    out, report = scale_joint_limits(theta, [-1.0], [1.0])
    assert report.bounds[0] == ((8, 24),)
    assert report.segments.tolist() == [1] and report.merged.tolist() == [1]
    assert report.runs_above.tolist() == [2] and report.pivots_clipped.tolist() == [0]
    expected, _ = reference(theta, np.array([-1.0]), np.array([1.0]))
    np.testing.assert_allclose(out, expected, atol=1e-15)
    np.testing.assert_allclose(out[8:25, 0], theta[8:25, 0] / 2.0, atol=1e-15)  # pivots 0
    assert_inside(out, -1.0, 1.0)


def test_touching_segments_keep_their_shared_anchor() -> None:
    theta = np.zeros((20, 1))
    theta[3:5, 0] = 2.0  # run [3, 4] -> [2, 5]
    theta[6:8, 0] = 3.0  # run [6, 7] -> [5, 8]
    theta[5, 0] = 0.5
    out, report = scale_joint_limits(theta, [-1.0], [1.0])
    assert report.bounds[0] == ((2, 5), (5, 8))
    assert report.merged.tolist() == [0]
    assert out[5, 0] == theta[5, 0]


def test_merged_segment_with_upper_and_lower_excursions() -> None:
    theta = np.zeros((40, 1))
    theta[10:14, 0] = [1.5, 2.5, 2.0, 1.2]  # above 1: [10, 13] -> [9, 14]
    theta[14:18, 0] = [-1.5, -3.0, -2.0, -1.2]  # below -1: [14, 17] -> [13, 18]: overlap
    out, report = scale_joint_limits(theta, [-1.0], [1.0])
    assert report.runs_above.tolist() == [1] and report.runs_below.tolist() == [1]
    assert report.segments.tolist() == [1] and report.merged.tolist() == [1]
    ((a, b),) = report.bounds[0]
    # pivots 0 at both anchors: S = min(1 / 2.5, 1 / 3): both extremes inside, no clamp needed
    assert theta[a, 0] == 0.0 and theta[b, 0] == 0.0
    np.testing.assert_allclose(out[a : b + 1, 0], theta[a : b + 1, 0] / 3.0, atol=1e-15)
    assert report.clamped.tolist() == [0]
    assert out.min() == pytest.approx(-1.0) and out.max() <= 1.0


def test_trial_starting_and_ending_outside_pins_to_the_limit() -> None:
    theta = np.concatenate((np.linspace(2.0, 0.0, 10), np.zeros(10), np.linspace(0, -3, 10)))
    out, report = scale_joint_limits(theta[:, None], [-1.0], [1.0])
    assert report.bounds[0][0][0] == 0 and report.bounds[0][-1][1] == 29
    assert report.pivots_clipped.tolist() == [2]
    assert out[0, 0] == 1.0 and out[-1, 0] == -1.0  # pivot clipped: S = 0 at that end
    assert_inside(out, -1.0, 1.0)


def test_whole_trial_outside_is_held_at_the_limit() -> None:
    theta = 3.0 + 0.2 * np.sin(np.arange(50) / 3.0)
    out, report = scale_joint_limits(theta[:, None], [-1.0], [1.0])
    assert report.bounds[0] == ((0, 49),)
    assert np.all(out == 1.0)


@given(seed=st.integers(0, 2**31), frames=st.integers(1, 160), joints=st.integers(1, 4))
@PROPERTY
def test_inner_anchors_are_inside_the_limits(seed: int, frames: int, joints: int) -> None:
    lo, hi, _ = random_limits(seed, joints)
    theta = random_trajectory(seed, frames, lo, hi)
    _, report = scale_joint_limits(theta, lo, hi, margin=0.5)
    for j in range(joints):
        for a, b in report.bounds[j]:
            for anchor in (a, b):
                if 0 < anchor < frames - 1:
                    assert lo[j] <= theta[anchor, j] <= hi[j]


@given(
    seed=st.integers(0, 2**31),
    frames=st.integers(1, 160),
    joints=st.integers(1, 4),
    coupled=st.booleans(),
)
@PROPERTY
def test_the_blend_never_crosses_beyond_rounding(
    seed: int, frames: int, joints: int, coupled: bool
) -> None:
    lo, hi, _ = random_limits(seed, joints)
    theta = random_trajectory(seed, frames, lo, hi)
    modes = ['coupled' if coupled else 'local'] * joints
    groups = [tuple(range(joints))] if coupled else []
    out, report = scale_joint_limits(theta, lo, hi, modes=modes, groups=groups)
    assert np.all(report.clamp_excess <= 1e-12)  # the final clamp only corrects rounding
    assert_inside(out, lo, hi)


def test_the_final_clamp_is_counted() -> None:
    theta = np.array([0.5, 0.9, 3.0, 0.9, 0.5])[:, None]
    out, report = scale_joint_limits(theta, [-1.0], [1.0], modes=['clamp'])
    assert report.clamped.tolist() == [1] and report.clamp_excess.tolist() == [2.0]
    assert out[2, 0] == 1.0


# --- properties on random and real trajectories ----------------------------------------------
@given(
    seed=st.integers(0, 2**31),
    frames=st.integers(1, 160),
    joints=st.integers(1, 4),
    margin=st.sampled_from([0.0, 0.2, 0.5, 1.0]),
)
@PROPERTY
def test_local_matches_the_reference_and_keeps_the_rest(
    seed: int, frames: int, joints: int, margin: float
) -> None:
    lo, hi, _ = random_limits(seed, joints)
    theta = random_trajectory(seed, frames, lo, hi)
    out, report = scale_joint_limits(theta, lo, hi, margin=margin)
    assert_inside(out, lo, hi)
    for j in range(joints):
        expected, spans = reference(theta[:, [j]], lo[[j]], hi[[j]], margin)
        np.testing.assert_allclose(out[:, j], expected[:, 0], rtol=0, atol=1e-12)
        assert [tuple(s) for s in spans] == list(report.bounds[j])
        keep = outside_segments(report, frames, j)
        assert np.array_equal(out[keep, j], theta[keep, j])  # bit for bit


def test_real_trajectories_inside_and_untouched_outside_segments(arm_trials, robot) -> None:
    for name, names, _, q in arm_trials:
        limits = robot.limits.select(names)
        out, report = scale_trajectory(q, limits)
        assert_inside(out, limits.min_position, limits.max_position)
        for j in range(len(names)):
            keep = outside_segments(report, q.shape[0], j)
            assert np.array_equal(out[keep, j], q[keep, j]), name
        expected = [
            reference(q[:, [j]], limits.min_position[[j]], limits.max_position[[j]])[0][:, 0]
            for j in range(len(names))
        ]
        np.testing.assert_allclose(out, np.array(expected).T, rtol=0, atol=1e-12)


def test_real_trajectories_exceed_the_limits(arm_trials, robot) -> None:
    runs = 0
    for _, names, _, q in arm_trials:
        limits = robot.limits.select(names)
        runs += int(scale_trajectory(q, limits)[1].segments.sum())
    assert runs > 100  # the test input does what it is for


# --- modes --------------------------------------------------------------------------------------
@given(seed=st.integers(0, 2**31), frames=st.integers(2, 160), joints=st.integers(1, 4))
@PROPERTY
def test_clamp_mode_equals_np_clip(seed: int, frames: int, joints: int) -> None:
    lo, hi, _ = random_limits(seed, joints)
    theta = random_trajectory(seed, frames, lo, hi)
    out, report = scale_joint_limits(theta, lo, hi, modes=['clamp'] * joints)
    assert np.array_equal(out, np.clip(theta, lo, hi))
    assert (
        report.clamped.tolist()
        == np.count_nonzero(np.clip(theta, lo, hi) != theta, axis=0).tolist()
    )


@given(seed=st.integers(0, 2**31), frames=st.integers(2, 160), joints=st.integers(1, 4))
@PROPERTY
def test_global_mode_is_one_affine_map_per_joint(seed: int, frames: int, joints: int) -> None:
    lo, hi, _ = random_limits(seed, joints)
    theta = random_trajectory(seed, frames, lo, hi)
    out, _ = scale_joint_limits(theta, lo, hi, modes=['global'] * joints)
    assert_inside(out, lo, hi)
    for j in range(joints):
        x, y = theta[:, j], out[:, j]
        if np.ptp(x) == 0:
            continue
        slope, offset = np.polyfit(x, y, 1)
        np.testing.assert_allclose(slope * x + offset, y, atol=1e-9)
        assert 0.0 <= slope <= 1.0 + 1e-12
        room = hi[j] - lo[j]
        if np.ptp(x) > room:  # the whole range is used
            assert np.ptp(y) == pytest.approx(room, rel=1e-9)
        if lo[j] <= x.min() and x.max() <= hi[j]:
            assert np.array_equal(y, x)


def test_real_trajectories_clamp_and_global_modes(arm_trials, robot) -> None:
    for name, names, _, q in arm_trials:
        limits = robot.limits.select(names)
        lo, hi = limits.min_position, limits.max_position
        clamped, _ = scale_trajectory(q, limits, ScalerOptions(default_mode='clamp'))
        assert np.array_equal(clamped, np.clip(q, lo, hi)), name
        moved, _ = scale_trajectory(q, limits, ScalerOptions(default_mode='global'))
        assert_inside(moved, lo, hi)
        for j in range(len(names)):
            slope, offset = np.polyfit(q[:, j], moved[:, j], 1)
            np.testing.assert_allclose(slope * q[:, j] + offset, moved[:, j], atol=1e-9)


def test_global_mode_translates_when_the_range_fits() -> None:
    theta = np.linspace(0.5, 1.5, 11)[:, None]
    out, _ = scale_joint_limits(theta, [-1.0], [1.0], modes=['global'])
    np.testing.assert_allclose(out, theta - 0.5, atol=1e-15)


def _coupled_factor(theta, out, lo, hi, a, b):
    """Per frame of [a, b], each member's (θ' − Δθ) / (θ − Δθ) (NaN where θ = Δθ)."""
    c0, c1 = np.clip(theta[a], lo, hi), np.clip(theta[b], lo, hi)
    w = (np.arange(a, b + 1) - a)[:, None] / max(b - a, 1)
    delta = (1 - w) * c0 + w * c1
    num, den = out[a : b + 1] - delta, theta[a : b + 1] - delta
    with np.errstate(invalid='ignore', divide='ignore'):
        return np.where(np.abs(den) > 1e-9, num / den, np.nan)


@given(seed=st.integers(0, 2**31), frames=st.integers(2, 160), joints=st.integers(2, 4))
@PROPERTY
def test_coupled_mode_scales_the_group_by_one_factor(seed: int, frames: int, joints: int) -> None:
    lo, hi, _ = random_limits(seed, joints)
    lo, hi = lo - 0.2, hi + 0.2
    theta = random_trajectory(seed, frames, lo + 0.2, hi - 0.2)
    group = tuple(range(joints))
    out, report = scale_joint_limits(theta, lo, hi, modes=['coupled'] * joints, groups=[group])
    assert_inside(out, lo, hi)
    assert len(set(report.bounds)) == 1  # every member shares the group's segments
    expected, spans = reference(theta, lo, hi, coupled=True)
    np.testing.assert_allclose(out, expected, rtol=0, atol=1e-12)
    keep = outside_segments(report, frames, 0)
    assert np.array_equal(out[keep], theta[keep])
    # The invariant: one factor per frame for every member, where no clamp acted.
    unclamped, _ = _unclamped(theta, lo, hi, group)
    for a, b in report.bounds[0]:
        ratio = _coupled_factor(theta, unclamped, lo, hi, a, b)
        for row in ratio:
            seen = row[np.isfinite(row)]
            if seen.size > 1:
                assert np.ptp(seen) < 1e-9


def _unclamped(theta, lo, hi, group):
    """The coupled result before the final clamp: with limits widened after the fact."""
    expected, spans = reference(theta, lo, hi, coupled=True)
    out = theta.copy()
    for a, b in spans:
        seg = theta[a : b + 1]
        c0, c1 = np.clip(theta[a], lo, hi), np.clip(theta[b], lo, hi)
        s = []
        for c in (c0, c1):
            f = np.ones(len(group))
            for k in range(len(group)):
                if seg[:, k].max() > hi[k]:
                    f[k] = min(f[k], (hi[k] - c[k]) / (seg[:, k].max() - c[k]))
                if seg[:, k].min() < lo[k]:
                    f[k] = min(f[k], (c[k] - lo[k]) / (c[k] - seg[:, k].min()))
            s.append(f)
        for i in range(a, b + 1):
            w = (i - a) / (b - a) if b > a else 0.0
            factor = ((1 - w) * s[0] + w * s[1]).min()
            d = (1 - w) * c0 + w * c1
            out[i] = factor * (theta[i] - d) + d
    return out, expected


def test_coupled_mode_on_real_shoulders(shoulder_trials, robot) -> None:
    options = ScalerOptions(
        coupled_groups=(('L_SFE', 'L_SAA', 'L_HR'), ('R_SFE', 'R_SAA', 'R_HR'))
    )
    reduced_inside = 0
    for name, names, _, q in shoulder_trials:
        limits = robot.limits.select(names)
        out, report = scale_trajectory(q, limits, options)
        assert_inside(out, limits.min_position, limits.max_position)
        assert report.bounds[0] == report.bounds[1] == report.bounds[2], name
        lo, hi = limits.min_position[:3], limits.max_position[:3]
        for a, b in report.bounds[0]:
            ratio = _coupled_factor(q[:, :3], out[:, :3], lo, hi, a, b)
            clamped = np.any((out[a : b + 1, :3] == lo) | (out[a : b + 1, :3] == hi), axis=1)
            for row in ratio[~clamped]:
                seen = row[np.isfinite(row)]
                if seen.size > 1:
                    assert np.ptp(seen) < 1e-9, name
            inside = (q[a : b + 1, :3] >= lo) & (q[a : b + 1, :3] <= hi)
            reduced_inside += int(
                np.count_nonzero(inside & (out[a : b + 1, :3] != q[a : b + 1, :3]))
            )
    assert reduced_inside > 0  # members inside their limits move with the group


def test_a_group_of_one_is_local() -> None:
    theta = random_trajectory(3, 100, np.array([-1.0]), np.array([1.0]))
    local, _ = scale_joint_limits(theta, [-1.0], [1.0])
    alone, _ = scale_joint_limits(theta, [-1.0], [1.0], modes=['coupled'], groups=[(0,)])
    assert np.array_equal(local, alone)


def test_mixed_modes_per_joint() -> None:
    lo, hi, _ = random_limits(5, 4)
    theta = random_trajectory(5, 120, lo, hi)
    out, report = scale_joint_limits(theta, lo, hi, modes=['local', 'global', 'clamp', 'local'])
    assert report.modes == ('local', 'global', 'clamp', 'local')
    assert np.array_equal(out[:, 2], np.clip(theta[:, 2], lo[2], hi[2]))
    for j in (0, 3):
        alone, _ = scale_joint_limits(theta[:, [j]], lo[[j]], hi[[j]])
        assert np.array_equal(out[:, j], alone[:, 0])


def test_no_limits_no_change() -> None:
    theta = random_trajectory(1, 50, np.array([-1.0, -1.0]), np.array([1.0, 1.0]))
    for mode in ('local', 'global', 'clamp'):
        out, _ = scale_joint_limits(theta, [-np.inf] * 2, [np.inf] * 2, modes=[mode] * 2)
        assert np.array_equal(out, theta)


@pytest.mark.parametrize(
    ('kwargs', 'match'),
    [
        ({'q': np.zeros(5)}, 'q: expected shape'),
        ({'q': np.array([[0.0], [np.nan]])}, 'q: not finite at frame 1, joint index 0'),
        ({'q_max': [-2.0]}, 'q_min <= q_max'),
        ({'margin': -0.1}, 'margin'),
        ({'modes': ['local', 'local']}, 'modes: expected 1 modes'),
        ({'modes': ['shrink']}, 'modes\\[0\\]'),
        ({'modes': ['local'], 'groups': [(0,)]}, "groups\\[0\\]: joint index 0 has mode 'local'"),
        ({'modes': ['coupled'], 'groups': [(1,)]}, 'out of range'),
    ],
)
def test_bad_arguments_name_the_parameter(kwargs, match) -> None:
    args = {'q': np.zeros((3, 1)), 'q_min': [-1.0], 'q_max': [1.0]}
    args.update(kwargs)
    q, q_min, q_max = args.pop('q'), args.pop('q_min'), args.pop('q_max')
    with pytest.raises(LimitFiltersError, match=match):
        scale_joint_limits(q, q_min, q_max, **args)
