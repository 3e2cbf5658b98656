"""Shared test helpers: seeded random trajectories, limits, and the checks every test makes."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
from hypothesis import settings

FloatArray = npt.NDArray[np.float64]

#: Hypothesis settings for this package: reproducible, no deadline, modest example counts.
PROPERTY = settings(max_examples=40, derandomize=True, deadline=None, database=None)
FEW = settings(max_examples=15, derandomize=True, deadline=None, database=None)

#: Tolerance of the velocity checks [rad] (floating point adds a few ulps).
STEP_TOL = 1e-9


def random_limits(seed: int, joints: int) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Limits [rad] and speed limits [rad/s] of ``joints`` joints (some one-sided)."""
    rng = np.random.default_rng(seed)
    lo = rng.uniform(-1.5, 0.0, joints)
    hi = lo + rng.uniform(0.3, 2.0, joints)
    vmax = rng.uniform(0.5, 3.0, joints)
    if joints > 2:
        hi[0] = np.inf  # one joint with only a lower limit
    return lo, hi, vmax


def random_trajectory(seed: int, frames: int, lo: FloatArray, hi: FloatArray) -> FloatArray:
    """``(frames, J)``: smooth swings, noise and spikes that leave ``[lo, hi]`` often."""
    rng = np.random.default_rng(seed + 1)
    joints = lo.size
    t = np.arange(frames)[:, None]
    finite_lo = np.where(np.isfinite(lo), lo, -1.0)
    finite_hi = np.where(np.isfinite(hi), hi, finite_lo + 1.0)
    middle = 0.5 * (finite_lo + finite_hi)
    half = 0.5 * (finite_hi - finite_lo)
    amplitude = half * rng.uniform(0.5, 2.5, joints)
    period = rng.uniform(8, 80, joints)
    phase = rng.uniform(0, 2 * np.pi, joints)
    q = middle + amplitude * np.sin(2 * np.pi * t / period + phase)
    q += np.cumsum(rng.normal(0.0, 0.05, (frames, joints)), axis=0)
    spikes = rng.random((frames, joints)) < 0.03
    q[spikes] += rng.normal(0.0, 3.0 * half.max(), int(spikes.sum()))
    return q


def assert_inside(q: FloatArray, lo: FloatArray, hi: FloatArray) -> None:
    """Every frame inside the position limits (exactly)."""
    assert np.all(q >= lo), f'below the lower limit by {np.max(lo - q)}'
    assert np.all(q <= hi), f'above the upper limit by {np.max(q - hi)}'


def assert_speed(q: FloatArray, v_frame: FloatArray, tol: float = STEP_TOL) -> None:
    """Every frame-to-frame step within ``v_frame`` [rad/frame] to ``tol``."""
    if q.shape[0] > 1:
        excess = np.abs(np.diff(q, axis=0)) - v_frame
        assert np.all(excess <= tol), f'a step exceeds the speed limit by {excess.max()}'
