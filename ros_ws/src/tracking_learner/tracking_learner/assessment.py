"""How well the robot followed (no ROS here): tracking error and lag.

- :func:`rms_error`: RMS over frames and joints of desired − executed [rad].
- :func:`lag_ms`: per joint, the delay [ms] that best aligns the executed motion with the
  desired one — the peak of their normalized cross-correlation (each overlap's own mean
  removed and norm divided out, so a short, non-stationary trial's shrinking overlap does not
  bias the peak) over delays ``0 .. max_lag_s``, refined to a fraction of a frame by a
  parabola through the peak.
"""

from __future__ import annotations

from collections.abc import Sequence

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
