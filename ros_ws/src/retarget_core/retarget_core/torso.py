"""The torso from the triangle through the waist and the two shoulder points (SPEC §2.1).

The paper sets the robot's torso so that the triangle containing the waist and shoulder
positions has the same orientation for both skeletons. The triangle's frame here: ``y`` from
the right shoulder to the left, ``z`` from the waist towards the shoulders' midpoint made
orthogonal to ``y`` (up the back), ``x = y × z`` (forward). On the robot the three points
ride on the link that carries both shoulders (its waist point is on the trunk joints' axes),
so the triangle is rigid with that link; the calibration (:mod:`retarget_core.calibration`)
then treats the human triangle frame like a segment driving that link.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]


def triangle_frames(waist: FloatArray, left: FloatArray, right: FloatArray) -> FloatArray:
    """World orientation of the torso triangle per frame.

    Args:
        waist: ``(N, 3)`` waist point [m].
        left: ``(N, 3)`` left shoulder point [m].
        right: ``(N, 3)`` right shoulder point [m].

    Returns:
        ``(N, 3, 3)`` rotation matrices, columns x (forward), y (left), z (up); NaN where
        the points are (nearly) collinear.
    """
    # Plain array arithmetic: np.linalg.norm and np.cross cost ~5-15 µs per call on the
    # one-frame arrays of the streaming path.
    y = left - right
    y = y / np.sqrt(np.add.reduce(y * y, axis=1))[:, None]
    up = (left + right) * 0.5 - waist
    z = up - np.add.reduce(up * y, axis=1)[:, None] * y
    norm = np.sqrt(np.add.reduce(z * z, axis=1))
    z = z / np.where(norm > 1e-9, norm, np.nan)[:, None]
    out = np.empty(y.shape + (3,))
    out[:, :, 1] = y
    out[:, :, 2] = z
    out[:, 0, 0] = y[:, 1] * z[:, 2] - y[:, 2] * z[:, 1]  # x = y × z
    out[:, 1, 0] = y[:, 2] * z[:, 0] - y[:, 0] * z[:, 2]
    out[:, 2, 0] = y[:, 0] * z[:, 1] - y[:, 1] * z[:, 0]
    return out
