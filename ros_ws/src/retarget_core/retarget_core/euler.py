"""3-DOF split: a group's relative rotation → its two Euler solutions → smooth tracks.

In a group's canonical frame (:mod:`retarget_core.robot`) every 3-DOF group is the intrinsic
sequence ``Rx(φ1) · Ry(φ2) · Rz(φ3)``; scipy's ``as_euler('XYZ')`` gives the solution **A**
with ``φ2 ∈ [−π/2, π/2]``. Every rotation has a second solution **B** =
``(φ1 + π, π − φ2, φ3 + π)`` (the same rotation, since ``Rx(π)·Ry(π − φ2)·Rz(π) = Ry(φ2)``;
tested). Away from the singularity (``φ2 = ±π/2``) both are
continuous functions of the rotation, up to the ±π wrap of φ1 and φ3, so each **track** is the
solution made continuous in time by adding multiples of 2π (:func:`continue_track`); the
solutions swap only where a motion crosses the singularity, i.e. inside a singular period
(:mod:`retarget_core.singular`), never inside a non-singular run.

Outside singular periods the paper takes the solution closest to the middle of the joint
range. Here that choice is made once per run (a maximal stretch of non-singular frames), by
the mean over the run of ``Σ_j (wrap(q_j − mid_j) / half_j)²`` (:func:`choose_track`), so a
run never switches solution inside itself; the first run's 2π offsets put its first frame
within π of the middle of the range (:func:`nearest`).

Near a singularity only one combination of the two aligned angles is defined:
``σ = φ1 + ε·φ3`` with ``ε = +1`` near ``φ2 = +π/2`` and ``−1`` near ``−π/2`` (at
``φ2 = ε·π/2``, ``Rx(φ1)·Ry(επ/2)·Rz(φ3) = Rx(φ1 + ε·φ3)·Ry(επ/2)``). σ is the same for both
solutions (mod 2π) and a smooth function of the rotation near that singularity
(:func:`sum_or_difference`). For the SPEC's XYZ example it is ``atan2(M[1,0], M[1,1])`` at
``+π/2`` and ``atan2(M[2,1], M[2,0])`` at ``−π/2`` (tested).

The DB's shoulders, SFE (about −y) → SAA (+x left, −x right) → HR (−z left, +z right), are
this sequence with ``φ = (SFE, SAA, −HR)`` on both sides (``K = [a1 | a2 | −a3]``), so with
``R`` the thorax → upper-arm rotation (row, column):

* at SAA = +90° (in range: the arm straight out sideways) only ``SFE − HR`` is defined:
  left ``SFE − HR = atan2(−R[0,1], R[0,0])``, right ``SFE − HR = atan2(R[0,1], R[0,0])``;
* at SAA = −90° (out of range) only ``SFE + HR``: left ``atan2(R[2,0], −R[2,1])``, right
  ``atan2(R[2,0], R[2,1])`` (both tested against Pinocchio's forward kinematics).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt
from scipy.spatial.transform import Rotation

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]

TWO_PI = 2.0 * math.pi


def wrap(x: FloatArray) -> FloatArray:
    """Angles reduced to [−π, π] [rad], same shape (``np.rint``: a plain ufunc, several µs
    cheaper per call than ``np.round`` on the streaming path's small arrays)."""
    out: FloatArray = x - TWO_PI * np.rint(x / TWO_PI)
    return out


def nearest(value: FloatArray, reference: FloatArray) -> FloatArray:
    """``value`` plus the multiple of 2π that brings it nearest to ``reference`` [rad]."""
    out: FloatArray = value + TWO_PI * np.rint((reference - value) / TWO_PI)
    return out


def split_xyz(m: FloatArray) -> FloatArray:
    """Solution A of ``m = Rx(φ1)·Ry(φ2)·Rz(φ3)``.

    Args:
        m: ``(N, 3, 3)`` rotation matrices in a group's canonical frame.

    Returns:
        ``(N, 3)`` angles [rad], ``φ2 ∈ [−π/2, π/2]``, ``φ1, φ3 ∈ [−π, π]``. At exact gimbal
        lock scipy sets φ3 = 0 (the sum or difference is still right); its warning is silenced.
    """
    with warnings.catch_warnings():
        warnings.simplefilter('ignore', UserWarning)
        angles = Rotation.from_matrix(m, assume_valid=True).as_euler('XYZ')
    return np.asarray(angles, dtype=np.float64).reshape(-1, 3)


def second_solution(a: FloatArray) -> FloatArray:
    """Solution B ``(φ1 + π, π − φ2, φ3 + π)`` of the same rotations, ``(..., 3)`` [rad]."""
    b = np.empty_like(a)
    b[..., 0] = a[..., 0] + math.pi
    b[..., 1] = math.pi - a[..., 1]
    b[..., 2] = a[..., 2] + math.pi
    return b


def track_values(a: FloatArray, track: int) -> FloatArray:
    """Solution A (``track`` 0) or B (1) of raw solutions ``a`` ``(..., 3)``."""
    return a if track == 0 else second_solution(a)


def singular_frames(
    a: FloatArray, singular_at: Sequence[float], threshold: float
) -> tuple[BoolArray, FloatArray]:
    """Frames near a singularity, and which one.

    Args:
        a: ``(N, 3)`` solutions A.
        singular_at: Singular values of φ2 [rad] (each ±π/2).
        threshold: Half-width of the singular band [rad].

    Returns:
        ``(near, eps)``: ``(N,)`` bool, and ``(N,)`` ``ε = sin`` of the nearest singular value
        (+1 near +π/2, −1 near −π/2). The distance is the same for both solutions.
    """
    n = a.shape[0]
    if not singular_at:
        return np.zeros(n, dtype=bool), np.ones(n)
    values = np.asarray(singular_at, dtype=np.float64)
    dist = np.abs(wrap(a[:, 1, None] - values[None, :]))
    which = np.argmin(dist, axis=1)
    near = dist[np.arange(n), which] < threshold
    eps = np.sign(np.sin(values[which]))
    return near, np.asarray(eps, dtype=np.float64)


def sum_or_difference(a: FloatArray, eps: float | FloatArray) -> FloatArray:
    """``σ = φ1 + ε·φ3`` (mod 2π), the combination defined at the singularity ``φ2 = ε·π/2``."""
    return np.asarray(a[..., 0] + eps * a[..., 2], dtype=np.float64)


def continue_track(start: FloatArray, values: FloatArray) -> FloatArray:
    """Make a sequence continuous from a start value: out[0] = start,
    out[i] = out[i−1] + wrap(values[i] − values[i−1]).

    Args:
        start: ``(k,)`` the first output (``values[0]`` plus multiples of 2π).
        values: ``(n, k)`` raw angles [rad].

    Returns:
        ``(n, k)`` continuous angles. The sum is a sequential left fold (``np.cumsum``), the
        same arithmetic as the streaming class's frame-by-frame update.
    """
    steps = np.empty_like(values)
    steps[0] = start
    steps[1:] = wrap(np.diff(values, axis=0))
    return np.asarray(np.cumsum(steps, axis=0), dtype=np.float64)


def track_cost(values: FloatArray, mid: FloatArray, half: FloatArray) -> float:
    """Mean over frames of ``Σ_j (wrap(v_j − mid_j) / half_j)²`` for ``values`` ``(n, k)``."""
    return float(np.mean(np.sum((wrap(values - mid) / half) ** 2, axis=-1)))


def choose_track(a: FloatArray, mid: FloatArray, half: FloatArray) -> int:
    """The solution (0 = A, 1 = B) closest to mid-range over a run of raw solutions ``(n, 3)``."""
    return int(track_cost(second_solution(a), mid, half) < track_cost(a, mid, half))
