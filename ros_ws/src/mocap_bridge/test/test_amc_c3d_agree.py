"""The same HDM05 takes as markers (C3D) and as a skeleton (ASF/AMC) must move alike.

Two pairs: ``HDM_bd_rotateArmsBothBackward1Reps_001`` (92 frames, arm circles while standing)
and the HDM05 parser sample ``HDM_dg_06-03_03`` (202 frames, walking ~4 m). The AMC world and
the C3D lab frame are both z up [m]; a constant turn about z between them is estimated from the
arm directions (a closed-form one-axis Kabsch fit) and removed before comparing. Measured with
the present :mod:`mocap_bridge.asf_amc` world mapping (``Y_UP_TO_Z_UP``: ASF (x, y, z) is lab
(y, z, x)): -1.8 degrees (bd) and -0.3 degrees (dg) from the arms and 0.0 degrees from the
root trajectory of the walk, so the AMC world *is* the lab frame. The test accepts any
multiple of 90 degrees, the same for both takes: it checks the relation, not a convention.

Per segment, the angle between the marker-built direction and the skeleton's, over all frames
(measured; tolerances are the measurements rounded up with margin):

=================  ==============================  ============  =============  ===========
marker segment     AMC                             bd med / max  dg med / max   tolerance
=================  ==============================  ============  =============  ===========
x_upperarm         xhumerus                        8 / 12        15 / 16        18 / 25
x_forearm          xradius                         8 / 13        4 / 5          12 / 20
x_hand             xhand                           3 / 5         8 / 9          12 / 18
thorax z           thorax direction                3 / 3         3 / 3          8 / 10
pelvis y           lfemur - rfemur origins         5 / 5         3 / 3          8 / 10
=================  ==============================  ============  =============  ===========

The differences are the joint-centre estimates: xSHO/xELB are surface markers (acromion,
lateral epicondyle) while the ASF joints are Vicon's fitted centres. The head's marker z is
27-28 degrees from the ASF head bone (a constant: the head-band plane is not the bone axis),
so for pelvis, thorax and head the whole orientation is compared after removing its constant
offset: Vicon's skeleton follows the same rigid marker clusters to within 0.3 degrees. (The
arms' roll about their length axis is not compared: the marker upper arm takes it from the
elbow plane, Vicon's solver from its own fit, and the ASF radius has one degree of freedom.)
"""

from __future__ import annotations

from functools import cache
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from mocap_bridge.c3d import read_c3d
from mocap_bridge.motion import Motion, segment_directions

try:
    from mocap_bridge.asf_amc import read_amc
except ImportError as exc:  # the AMC reader is written in parallel
    pytest.skip(f'mocap_bridge.asf_amc is not importable: {exc}', allow_module_level=True)

HDM = Path(__file__).resolve().parents[4] / 'data' / 'mocap' / 'hdm05'
PAIRS = {
    'bd_rotateArms': (
        HDM / 'c3d' / 'HDM_bd_rotateArmsBothBackward1Reps_001_120.C3D',
        HDM
        / 'amc'
        / 'rotateArmsBothBackward1Reps'
        / 'HDM_bd_rotateArmsBothBackward1Reps_001_120.amc',
        HDM / 'asf' / 'HDM_bd.asf',
    ),
    'dg_parser_sample': (
        HDM / 'parser_sample' / 'HDM_dg_06-03_03_120.c3d',
        HDM / 'parser_sample' / 'HDM_dg_06-03_03_120.amc',
        HDM / 'parser_sample' / 'HDM_dg.asf',
    ),
}
LIMBS = (('upperarm', 'humerus'), ('forearm', 'radius'), ('hand', 'hand'))
#: Tolerances [deg]: (median, max) of the angle over all frames and both sides.
TOLERANCE = {
    'upperarm': (18.0, 25.0),
    'forearm': (12.0, 20.0),
    'hand': (12.0, 18.0),
    'thorax': (8.0, 10.0),
    'pelvis': (8.0, 10.0),
}


@cache
def pair(name: str) -> tuple[Motion, Motion]:
    c3d, amc, asf = PAIRS[name]
    return read_c3d(c3d), read_amc(amc, asf)


def unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def angle_deg(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    a, b = unit(a), unit(b)
    return np.degrees(np.arctan2(np.linalg.norm(np.cross(a, b), axis=-1), np.sum(a * b, axis=-1)))


def z_axis(m: Motion, segment: str) -> np.ndarray:
    return Rotation.from_quat(m.rotations[:, m.skeleton.index(segment)]).apply([0.0, 0.0, 1.0])


def origin(m: Motion, segment: str) -> np.ndarray:
    return m.positions[:, m.skeleton.index(segment)]


def yaw_between(a: np.ndarray, b: np.ndarray) -> float:
    """The rotation about z [rad] that best turns directions ``b`` onto ``a`` (least squares)."""
    cross = np.sum(b[:, 0] * a[:, 1] - b[:, 1] * a[:, 0])
    dot = np.sum(b[:, 0] * a[:, 0] + b[:, 1] * a[:, 1])
    return float(np.arctan2(cross, dot))


def directions(
    markers: Motion, skeleton: Motion
) -> dict[str, list[tuple[np.ndarray, np.ndarray]]]:
    """Per compared segment: (marker direction, skeleton direction) pairs, ``(N, 3)`` each."""
    out: dict[str, list[tuple[np.ndarray, np.ndarray]]] = {}
    for ours, bone in LIMBS:
        out[ours] = [
            (
                segment_directions(markers, f'{s}_{ours}'),
                segment_directions(skeleton, f'{s}{bone}'),
            )
            for s in 'lr'
        ]
    out['thorax'] = [(z_axis(markers, 'thorax'), segment_directions(skeleton, 'thorax'))]
    hips = origin(skeleton, 'lfemur') - origin(skeleton, 'rfemur')
    pelvis_y = Rotation.from_quat(markers.rotations[:, 0]).apply([0.0, 1.0, 0.0])
    out['pelvis'] = [(pelvis_y, hips)]
    return out


def lab_turn(name: str) -> Rotation:
    """The constant rotation about z from the AMC world to the C3D lab, fitted to the arms."""
    markers, skeleton = pair(name)
    found = directions(markers, skeleton)
    arms = [p for seg in ('upperarm', 'forearm') for p in found[seg]]
    yaw = yaw_between(np.concatenate([a for a, _ in arms]), np.concatenate([b for _, b in arms]))
    return Rotation.from_euler('z', yaw)


@pytest.mark.parametrize('name', sorted(PAIRS))
def test_same_take_same_frames(name: str) -> None:
    markers, skeleton = pair(name)
    assert markers.frames == skeleton.frames
    assert markers.rate_hz == skeleton.rate_hz == 120.0


def test_lab_frame_and_amc_world_differ_by_one_turn_about_z() -> None:
    yaws = {name: float(np.degrees(lab_turn(name).as_rotvec()[2])) for name in PAIRS}
    quarter = 90.0 * round(yaws['dg_parser_sample'] / 90.0)
    for yaw in yaws.values():  # the same lab: the same turn, a multiple of 90 degrees
        assert abs(yaw - quarter) < 2.5, yaws
    for name in PAIRS:
        markers, skeleton = pair(name)
        travel = origin(markers, 'pelvis')[-1] - origin(markers, 'pelvis')[0]
        if np.linalg.norm(travel) > 1.0:  # the walk: the root trajectory gives the same turn
            root = origin(skeleton, 'root')[-1] - origin(skeleton, 'root')[0]
            assert abs(np.degrees(yaw_between(travel[None], root[None])) - yaws[name]) < 1.0
        # the root follows the pelvis-marker centroid at a constant offset (a few cm)
        offset = origin(markers, 'pelvis') - lab_turn(name).apply(origin(skeleton, 'root'))
        assert offset.std(axis=0).max() < 0.03


@pytest.mark.parametrize('name', sorted(PAIRS))
@pytest.mark.parametrize('segment', sorted(TOLERANCE))
def test_segment_directions_agree(name: str, segment: str) -> None:
    markers, skeleton = pair(name)
    turn = lab_turn(name)
    angles = np.concatenate(
        [angle_deg(a, turn.apply(b)) for a, b in directions(markers, skeleton)[segment]]
    )
    median, worst = TOLERANCE[segment]
    assert np.median(angles) < median and angles.max() < worst, (
        f'{segment}: median {np.median(angles):.1f}, max {angles.max():.1f} deg'
    )


@pytest.mark.parametrize('name', sorted(PAIRS))
@pytest.mark.parametrize(
    ('ours', 'bone'), [('pelvis', 'root'), ('thorax', 'thorax'), ('head', 'head')]
)
def test_trunk_and_head_orientation_agree_up_to_a_constant(
    name: str, ours: str, bone: str
) -> None:
    markers, skeleton = pair(name)
    mine = Rotation.from_quat(markers.rotations[:, markers.skeleton.index(ours)])
    theirs = lab_turn(name) * Rotation.from_quat(
        skeleton.rotations[:, skeleton.skeleton.index(bone)]
    )
    relative = mine.inv() * theirs
    drift = np.degrees((relative.mean().inv() * relative).magnitude())
    assert drift.max() < 1.0  # measured at most 0.3 degrees
