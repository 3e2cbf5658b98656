"""Singular-region treatment on synthetic rotations near φ2 = ±90° (canonical XYZ)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from retarget_core.euler import second_solution, split_xyz, sum_or_difference, wrap
from retarget_core.singular import causal_frame, fill_period, next_start

THR = math.radians(10)
MID = np.radians([27.5, 45.0, 0.0])
HALF = np.radians([72.5, 55.0, 60.0])


def _period(true: np.ndarray, eps: float) -> tuple[np.ndarray, np.ndarray]:
    """Raw solutions A of a true path, and its near-singular frames."""
    a = split_xyz(Rotation.from_euler('XYZ', true).as_matrix())
    near = np.abs(wrap(a[:, 1] - eps * math.pi / 2)) < THR
    return a, near


def _path(eps: float, crossing: bool, n: int = 61) -> np.ndarray:
    t = np.linspace(0, 1, n)
    phi2 = eps * (math.pi / 2 + math.radians(25) * (2 * t - 1))  # crosses ε·90° once
    if not crossing:
        phi2 = eps * (math.pi / 2 - math.radians(4) - math.radians(25) * (1 - np.sin(math.pi * t)))
    return np.column_stack([1.0 + 0.8 * t, phi2, -0.5 + 1.3 * t**2])


@pytest.mark.parametrize('eps', [1.0, -1.0])
@pytest.mark.parametrize('crossing', [True, False])
@pytest.mark.parametrize('middle', ['measured', 'interpolated'])
def test_period_meets_the_constraint_and_joins_both_runs(
    eps: float, crossing: bool, middle: str
) -> None:
    true = _path(eps, crossing)
    a, near = _period(true, eps)
    idx = np.flatnonzero(near)
    s, e = idx[0], idx[-1] + 1
    assert near[s:e].all() and s > 0 and e < len(a)
    prev = true[s - 1]
    nxt_raw = a[e] if abs(wrap(a[e] - true[e])).max() < 1e-9 else second_solution(a[e])
    out, start = fill_period(a[s:e], eps, prev, nxt_raw, MID, HALF, THR, middle)
    assert start is not None
    # the sum or difference is exactly the rotation's on every frame
    assert np.abs(wrap(sum_or_difference(out, eps) - sum_or_difference(a[s:e], eps))).max() < 1e-9
    # the next run starts on the true values (no 2π offset), and the output joins both sides
    assert np.abs(start - true[e]).max() < 1e-9
    path = np.vstack([prev, out, start])
    true_step = np.abs(np.diff(true, axis=0)).max()
    assert np.abs(np.diff(path, axis=0)).max() <= 2 * true_step
    # τ = φ1 − ε φ3 is interpolated linearly
    tau = path[:, 0] - eps * path[:, 2]
    assert np.abs(np.diff(tau, 2)).max() < 1e-12
    if middle == 'interpolated':
        assert np.abs(np.diff(path[:, 1], 2)).max() < 1e-12
    elif not crossing:  # a stay near the singularity without crossing it is exact
        assert np.abs(out[:, 1] - true[s:e, 1]).max() < 1e-9


def test_one_sided_and_lonely_periods() -> None:
    true = _path(1.0, True)
    a, near = _period(true, 1.0)
    out, start = fill_period(a, 1.0, None, None, MID, HALF, THR)  # no neighbour at all
    assert start is None
    assert np.abs(wrap(sum_or_difference(out, 1.0) - sum_or_difference(a, 1.0))).max() < 1e-9
    assert np.abs(out[0] - true[0]).max() < 1e-9  # starts on the exact solution
    assert np.abs(np.diff(out, axis=0)).max() <= 3 * np.abs(np.diff(true, axis=0)).max()
    idx = np.flatnonzero(near)
    s, e = idx[0], idx[-1] + 1
    out, start = fill_period(a[:e], 1.0, None, a[e], MID, HALF, THR)  # period at the trial start
    assert start is not None
    joined = np.vstack([out, start])
    assert np.abs(np.diff(joined, axis=0)).max() < 0.5
    out, start = fill_period(a[s:], 1.0, true[s - 1], None, MID, HALF, THR)  # at the trial end
    assert start is None
    assert np.abs(out[0] - true[s - 1]).max() < 0.1


def test_next_start_continues_sigma() -> None:
    prev = np.array([0.3, 1.5, -0.2])
    nxt = np.array([0.35 + 2 * math.pi, 1.52, -0.25 - 2 * math.pi])
    start = next_start(prev, 0.1, 0.1, nxt, 1.0)
    assert np.allclose(start, [0.35, 1.52, -0.25])


def test_causal_rule_is_continuous() -> None:
    true = _path(1.0, True, n=241)
    a, near = _period(true, 1.0)
    s = int(np.flatnonzero(near)[0])
    last = true[s - 1]
    outs = [last]
    for j in range(s, len(a)):
        if not near[j]:
            break
        last = causal_frame(a[j], 1.0, last, THR)
        outs.append(last)
        assert (
            abs(wrap(np.asarray(sum_or_difference(last, 1.0) - sum_or_difference(a[j], 1.0))))
            < 1e-9
        )
    steps = np.abs(np.diff(np.array(outs), axis=0)).max()
    assert steps <= 3 * np.abs(np.diff(true, axis=0)).max()
