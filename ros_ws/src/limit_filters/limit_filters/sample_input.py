"""Test input until the retargeter lands: HDM05 human joint angles used as robot joint paths.

Not part of the filters. The HDM05 captures (ASF/AMC, 120 Hz) carry human Euler angles that
exceed the DB's ranges and speeds, which is what the filters' tests, benchmarks and figure
need. Each DB joint takes one AMC channel (:data:`HDM05_CHANNELS`, e.g. L_SFE ← lhumerus_rz);
the channel is unwrapped in time (Euler channels jump by 2π) and shifted by a whole number of
turns so that its mean is nearest the middle of the joint's range (the same angle, so still
human motion). They are *not* retargeted robot angles.

Needs ``mocap_bridge`` (imported when called) and the data in ``data/mocap/hdm05/amc``.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import numpy.typing as npt

from humanoid_description.limits import LimitArrays

from .errors import LimitFiltersError

FloatArray = npt.NDArray[np.float64]

#: DB joint ← HDM05 AMC channel [rad].
HDM05_CHANNELS: dict[str, str] = {
    'B_TR': 'thorax_ry',
    'B_TAA': 'thorax_rz',
    'B_TFE': 'thorax_rx',
    'B_HN': 'head_rx',
    'B_HT': 'head_rz',
    'B_HR': 'head_ry',
    'L_SFE': 'lhumerus_rz',
    'L_SAA': 'lhumerus_rx',
    'L_HR': 'lhumerus_ry',
    'L_EB': 'lradius_rx',
    'L_WR': 'lwrist_ry',
    'L_WFE': 'lhand_rx',
    'L_WAA': 'lhand_rz',
    'R_SFE': 'rhumerus_rz',
    'R_SAA': 'rhumerus_rx',
    'R_HR': 'rhumerus_ry',
    'R_EB': 'rradius_rx',
    'R_WR': 'rwrist_ry',
    'R_WFE': 'rhand_rx',
    'R_WAA': 'rhand_rz',
}

#: The arm joints the tests and the figure use (humerus and radius channels).
ARM_JOINTS = ('L_SFE', 'L_SAA', 'L_EB', 'R_SFE', 'R_SAA', 'R_EB')


def project_root() -> Path:
    """The project checkout: ``$PUPPET_ROOT``, else four levels above this package."""
    env = os.environ.get('PUPPET_ROOT')
    return Path(env) if env else Path(__file__).resolve().parents[4]


def hdm05_trials(root: str | Path | None = None) -> list[Path]:
    """Every HDM05 AMC trial the project carries, sorted.

    Args:
        root: The project checkout (default :func:`project_root`).

    Returns:
        Paths of ``data/mocap/hdm05/amc/*/*.amc``.
    """
    base = Path(root) if root is not None else project_root()
    return sorted((base / 'data' / 'mocap' / 'hdm05' / 'amc').glob('*/*.amc'))


def hdm05_joint_trajectories(
    path: str | Path, limits: LimitArrays, names: Sequence[str] = ARM_JOINTS
) -> tuple[tuple[str, ...], FloatArray, FloatArray]:
    """HDM05 human joint angles as trajectories for robot joints ``names``.

    Args:
        path: An AMC file.
        limits: Limits of (at least) ``names``: each channel is shifted by whole turns so
            its mean is nearest the middle of the joint's range.
        names: DB joints, each a key of :data:`HDM05_CHANNELS`.

    Returns:
        ``(names, t, q)``: ``t`` ``(N,)`` [s] from 0, ``q`` ``(N, J)`` [rad].

    Raises:
        LimitFiltersError: An unknown joint name or an unreadable file.
    """
    from mocap_bridge.asf_amc import read_amc
    from mocap_bridge.errors import MocapBridgeError

    unknown = [name for name in names if name not in HDM05_CHANNELS]
    if unknown:
        raise LimitFiltersError(f'names: no HDM05 channel for {", ".join(unknown)}')
    try:
        motion = read_amc(path)
    except MocapBridgeError as err:
        raise LimitFiltersError(str(err)) from None
    channels = motion.skeleton.channel_names
    columns = [channels.index(HDM05_CHANNELS[name]) for name in names]
    q = np.unwrap(motion.values[:, columns], axis=0)
    chosen = limits.select(names)
    lo, hi = chosen.min_position, chosen.max_position
    middle = np.where(np.isfinite(lo) & np.isfinite(hi), 0.5 * (lo + hi), 0.0)
    turns = np.round((q.mean(axis=0) - middle) / (2.0 * math.pi))
    q = q - 2.0 * math.pi * turns
    t = np.arange(q.shape[0], dtype=np.float64) / motion.rate_hz
    return tuple(names), t, np.ascontiguousarray(q)
