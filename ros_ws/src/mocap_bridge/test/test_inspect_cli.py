"""``inspect`` on every motion file: agrees with the manifests; bad files exit 2, located."""

from __future__ import annotations

import csv
import json
import subprocess
from pathlib import Path

import pytest

from mocap_bridge.inspect_cli import main

PROJECT_ROOT = Path(__file__).resolve().parents[4]
DATA = PROJECT_ROOT / 'data' / 'mocap'
SHARED_MOCAP = PROJECT_ROOT.parent / 'shared' / 'mocap'

MOTION_SUFFIXES = {'.bvh', '.amc', '.c3d'}


def manifest_rows(root: Path) -> list[dict[str, str]]:
    with open(root / 'MANIFEST.tsv', newline='') as stream:
        rows = list(csv.DictReader(stream, delimiter='\t'))
    return [r for r in rows if Path(r['path']).suffix.lower() in MOTION_SUFFIXES]


def check_against_manifest(root: Path, capsys: pytest.CaptureFixture[str]) -> int:
    rows = manifest_rows(root)
    on_disk = {
        p.relative_to(root).as_posix()
        for p in root.rglob('*')
        if p.suffix.lower() in MOTION_SUFFIXES
    }
    assert on_disk == {r['path'] for r in rows}, 'every motion file is in the manifest'
    for row in rows:
        path = root / row['path']
        assert main([str(path), '--json']) == 0, path
        report = json.loads(capsys.readouterr().out)
        assert report['frames'] == int(row['frames']), path
        assert report['rate_hz'] == pytest.approx(float(row['fps']), rel=1e-6), path
        assert report['duration_s'] == pytest.approx((report['frames'] - 1) / report['rate_hz'])
        assert report['format'] == path.suffix.lower()[1:]
        assert report['joints'] and isinstance(report['gaps'], list)
        if report['format'] == 'c3d':
            assert len(report['markers']) >= 39
    return len(rows)


def test_inspect_agrees_with_project_manifest(capsys: pytest.CaptureFixture[str]) -> None:
    assert check_against_manifest(DATA, capsys) == 46  # 41 AMC + 5 C3D


@pytest.mark.skipif(not SHARED_MOCAP.is_dir(), reason='../shared/mocap is not on this machine')
def test_inspect_agrees_with_shared_manifest(capsys: pytest.CaptureFixture[str]) -> None:
    assert check_against_manifest(SHARED_MOCAP, capsys) >= 89  # + 43 Bandai BVH


def run_inspect(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [str(PROJECT_ROOT / 'scripts' / 'run'), 'mocap_bridge', 'inspect', *args],
        capture_output=True,
        text=True,
        timeout=120,
    )


def test_inspect_executable_json_on_a_c3d() -> None:
    c3d = DATA / 'hdm05/c3d/HDM_bd_rotateArmsBothBackward1Reps_001_120.C3D'
    done = run_inspect(str(c3d), '--json')
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    assert report['frames'] == 92  # its TRIAL:ACTUAL_END_FIELD says 6334
    assert report['rate_hz'] == 120.0


@pytest.mark.parametrize(
    ('name', 'content', 'where'),
    [
        ('broken.bvh', 'HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n', 'line 4'),
        ('broken.amc', ':FULLY-SPECIFIED\n:DEGREES\n1\nroot 1 2 x 4 5 6\n', 'line 4'),
        ('broken.c3d', 'not a c3d file at all', ''),
    ],
)
def test_inspect_executable_reports_malformed_file(
    tmp_path: Path, name: str, content: str, where: str
) -> None:
    path = tmp_path / name
    path.write_text(content)
    args = [str(path)]
    if name.endswith('.amc'):
        args += ['--asf', str(DATA / 'hdm05/asf/HDM_bd.asf')]
    done = run_inspect(*args)
    assert done.returncode == 2
    assert 'Traceback' not in done.stderr
    first = done.stderr.strip().splitlines()[-1]
    assert first.startswith(f'{path}:'), first
    assert where in first, first
