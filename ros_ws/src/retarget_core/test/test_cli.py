"""The ``retarget`` command: writes the npz; bad input gives ``<file>:<where>: <what>``, exit 2."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from retarget_paths import DATA, SKELETON_MAPS
from retarget_realdata import CMU_BVH

from retarget_core import retarget_cli

KEYS = {
    'names',
    't',
    'q',
    'human_upperarm_dir',
    'human_forearm_dir',
    'arm_sides',
    'group_names',
    'singular',
    'limited',
    'glitches',
    'source',
    'format',
    'rate_hz',
    'skeleton_map',
    'robot',
    'singular_threshold',
    'track_window',
}
AMC = DATA / 'hdm05/amc/grabHighR/HDM_bd_grabHighR_001_120.amc'


@pytest.mark.parametrize(
    ('path', 'family'),
    [(AMC, 'asf_cmu_hdm05'), (DATA / 'cmu_c3d/85_02.c3d', 'c3d_segments'), (CMU_BVH, 'bvh_cmu')],
)
def test_writes_the_npz(
    path: Path, family: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / 'sub' / 'out.npz'
    assert retarget_cli.main([str(path), '--out', str(out)]) == 0
    assert f'map {family}' in capsys.readouterr().out
    with np.load(out) as data:
        assert set(data.files) == KEYS
        n = data['t'].shape[0]
        assert data['q'].shape == (n, 20) and np.isfinite(data['q']).all()
        assert list(data['names'][:3]) == ['B_TR', 'B_TAA', 'B_TFE']
        assert data['human_upperarm_dir'].shape == (n, 2, 3)
        assert np.allclose(np.linalg.norm(data['human_forearm_dir'], axis=2), 1.0)
        assert data['singular'].shape == (n, len(data['group_names']))
        assert str(data['skeleton_map']) == family
        assert float(data['rate_hz']) == 120.0
        assert np.allclose(np.diff(data['t']), 1 / 120)


def test_explicit_map_and_asf(tmp_path: Path) -> None:
    out = tmp_path / 'o.npz'
    args = [
        str(AMC),
        '--asf',
        str(DATA / 'hdm05/asf/HDM_bd.asf'),
        '--map',
        str(SKELETON_MAPS / 'asf_cmu_hdm05.yaml'),
        '--threshold-deg',
        '15',
        '--out',
        str(out),
    ]
    assert retarget_cli.main(args) == 0
    with np.load(out) as data:
        assert abs(float(data['singular_threshold']) - np.radians(15)) < 1e-12


def _fails(args: list[str], capsys: pytest.CaptureFixture[str]) -> str:
    assert retarget_cli.main(args) == 2
    err = capsys.readouterr().err
    assert 'Traceback' not in err
    return err


def test_malformed_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / 'broken.bvh'
    bad.write_text('HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n')
    err = _fails([str(bad), '--out', str(tmp_path / 'o.npz')], capsys)
    assert err.startswith(f'{bad}:line ')
    assert not (tmp_path / 'o.npz').exists()


def test_missing_file_and_unknown_format(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    err = _fails([str(tmp_path / 'none.amc'), '--out', str(tmp_path / 'o.npz')], capsys)
    assert 'none.amc:file: no such file' in err
    other = tmp_path / 'walk.fbx'
    other.write_text('x')
    assert 'unknown motion file extension' in _fails([str(other), '--out', 'o.npz'], capsys)


def test_map_that_does_not_fit(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    args = [str(AMC), '--map', str(SKELETON_MAPS / 'c3d_segments.yaml'), '--out', 'o.npz']
    err = _fails(args, capsys)
    assert f'{AMC}: ' in err and "pelvis: segment 'pelvis' is not in the skeleton" in err


def test_bad_map_yaml(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / 'bad.yaml'
    bad.write_text((SKELETON_MAPS / 'asf_cmu_hdm05.yaml').read_text() + 'colour: red\n')
    err = _fails([str(AMC), '--map', str(bad), '--out', str(tmp_path / 'o.npz')], capsys)
    assert 'bad.yaml: colour: unknown key' in err


def test_non_finite_value(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    text = AMC.read_text(encoding='latin-1').splitlines()
    for i, line in enumerate(text):
        if line.startswith('lhumerus') and i > 200:
            text[i] = 'lhumerus nan 0 0'
            break
    bad = tmp_path / 'HDM_bd_nan.amc'
    bad.write_text('\n'.join(text) + '\n', encoding='latin-1')
    args = [
        str(bad),
        '--asf',
        str(DATA / 'hdm05/asf/HDM_bd.asf'),
        '--out',
        str(tmp_path / 'o.npz'),
    ]
    err = _fails(args, capsys)
    assert err.startswith(f'{bad}:line ') and 'frame 8' in err
