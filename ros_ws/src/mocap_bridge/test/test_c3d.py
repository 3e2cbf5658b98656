"""Tests of the C3D marker reader (:mod:`mocap_bridge.c3d`) on the project's real C3D files."""

from __future__ import annotations

import ast
import hashlib
import os
import struct
import subprocess
import sys
from collections.abc import Callable
from functools import cache
from pathlib import Path
from typing import Any

import ezc3d
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from mocap_bridge.c3d import MARKER_SETS, SEGMENTS, read_c3d
from mocap_bridge.errors import MarkerGapError, MocapParseError
from mocap_bridge.motion import Gap, Motion, forward_kinematics, segment_directions

PACKAGE = Path(__file__).resolve().parents[1]
DATA = Path(__file__).resolve().parents[4] / 'data' / 'mocap'
MANIFEST = Path(__file__).resolve().parents[5] / 'shared' / 'mocap' / 'MANIFEST.tsv'
HDM_BD = 'hdm05/c3d/HDM_bd_rotateArmsBothBackward1Reps_001_120.C3D'
STATIC = 'vicon_plugin_gait/Static_trial.c3d'
MOVEMENT = 'vicon_plugin_gait/Movement_trial.c3d'

#: Every C3D file of the project: frames, marker set, subject prefix, markers kept.
KNOWN: dict[str, tuple[int, str, str, int]] = {
    HDM_BD: (92, 'cmu41', 'Bastian', 41),
    'hdm05/parser_sample/HDM_dg_06-03_03_120.c3d': (202, 'cmu41', 'Daniel', 41),
    'cmu_c3d/85_02.c3d': (810, 'cmu41', 'Male', 41),
    STATIC: (498, 'plugin_gait', '', 39),
    MOVEMENT: (323, 'plugin_gait', '', 39),
}
#: Every C3D file under data/mocap (a new one is read too) and the known ones.
ALL = sorted({p.relative_to(DATA).as_posix() for p in DATA.rglob('*.[cC]3[dD]')} | set(KNOWN))
STANDING = {HDM_BD: 30.0, STATIC: 35.0}  # max pelvis z tilt from vertical [deg]


@cache
def motion(rel: str) -> Motion:
    """Each real file is read once per test session (the Motion is never modified)."""
    return read_c3d(DATA / rel)


def axes(m: Motion, segment: str) -> np.ndarray:
    """``(N, 3, 3)`` world axes (columns x, y, z) of a segment."""
    return Rotation.from_quat(m.rotations[:, m.skeleton.index(segment)]).as_matrix()


def unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def angle_deg(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Angle between rows of ``a`` and ``b`` [deg] (atan2: exact near 0 and 180)."""
    a, b = unit(a), unit(b)
    return np.degrees(np.arctan2(np.linalg.norm(np.cross(a, b), axis=-1), np.sum(a * b, axis=-1)))


# ------------------------------------------------------------------------------------------
# Every real file


@pytest.mark.parametrize('rel', ALL)
def test_reads_real_file(rel: str) -> None:
    m = motion(rel)
    assert m.format == 'c3d' and m.source == str(DATA / rel)
    assert m.frames == m.info['frames'] == m.info['header_frames'] > 0
    assert m.skeleton.names == SEGMENTS
    assert all(v.shape == (m.frames, 3) for v in m.markers.values())
    if rel not in KNOWN:
        return
    frames, marker_set, prefix, count = KNOWN[rel]
    assert m.frames == frames
    assert m.rate_hz == 120.0
    assert m.info['units'] == 'mm'
    assert m.info['marker_set'] == marker_set
    assert m.info['subject_prefix'] == prefix
    assert len(m.markers) == count == m.info['markers']
    assert set(MARKER_SETS[marker_set].markers) <= set(m.markers)
    assert np.isfinite(m.values).all() and np.isfinite(m.rotations).all()
    assert m.gaps == ()  # the real files have no missing marker samples


def test_manifest_frames_and_rates_agree() -> None:
    if not MANIFEST.is_file():
        pytest.skip(f'{MANIFEST} not available')
    rows = [line.split('\t') for line in MANIFEST.read_text().splitlines()]
    header = rows[0]
    by_hash = {r[header.index('sha256')]: r for r in rows[1:] if len(r) == len(header)}
    for rel in KNOWN:
        digest = hashlib.sha256((DATA / rel).read_bytes()).hexdigest()
        row = by_hash[digest]  # the project copy is byte-identical to a manifest entry
        assert int(row[header.index('frames')]) == motion(rel).frames
        assert float(row[header.index('fps')]) == motion(rel).rate_hz


def test_hdm05_cut_file_counts_frames_from_the_data() -> None:
    m = motion(HDM_BD)
    assert m.frames == 92
    assert m.info['actual_end_field'] == 6334
    assert (m.info['first_frame'], m.info['last_frame']) == (1, 92)
    notes = ' '.join(m.info['notes'])  # type: ignore[arg-type]
    assert '6334' in notes and '92 frames' in notes


def test_parser_sample_keeps_the_file_frame_numbers() -> None:
    m = motion('hdm05/parser_sample/HDM_dg_06-03_03_120.c3d')
    assert (m.info['first_frame'], m.info['last_frame']) == (2925, 3126)


def test_unlabelled_points_and_model_outputs_are_not_markers() -> None:
    m = motion(MOVEMENT)
    assert set(m.markers) == set(MARKER_SETS['plugin_gait'].markers)
    assert m.info['unlabelled_points'] == 42 and m.info['model_output_points'] == 158
    assert m.info['analog_channels'] == 69 and m.info['analog_rate_hz'] == 1080.0
    hdm = motion(HDM_BD)
    assert hdm.info['unlabelled_points'] == 3 and '*0' not in hdm.markers
    assert set(hdm.markers) == set(MARKER_SETS['cmu41'].markers)


def test_markers_are_metres_in_the_file_frame() -> None:
    raw = ezc3d.c3d(str(DATA / HDM_BD))
    labels = raw['parameters']['POINT']['LABELS']['value']
    mm = raw['data']['points'][:3, labels.index('Bastian:LFHD')].T
    np.testing.assert_allclose(motion(HDM_BD).markers['LFHD'], mm / 1000.0)
    assert 1.5 < np.median(mm[:, 2]) / 1000.0 < 2.0  # z up: head height


# ------------------------------------------------------------------------------------------
# Segment frames


@pytest.mark.parametrize('rel', sorted(KNOWN))
def test_segment_frames_are_right_handed_and_anatomical(rel: str) -> None:
    m = motion(rel)
    mk = m.markers
    pelvis = MARKER_SETS[m.info['marker_set']].pelvis  # type: ignore[index]
    np.testing.assert_allclose(np.linalg.norm(m.rotations, axis=2), 1.0, atol=1e-12)
    for seg in SEGMENTS:
        r = axes(m, seg)
        np.testing.assert_allclose(
            r.transpose(0, 2, 1) @ r, np.tile(np.eye(3), (m.frames, 1, 1)), atol=1e-9
        )
        np.testing.assert_allclose(np.linalg.det(r), 1.0, atol=1e-9)
    lf, rf, lb, rb = (mk[n] for n in pelvis)
    # y left, x forward, z up, each from the markers named in the module docstring
    assert (angle_deg(axes(m, 'pelvis')[:, :, 1], lf + lb - rf - rb) < 1e-6).all()
    assert (np.sum(axes(m, 'pelvis')[:, :, 0] * (lf + rf - lb - rb), axis=1) > 0).all()
    neck = (mk['C7'] + mk['CLAV']) / 2
    assert (
        angle_deg(axes(m, 'thorax')[:, :, 2], neck - (mk['T10'] + mk['STRN']) / 2) < 1e-6
    ).all()
    front = mk['CLAV'] + mk['STRN'] - mk['C7'] - mk['T10']
    assert (np.sum(axes(m, 'thorax')[:, :, 0] * front, axis=1) > 0).all()
    left = mk['LFHD'] + mk['LBHD'] - mk['RFHD'] - mk['RBHD']
    assert (angle_deg(axes(m, 'head')[:, :, 1], left) < 1e-6).all()
    for s in 'LR':
        side = s.lower()
        wrist = (mk[f'{s}WRA'] + mk[f'{s}WRB']) / 2
        for seg, top, bottom in (
            ('upperarm', mk[f'{s}SHO'], mk[f'{s}ELB']),
            ('forearm', mk[f'{s}ELB'], wrist),
            ('hand', wrist, mk[f'{s}FIN']),
        ):
            name = f'{side}_{seg}'
            j = m.skeleton.index(name)
            # the length axis is -z, from the proximal to the distal joint
            assert (angle_deg(-axes(m, name)[:, :, 2], bottom - top) < 1e-6).all()
            assert (angle_deg(segment_directions(m, name), bottom - top) < 1e-6).all()
            np.testing.assert_allclose(m.positions[:, j], top, atol=1e-12)
        bar = (1.0 if s == 'L' else -1.0) * (mk[f'{s}WRA'] - mk[f'{s}WRB'])
        assert (np.sum(axes(m, f'{side}_forearm')[:, :, 1] * bar, axis=1) > 0).all()


@pytest.mark.parametrize('rel', sorted(STANDING))
def test_pelvis_is_upright_when_standing(rel: str) -> None:
    # Plug-in Gait's own pelvis (PELO..PELP in the file) is tilted as much: the ASIS-PSIS plane
    # of this subject leans 31 degrees (see test_plugin_gait_model_segments_agree).
    tilt = angle_deg(axes(motion(rel), 'pelvis')[:, :, 2], np.array([0.0, 0.0, 1.0]))
    assert tilt.max() < STANDING[rel]


@pytest.mark.parametrize('rel', sorted(KNOWN))
def test_segment_lengths_are_plausible(rel: str) -> None:
    m = motion(rel)
    sk = m.skeleton

    def length(seg: str) -> float:
        return float(np.linalg.norm(sk.ends[sk.index(seg)]))

    for side in 'lr':
        assert 0.2 < length(f'{side}_upperarm') < 0.4
        assert 0.18 < length(f'{side}_forearm') < 0.35
        assert 0.03 < length(f'{side}_hand') < 0.2
        # a child starts at its parent's tip: the offset is the parent's end
        for parent, child in (('upperarm', 'forearm'), ('forearm', 'hand')):
            np.testing.assert_allclose(
                sk.offsets[sk.index(f'{side}_{child}')],
                sk.ends[sk.index(f'{side}_{parent}')],
                atol=1e-12,
            )
    assert 0.1 < length('thorax') < 0.3  # lower thorax to neck
    assert 0.05 < length('head') < 0.15  # head centre to forehead
    assert 0.1 < length('pelvis') < 0.45  # pelvis centre to lower thorax
    shoulders = sk.offsets[sk.index('l_upperarm')] - sk.offsets[sk.index('r_upperarm')]
    assert 0.25 < shoulders[1] < 0.5  # left shoulder on +y of the thorax
    np.testing.assert_array_equal(sk.offsets[0], 0.0)
    np.testing.assert_array_equal(sk.rest_rotations, np.tile([0.0, 0.0, 0.0, 1.0], (9, 1)))


@pytest.mark.parametrize('rel', sorted(KNOWN))
def test_forward_kinematics_reproduces_the_marker_frames(rel: str) -> None:
    m = motion(rel)
    assert m.skeleton.channels[0] == ('tx', 'ty', 'tz', 'rz', 'ry', 'rx')
    assert all(c == ('rz', 'ry', 'rx') for c in m.skeleton.channels[1:])
    positions, quats = forward_kinematics(m.skeleton, m.values)
    dots = np.abs(np.sum(quats * m.rotations, axis=2))  # sign-aware
    assert (1.0 - dots).max() < 1e-9
    np.testing.assert_allclose(positions[:, 0], m.positions[:, 0], atol=1e-12)
    err = np.linalg.norm(positions - m.positions, axis=2)
    # joint centres from surface markers slide in the parent frame (shoulder girdle, spine)
    assert np.median(err, axis=0).max() < 0.07
    # angles are continuous: no step near a whole (or half) turn between frames at 120 Hz
    assert np.abs(np.diff(m.values[:, 3:], axis=0)).max() < 1.2


def test_plugin_gait_model_segments_agree() -> None:
    """Vicon's own Plug-in Gait segment axes (``PELO PELA PELL PELP`` ...) stored in the file."""
    raw = ezc3d.c3d(str(DATA / STATIC))
    labels = raw['parameters']['POINT']['LABELS']['value']
    pts = raw['data']['points'][:3]
    m = motion(STATIC)

    def pig(stem: str, axis: str) -> np.ndarray:
        return (pts[:, labels.index(stem + axis)] - pts[:, labels.index(stem + 'O')]).T

    def worst(seg: str, col: int, vec: np.ndarray) -> float:
        return float(angle_deg(axes(m, seg)[:, :, col], vec).max())

    for col, axis in enumerate('ALP'):  # anterior, left, proximal
        assert worst('pelvis', col, pig('PEL', axis)) < 5.0
        assert worst('head', col, pig('HED', axis)) < 5.0
    assert worst('thorax', 0, pig('TRX', 'A')) < 5.0  # Plug-in Gait's thorax z points down
    assert worst('thorax', 2, -pig('TRX', 'P')) < 5.0
    for seg, stem in (('upperarm', 'HU'), ('forearm', 'RA'), ('hand', 'HN')):
        for s in 'LR':
            assert worst(f'{s.lower()}_{seg}', 2, pig(s + stem, 'P')) < 15.0


# ------------------------------------------------------------------------------------------
# Gaps


def write_copy(tmp_path: Path, name: str, edit: Callable[[Any, list[str]], None]) -> Path:
    """A copy of the HDM05 cut file written by ezc3d after ``edit(c3d, labels)``."""
    c3d = ezc3d.c3d(str(DATA / HDM_BD))
    edit(c3d, list(c3d['parameters']['POINT']['LABELS']['value']))
    out = tmp_path / name
    c3d.write(str(out))
    return out


def blank(c3d: Any, labels: list[str], marker: str, frames: slice, value: float) -> None:
    points = c3d['data']['points']
    points[:3, labels.index(f'Bastian:{marker}'), frames] = value
    c3d['data']['points'] = points


def set_residual(c3d: Any, labels: list[str], marker: str, frames: slice) -> None:
    meta = c3d['data']['meta_points']
    residuals = meta['residuals'].copy()
    residuals[0, labels.index(f'Bastian:{marker}'), frames] = -1.0
    c3d['data']['meta_points'] = {'residuals': residuals, 'camera_masks': meta['camera_masks']}


@pytest.fixture(scope='module')
def gappy(tmp_path_factory: pytest.TempPathFactory) -> Path:
    def edit(c3d: Any, labels: list[str]) -> None:
        blank(c3d, labels, 'LELB', slice(20, 25), 0.0)  # 5 frames of zeros
        blank(c3d, labels, 'LWRA', slice(50, 58), np.nan)  # 8 frames of NaN
        blank(c3d, labels, 'RELB', slice(30, 60), 0.0)  # 30 frames: longer than 0.1 s
        blank(c3d, labels, 'RFIN', slice(0, 3), np.nan)  # at the start: nothing before it
        blank(c3d, labels, 'LKNE', slice(None), np.nan)  # a marker no segment needs, all gone
        set_residual(c3d, labels, 'LFIN', slice(70, 73))  # C3D's own "invalid" flag

    return write_copy(tmp_path_factory.mktemp('c3d'), 'gappy.c3d', edit)


def test_gaps_are_found_filled_and_reported(gappy: Path) -> None:
    m = read_c3d(gappy)
    assert set(m.gaps) == {
        Gap('LELB', 20, 24, True),
        Gap('LWRA', 50, 57, True),
        Gap('LFIN', 70, 72, True),
        Gap('RELB', 30, 59, False),
        Gap('RFIN', 0, 2, False),
        Gap('LKNE', 0, 91, False),
    }
    assert m.info['max_gap_frames'] == 12
    original = motion(HDM_BD).markers
    for name, frames in (
        ('LELB', slice(20, 25)),
        ('LWRA', slice(50, 58)),
        ('LFIN', slice(70, 73)),
    ):
        err = np.linalg.norm(m.markers[name][frames] - original[name][frames], axis=1)
        assert err.max() < 0.005, (name, err)  # measured: 0.8, 3.7 and 0.1 mm
        np.testing.assert_array_equal(m.markers[name][:15], original[name][:15])
    assert np.isnan(m.markers['RELB'][30:60]).all() and np.isfinite(m.markers['RELB'][:30]).all()
    assert np.isnan(m.markers['LKNE']).all()


def test_unfilled_gaps_leave_dependent_segments_undefined(gappy: Path) -> None:
    m = read_c3d(gappy)
    sk = m.skeleton
    gap = np.zeros(m.frames, dtype=bool)
    gap[30:60] = True
    start = np.zeros(m.frames, dtype=bool)
    start[:3] = True
    for seg in ('r_upperarm', 'r_forearm'):  # need RELB
        j = sk.index(seg)
        assert np.isnan(m.rotations[gap, j]).all() and np.isfinite(m.rotations[~gap, j]).all()
        assert np.isnan(m.positions[gap, j]).all()
    r_hand = sk.index('r_hand')  # needs RFIN; its parent r_forearm needs RELB
    assert np.isnan(m.rotations[start, r_hand]).all()
    assert np.isfinite(m.rotations[~start, r_hand]).all()
    col = {name: k for k, name in enumerate(sk.channel_names)}
    for seg, bad in (('r_upperarm', gap), ('r_forearm', gap), ('r_hand', gap | start)):
        values = m.values[:, col[f'{seg}_rz']]
        assert np.isnan(values[bad]).all() and np.isfinite(values[~bad]).all()
    for seg in ('pelvis', 'thorax', 'head', 'l_upperarm', 'l_forearm', 'l_hand'):
        assert np.isfinite(m.rotations[:, sk.index(seg)]).all()
    ok = np.isfinite(m.values).all(axis=1)
    assert ok.sum() == m.frames - 33
    _, quats = forward_kinematics(sk, m.values[ok])  # (it cannot take NaN values)
    assert (1.0 - np.abs(np.sum(quats * m.rotations[ok], axis=2))).max() < 1e-9
    assert m.info['gaps_unfilled'] == 3 and m.info['gaps_filled'] == 3


def test_max_gap_sets_what_is_filled(gappy: Path) -> None:
    longer = read_c3d(gappy, max_gap_s=0.5)
    assert Gap('RELB', 30, 59, True) in longer.gaps
    assert np.isfinite(longer.rotations[:, longer.skeleton.index('r_forearm')]).all()
    assert Gap('RFIN', 0, 2, False) in longer.gaps  # the start is never extrapolated
    none = read_c3d(gappy, max_gap_s=0.0)
    assert not any(g.filled for g in none.gaps)
    with pytest.raises(ValueError, match='max_gap_s'):
        read_c3d(gappy, max_gap_s=-1.0)


def test_needed_marker_removed_entirely(tmp_path: Path) -> None:
    def remove(c3d: Any, labels: list[str]) -> None:
        keep = [k for k, label in enumerate(labels) if label != 'Bastian:LELB']
        meta = c3d['data']['meta_points']
        c3d['data']['points'] = c3d['data']['points'][:, keep]
        c3d['data']['meta_points'] = {k: v[:, keep] for k, v in meta.items()}
        c3d['parameters']['POINT']['LABELS']['value'] = [labels[k] for k in keep]

    path = write_copy(tmp_path, 'no_lelb.c3d', remove)
    with pytest.raises(MarkerGapError, match='LELB') as err:
        read_c3d(path)
    assert str(path) in str(err.value) and err.value.where == 'marker LELB'


def test_needed_marker_missing_on_every_frame(tmp_path: Path) -> None:
    path = write_copy(
        tmp_path, 'no_strn.c3d', lambda c, lab: blank(c, lab, 'STRN', slice(None), 0.0)
    )
    with pytest.raises(MarkerGapError, match='STRN.*all 92 frames') as err:
        read_c3d(path)
    assert str(path) in str(err.value)


def test_marker_set_can_be_forced_or_is_missing(tmp_path: Path) -> None:
    with pytest.raises(MarkerGapError, match='LASI'):
        read_c3d(DATA / HDM_BD, marker_set='plugin_gait')
    with pytest.raises(ValueError, match='marker_set'):
        read_c3d(DATA / HDM_BD, marker_set='vicon99')

    def rename(c3d: Any, labels: list[str]) -> None:
        c3d['parameters']['POINT']['LABELS']['value'] = [f'X{k}' for k in range(len(labels))]

    with pytest.raises(MarkerGapError, match='pelvis markers'):
        read_c3d(write_copy(tmp_path, 'unknown_set.c3d', rename))


# ------------------------------------------------------------------------------------------
# Malformed files


def records(data: bytes) -> dict[tuple[str, str], tuple[int, int]]:
    """``(group, parameter) -> (record start, data start)`` of a little-endian C3D file."""
    start = (data[0] - 1) * 512
    pos, groups, params = start + 4, {}, []
    while True:
        name_len, group = struct.unpack_from('bb', data, pos)
        if name_len == 0:
            break
        name = data[pos + 2 : pos + 2 + abs(name_len)].decode()
        at = pos + 2 + abs(name_len)
        step = struct.unpack_from('<h', data, at)[0]
        if group < 0:
            groups[-group] = name
        else:
            params.append((group, name, pos, at + 4 + data[at + 3]))
        if step == 0:
            break
        pos = at + step
    return {(groups[g], n): (p, d) for g, n, p, d in params}


def patched(tmp_path: Path, name: str, data: bytes, changes: dict[int, int]) -> Path:
    out = bytearray(data)
    for offset, value in changes.items():
        out[offset] = value
    path = tmp_path / name
    path.write_bytes(bytes(out))
    return path


def assert_parse_error(path: Path, match: str | None = None) -> MocapParseError:
    with pytest.raises(MocapParseError, match=match) as err:
        read_c3d(path)
    assert str(path) in str(err.value)
    return err.value


FRAME_BYTES = 44 * 4 * 4  # HDM05 cut file: 44 float points (x, y, z, residual word)


@pytest.mark.parametrize(
    ('cut', 'match'),
    [
        (0, 'shorter than the header'),
        (100, 'shorter than the header'),
        (511, 'shorter than the header'),
        (512, 'parameter section'),
        (700, None),
        (3000, None),
        (4608, 'no frames.*declares 92'),
        (4608 + 10 * FRAME_BYTES, 'truncated.*declares 92.*10 complete frames'),
        (4608 + 10 * FRAME_BYTES + 100, 'truncated.*10 complete frames'),
        (69376 - 1, 'truncated.*91 complete frames'),
    ],
)
def test_truncated_file(tmp_path: Path, cut: int, match: str | None) -> None:
    data = (DATA / HDM_BD).read_bytes()
    assert len(data) == 4608 + 92 * FRAME_BYTES
    path = tmp_path / 'cut.c3d'
    path.write_bytes(data[:cut])
    assert_parse_error(path, match)


def test_not_a_c3d_file(tmp_path: Path) -> None:
    text = tmp_path / 'text.c3d'
    text.write_text('this is not a motion capture file\n' * 40)
    assert_parse_error(text, 'not a C3D file')
    amc = tmp_path / 'motion.c3d'
    amc.write_bytes((DATA / 'hdm05/parser_sample/HDM_dg_06-03_03_120.amc').read_bytes())
    assert_parse_error(amc, 'not a C3D file')
    noise = tmp_path / 'noise.c3d'
    noise.write_bytes(bytes([0x02, 0x50]) + np.random.default_rng(7).bytes(8000))
    assert_parse_error(noise)
    with pytest.raises(MocapParseError, match='cannot read'):
        read_c3d(tmp_path / 'absent.c3d')


def test_zero_frame_file(tmp_path: Path) -> None:
    def empty(c3d: Any, labels: list[str]) -> None:
        meta = c3d['data']['meta_points']
        c3d['data']['points'] = c3d['data']['points'][:, :, :0]
        c3d['data']['meta_points'] = {k: v[:, :, :0] for k, v in meta.items()}
        c3d['data']['analogs'] = c3d['data']['analogs'][:, :, :0]
        del c3d['data']['rotations']

    assert_parse_error(write_copy(tmp_path, 'empty.c3d', empty), 'no frames')


def rate_patched(tmp_path: Path, rate: float, header: bool) -> Path:
    """A copy whose POINT:RATE (and the header's rate if ``header``) is ``rate`` [Hz].

    ezc3d's writer aborts the process on a rate of 0, so a marked rate is written and patched.
    """

    def marked(c3d: Any, labels: list[str]) -> None:
        c3d['parameters']['POINT']['RATE']['value'] = np.array([123.456])

    data = write_copy(tmp_path, 'marked.c3d', marked).read_bytes()
    mark, new = struct.pack('<f', 123.456), struct.pack('<f', rate)
    changes: dict[int, int] = {}
    at = data.find(mark, 0 if header else 512)
    while at >= 0:
        changes.update({at + k: new[k] for k in range(4)})
        at = data.find(mark, at + 4)
    return patched(tmp_path, 'rate.c3d', data, changes)


@pytest.mark.parametrize(('rate', 'header'), [(-5.0, False), (0.0, True), (-5.0, True)])
def test_rate_not_positive(tmp_path: Path, rate: float, header: bool) -> None:
    err = assert_parse_error(rate_patched(tmp_path, rate, header), 'must be > 0')
    assert err.where in ('POINT:RATE', 'header')


def test_zero_point_rate_parameter_takes_the_header_rate(tmp_path: Path) -> None:
    # ezc3d replaces a POINT:RATE of 0 by the header's rate when it reads the file
    assert read_c3d(rate_patched(tmp_path, 0.0, False)).rate_hz == pytest.approx(123.456)


def test_unknown_units(tmp_path: Path) -> None:
    def furlongs(c3d: Any, labels: list[str]) -> None:
        c3d['parameters']['POINT']['UNITS']['value'] = ['fur']

    assert_parse_error(write_copy(tmp_path, 'units.c3d', furlongs), "unknown length unit 'fur'")


def corruptions() -> list[tuple[str, str, int, int]]:
    """Single-byte faults that crashed ezc3d 1.7.2 (segfault) before the structure check.

    ``(file, description, offset, new byte)``; offsets are found from the record structure.
    """
    hdm = (DATA / HDM_BD).read_bytes()
    static = (DATA / STATIC).read_bytes()
    labels, _ = records(hdm)[('POINT', 'LABELS')]
    rate, rate_data = records(hdm)[('POINT', 'RATE')]
    units, _ = records(hdm)[('POINT', 'UNITS')]
    scale, _ = records(static)[('ANALOG', 'SCALE')]
    offset, _ = records(static)[('ANALOG', 'OFFSET')]
    return [
        (HDM_BD, 'POINT:LABELS becomes group -4 (id taken)', labels + 1, 252),
        (HDM_BD, 'POINT:LABELS group id -128', labels + 1, 128),
        (HDM_BD, 'POINT:LABELS becomes a group with a 255-byte description', labels + 1, 204),
        (HDM_BD, 'POINT:UNITS becomes a group, description length 255', units + 1, 256 - 9),
        (HDM_BD, 'POINT:RATE scalar becomes characters', rate_data - 2, 255),
        (STATIC, 'ANALOG:SCALE renamed', scale + 2, ord('b')),
        (STATIC, 'ANALOG:OFFSET renamed', offset + 2, ord('b')),
    ]


def refuse_corruptions(workdir: str) -> None:
    """Every fault of :func:`corruptions` is refused as a corrupt parameter section.

    Run in a child process by :func:`test_corruptions_that_crash_ezc3d_are_refused`: should
    the check ever let one through, ezc3d would take the process down with it.
    """
    for rel, what, offset, value in corruptions():
        path = patched(Path(workdir), 'corrupt.c3d', (DATA / rel).read_bytes(), {offset: value})
        try:
            read_c3d(path)
        except MocapParseError as exc:
            assert exc.where == 'parameter section' and 'corrupt' in exc.detail, (what, exc)
        else:
            raise AssertionError(f'{what}: read without error')
        print('refused:', what)


def in_child(function: str, *args: object) -> subprocess.CompletedProcess[str]:
    """Run ``function(*args)`` of this module in a fresh Python; fail on a non-zero exit."""
    plain = tuple(str(a) if isinstance(a, Path) else a for a in args)
    code = f'import runpy; runpy.run_path({str(Path(__file__))!r})[{function!r}](*{plain!r})'

    path = os.pathsep.join([str(PACKAGE), os.environ.get('PYTHONPATH', '')])
    done = subprocess.run(
        [sys.executable, '-c', code],
        env=dict(os.environ, PYTHONPATH=path),
        capture_output=True,
        text=True,
        timeout=240,
    )
    assert done.returncode == 0, (
        f'{function}: child exit {done.returncode} (negative: killed by that signal)\n'
        f'{done.stdout[-3000:]}\n{done.stderr[-3000:]}'
    )
    return done


def test_corruptions_that_crash_ezc3d_are_refused(tmp_path: Path) -> None:
    done = in_child('refuse_corruptions', tmp_path)
    assert done.stdout.count('refused:') == len(corruptions())


def fuzz_mutations(workdir: str, examples: int) -> None:
    """Byte mutations and cuts of a real file raise nothing but MocapParseError.

    Run in a child process by :func:`test_fuzz_byte_mutations` so that a crash of the C++
    reader fails that test instead of killing pytest. Prints ``outcomes {...}``: how many
    examples read, and how many raised MocapParseError at each place.
    """
    data = (DATA / HDM_BD).read_bytes()
    outcomes: dict[str, int] = {}
    offsets = st.integers(0, 5119) | st.integers(0, len(data) - 1)  # header and parameters
    path = Path(workdir) / 'fuzz.c3d'

    @settings(
        max_examples=examples,
        deadline=None,
        derandomize=True,
        database=None,
        suppress_health_check=list(HealthCheck),
    )
    @given(
        st.lists(st.tuples(offsets, st.integers(0, 255)), min_size=1, max_size=8),
        st.none() | st.integers(0, len(data)),
    )
    def check(changes: list[tuple[int, int]], cut: int | None) -> None:
        out = bytearray(data)
        for offset, value in changes:
            out[offset] = value
        path.write_bytes(bytes(out[:cut]))
        try:
            read_c3d(path)
            kind = 'read'
        except MocapParseError as exc:
            assert str(path) in str(exc)
            kind = exc.where
        outcomes[kind] = outcomes.get(kind, 0) + 1

    check()
    print('outcomes', outcomes)


def test_fuzz_byte_mutations(tmp_path: Path) -> None:
    done = in_child('fuzz_mutations', tmp_path, 400)
    outcomes = ast.literal_eval(done.stdout.split('outcomes', 1)[1].strip().splitlines()[0])
    assert outcomes['read'] > 0 and sum(outcomes.values()) > outcomes['read']
