"""Segment frames from marker triples (orthonormal, with the elbow-plane blend)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from mocap_bridge.motion import FloatArray

from .markers import _HEAD, ELBOW_PLANE_BLEND, MarkerSet

BoolArray = npt.NDArray[np.bool_]

_MIN_LENGTH = 1e-6  # [m] shorter vectors do not define a direction
_MIN_SINE = 1e-3  # a secondary axis this close to parallel to the primary defines no frame


@dataclass(frozen=True)
class _Frames:
    """One segment's frame over time: origin ``(N, 3)``, axes ``(N, 3, 3)`` (columns x, y, z),
    tip ``(N, 3)`` [m], and where it is defined ``(N,)``."""

    origin: FloatArray
    axes: FloatArray
    tip: FloatArray
    valid: BoolArray


def _unit(v: FloatArray) -> tuple[FloatArray, BoolArray]:
    """Unit vectors of ``(N, 3)`` rows and which rows were long enough to have a direction."""
    with np.errstate(invalid='ignore', divide='ignore', over='ignore'):
        norm = np.linalg.norm(v, axis=1)
        ok = np.isfinite(norm) & (norm > _MIN_LENGTH)
        unit = v / np.where(ok, norm, 1.0)[:, None]
    return np.where(ok[:, None], unit, np.nan), ok


def _orthonormal(
    primary: int, p: FloatArray, secondary: int, s: FloatArray
) -> tuple[FloatArray, BoolArray]:
    """Right-handed axes with axis ``primary`` along ``p`` and ``secondary`` in the p-s plane.

    Args:
        primary: index (0 x, 1 y, 2 z) of the axis along ``p``.
        p: ``(N, 3)`` primary directions.
        secondary: index of the axis taken from ``s`` made orthogonal to ``p``.
        s: ``(N, 3)`` secondary directions.

    Returns:
        ``(N, 3, 3)`` matrices whose columns are the x, y, z axes, and ``(N,)`` validity.
    """
    a, ok_a = _unit(p)
    with np.errstate(invalid='ignore', over='ignore'):
        s_norm = np.linalg.norm(s, axis=1)
        b_raw = s - np.sum(s * a, axis=1, keepdims=True) * a
        sine = np.linalg.norm(b_raw, axis=1) / np.where(s_norm > 0, s_norm, 1.0)
    b, ok_b = _unit(b_raw)
    ok = ok_a & ok_b & (sine > _MIN_SINE)
    third = 3 - primary - secondary
    cols: list[FloatArray] = [a, a, a]
    cols[primary] = a
    cols[secondary] = b
    cols[third] = np.cross(cols[(third + 1) % 3], cols[(third + 2) % 3])
    axes = np.stack(cols, axis=2)
    axes[~ok] = np.nan
    return axes, ok


def _build_frames(markers: Mapping[str, FloatArray], marker_set: MarkerSet) -> dict[str, _Frames]:
    """Every segment's frame from the markers (see the module docstring)."""
    m = markers
    out: dict[str, _Frames] = {}
    lf, rf, lb, rb = (m[name] for name in marker_set.pelvis)
    thorax_origin = (m['T10'] + m['STRN']) / 2
    axes, ok = _orthonormal(1, (lf + lb - rf - rb) / 2, 0, (lf + rf - lb - rb) / 2)
    out['pelvis'] = _frames((lf + rf + lb + rb) / 4, axes, ok, thorax_origin)
    neck = (m['C7'] + m['CLAV']) / 2
    front, back = (m['CLAV'] + m['STRN']) / 2, (m['C7'] + m['T10']) / 2
    axes, ok = _orthonormal(2, neck - thorax_origin, 0, front - back)
    out['thorax'] = _frames(thorax_origin, axes, ok, neck)
    lfhd, rfhd, lbhd, rbhd = (m[name] for name in _HEAD)
    axes, ok = _orthonormal(1, (lfhd + lbhd - rfhd - rbhd) / 2, 0, (lfhd + rfhd - lbhd - rbhd) / 2)
    out['head'] = _frames((lfhd + rfhd + lbhd + rbhd) / 4, axes, ok, (lfhd + rfhd) / 2)
    for side, s, sign in (('l', 'L', 1.0), ('r', 'R', -1.0)):
        shoulder, elbow, fin = m[f'{s}SHO'], m[f'{s}ELB'], m[f'{s}FIN']
        radial, ulnar = m[f'{s}WRA'], m[f'{s}WRB']
        wrist = (radial + ulnar) / 2
        bar = sign * (radial - ulnar)  # points left in the anatomical pose
        axes, ok = _upper_arm_axes(shoulder, elbow, wrist, bar)
        out[f'{side}_upperarm'] = _frames(shoulder, axes, ok, elbow)
        axes, ok = _orthonormal(2, elbow - wrist, 1, bar)
        out[f'{side}_forearm'] = _frames(elbow, axes, ok, wrist)
        axes, ok = _orthonormal(2, wrist - fin, 1, bar)
        out[f'{side}_hand'] = _frames(wrist, axes, ok, fin)
    return out


def _frames(origin: FloatArray, axes: FloatArray, ok: BoolArray, tip: FloatArray) -> _Frames:
    valid = ok & np.all(np.isfinite(origin), axis=1)
    return _Frames(
        origin=np.where(valid[:, None], origin, np.nan),
        axes=np.where(valid[:, None, None], axes, np.nan),
        tip=np.where(valid[:, None], tip, np.nan),
        valid=valid,
    )


def _upper_arm_axes(
    shoulder: FloatArray, elbow: FloatArray, wrist: FloatArray, bar: FloatArray
) -> tuple[FloatArray, BoolArray]:
    """Upper-arm axes: z elbow->shoulder, y the elbow flexion axis (plane normal), see module doc.

    Args:
        shoulder, elbow, wrist: ``(N, 3)`` joint centre estimates [m].
        bar: ``(N, 3)`` wrist-bar direction pointing left in the anatomical pose.
    """
    z, ok_z = _unit(shoulder - elbow)
    forearm, ok_f = _unit(wrist - elbow)
    with np.errstate(invalid='ignore'):
        cosine = np.clip(np.sum(-z * forearm, axis=1), -1.0, 1.0)
        angle = np.arccos(cosine)  # elbow angle, 0 = straight
        normal, ok_n = _unit(np.cross(z, forearm))
        bar_perp, ok_b = _unit(bar - np.sum(bar * z, axis=1, keepdims=True) * z)
        lo, hi = ELBOW_PLANE_BLEND
        weight = np.clip((angle - lo) / (hi - lo), 0.0, 1.0)
        turn = np.arctan2(
            np.sum(np.cross(bar_perp, normal) * z, axis=1), np.sum(bar_perp * normal, axis=1)
        )
        turn = np.where(ok_n, turn, 0.0) * weight
        y = np.cos(turn)[:, None] * bar_perp + np.sin(turn)[:, None] * np.cross(z, bar_perp)
    ok = ok_z & ok_f & ok_b & (ok_n | (weight == 0.0))
    axes, ok_axes = _orthonormal(2, z, 1, y)
    return axes, ok_axes & ok
