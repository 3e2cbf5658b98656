"""Tests of the BVH reader and writer (mocap_bridge.bvh)."""

from __future__ import annotations

import csv
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation
from text_fuzzing import FUZZ_SETTINGS, MUTATION, mutate_bytes

from mocap_bridge import motion
from mocap_bridge.asf_amc import CMU_BVH_NAMES, read_amc
from mocap_bridge.bvh import infer_length_unit, read_bvh, write_bvh
from mocap_bridge.errors import MocapParseError
from mocap_bridge.motion import Y_UP_TO_Z_UP, Motion, Skeleton, motion_from_values

HERE = Path(__file__).resolve().parent
PROJECT = HERE.parents[3]
SHARED = PROJECT.parent / 'shared' / 'mocap'
BANDAI = SHARED / 'bandai_namco'
MANIFEST = SHARED / 'MANIFEST.tsv'
HDM05 = PROJECT / 'data' / 'mocap' / 'hdm05'
AMC_BD = HDM05 / 'amc/rotateArmsBothBackward1Reps/HDM_bd_rotateArmsBothBackward1Reps_001_120.amc'
ASF_BD = HDM05 / 'asf/HDM_bd.asf'
FIXTURE = HERE / 'data' / 'cmu_style_HDM_bd_rotateArmsBothBackward1Reps_001.bvh'
CMU_UNIT = 0.0254 / 0.45

BANDAI_JOINTS = (
    'joint_Root Hips Spine Chest Neck Head Shoulder_L UpperArm_L LowerArm_L Hand_L Shoulder_R '
    'UpperArm_R LowerArm_R Hand_R UpperLeg_L LowerLeg_L Foot_L Toes_L UpperLeg_R LowerLeg_R '
    'Foot_R Toes_R'
).split()


def manifest_frames() -> dict[str, int]:
    """Frame counts by path relative to shared/mocap (empty when the manifest is absent)."""
    if not MANIFEST.is_file():
        return {}
    with MANIFEST.open(newline='') as fh:
        rows = csv.DictReader(fh, delimiter='\t')
        return {row['path']: int(row['frames']) for row in rows if row['frames']}


def quat_angle(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Angle [rad] between quaternion arrays (sign-aware: q and -q are the same)."""
    diff = Rotation.from_quat(a.reshape(-1, 4)).inv() * Rotation.from_quat(b.reshape(-1, 4))
    return np.asarray(diff.magnitude())


# --------------------------------------------------------------------------- real data


@pytest.mark.skipif(not BANDAI.is_dir(), reason='shared/mocap/bandai_namco is not present')
def test_bandai_files_read() -> None:
    files = sorted(BANDAI.glob('dataset-*/data/*.bvh'))
    assert len(files) >= 40
    frames = manifest_frames()
    for path in files:
        m = read_bvh(path)
        assert m.format == 'bvh'
        assert m.rate_hz == 30.0
        assert m.skeleton.names == tuple(BANDAI_JOINTS)
        assert m.skeleton.channels[1] == ('tx', 'ty', 'tz', 'rz', 'rx', 'ry')
        assert m.info['length_unit_m'] == 0.01
        key = str(path.relative_to(SHARED))
        if frames:
            assert m.frames == frames[key], key
        assert np.all(np.isfinite(m.values)) and np.all(np.isfinite(m.positions))
        z = {name: m.positions[:, m.skeleton.index(name), 2] for name in BANDAI_JOINTS}
        toes = np.minimum(z['Toes_L'], z['Toes_R'])
        assert np.all(z['Head'] - toes > 1.0), key  # z up, standing
        assert 0.7 < np.median(z['Hips']) < 1.1, key
        assert 1.2 < np.median(z['Head']) < 1.8, key
        assert np.all(toes > -0.1) and np.median(toes) < 0.15


@pytest.mark.skipif(not BANDAI.is_dir(), reason='shared/mocap/bandai_namco is not present')
def test_bandai_zero_values_are_the_rest_pose() -> None:
    path = sorted(BANDAI.glob('dataset-2/data/*.bvh'))[0]
    m = read_bvh(path)
    rest_pos, _ = motion.forward_kinematics(m.skeleton, np.zeros((1, m.values.shape[1])))
    offsets = m.skeleton.offsets
    # Rest: origins are the summed OFFSETs (y up → z up).
    expected = np.zeros_like(offsets)
    for j, p in enumerate(m.skeleton.parents):
        expected[j] = offsets[j] + (expected[p] if p >= 0 else 0.0)
    np.testing.assert_allclose(rest_pos[0], Y_UP_TO_Z_UP.apply(expected), atol=1e-12)
    # The Hips position channels are absolute: world Hips = channel values (y up → z up).
    text = path.read_text().splitlines()
    first = next(i for i, line in enumerate(text) if line.startswith('Frame Time')) + 1
    raw = np.array(text[first].split(), dtype=float)
    np.testing.assert_allclose(m.positions[0, 1], Y_UP_TO_Z_UP.apply(raw[6:9] * 0.01), atol=1e-9)


def test_cmu_style_fixture_matches_the_amc() -> None:
    amc = read_amc(AMC_BD, ASF_BD)
    bvh = read_bvh(FIXTURE)
    assert bvh.rate_hz == 120.0 and bvh.frames == amc.frames == 92
    assert bvh.info['length_unit_m'] == pytest.approx(CMU_UNIT)
    assert 'CMU ASF unit' in str(bvh.info['units'])
    assert bvh.skeleton.names[0] == 'Hips'
    assert bvh.skeleton.channels[0] == ('tx', 'ty', 'tz', 'rz', 'ry', 'rx')
    assert all(c == ('rz', 'ry', 'rx') for c in bvh.skeleton.channels[1:])
    index = [bvh.skeleton.index(CMU_BVH_NAMES[name]) for name in amc.skeleton.names]
    np.testing.assert_allclose(bvh.positions[:, index], amc.positions, atol=1e-4)
    for name in ('lhumerus', 'lradius', 'rfemur', 'head', 'lthumb'):
        a = motion.segment_directions(amc, name)
        b = motion.segment_directions(bvh, CMU_BVH_NAMES[name])
        assert np.max(np.abs(a - b)) < 1e-4


def test_fixture_generator_reproduces_the_fixture(tmp_path: Path) -> None:
    out = tmp_path / 'again.bvh'
    write_bvh(read_amc(AMC_BD, ASF_BD), out, length_unit=CMU_UNIT, names=CMU_BVH_NAMES, decimals=4)
    a, b = read_bvh(FIXTURE), read_bvh(out)
    assert a.skeleton.names == b.skeleton.names
    np.testing.assert_allclose(a.positions, b.positions, atol=2e-5)


# --------------------------------------------------------------------------- semantics


def write_text(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


ONE_JOINT = """HIERARCHY
ROOT base
{
  OFFSET 1 2 3
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT arm
  {
    OFFSET 10 0 0
    CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 5 0 0
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.0333333
1 2 3 0 0 0 10 0 0 0 0 0
4 5 6 30 40 50 12 1 -1 10 20 30
"""


def test_channel_semantics(tmp_path: Path) -> None:
    m = read_bvh(write_text(tmp_path / 'one.bvh', ONE_JOINT), length_unit=0.01)
    assert m.rate_hz == 30.0 and m.info['rate_rounded'] is True
    sk = m.skeleton
    assert sk.channels == (('tx', 'ty', 'tz', 'rz', 'rx', 'ry'),) * 2
    # Frame 0: every position channel equals its OFFSET → all values zero, the rest pose.
    np.testing.assert_allclose(m.values[0], 0.0, atol=1e-15)
    # Frame 1: translations relative to the OFFSET [m]; rotations in radians, file order.
    np.testing.assert_allclose(m.values[1, :3], [0.03, 0.03, 0.03])
    np.testing.assert_allclose(m.values[1, 3:6], np.radians([30, 40, 50]))
    np.testing.assert_allclose(m.values[1, 6:9], [0.02, 0.01, -0.01])
    base = Rotation.from_euler('ZXY', [30, 40, 50], degrees=True)  # intrinsic Z, X, Y
    arm = Rotation.from_euler('ZXY', [10, 20, 30], degrees=True)
    world = Y_UP_TO_Z_UP
    np.testing.assert_allclose(m.positions[1, 0], world.apply([0.04, 0.05, 0.06]), atol=1e-12)
    np.testing.assert_allclose(
        m.positions[1, 1], world.apply([0.04, 0.05, 0.06] + base.apply([0.12, 0.01, -0.01]))
    )
    assert quat_angle(m.rotations[1, 1], (world * base * arm).as_quat()).max() < 1e-12
    np.testing.assert_allclose(sk.ends[1], [0.05, 0, 0])
    assert sk.ends[0] == pytest.approx([0.1, 0, 0])  # the only child's offset


def test_tip_rule_prefers_the_unsided_child(tmp_path: Path) -> None:
    text = """HIERARCHY
ROOT Hips
{
OFFSET 0 0 0
CHANNELS 3 Xposition Yposition Zposition
JOINT UpperLeg_L
{
OFFSET 10 -5 0
CHANNELS 0
}
JOINT Spine
{
OFFSET 0 20 0
CHANNELS 1 Zrotation
}
JOINT RightUpLeg
{
OFFSET -10 -5 0
CHANNELS 0
}
}
MOTION
Frames: 1
Frame Time: 0.01
0 90 0 0
"""
    m = read_bvh(write_text(tmp_path / 'tips.bvh', text), length_unit=0.01)
    np.testing.assert_allclose(m.skeleton.ends[0], [0, 0.2, 0])
    np.testing.assert_allclose(m.skeleton.ends[1:], 0.0)  # no child, no end site
    assert m.rate_hz == 100.0


@pytest.mark.parametrize(
    ('frame_time', 'rate', 'rounded'),
    [('0.0333333', 30.0, True), ('0.008333', 120.0, True), ('0.0166667', 60.0, True),
     ('0.0123', 1 / 0.0123, False)],
)  # fmt: skip
def test_rate_rounding(tmp_path: Path, frame_time: str, rate: float, rounded: bool) -> None:
    text = ONE_JOINT.replace('0.0333333', frame_time)
    m = read_bvh(write_text(tmp_path / 'r.bvh', text))
    assert m.rate_hz == pytest.approx(rate, rel=1e-12)
    assert m.info['rate_rounded'] is rounded


@pytest.mark.parametrize(
    ('unit', 'name'),
    [(1.0, 'm'), (0.01, 'cm'), (0.001, 'mm'), (0.0254, 'in'), (CMU_UNIT, 'CMU')],
)
def test_length_unit_inference(tmp_path: Path, unit: float, name: str) -> None:
    source = read_bvh(FIXTURE)
    out = tmp_path / f'{name}.bvh'
    write_bvh(source, out, length_unit=unit)
    m = read_bvh(out)
    assert m.info['length_unit_m'] == pytest.approx(unit)
    assert str(m.info['units']).startswith(f'inferred {name}')
    np.testing.assert_allclose(m.positions, source.positions, atol=1e-5)
    given = read_bvh(out, length_unit=unit)
    assert given.info['units'] == f'given: {unit} m per file unit'


def test_infer_length_unit_degenerate() -> None:
    unit, note = infer_length_unit(np.zeros((3, 3)))
    assert unit == 0.01 and note.startswith('assumed cm')


def test_line_endings_tabs_and_trailing_whitespace(tmp_path: Path) -> None:
    text = FIXTURE.read_text()
    crlf = '\r\n'.join(line.replace(' ', ' \t ') + '  ' for line in text.split('\n'))
    m = read_bvh(write_text(tmp_path / 'crlf.bvh', crlf))
    ref = read_bvh(FIXTURE)
    np.testing.assert_array_equal(m.values, ref.values)
    assert m.skeleton.names == ref.skeleton.names


def test_braces_on_the_keyword_line(tmp_path: Path) -> None:
    text = ONE_JOINT.replace('base\n{', 'base {').replace('arm\n  {', 'arm {')
    text = text.replace('End Site\n    {', 'End Site {')
    ref = read_bvh(write_text(tmp_path / 'a.bvh', ONE_JOINT))
    m = read_bvh(write_text(tmp_path / 'b.bvh', text))
    np.testing.assert_array_equal(m.positions, ref.positions)


# --------------------------------------------------------------------------- round trips


def random_skeleton(rng: np.random.Generator, count: int, *, bvh_like: bool) -> Skeleton:
    parents = [-1] + [int(rng.integers(0, j)) for j in range(1, count)]
    orders = [('rx', 'ry', 'rz'), ('rz', 'rx', 'ry'), ('ry', 'rz', 'rx'), ('rz', 'ry', 'rx')]
    channels: list[tuple[str, ...]] = [('tx', 'ty', 'tz', 'rz', 'ry', 'rx')]
    for j in range(1, count):
        chans: tuple[str, ...] = orders[int(rng.integers(len(orders)))]
        if j % 4 == 3:
            chans = ('tx', 'ty', 'tz', *chans)  # a joint that translates
        elif j % 5 == 4:
            chans = ()  # a fixed joint
        channels.append(chans)
    offsets = rng.normal(0.0, 0.2, (count, 3))
    offsets[0] = [0.1, 0.9, -0.2]
    if bvh_like:
        rests = np.tile([0.0, 0.0, 0.0, 1.0], (count, 1))
        world = Y_UP_TO_Z_UP.as_quat()
    else:
        rests = Rotation.random(count, rng=rng).as_quat()
        world = Rotation.random(rng=rng).as_quat()
    return Skeleton(
        names=tuple(f'seg{j}' for j in range(count)),
        parents=tuple(parents),
        offsets=offsets,
        rest_rotations=rests,
        channels=tuple(channels),
        ends=rng.normal(0.0, 0.1, (count, 3)),
        world_rotation=world,
    )


def random_motion(seed: int, *, bvh_like: bool, frames: int = 20, count: int = 12) -> Motion:
    rng = np.random.default_rng(seed)
    skeleton = random_skeleton(rng, count, bvh_like=bvh_like)
    values = rng.uniform(-1.2, 1.2, (frames, len(skeleton.channel_names)))
    return motion_from_values('random', 'test', 50.0, skeleton, values)


def delta_rotations(m: Motion) -> np.ndarray:
    """``(N, J, 4)`` world rotation × rest world rotation⁻¹ (free of the frame convention)."""
    _, rest = motion.forward_kinematics(m.skeleton, np.zeros((1, m.values.shape[1])))
    rot = Rotation.from_quat(m.rotations.reshape(-1, 4))
    delta = rot * Rotation.from_quat(np.tile(rest[0], (m.frames, 1)).reshape(-1, 4)).inv()
    return np.asarray(delta.as_quat().reshape(m.frames, -1, 4))


def by_name(back: Motion, source: Motion) -> list[int]:
    """Indices into ``back``'s segments of ``source``'s segment names."""
    return [back.skeleton.index(name) for name in source.skeleton.names]


@pytest.mark.parametrize('bvh_like', [True, False])
@pytest.mark.parametrize('seed', [1, 2, 3])
def test_round_trip_random(tmp_path: Path, seed: int, bvh_like: bool) -> None:
    source = random_motion(seed, bvh_like=bvh_like)
    out = tmp_path / 'rt.bvh'
    write_bvh(source, out, length_unit=0.01, decimals=9)
    back = read_bvh(out, length_unit=0.01)
    idx = by_name(back, source)
    parents = tuple(-1 if p < 0 else idx[p] for p in source.skeleton.parents)
    assert tuple(back.skeleton.parents[i] for i in idx) == parents
    assert back.rate_hz == 50.0
    np.testing.assert_allclose(back.positions[:, idx], source.positions, atol=1e-8)
    assert quat_angle(delta_rotations(back)[:, idx], delta_rotations(source)).max() < 1e-8
    if bvh_like:  # same frames: the world rotations agree directly
        assert quat_angle(back.rotations[:, idx], source.rotations).max() < 1e-8
    # Segments whose translation channels move keep 6 channels; others get 3.
    for j, chans in enumerate(source.skeleton.channels):
        assert len(back.skeleton.channels[idx[j]]) == (6 if j == 0 or 'tx' in chans else 3)
    zeros = np.zeros((1, source.values.shape[1]))
    rest_src = motion.forward_kinematics(source.skeleton, zeros)
    rest_back = motion.forward_kinematics(back.skeleton, np.zeros((1, back.values.shape[1])))
    np.testing.assert_allclose(rest_back[0][:, idx], rest_src[0], atol=1e-8)  # same rest pose
    for j in range(len(idx)):  # tips of leaf segments in world at rest
        if source.skeleton.children(j):
            continue
        a = Rotation.from_quat(rest_src[1][0, j]).apply(source.skeleton.ends[j])
        b = Rotation.from_quat(rest_back[1][0, idx[j]]).apply(back.skeleton.ends[idx[j]])
        np.testing.assert_allclose(a, b, atol=1e-8)


def test_round_trip_keeps_values_of_a_cmu_skeleton(tmp_path: Path) -> None:
    source = read_bvh(FIXTURE)
    out = tmp_path / 'same.bvh'
    write_bvh(source, out, length_unit=CMU_UNIT, decimals=4)
    back = read_bvh(out)
    assert back.skeleton.channels == source.skeleton.channels
    np.testing.assert_allclose(back.skeleton.offsets, source.skeleton.offsets, atol=1e-9)
    diff = np.angle(np.exp(1j * (back.values - source.values)))  # equal modulo 2π
    assert np.max(np.abs(diff)) < 2e-6


@pytest.mark.parametrize('order', ['XYZ', 'XZY', 'YXZ', 'YZX', 'ZXY', 'ZYX', 'zxy'])
def test_channel_orders_agree(tmp_path: Path, order: str) -> None:
    source = random_motion(7, bvh_like=False)
    out = tmp_path / f'{order}.bvh'
    write_bvh(source, out, channel_order=order, length_unit=0.01, decimals=9)
    back = read_bvh(out, length_unit=0.01)
    rot = tuple(f'r{axis}' for axis in order.lower())
    assert back.skeleton.channels[0] == ('tx', 'ty', 'tz', *rot)
    idx = by_name(back, source)
    np.testing.assert_allclose(back.positions[:, idx], source.positions, atol=1e-8)
    assert quat_angle(delta_rotations(back)[:, idx], delta_rotations(source)).max() < 1e-8


def test_write_rejects_bad_arguments(tmp_path: Path) -> None:
    source = random_motion(3, bvh_like=True, frames=2, count=3)
    with pytest.raises(ValueError, match='permutation'):
        write_bvh(source, tmp_path / 'x.bvh', channel_order='XXY')
    with pytest.raises(ValueError, match='unique'):
        write_bvh(source, tmp_path / 'x.bvh', names={'seg1': 'seg0'})
    with pytest.raises(ValueError, match='length_unit'):
        write_bvh(source, tmp_path / 'x.bvh', length_unit=0.0)


# --------------------------------------------------------------------------- malformed files

Mutation = Callable[[list[str]], tuple[list[str], int]]


def _frame_line(lines: list[str], k: int) -> int:
    """0-based index of frame ``k`` (0-based) in the fixture's lines."""
    return lines.index('MOTION') + 3 + k


def _replace_value(lines: list[str], k: int, column: int, token: str) -> tuple[list[str], int]:
    i = _frame_line(lines, k)
    values = lines[i].split()
    values[column] = token
    lines[i] = ' '.join(values)
    return lines, i + 1


def _find(lines: list[str], text: str) -> int:
    return next(i for i, line in enumerate(lines) if line.strip() == text)


def _truncated(lines: list[str]) -> tuple[list[str], int]:
    kept = lines[:-5]
    return kept, len(kept) + 1


def _cut_mid_line(lines: list[str]) -> tuple[list[str], int]:
    lines[-1] = lines[-1][: len(lines[-1]) // 2]
    return lines, len(lines)


def _missing_value(lines: list[str]) -> tuple[list[str], int]:
    i = _frame_line(lines, 10)
    lines[i] = lines[i].rsplit(' ', 1)[0]
    return lines, i + 1


def _extra_value(lines: list[str]) -> tuple[list[str], int]:
    i = _frame_line(lines, 0)
    lines[i] += ' 1.0'
    return lines, i + 1


def _zero_frames(lines: list[str]) -> tuple[list[str], int]:
    i = lines.index('MOTION')
    return lines[: i + 1] + ['Frames: 0', lines[i + 2]], i + 2


def _too_many_frames(lines: list[str]) -> tuple[list[str], int]:
    i = lines.index('MOTION')
    lines[i + 1] = 'Frames: 90'
    return lines, _frame_line(lines, 90) + 1


def _sub_line(text: str, new: str) -> Mutation:
    def mutate(lines: list[str]) -> tuple[list[str], int]:
        i = next(k for k, line in enumerate(lines) if text in line)
        lines[i] = lines[i].replace(text, new)
        return lines, i + 1

    return mutate


def _missing_close_brace(lines: list[str]) -> tuple[list[str], int]:
    i = _find(lines, 'JOINT LeftToeBase')
    close = next(k for k in range(i, len(lines)) if lines[k].strip() == '}')
    del lines[close]
    return lines, lines.index('MOTION') + 1


def _missing_open_brace(lines: list[str]) -> tuple[list[str], int]:
    i = _find(lines, 'JOINT LeftLeg')
    del lines[i + 1]
    return lines, i + 2


def _extra_close_brace(lines: list[str]) -> tuple[list[str], int]:
    i = lines.index('MOTION')
    lines.insert(i, '}')
    return lines, i + 1


def _no_motion(lines: list[str]) -> tuple[list[str], int]:
    kept = lines[: lines.index('MOTION')]
    return kept, len(kept) + 1


def _duplicate_name(lines: list[str]) -> tuple[list[str], int]:
    i = _find(lines, 'JOINT Neck1')
    lines[i] = lines[i].replace('Neck1', 'Neck')
    return lines, i + 1


MALFORMED: dict[str, Mutation] = {
    'truncated': _truncated,
    'cut_mid_line': _cut_mid_line,
    'missing_value': _missing_value,
    'extra_value': _extra_value,
    'non_numeric': lambda lines: _replace_value(lines, 20, 7, '1.2.3'),
    'word_value': lambda lines: _replace_value(lines, 3, 0, 'abc'),
    'nan_value': lambda lines: _replace_value(lines, 40, 12, 'nan'),
    'inf_value': lambda lines: _replace_value(lines, 41, 2, '-inf'),
    'zero_frames': _zero_frames,
    'too_many_frames': _too_many_frames,
    'bad_frame_count': _sub_line('Frames: 92', 'Frames: many'),
    'bad_frame_time': _sub_line('Frame Time:', 'Frame Time: 0 '),
    'unknown_channel': _sub_line('Zrotation Yrotation Xrotation', 'Zrotation Yrotation Wrotation'),
    'channel_count': _sub_line('CHANNELS 3', 'CHANNELS 4'),
    'repeated_channel': _sub_line(
        'Zrotation Yrotation Xrotation', 'Zrotation Yrotation Zrotation'
    ),
    'bad_offset': _sub_line('OFFSET 2.510532 -6.897636 0.000000', 'OFFSET 2.510532 -6.897636'),
    'nan_offset': _sub_line('OFFSET 2.510532 -6.897636 0.000000', 'OFFSET 2.510532 nan 0'),
    'missing_close_brace': _missing_close_brace,
    'missing_open_brace': _missing_open_brace,
    'extra_close_brace': _extra_close_brace,
    'unknown_keyword': _sub_line('JOINT LeftLeg', 'JOINTS LeftLeg'),
    'no_hierarchy': _sub_line('HIERARCHY', 'HIERARCH'),
    'no_motion': _no_motion,
    'duplicate_name': _duplicate_name,
    'second_root': _sub_line('JOINT RHipJoint', 'ROOT RHipJoint'),
}


@pytest.mark.parametrize('kind', sorted(MALFORMED))
def test_malformed_bvh(tmp_path: Path, kind: str) -> None:
    lines = FIXTURE.read_text().split('\n')
    while lines and not lines[-1]:
        lines.pop()
    mutated, expected_line = MALFORMED[kind](lines)
    path = tmp_path / f'broken_{kind}.bvh'
    path.write_text('\n'.join(mutated) + '\n')
    with pytest.raises(MocapParseError) as caught:
        read_bvh(path)
    assert caught.value.path == str(path)
    assert path.name in str(caught.value)
    assert caught.value.where == f'line {expected_line}', str(caught.value)
    assert 'expected' in caught.value.detail


def test_unreadable_and_binary_files(tmp_path: Path) -> None:
    with pytest.raises(MocapParseError, match='cannot read'):
        read_bvh(tmp_path / 'absent.bvh')
    path = tmp_path / 'binary.bvh'
    path.write_bytes(bytes(range(256)) * 4)
    with pytest.raises(MocapParseError):
        read_bvh(path)
    path.write_bytes(b'')
    with pytest.raises(MocapParseError, match='HIERARCHY'):
        read_bvh(path)


# --------------------------------------------------------------------------- fuzz


def _small_fixture() -> bytes:
    lines = FIXTURE.read_text().split('\n')
    i = lines.index('MOTION')
    head = lines[: i + 1] + ['Frames: 6', lines[i + 2]] + lines[i + 3 : i + 9]
    return ('\n'.join(head) + '\n').encode()


SMALL_BVH = _small_fixture()


@FUZZ_SETTINGS
@given(st.lists(MUTATION, min_size=1, max_size=4))
def test_fuzz_bvh_raises_only_parse_errors(
    tmp_path: Path, mutations: list[tuple[str, float, float, bytes]]
) -> None:
    path = tmp_path / 'fuzz.bvh'
    path.write_bytes(mutate_bytes(SMALL_BVH, mutations))
    try:
        m = read_bvh(path)
    except MocapParseError as exc:
        assert exc.path == str(path) and exc.where
    else:
        assert m.frames >= 1 and np.all(np.isfinite(m.values))
