"""How well the robot followed (no ROS here): tracking error and lag.

- :func:`rms_error`: RMS over frames and joints of desired − executed [rad].
- :func:`lag_ms`: per joint, the delay [ms] that best aligns the executed motion with the
  desired one — the peak of their normalized cross-correlation (each overlap's own mean
  removed and norm divided out, so a short, non-stationary trial's shrinking overlap does not
  bias the peak) over delays ``0 .. max_lag_s``, refined to a fraction of a frame by a
  parabola through the peak.
- :func:`best_feasible`: the trajectory inside a joint's position, speed (and acceleration)
  limits nearest to a target (summed squared wrapped difference), by dynamic programming on a
  grid — a bound on what any limiter can achieve on a robot, for judging an error-matrix bar.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numba
import numpy as np
import numpy.typing as npt

from .errors import LearningError

FloatArray = npt.NDArray[np.float64]


def rms_error(
    desired: npt.ArrayLike, executed: npt.ArrayLike, columns: Sequence[int] | None = None
) -> float:
    """RMS over frames and joints (``columns``, default all) of desired − executed [rad]."""
    error = np.asarray(desired, dtype=np.float64) - np.asarray(executed, dtype=np.float64)
    if columns is not None:
        error = error[:, list(columns)]
    return float(np.sqrt(np.mean(error**2)))


def lag_ms(
    desired: npt.ArrayLike,
    executed: npt.ArrayLike,
    rate_hz: float,
    max_lag_s: float = 0.25,
    min_range_rad: float = 0.01,
) -> FloatArray:
    """Per joint, the executed motion's delay behind the desired one [ms].

    Args:
        desired: ``(N, J)`` desired trajectory [rad].
        executed: ``(N, J)`` executed trajectory [rad].
        rate_hz: frame rate [Hz].
        max_lag_s: longest delay searched [s].
        min_range_rad: joints whose desired motion spans less than this [rad] get NaN
            (too little motion for the correlation to mean anything).

    Returns:
        ``(J,)`` delays [ms].

    Raises:
        LearningError: shapes differ, or the trial is shorter than twice the longest delay.
    """
    d = np.asarray(desired, dtype=np.float64)
    x = np.asarray(executed, dtype=np.float64)
    if d.shape != x.shape or d.ndim != 2:
        raise LearningError(f'desired {d.shape} and executed {x.shape}: expected equal (N, J)')
    n = d.shape[0]
    max_lag = int(round(max_lag_s * rate_hz))
    if n < 2 * max_lag + 2:
        raise LearningError(
            f'{n} frames: too short to measure delays up to {max_lag_s:g} s at {rate_hz:g} Hz'
        )
    moving = np.ptp(d, axis=0) >= min_range_rad
    result = np.full(d.shape[1], np.nan)
    for j in range(d.shape[1]):
        if not moving[j]:
            continue
        # c[L] = corr(d[i], x[i + L]) over the overlap: executed at i + L matches desired at i
        c = np.array([_correlation(d[: n - lag, j], x[lag:, j]) for lag in range(max_lag + 1)])
        k = int(np.argmax(c))
        shift = 0.0
        if 0 < k < max_lag:
            den = c[k - 1] - 2 * c[k] + c[k + 1]
            if den < 0:
                shift = 0.5 * (c[k - 1] - c[k + 1]) / den
        result[j] = (k + shift) / rate_hz * 1000.0
    return result


def _correlation(a: FloatArray, b: FloatArray) -> float:
    """Pearson correlation of ``a`` and ``b`` (0 if either is constant)."""
    a = a - a.mean()
    b = b - b.mean()
    den = float(np.sqrt(np.dot(a, a) * np.dot(b, b)))
    return float(np.dot(a, b)) / den if den > 0 else 0.0


def best_feasible(
    target: npt.ArrayLike,
    lower: float,
    upper: float,
    max_step: float,
    resolution: int = 2,
    max_accel: float = math.inf,
) -> FloatArray:
    """The trajectory nearest to ``target`` that a joint with these limits can move along.

    With a finite ``max_accel`` [rad/frame²] the trajectory also changes its step by at most
    that much per frame, starting at rest (the robot stands still before a trial): see
    :func:`best_feasible_accelerating`, which this then returns.

    Minimizes ``Σ_i wrap(target_i − r_i)²`` (differences wrapped to ±π, as the report's
    error matrix compares angles) over trajectories ``r`` with ``lower ≤ r_i ≤ upper`` and
    ``|r_i − r_{i−1}| ≤ max_step``, exactly on a grid of spacing ``max_step / resolution``
    (moves of up to ``resolution`` grid steps per frame), by dynamic programming: frames ×
    grid points × (2·resolution + 1) operations. No limiter keeping the joint inside these
    limits does better than this, up to the grid's spacing. (No library solves this: it is a
    shortest path on a frame × angle lattice with a wrapped cost.)

    Args:
        target: ``(N,)`` the joint's wanted angles [rad] (any number of turns).
        lower, upper: position limits [rad], ``lower < upper``.
        max_step: speed limit per frame [rad/frame], > 0.
        resolution: grid points per ``max_step``.

    Returns:
        ``(N,)`` the optimal trajectory [rad], on the grid.

    Raises:
        LearningError: Bad limits or a non-finite target.
    """
    x = np.asarray(target, dtype=np.float64)
    if x.ndim != 1 or not np.isfinite(x).all():
        raise LearningError(f'best_feasible: expected a finite (N,) target, got shape {x.shape}')
    if not (lower < upper and max_step > 0 and resolution >= 1 and max_accel > 0):
        raise LearningError(
            f'best_feasible: bad limits [{lower}, {upper}], step {max_step}, '
            f'acceleration {max_accel}, resolution {resolution}'
        )
    if max_accel < math.inf:
        return best_feasible_accelerating(x, lower, upper, max_step, max_accel)
    grid = np.linspace(lower, upper, int(np.ceil((upper - lower) / max_step * resolution)) + 1)
    points = grid.size
    if x.size == 0:
        return x.copy()

    def cost(value: float) -> FloatArray:
        d = value - grid
        d -= 2.0 * np.pi * np.rint(d / (2.0 * np.pi))
        result: FloatArray = d * d
        return result

    total = cost(float(x[0]))
    came_from = np.zeros((x.size, points), dtype=np.int64)
    index = np.arange(points)
    shifts = np.arange(-resolution, resolution + 1)
    # the predecessors within one frame's reach of each grid point, the same every frame
    sources = index[None, :] - shifts[:, None]
    reachable = (sources >= 0) & (sources < points)
    sources = np.clip(sources, 0, points - 1)
    candidates = np.empty((shifts.size, points))
    for i in range(1, x.size):
        # best predecessor of each grid point among those within one frame's reach
        np.copyto(candidates, total[sources])
        candidates[~reachable] = np.inf
        best = np.argmin(candidates, axis=0)
        came_from[i] = index - shifts[best]
        total = candidates[best, index] + cost(float(x[i]))
    path = np.empty(x.size, dtype=np.int64)
    path[-1] = int(np.argmin(total))
    for i in range(x.size - 1, 0, -1):
        path[i - 1] = came_from[i, path[i]]
    out: FloatArray = grid[path]
    return out


#: Speed levels the accelerating bound's grid has at least on each side of rest.
SPEED_LEVELS = 20


def best_feasible_accelerating(
    target: FloatArray, lower: float, upper: float, max_step: float, max_accel: float
) -> FloatArray:
    """:func:`best_feasible` with an acceleration limit: the same wrapped cost over
    trajectories inside ``[lower, upper]`` whose steps stay within ``max_step`` and change by
    at most ``max_accel`` per frame, the first step from rest.

    The state is (position, step) on a lattice of spacing ``h``: positions ``lower + k·h``,
    steps ``s·h`` with ``|s| <= m``, and per frame the step changes by at most ``r`` units.
    ``h = max_step / SPEED_LEVELS`` (so the speed limit is exact) and ``r = ⌊max_accel / h⌋``
    (the acceleration limit rounded down to the grid, at most ``2m``); where ``max_accel <
    h``, ``h = max_accel`` and ``r = 1`` (exact acceleration, speed rounded down). Dynamic
    programming
    over frames × positions × steps × (2r + 1); compiled with numba (the G1's shoulder:
    1,900 positions × 201 steps, 0.1 s for a 100-frame take).

    Args:
        target: ``(N,)`` finite wanted angles [rad].
        lower, upper: position limits [rad], ``lower < upper``.
        max_step: speed limit [rad/frame], > 0.
        max_accel: acceleration limit [rad/frame²], > 0 and finite.

    Returns:
        ``(N,)`` the optimal trajectory on the lattice [rad].
    """
    h = max_step / SPEED_LEVELS
    if max_accel < h:
        h = max_accel
    levels = int(math.floor(max_step / h * (1.0 + 1e-12)))
    # (a change of more than 2·levels never binds: the steps span only that)
    reach = min(2 * levels, max(1, int(math.floor(max_accel / h * (1.0 + 1e-12)))))
    points = int(math.floor((upper - lower) / h * (1.0 + 1e-12))) + 1
    grid: FloatArray = lower + h * np.arange(points, dtype=np.float64)
    if target.size == 0:
        return target.copy()
    d = target[:, None] - grid[None, :]
    d -= 2.0 * np.pi * np.rint(d / (2.0 * np.pi))
    result: FloatArray = grid[_accelerating_path(d * d, levels, reach)]
    return result


@numba.njit(cache=True, nogil=True)
def _accelerating_path(cost: FloatArray, levels: int, reach: int) -> npt.NDArray[np.int64]:
    """The grid path of least total ``cost[i, p]`` (N frames × P positions) whose step ``s``
    (in grid units, ``|s| <= levels``) changes by at most ``reach`` per frame, from ``s = 0``."""
    frames, points = cost.shape
    speeds = 2 * levels + 1
    total = np.full((speeds, points), np.inf)
    total[levels, :] = cost[0]
    came = np.zeros((frames, speeds, points), dtype=np.int16)
    for i in range(1, frames):
        new = np.full((speeds, points), np.inf)
        for si in range(speeds):
            step = si - levels
            for p in range(max(0, step), min(points, points + step)):
                best, arg = np.inf, 0
                for change in range(-reach, reach + 1):
                    before = si - change
                    if 0 <= before < speeds and total[before, p - step] < best:
                        best, arg = total[before, p - step], change
                new[si, p] = best + cost[i, p]
                came[i, si, p] = arg
        total = new
    k = int(np.argmin(total))
    si, p = k // points, k % points
    path = np.empty(frames, dtype=np.int64)
    path[frames - 1] = p
    for i in range(frames - 1, 0, -1):
        change = came[i, si, p]
        p -= si - levels
        si -= change
        path[i - 1] = p
    return path
