"""Tests of the ASF/AMC reader (mocap_bridge.asf_amc)."""

from __future__ import annotations

import csv
import shutil
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation
from text_fuzzing import FUZZ_SETTINGS, MUTATION, mutate_bytes

from mocap_bridge import motion
from mocap_bridge.asf_amc import AsfSkeleton, find_asf, read_amc, read_asf
from mocap_bridge.errors import MocapParseError
from mocap_bridge.motion import Y_UP_TO_Z_UP, segment_directions

HERE = Path(__file__).resolve().parent
PROJECT = HERE.parents[3]
HDM05 = PROJECT / 'data' / 'mocap' / 'hdm05'
MANIFEST = PROJECT.parent / 'shared' / 'mocap' / 'MANIFEST.tsv'
AMC_BD = HDM05 / 'amc/rotateArmsBothBackward1Reps/HDM_bd_rotateArmsBothBackward1Reps_001_120.amc'
ASF_BD = HDM05 / 'asf/HDM_bd.asf'
C3D_BD = HDM05 / 'c3d/HDM_bd_rotateArmsBothBackward1Reps_001_120.C3D'
SAMPLE = HDM05 / 'parser_sample'
UNIT = 0.0254 / 0.45  # metres per HDM05/CMU ASF length unit
AMC_FILES = sorted(HDM05.rglob('*.amc'))


def manifest_frames() -> dict[str, int]:
    """Frame counts by path relative to shared/mocap (empty when the manifest is absent)."""
    if not MANIFEST.is_file():
        return {}
    with MANIFEST.open(newline='') as fh:
        rows = csv.DictReader(fh, delimiter='\t')
        return {row['path']: int(row['frames']) for row in rows if row['frames']}


@pytest.fixture(scope='module')
def asf_bd() -> AsfSkeleton:
    return read_asf(ASF_BD)


# --------------------------------------------------------------------------- real data


def test_every_hdm05_amc_reads() -> None:
    assert len(AMC_FILES) >= 40
    frames = manifest_frames()
    checked = 0
    skeletons: dict[Path, AsfSkeleton] = {}
    for path in AMC_FILES:
        asf_path = find_asf(path)
        asf = skeletons.setdefault(asf_path, read_asf(asf_path))
        m = read_amc(path, asf)
        assert m.format == 'amc' and m.rate_hz == 120.0
        assert m.info['rate_source'] == "file name suffix '_120'"
        assert m.info['angle_unit'] == 'deg'
        assert len(m.skeleton.names) == 31
        key = 'hdm05/' + path.relative_to(HDM05).as_posix()
        if frames:
            assert m.frames == frames[key], key
            checked += 1
        assert np.all(np.isfinite(m.values)) and np.all(np.isfinite(m.positions))
        z = {s: m.positions[:, m.skeleton.index(s), 2] for s in ('root', 'head', 'ltoes', 'rtoes')}
        assert 0.8 < np.median(z['root']) < 1.15, key
        assert np.all(z['head'] > z['root'] + 0.3), key  # z is up
        assert np.all(z['root'] > np.minimum(z['ltoes'], z['rtoes']) + 0.5), key
    assert checked == len(AMC_FILES) or not frames


def test_known_frame_counts() -> None:
    m = read_amc(AMC_BD)  # the ASF is found by name (hdm05/asf/HDM_bd.asf)
    assert (m.frames, m.rate_hz) == (92, 120.0)
    assert Path(str(m.info['asf'])) == ASF_BD.resolve()
    sample = read_amc(SAMPLE / 'HDM_dg_06-03_03_120.amc')
    assert sample.frames == 202
    assert Path(str(sample.info['asf'])) == (SAMPLE / 'HDM_dg.asf').resolve()


def test_asf_units_and_rest_pose(asf_bd: AsfSkeleton) -> None:
    assert asf_bd.length_unit_m == pytest.approx(UNIT)
    assert asf_bd.angle_unit == 'deg' and asf_bd.mass == 1.0
    sk = asf_bd.skeleton
    assert sk.names[0] == 'root' and len(sk.names) == 31
    hum = asf_bd.bone('lhumerus')
    assert hum.length == pytest.approx(4.83125 * UNIT)
    assert hum.dofs == ('rx', 'ry', 'rz')
    assert len(hum.limits) == 3
    assert asf_bd.bone('lfemur').limits[0] == pytest.approx(np.radians([-160.0, 20.0]))
    assert sk.channels[0] == ('tx', 'ty', 'tz', 'rz', 'ry', 'rx')
    assert sk.channels[sk.index('lfoot')] == ('rz', 'rx')
    assert sk.channels[sk.index('lhipjoint')] == ()
    np.testing.assert_allclose(sk.world_rotation, Y_UP_TO_Z_UP.as_quat())
    # At rest each bone points along its ASF direction and starts at its parent's end.
    zeros = np.zeros((1, len(sk.channel_names)))
    rest = motion.motion_from_values('rest', 'amc', 120.0, sk, zeros)
    for j, bone in enumerate(asf_bd.bones[1:], start=1):
        tip = bone.direction * bone.length
        got = Rotation.from_quat(rest.rotations[0, j]).apply(sk.ends[j])
        np.testing.assert_allclose(got, Y_UP_TO_Z_UP.apply(tip), atol=1e-12)
        parent = sk.parents[j]
        start = rest.positions[0, parent]
        if parent > 0:
            pb = asf_bd.bones[parent]
            start = start + Y_UP_TO_Z_UP.apply(pb.direction * pb.length)
        np.testing.assert_allclose(rest.positions[0, j], start, atol=1e-12)


SMALL_ASF = """# a two-bone test skeleton
:version 1.10
:name test
:units
  mass 2.0
  length 0.45
  angle deg
:documentation
  made for the tests
:root
   order TX TY TZ RX RY RZ
   axis XYZ
   position 0 0 0
   orientation 0 0 0
:bonedata
  begin
     id 1
     name upper
     direction 0 1 0
     length 4.5
     axis 10 20 30 XYZ
    dof rx ry rz
    limits (-180.0 180.0)
           (-90 90)
           (-inf inf)
  end
  begin
     id 2
     name lower
     direction 1 0 0
     length 9
     axis -40 25 70 ZXY
    dof rz tx
  end
:hierarchy
  begin
    root upper
    upper lower
  end
"""

SMALL_AMC = """:FULLY-SPECIFIED
:DEGREES
1
root 45 9 -4.5 5 -10 90
upper 10 20 30
lower 15 4.5
2
lower 0 0
upper 0 0 0
root 0 0 0 0 0 0
"""


def test_conventions_on_a_small_skeleton(tmp_path: Path) -> None:
    asf_path = tmp_path / 'test.asf'
    asf_path.write_text(SMALL_ASF)
    amc_path = tmp_path / 'test_01.amc'
    amc_path.write_text(SMALL_AMC)
    asf = read_asf(asf_path)
    assert asf.mass == 2.0 and asf.info['name'] == 'test'
    assert asf.bone('upper').limits[2] == (-np.inf, np.inf)
    m = read_amc(amc_path, asf)
    assert str(m.info['rate_source']).startswith('default 120')
    sk = m.skeleton
    assert sk.channels == (('tx', 'ty', 'tz', 'rz', 'ry', 'rx'), ('rz', 'ry', 'rx'), ('tx', 'rz'))
    y_up = Y_UP_TO_Z_UP

    def fixed(order: str, angles: list[float]) -> Rotation:
        return Rotation.from_euler(order.lower(), angles, degrees=True)

    c_upper = fixed('XYZ', [10, 20, 30])  # axis: C = Rz(c)·Ry(b)·Rx(a)
    c_lower = fixed('ZXY', [-40, 25, 70])  # letters in application order (fixed axes)
    root_rot = fixed('XYZ', [5, -10, 90])  # AMC dof rx ry rz: M = Rz·Ry·Rx
    root_pos = np.array([45, 9, -4.5]) * UNIT
    upper = root_rot * c_upper * fixed('XYZ', [10, 20, 30])  # frame = C·M in ASF world
    upper_tip = root_pos + upper.apply(c_upper.inv().apply([0, 4.5 * UNIT, 0]))
    lower_base = upper * c_upper.inv() * c_lower
    lower_origin = upper_tip + lower_base.apply([4.5 * UNIT, 0, 0])  # tx along C_lower x
    lower = lower_base * fixed('Z', [15])
    np.testing.assert_allclose(m.positions[0, 0], y_up.apply(root_pos), atol=1e-12)
    np.testing.assert_allclose(m.positions[0, 2], y_up.apply(lower_origin), atol=1e-12)
    for j, rot in ((0, root_rot), (1, upper), (2, lower)):
        diff = Rotation.from_quat(m.rotations[0, j]).inv() * y_up * rot
        assert diff.magnitude() < 1e-12
    # Frame 2 (bones in another order): all zero, the rest pose.
    rest = motion.forward_kinematics(sk, np.zeros((1, m.values.shape[1])))
    np.testing.assert_allclose(m.positions[1], rest[0][0], atol=1e-12)


def test_root_position_and_orientation(tmp_path: Path) -> None:
    asf_path = tmp_path / 'turned.asf'
    asf_path.write_text(
        SMALL_ASF.replace('position 0 0 0', 'position 4.5 9 0').replace(
            'orientation 0 0 0', 'orientation 0 90 0'
        )
    )
    amc_path = tmp_path / 'turned.amc'
    amc_path.write_text(':DEGREES\n1\nroot 4.5 9 0 0 0 0\nupper 0 0 0\nlower 0 0\n'
                        '2\nroot 9 9 9 0 0 0\nupper 0 0 0\nlower 0 0\n')  # fmt: skip
    m = read_amc(amc_path, asf_path)
    np.testing.assert_allclose(m.values[0], 0.0, atol=1e-12)  # AMC root = position: rest
    np.testing.assert_allclose(m.positions[1, 0], Y_UP_TO_Z_UP.apply([9 * UNIT] * 3))
    turned = Rotation.from_quat(m.rotations[1, 0]).inv() * Y_UP_TO_Z_UP
    assert turned.magnitude() == pytest.approx(np.pi / 2)


def test_radians_when_no_degrees_keyword(tmp_path: Path) -> None:
    (tmp_path / 'test.asf').write_text(SMALL_ASF)
    for text, unit in (('', 'rad'), (':RADIANS\n', 'rad'), (':DEGREES\n', 'deg')):
        amc = tmp_path / 'test_1.amc'
        amc.write_text(text + '1\nroot 0 0 0 0 0 0.5\nupper 0 0 0\nlower 0 0\n')
        m = read_amc(amc)
        assert m.info['angle_unit'] == unit
        expected = 0.5 if unit == 'rad' else np.radians(0.5)
        assert m.values[0, 3] == pytest.approx(expected)  # root rz


def markers(path: Path) -> Callable[[str], np.ndarray]:
    ezc3d = pytest.importorskip('ezc3d')
    c3d = ezc3d.c3d(str(path))
    points = c3d['data']['points'][:3] / 1000.0
    labels = [s.split(':')[-1] for s in c3d['parameters']['POINT']['LABELS']['value']]
    # The Vicon (C3D) lab frame is the model's world: no rotation between them.
    return lambda name: np.asarray(points[:, labels.index(name)].T)


def angles_deg(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    a = a / np.linalg.norm(a, axis=1, keepdims=True)
    b = b / np.linalg.norm(b, axis=1, keepdims=True)
    return np.asarray(np.degrees(np.arccos(np.clip((a * b).sum(axis=1), -1.0, 1.0))))


@pytest.mark.parametrize(
    ('c3d', 'amc', 'limit_deg'),
    [(C3D_BD, AMC_BD, 15.0),
     (SAMPLE / 'HDM_dg_06-03_03_120.c3d', SAMPLE / 'HDM_dg_06-03_03_120.amc', 20.0)],
)  # fmt: skip
def test_conventions_agree_with_the_markers(c3d: Path, amc: Path, limit_deg: float) -> None:
    marker = markers(c3d)
    m = read_amc(amc)
    n = m.frames
    assert marker('LELB').shape == (n, 3)

    def wrist(side: str) -> np.ndarray:
        return np.asarray((marker(f'{side}WRA') + marker(f'{side}WRB')) / 2)

    pairs = {
        'lhumerus': marker('LELB') - marker('LSHO'),
        'rhumerus': marker('RELB') - marker('RSHO'),
        'lradius': wrist('L') - marker('LELB'),
        'rradius': wrist('R') - marker('RELB'),
        'ltibia': marker('LANK') - marker('LKNE'),
        'rtibia': marker('RANK') - marker('RKNE'),
        'lfemur': marker('LKNE') - (marker('LFWT') + marker('LBWT')) / 2,
    }
    for segment, vector in pairs.items():
        err = angles_deg(segment_directions(m, segment), vector)
        assert np.median(err) < limit_deg, (segment, np.median(err))
        assert np.max(err) < limit_deg + 10.0, (segment, np.max(err))
    pelvis = sum(marker(k) for k in ('LFWT', 'RFWT', 'LBWT', 'RBWT')) / 4
    offset = m.positions[:, 0] - pelvis
    assert np.all(np.std(offset, axis=0) < 0.01)  # the root follows the pelvis markers
    assert np.linalg.norm(offset.mean(axis=0)) < 0.05


# --------------------------------------------------------------------------- file handling


def test_line_endings_and_whitespace(tmp_path: Path, asf_bd: AsfSkeleton) -> None:
    ref = read_amc(AMC_BD, asf_bd)
    text = AMC_BD.read_bytes().decode('latin-1').replace('\r\n', '\n')
    for name, variant in (
        ('lf', text),
        ('crlf', text.replace('\n', '\r\n')),
        ('tabs', text.replace(' ', '\t ').replace('\n', '  \n')),
    ):
        path = tmp_path / f'{name}.amc'
        path.write_bytes(variant.encode('latin-1'))
        np.testing.assert_array_equal(read_amc(path, asf_bd).values, ref.values)


def test_bones_in_any_order(tmp_path: Path, asf_bd: AsfSkeleton) -> None:
    lines = AMC_BD.read_bytes().decode('latin-1').split('\n')
    body = lines[3:]
    period = 30
    for f in range(0, len(body) - period, period * 3):  # reverse the bones of some frames
        body[f + 1 : f + period] = body[f + 1 : f + period][::-1]
    path = tmp_path / 'shuffled.amc'
    path.write_bytes('\n'.join(lines[:3] + body).encode('latin-1'))
    np.testing.assert_array_equal(read_amc(path, asf_bd).values, read_amc(AMC_BD, asf_bd).values)


@pytest.mark.parametrize(
    ('name', 'rate', 'source'),
    [('HDM_bd_walk_001_120.amc', 120.0, "file name suffix '_120'"),
     ('walk_60.amc', 60.0, "file name suffix '_60'"),
     ('26_03.amc', 120.0, 'default 120 Hz'),
     ('60_12.amc', 120.0, 'default 120 Hz'),
     ('take_07.amc', 120.0, 'default 120 Hz'),
     ('take_12345.amc', 120.0, 'default 120 Hz')],
)  # fmt: skip
def test_rate_from_the_file_name(
    tmp_path: Path, asf_bd: AsfSkeleton, name: str, rate: float, source: str
) -> None:
    path = tmp_path / name
    shutil.copy(AMC_BD, path)
    m = read_amc(path, asf_bd)
    assert m.rate_hz == rate
    assert str(m.info['rate_source']).startswith(source)
    given = read_amc(path, asf_bd, rate_hz=100.0)
    assert given.rate_hz == 100.0 and given.info['rate_source'] == 'given'


def test_find_asf(tmp_path: Path) -> None:
    cmu = tmp_path / 'cmu'
    (cmu / 'asf').mkdir(parents=True)
    (cmu / 'asf' / '26.asf').write_text(SMALL_ASF)
    deep = cmu / 'subjects' / '26' / 'takes'
    deep.mkdir(parents=True)
    amc = deep / '26_03.amc'
    amc.write_text('1\n')
    assert find_asf(amc) == (cmu / 'asf' / '26.asf').resolve()
    # A nearer one wins; the extension may be upper case.
    (deep.parent / '26.ASF').write_text(SMALL_ASF)
    assert find_asf(amc) == (deep.parent / '26.ASF').resolve()

    hdm = tmp_path / 'hdm05'
    (hdm / 'asf').mkdir(parents=True)
    (hdm / 'asf' / 'HDM_bd.asf').write_text(SMALL_ASF)
    (hdm / 'asf' / 'HDM_bk.asf').write_text(SMALL_ASF)
    take = hdm / 'amc' / 'walk' / 'HDM_bd_walk_001_120.amc'
    take.parent.mkdir(parents=True)
    take.write_text('1\n')
    assert find_asf(take) == (hdm / 'asf' / 'HDM_bd.asf').resolve()

    lost = tmp_path / 'lost' / 'HDM_xx_walk_001_120.amc'
    lost.parent.mkdir()
    lost.write_text('1\n')
    with pytest.raises(MocapParseError) as caught:
        find_asf(lost)
    message = str(caught.value)
    assert 'HDM_xx_walk_001_120.amc' in message and '--asf' in message
    assert str(lost.parent) in message and 'hdm_xx.asf' in message
    with pytest.raises(MocapParseError):
        read_amc(lost)


# --------------------------------------------------------------------------- malformed files

Mutation = Callable[[list[str]], tuple[list[str], str]]


def _frame_index(lines: list[str], number: int) -> int:
    return next(i for i, line in enumerate(lines) if line.strip() == str(number))


def _bone_index(lines: list[str], number: int, bone: str) -> int:
    start = _frame_index(lines, number)
    return next(i for i in range(start, len(lines)) if lines[i].split()[:1] == [bone])


def _edit_bone(number: int, bone: str, edit: Callable[[list[str]], list[str]]) -> Mutation:
    def mutate(lines: list[str]) -> tuple[list[str], str]:
        i = _bone_index(lines, number, bone)
        lines[i] = ' '.join(edit(lines[i].split())) + '\r'
        return lines, f'line {i + 1}, frame {number}'

    return mutate


def _set_value(tokens: list[str], token: str) -> list[str]:
    return [*tokens[:2], token, *tokens[3:]]


def _truncated(lines: list[str]) -> tuple[list[str], str]:
    last = _frame_index(lines, 92)
    return lines[:-4], f'line {last + 1}, frame 92'


def _missing_bone(lines: list[str]) -> tuple[list[str], str]:
    del lines[_bone_index(lines, 10, 'lhumerus')]
    return lines, f'line {_frame_index(lines, 10) + 1}, frame 10'


def _duplicate_bone(lines: list[str]) -> tuple[list[str], str]:
    i = _bone_index(lines, 5, 'head')
    lines.insert(i + 2, lines[i])
    return lines, f'line {i + 3}, frame 5'


def _non_consecutive(lines: list[str]) -> tuple[list[str], str]:
    i = _frame_index(lines, 50)
    lines[i] = '51'
    return lines, f'line {i + 1}, frame 50'


def _zero_frames(lines: list[str]) -> tuple[list[str], str]:
    kept = lines[: _frame_index(lines, 1)]
    return kept, f'line {len(kept) + 1}'


def _bone_before_frames(lines: list[str]) -> tuple[list[str], str]:
    i = _frame_index(lines, 1)
    lines.insert(i, 'root 0 0 0 0 0 0')
    return lines, f'line {i + 1}'


def _fixed_bone_with_values(lines: list[str]) -> tuple[list[str], str]:
    i = _bone_index(lines, 3, 'root')
    lines.insert(i + 1, 'lhipjoint 1 2 3')
    return lines, f'line {i + 2}, frame 3'


MALFORMED_AMC: dict[str, Mutation] = {
    'truncated_last_frame': _truncated,
    'missing_bone': _missing_bone,
    'duplicate_bone': _duplicate_bone,
    'unknown_bone': _edit_bone(20, 'lradius', lambda t: ['lradiux', *t[1:]]),
    'too_few_values': _edit_bone(30, 'rhumerus', lambda t: t[:-1]),
    'too_many_values': _edit_bone(31, 'lfoot', lambda t: [*t, '0.5']),
    'non_numeric': _edit_bone(40, 'rfemur', lambda t: _set_value(t, '1,5')),
    'nan_value': _edit_bone(41, 'root', lambda t: _set_value(t, 'NaN')),
    'inf_value': _edit_bone(42, 'thorax', lambda t: _set_value(t, 'inf')),
    'non_consecutive_frames': _non_consecutive,
    'zero_frames': _zero_frames,
    'bone_before_frames': _bone_before_frames,
    'fixed_bone_with_values': _fixed_bone_with_values,
}


@pytest.mark.parametrize('kind', sorted(MALFORMED_AMC))
def test_malformed_amc(tmp_path: Path, asf_bd: AsfSkeleton, kind: str) -> None:
    lines = AMC_BD.read_bytes().decode('latin-1').split('\n')
    while lines and not lines[-1].strip():
        lines.pop()
    mutated, where = MALFORMED_AMC[kind](lines)
    path = tmp_path / f'broken_{kind}.amc'
    path.write_bytes(('\n'.join(mutated) + '\n').encode('latin-1'))
    with pytest.raises(MocapParseError) as caught:
        read_amc(path, asf_bd)
    assert caught.value.path == str(path)
    assert path.name in str(caught.value)
    assert caught.value.where == where, str(caught.value)
    assert 'expected' in caught.value.detail


def _asf_sub(old: str, new: str, *, nth: int = 0) -> Callable[[list[str]], tuple[list[str], int]]:
    def mutate(lines: list[str]) -> tuple[list[str], int]:
        hits = [i for i, line in enumerate(lines) if old in line]
        i = hits[nth]
        lines[i] = lines[i].replace(old, new)
        return lines, i + 1

    return mutate


def _asf_missing_end(lines: list[str]) -> tuple[list[str], int]:
    i = next(i for i, line in enumerate(lines) if line.strip() == 'end')
    del lines[i]
    return lines, i + 1  # the next bone's 'begin'


def _asf_orphan(lines: list[str]) -> tuple[list[str], int]:
    del lines[next(i for i, line in enumerate(lines) if line.split() == ['lhand', 'lfingers'])]
    begin = next(i for i, line in enumerate(lines) if line.strip() == 'name lfingers') - 2
    return lines, begin + 1


def _asf_limits(lines: list[str]) -> tuple[list[str], int]:
    i = next(i for i, line in enumerate(lines) if line.strip() == 'limits (-160.0 20.0)')
    del lines[i + 1]
    return lines, next(k for k in range(i, len(lines)) if lines[k].strip() == 'end') + 1


MALFORMED_ASF: dict[str, Callable[[list[str]], tuple[list[str], int]]] = {
    'unknown_child': _asf_sub('lfemur ltibia', 'lfemur ltibiax'),
    'bad_dof': _asf_sub('dof rx ry rz', 'dof rx ry rq'),
    'bad_axis_order': _asf_sub('axis 0 0 20  XYZ', 'axis 0 0 20  XXZ'),
    'short_axis': _asf_sub('axis 0 0 20  XYZ', 'axis 0 20  XYZ'),
    'bad_direction': _asf_sub('direction 0.34202 -0.939693 0', 'direction 0.34202 - 0'),
    'nan_length': _asf_sub('length 7.34031', 'length nan'),
    'bad_angle_unit': _asf_sub('angle deg', 'angle grad'),
    'bad_limits': _asf_sub('limits (-160.0 20.0)', 'limits (-160.0, 20.0)'),
    'missing_end': _asf_missing_end,
    'orphan_bone': _asf_orphan,
    'limit_count': _asf_limits,
}


@pytest.mark.parametrize('kind', sorted(MALFORMED_ASF))
def test_malformed_asf(tmp_path: Path, kind: str) -> None:
    lines = ASF_BD.read_bytes().decode('latin-1').split('\n')
    mutated, line = MALFORMED_ASF[kind](lines)
    path = tmp_path / f'broken_{kind}.asf'
    path.write_bytes('\n'.join(mutated).encode('latin-1'))
    with pytest.raises(MocapParseError) as caught:
        read_asf(path)
    assert path.name in str(caught.value)
    assert caught.value.where == f'line {line}', str(caught.value)
    with pytest.raises(MocapParseError):  # read_amc passes the ASF's error on
        read_amc(AMC_BD, path)


# --------------------------------------------------------------------------- fuzz


SMALL_BD_AMC = b'\n'.join(AMC_BD.read_bytes().split(b'\n')[: 3 + 30 * 4]) + b'\n'
FUZZ_ASF = read_asf(ASF_BD)


@FUZZ_SETTINGS
@given(st.lists(MUTATION, min_size=1, max_size=4))
def test_fuzz_amc_raises_only_parse_errors(
    tmp_path: Path, mutations: list[tuple[str, float, float, bytes]]
) -> None:
    path = tmp_path / 'HDM_bd_fuzz_001_120.amc'
    path.write_bytes(mutate_bytes(SMALL_BD_AMC, mutations))
    try:
        m = read_amc(path, FUZZ_ASF)
    except MocapParseError as exc:
        assert exc.path == str(path) and exc.where
    else:
        assert m.frames >= 1 and np.all(np.isfinite(m.values))


@settings(
    max_examples=80,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(st.lists(MUTATION, min_size=1, max_size=3))
def test_fuzz_asf_raises_only_parse_errors(
    tmp_path: Path, mutations: list[tuple[str, float, float, bytes]]
) -> None:
    path = tmp_path / 'fuzz.asf'
    path.write_bytes(mutate_bytes(ASF_BD.read_bytes(), mutations))
    try:
        asf = read_asf(path)
    except MocapParseError as exc:
        assert exc.path == str(path) and exc.where
    else:
        assert np.all(np.isfinite(asf.skeleton.offsets))
