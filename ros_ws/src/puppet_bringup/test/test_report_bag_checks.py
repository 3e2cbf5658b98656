"""``report`` on damaged bags (issue 20): one located line and exit 2, never a traceback, a
hang or a report of part of a trial as if it were whole; ``--salvage`` reports what is usable.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

os.environ.setdefault('MUJOCO_GL', 'osmesa')
os.environ.setdefault('PYOPENGL_PLATFORM', 'osmesa')

ROOT = Path(__file__).resolve().parents[4]
sys.path.insert(0, str(ROOT / 'ros_ws' / 'src' / 'puppet_graph' / 'test'))  # bag_damage

from bag_damage import (  # noqa: E402
    copy_bag,
    cut_bag,
    edit_metadata,
    joint_state_with_nan,
    on_topic,
    rewrite_bag,
    the_mcap,
)

from puppet_bringup import report  # noqa: E402
from puppet_bringup.report_cli import main  # noqa: E402
from puppet_graph.errors import BagError  # noqa: E402

REFERENCE = ROOT / 'bags' / 'reference'
A = REFERENCE / 'HDM_bd_rotateArmsBothBackward1Reps_001_120_iter0'
B = REFERENCE / 'HDM_bk_rotateArmsBothBackward1Reps_006_120_iter0'


def run_dir(tmp_path: Path, make: Callable[[Path, Path], object]) -> Path:
    """``tmp_path/run/bags/<A's name>``, made by ``make(source, target)``."""
    target = tmp_path / 'run' / 'bags' / A.name
    target.parent.mkdir(parents=True)
    make(A, target)
    return tmp_path / 'run'


def refused(run: Path, capsys: pytest.CaptureFixture[str], *args: str) -> str:
    """``report RUN`` exits 2 with one line on stderr, within 60 s; that line."""
    code: dict[str, int] = {}
    thread = threading.Thread(target=lambda: code.update(rc=main([str(run), *args])), daemon=True)
    thread.start()
    thread.join(60)
    assert not thread.is_alive(), 'report hangs'
    err = capsys.readouterr().err
    assert code['rc'] == 2, err
    assert err.count('\n') == 1 and err.startswith('report: '), err
    assert 'Traceback' not in err
    assert not (run / 'report' / 'summary.json').exists()
    return err


def test_a_cut_bag_is_refused_and_salvage_reports_its_frames(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Issue 20: report scored 87 of 92 frames of a bag cut at 165 kB (of 182) as if whole.
    Cut at half the file (inside the chunks), then just after the data (inside the summary:
    the footer gives where it starts)."""
    data = the_mcap(A).read_bytes()
    # footer: opcode, length, summary_start (u64), summary_offset_start, crc; then the magic
    summary_start = int.from_bytes(data[-37 + 9 : -37 + 17], 'little')
    assert 0 < summary_start < len(data)
    run = run_dir(tmp_path, lambda a, b: cut_bag(a, b, len(data) // 2))
    err = refused(run, capsys)
    assert A.name in err and the_mcap(A).name in err and 'unfinished' in err
    assert re.search(r'/[\w/]+: \d+ messages? read, metadata.yaml says \d+', err), err
    run = run_dir(tmp_path / 'summary_cut', lambda a, b: cut_bag(a, b, summary_start + 16))
    assert 'unfinished' in refused(run, capsys)  # every message there, the summary cut
    assert main([str(run), '--salvage']) == 0
    err = capsys.readouterr().err
    assert err.startswith('report: warning: ') and 'salvaged: 556 of 556' in err
    summary = json.loads((run / 'report' / 'summary.json').read_text())
    assert summary['frames'] == {A.name.removesuffix('_iter0'): [92]}
    assert len(summary['salvaged']) == 1 and 'unfinished' in summary['salvaged'][0]
    assert 'Salvaged (does not check out)' in (run / 'report' / 'index.html').read_text()


def test_a_file_list_naming_the_file_twice_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    def twice(a: Path, b: Path) -> None:
        copy_bag(a, b)
        edit_metadata(b, lambda i: i['relative_file_paths'].append(the_mcap(b).name))

    assert 'again' in refused(run_dir(tmp_path, twice), capsys)


def test_another_trials_file_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Issue 20: it merged two takes into one trial."""

    def merged(a: Path, b: Path) -> None:
        copy_bag(a, b)
        shutil.copy(the_mcap(B), b / the_mcap(B).name)
        edit_metadata(b, lambda i: i['relative_file_paths'].append(the_mcap(B).name))

    err = refused(run_dir(tmp_path, merged), capsys)
    assert 'messages read, metadata.yaml says' in err


def cut_cdr(log_time: int, data: bytes) -> tuple[int, bytes]:
    return log_time, data[:-9]


@pytest.mark.parametrize(
    ('damage', 'expected'),
    [
        (
            {'edit': on_topic('/db/joint_states', 5, cut_cdr)},
            'topic /db/joint_states: 1 message not deserializable',
        ),
        (
            {'schema_names': {'sensor_msgs/msg/JointState': 'std_msgs/msg/String'}},
            "the file's schema is std_msgs/msg/String, metadata.yaml says sensor_msgs",
        ),
        (
            {'schema_names': {'sensor_msgs/msg/JointState': 'nope_msgs/msg/Nothing'}},
            "the file's schema is nope_msgs/msg/Nothing",
        ),
        (
            {'edit': on_topic('/db/joint_states', 40, lambda t, d: (t + 10**15, d))},
            'logged outside the recorded time range',
        ),
    ],
    ids=['truncated-cdr', 'wrong-schema', 'unknown-type', 'late-log-time'],
)
def test_crc_valid_content_damage_is_one_line_not_a_traceback(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], damage: dict[str, Any], expected: str
) -> None:
    run = run_dir(tmp_path, lambda a, b: rewrite_bag(a, b, **damage))
    err = refused(run, capsys)
    assert expected in err and A.name in err


def test_nan_positions_name_bag_topic_frame_and_joint(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Issue 20: ValueError: Out of range float values are not JSON compliant."""
    nan = on_topic('/db/joint_states', 5, lambda t, d: (t, joint_state_with_nan(d, 3)))
    err = refused(run_dir(tmp_path, lambda a, b: rewrite_bag(a, b, edit=nan)), capsys)
    assert A.name in err and '/db/joint_states' in err
    # joint 3 of the recorded /db/joint_states names is B_HN
    assert 'message 5 at' in err and "position[3] of joint 'B_HN' is nan" in err
    assert 'JSON' not in err


def test_a_nan_in_a_scored_stage_names_bag_topic_frame_and_joint() -> None:
    """What the report checks itself (a salvaged bag keeps no such frame; this is the guard)."""
    frames = {7: report._JointFrame(('a', 'b'), (0.0, float('inf')), (), ())}
    with pytest.raises(BagError, match=r"bag: /db: frame 0 \(stamp 7 ns\): position of joint 'b'"):
        report._table(frames, [7], ['a', 'b'], 'position', 'bag: /db')


def test_compression_mode_7_is_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Issue 20: an AttributeError."""

    def mode(a: Path, b: Path) -> None:
        copy_bag(a, b)
        edit_metadata(b, lambda i: i.update(compression_mode=7))

    assert 'metadata.yaml: compression_mode 7' in refused(run_dir(tmp_path, mode), capsys)


def test_a_fifo_bag_file_does_not_hang(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    def fifo(a: Path, b: Path) -> None:
        copy_bag(a, b)
        the_mcap(b).unlink()
        os.mkfifo(b / the_mcap(a).name)

    started = time.monotonic()
    assert 'is a FIFO, not a regular file' in refused(run_dir(tmp_path, fifo), capsys)
    assert time.monotonic() - started < 30


def test_a_non_finite_summary_number_is_a_report_error() -> None:
    assert report._non_finite({'a': [1.0, {'b': float('nan')}]}) == "summary['a'][1]['b'] = nan"
    assert report._non_finite({'a': [1.0, None, 'x', 2]}) is None
