"""``assessment.best_feasible``: the nearest trajectory a joint's limits allow."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tracking_learner.assessment import best_feasible
from tracking_learner.errors import LearningError


def cost(target: np.ndarray, r: np.ndarray) -> float:
    d = target - r
    d -= 2 * np.pi * np.rint(d / (2 * np.pi))
    return float(np.sum(d * d))


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.floats(-8.0, 8.0), min_size=1, max_size=40),
    st.floats(0.01, 0.3),
)
def test_inside_the_limits_and_the_speed_limit(values: list[float], step: float) -> None:
    target = np.array(values)
    r = best_feasible(target, -1.0, 1.5, step)
    assert r.shape == target.shape
    assert np.all(r >= -1.0) and np.all(r <= 1.5)
    assert np.all(np.abs(np.diff(r)) <= step * (1 + 1e-9))


def test_a_feasible_target_on_the_grid_is_returned_exactly() -> None:
    step = 0.1
    grid = np.linspace(-1.0, 1.0, 41)  # spacing 0.05 = step / 2
    path = np.clip(np.cumsum(np.tile([2, 1, -1, 0, -2, 2], 5)), 0, 40)
    target = grid[path]
    assert np.all(np.abs(np.diff(target)) <= step + 1e-12)
    np.testing.assert_allclose(best_feasible(target, -1.0, 1.0, step), target, atol=1e-12)


def test_optimal_against_every_grid_trajectory() -> None:
    """Brute force over every trajectory on the grid (5 points, 5 frames)."""
    rng = np.random.default_rng(4)
    lower, upper, step = 0.0, 1.0, 0.5  # grid 0, 0.25, ..., 1
    grid = np.linspace(lower, upper, 5)
    for _ in range(5):
        target = rng.uniform(-4, 4, size=5)
        best = min(
            cost(target, grid[list(p)])
            for p in itertools.product(range(5), repeat=5)
            if all(abs(a - b) <= 2 for a, b in itertools.pairwise(p))
        )
        assert cost(target, best_feasible(target, lower, upper, step)) == pytest.approx(best)


def test_wrapped_cost_takes_the_near_turn() -> None:
    # 2π − 0.1 is 0.1 rad from 0 around the circle: the best trajectory stays at 0
    target = np.full(10, 2 * np.pi - 0.1)
    r = best_feasible(target, -0.5, 0.5, 0.05)
    assert np.all(np.abs(r + 0.1) <= 0.025 + 1e-12)


@pytest.mark.parametrize(
    ('lower', 'upper', 'step', 'target'),
    [(1.0, 0.0, 0.1, [0.0]), (0.0, 1.0, 0.0, [0.0]), (0.0, 1.0, 0.1, [np.nan])],
)
def test_bad_input_is_refused(
    lower: float, upper: float, step: float, target: list[float]
) -> None:
    with pytest.raises(LearningError, match='best_feasible'):
        best_feasible(np.array(target), lower, upper, step)


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.floats(-8.0, 8.0), min_size=1, max_size=40),
    st.floats(0.01, 0.3),
    st.floats(0.001, 0.5),
)
def test_with_an_acceleration_limit_inside_every_limit_from_rest(
    values: list[float], step: float, accel: float
) -> None:
    target = np.array(values)
    r = best_feasible(target, -1.0, 1.5, step, max_accel=accel)
    assert r.shape == target.shape
    assert np.all(r >= -1.0 - 1e-12) and np.all(r <= 1.5 + 1e-12)
    steps = np.diff(np.concatenate((r[:1], r)))  # at rest before the first frame
    assert np.all(np.abs(steps) <= step * (1 + 1e-9))
    assert np.all(np.abs(np.diff(steps)) <= accel * (1 + 1e-9))


def test_with_an_acceleration_limit_optimal_against_every_lattice_trajectory(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """Brute force over every (position, step) path of the lattice: speed limit 2 grid units
    per frame, acceleration 1 unit per frame², 6 positions, 5 frames, from rest."""
    from tracking_learner import assessment

    monkeypatch.setattr(assessment, 'SPEED_LEVELS', 2)  # h = 0.2 / 2 (20 is too fine here)
    rng = np.random.default_rng(5)
    lower, upper, h = 0.0, 0.5, 0.1
    for _ in range(5):
        target = rng.uniform(-4, 4, size=5)
        best = min(
            cost(target, h * np.array(p))
            for p in itertools.product(range(6), repeat=5)
            if all(abs(s) <= 2 for s in np.diff(p))
            and all(abs(c) <= 1 for c in np.diff(np.concatenate(([0], np.diff(p)))))
        )
        r = best_feasible(target, lower, upper, 2 * h, max_accel=h)
        assert cost(target, r) == pytest.approx(best)


def test_the_acceleration_limit_costs_what_it_forbids() -> None:
    # a step from 0 to 1 rad: at 0.1 rad/frame and no acceleration limit the best path ramps
    # in 10 frames; speeding up and braking at 0.01 rad/frame² takes 20
    target = np.concatenate((np.zeros(20), np.ones(40)))
    fast = cost(target, best_feasible(target, -0.5, 1.5, 0.1))
    slow = cost(target, best_feasible(target, -0.5, 1.5, 0.1, max_accel=0.01))
    assert slow > 1.1 * fast
