"""``run_trials``'s own bad input, and no process of a failed run left behind (issue 20).

- Bad arguments (``--out`` a file, ``--trials`` a folder that is not a bag, ``--timeout``
  -1, 0, nan, inf) and recorded trial bags that do not read — a wrong type on the human
  topic, damaged message content, no human frame — give one line and exit code 2, before
  anything starts. So do two sources of one trial and iteration (one bag name for both) and
  a graph of the project already running on the same ``ROS_DOMAIN_ID`` (an earlier run's
  orphan would feed this run's recorder: its trial went to ``<trial>_iter0`` and the real
  one to ``<trial>_iter0_1``, which the run never read, and it exited 0 with NaN).
- The recorder refuses a trial whose bag name is taken (reported, counted, not recorded),
  never writing a ``_1`` bag; the run's bag check fails on a bag with no human frame.
- A run that fails after its graph started — a node killed mid-trial, SIGTERM to
  ``run_trials``, a timeout — leaves no process: ``pgrep -g`` on the graph's process group
  (printed by ``run_trials``) finds none, nor do the pids seen during the run.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import signal
import subprocess
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import pytest

from puppet_bringup import graph_spec
from puppet_bringup.ros_orchestrator import (
    GraphFailed,
    Orchestrator,
    RunOptions,
    check_bag,
    main,
)
from puppet_graph.bag import BagWriter, read_bag
from puppet_graph.processes import NodeProcess, child_env, executable, group_members
from puppet_graph.recording import RecordOptions, TrialRecorder
from puppet_graph.trial import TrialEvent

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = ROOT / 'bags/reference/HDM_bd_rotateArmsBothBackward1Reps_001_120_iter0'
AMC = ROOT / 'data/mocap/hdm05/amc/throwBasketball/HDM_tr_throwBasketball_012_120.amc'
HUMAN = '/human/joint_states'
#: longest a graph test waits for the graph and its trial's player on a loaded machine [s]
STARTUP_S = 60.0


def run_trials(
    capsys: pytest.CaptureFixture[str], *args: str, domain: int | None = None
) -> tuple[int, list[str]]:
    """``run_trials ARGS`` in this process; its exit code and the lines it wrote on stderr."""
    with pytest.MonkeyPatch.context() as patch:
        if domain is not None:
            patch.setenv('ROS_DOMAIN_ID', str(domain))
        code = main(list(args))
    return code, capsys.readouterr().err.splitlines()


def copy_bag(
    target: Path,
    types: dict[str, str] | None = None,
    change: Callable[[str, int, bytes], bytes | None] | None = None,
) -> Path:
    """A copy of the reference bag written anew: topic types from ``types`` where given,
    each message's bytes through ``change(topic, n, data)`` (None: left out)."""
    counts: dict[str, int] = {}
    with BagWriter(target) as bag:
        for message in read_bag(REFERENCE):
            if message.topic not in counts:
                counts[message.topic] = 0
                bag.add_topic(message.topic, (types or {}).get(message.topic, message.msgtype))
            counts[message.topic] += 1
            data = change(message.topic, counts[message.topic], message.data) if change else None
            if change is None or data is not None:
                bag.write(message.topic, message.log_time_ns, data or message.data)
    return target


def without_frames(topic: str, n: int, data: bytes) -> bytes | None:
    return None if topic == HUMAN else data


def cut_fifth_frame(topic: str, n: int, data: bytes) -> bytes:
    return data[:20] if topic == HUMAN and n == 5 else data


# --- bad arguments and bad input bags: one line, exit 2, nothing started -----------------------
@pytest.mark.parametrize(
    ('args', 'expected'),
    [
        (['--out', 'FILE'], 'exists and is not a folder'),
        (['--trials', 'EMPTY'], 'EMPTY'),
        (['--timeout', '-1'], '--timeout: expected a finite time > 0'),
        (['--timeout', '0'], '--timeout: expected a finite time > 0'),
        (['--timeout', 'nan'], '--timeout: expected a finite time > 0'),
        (['--timeout', 'inf'], '--timeout: expected a finite time > 0'),
        (['--timeout', 'soon'], "--timeout: invalid float value: 'soon'"),
    ],
)
def test_a_bad_argument_is_one_line_and_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], args: list[str], expected: str
) -> None:
    (tmp_path / 'FILE').write_text('not a folder')
    (tmp_path / 'EMPTY').mkdir()
    given = {'--trials': str(REFERENCE), '--out': str(tmp_path / 'out')}
    given[args[0]] = str(tmp_path / args[1]) if args[1].isupper() else args[1]
    code, err = run_trials(capsys, *(word for pair in given.items() for word in pair))
    assert code == 2, err
    assert len(err) == 1 and err[0].startswith('run_trials: ') and expected in err[0], err
    assert not (tmp_path / 'out' / 'logs').exists()  # no node was started


@pytest.mark.parametrize(
    ('name', 'text', 'expected'),
    [
        ('take.npz', 'PK', "unknown motion file extension '.npz'"),
        ('empty.amc', '', 'expected an ASF skeleton'),
        ('short.bvh', 'HIERARCHY\n', 'short.bvh:'),
    ],
)
def test_a_motion_file_that_does_not_read_is_refused_before_the_graph_starts(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], name: str, text: str, expected: str
) -> None:
    (tmp_path / name).write_text(text)
    out = tmp_path / 'out'
    code, err = run_trials(capsys, '--trials', str(tmp_path / name), '--out', str(out))
    assert code == 2, err
    assert len(err) == 1 and err[0].startswith(f'run_trials: --trials: {tmp_path / name}:'), err
    assert expected in err[0], err
    assert not (out / 'logs').exists()  # no node was started


@pytest.mark.parametrize('damage', ['wrong type', 'cut message', 'no frames'])
def test_a_recorded_trial_bag_that_does_not_read_is_refused_before_the_graph_starts(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], damage: str
) -> None:
    bag = tmp_path / 'damaged'
    if damage == 'wrong type':  # the "bag whose schema is wrong"
        copy_bag(bag, types={HUMAN: 'std_msgs/msg/String'})
    elif damage == 'cut message':  # CRC-valid content that does not deserialize
        copy_bag(
            bag, change=lambda topic, n, data: data[:20] if topic == HUMAN and n == 5 else data
        )
    else:
        copy_bag(bag, change=without_frames)
    out = tmp_path / 'out'
    code, err = run_trials(capsys, '--trials', str(bag), '--out', str(out))
    assert code == 2, err
    assert len(err) == 1 and err[0].startswith(f'run_trials: {bag}'), err
    if damage != 'no frames':
        assert HUMAN in err[0], err
    assert not (out / 'logs').exists()


def test_two_sources_of_one_trial_and_iteration_are_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    other = tmp_path / 'elsewhere' / AMC.name  # the same trial label, another file
    other.parent.mkdir()
    shutil.copy(AMC, other)
    shutil.copy(ROOT / 'data/mocap/hdm05/asf/HDM_tr.asf', other.parent)  # it reads as a motion
    code, err = run_trials(capsys, '--trials', str(AMC), str(other), '--out', str(tmp_path / 'o'))
    assert code == 2, err
    assert len(err) == 1 and str(AMC) in err[0] and str(other) in err[0], err
    assert f'{AMC.stem}_iter0' in err[0]


def test_a_graph_already_running_on_the_domain_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], ros_domain: int
) -> None:
    orphan = NodeProcess(
        'puppet_graph',
        'record',
        log_dir=tmp_path / 'orphan',
        env=child_env(ros_domain),
        params={'output_dir': str(tmp_path / 'orphan' / 'bags')},
    ).start()
    try:
        out = tmp_path / 'out'
        code, err = run_trials(
            capsys, '--trials', str(REFERENCE), '--out', str(out), domain=ros_domain
        )
        assert code == 2, err
        assert len(err) == 1 and f'ROS_DOMAIN_ID {ros_domain}' in err[0], err
        assert f'pid {orphan.pid} (record)' in err[0], err
        assert not (out / 'logs').exists()
    finally:
        orphan.stop()  # (still starting, maybe: its exit code is not the point)


# --- the recorder and the bag check ------------------------------------------------------------
class Writer:
    def __init__(self, path: Path) -> None:
        self.path, self.messages = path, 0

    def add_topic(self, name: str, msgtype: str, *, qos_profiles: object = None) -> None:
        pass

    def write(self, topic: str, log_time_ns: int, cdr: bytes) -> None:
        self.messages += 1

    def flush_if_due(self) -> bool:
        return False

    def close(self) -> None:
        pass


def test_the_recorder_refuses_a_trial_whose_bag_name_is_taken(tmp_path: Path) -> None:
    (tmp_path / 'take_iter0').mkdir()  # e.g. what an earlier run's orphan had recorded
    writers: list[Writer] = []
    errors: list[str] = []
    recorder = TrialRecorder(
        RecordOptions(output_dir=str(tmp_path), preroll_s=0.1),
        lambda path: writers.append(Writer(path)) or writers[-1],
        frozenset(),
        lambda _: None,
        report=errors.append,
    )
    ns = 1_000_000_000
    for iteration in range(2):  # the taken name, then a free one
        t = iteration * 10 * ns
        start = TrialEvent('start', 'take', iteration, t, 2, 120.0)
        recorder.on_event(start, '/trial/events', 'std_msgs/msg/String', b'start', t)
        for k in range(3):
            recorder.on_message(HUMAN, 'sensor_msgs/msg/JointState', b'frame', t + k)
        end = TrialEvent('end', 'take', iteration, t, 2, 120.0)
        recorder.on_event(end, '/trial/events', 'std_msgs/msg/String', b'end', t + 5)
        recorder.tick(t + 5 * ns)  # past the end's grace: closed
        recorder.on_message(HUMAN, 'sensor_msgs/msg/JointState', b'late', t + 6 * ns)
        recorder.tick(t + 8 * ns)  # past the preroll: a live bag for what came after
    recorder.close()
    names = [w.path.name for w in writers]
    assert 'take_iter0_1' not in names and 'take_iter0' not in names, names
    # the next trial has its bag; what came outside both trials went to live bags
    assert [n for n in names if not n.startswith('live_')] == ['take_iter1'], names
    assert recorder.refused == [tmp_path / 'take_iter0']
    assert recorder.dropped == 5  # the refused trial's events and frames
    assert len(errors) == 1 and str(tmp_path / 'take_iter0') in errors[0], errors
    assert 'not recorded' in errors[0]


def test_a_trial_whose_bag_exists_before_it_is_played_fails_naming_the_bag(
    tmp_path: Path,
) -> None:
    orchestrator = Orchestrator(RunOptions((AMC,), 0, tmp_path), child_env())
    taken = tmp_path / 'bags' / f'{AMC.stem}_iter0'  # what another source had recorded
    taken.mkdir(parents=True)
    with pytest.raises(GraphFailed, match=f'{taken} exists before its trial was played'):
        orchestrator.play(AMC, AMC.stem, 0)  # (nothing is started: it fails first)


def test_the_bag_check_fails_on_a_bag_without_human_frames(tmp_path: Path) -> None:
    bag = copy_bag(
        tmp_path / 'bag', change=lambda topic, n, data: None if topic == HUMAN else data
    )
    with pytest.raises(GraphFailed, match=f'{bag}: {HUMAN} holds no frame'):
        check_bag(bag)


# --- a failed run leaves no process ------------------------------------------------------------
def group_of(line: str) -> int:
    found = re.search(r'graph in process group (\d+)', line)
    assert found, line
    return int(found.group(1))


def members(pgid: int) -> dict[int, str]:
    """pid → command line of the live processes in group ``pgid``."""
    out = {}
    for pid in group_members(pgid):
        try:
            out[pid] = Path(f'/proc/{pid}/cmdline').read_bytes().replace(b'\0', b' ').decode()
        except OSError:
            continue
    return out


@contextmanager
def run_trials_process(domain: int, out: Path, *args: str) -> Iterator[tuple[Any, int]]:
    """``run_trials --trials REFERENCE --out OUT ARGS`` as its own process; it and the
    process group of its graph. On the way out, whatever is left is killed (the assertions
    are the test's)."""
    command = [str(executable('puppet_bringup', 'run_trials')), '--trials', str(REFERENCE)]
    process = subprocess.Popen(
        [*command, '--out', str(out), *args],
        env=child_env(domain),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    pgid = None
    try:
        assert process.stdout is not None
        pgid = group_of(process.stdout.readline())
        yield process, pgid
    finally:
        if process.poll() is None:
            process.kill()
        process.wait()
        if pgid is not None and group_members(pgid):
            os.killpg(pgid, signal.SIGKILL)


def wait_for_player(pgid: int) -> dict[int, str]:
    """The graph's processes once the trial bag's player is among them."""
    deadline = time.monotonic() + STARTUP_S
    while time.monotonic() < deadline:
        seen = members(pgid)
        if any('bag_replay' in command for command in seen.values()):
            return seen
        time.sleep(0.05)
    raise AssertionError(f'no bag_replay in process group {pgid}: {members(pgid)}')


def assert_none_left(pgid: int, seen: dict[int, str]) -> None:
    """No process in the graph's group (``pgrep -g``), none of those seen alive."""
    done = subprocess.run(['pgrep', '-g', str(pgid)], capture_output=True, text=True)
    assert done.returncode == 1 and not done.stdout, done.stdout
    left = {pid: command for pid, command in seen.items() if Path(f'/proc/{pid}').exists()}
    assert not left, left


def test_a_node_killed_mid_trial_fails_the_run_and_leaves_no_process(
    tmp_path: Path, ros_domain: int
) -> None:
    out = tmp_path / 'out'
    with run_trials_process(ros_domain, out, '--rate-scale', '0.25') as (process, pgid):
        seen = wait_for_player(pgid)
        (victim,) = [pid for pid, command in seen.items() if '/ik_mapper ' in command]
        os.kill(victim, signal.SIGKILL)
        _, err = process.communicate(timeout=STARTUP_S)
    assert process.returncode == 1, err
    # the failure names the trial, its bag and the node
    bag = out / 'bags' / f'{REFERENCE.name}'
    assert f'iteration 0 ({REFERENCE} -> {bag}): node ik_mapper exited (code -9)' in err, err
    assert_none_left(pgid, seen)  # the bag's player included (it was left before)
    run = json.loads((out / 'run.json').read_text())
    assert run['process_group'] == pgid


def test_sigterm_to_run_trials_mid_trial_ends_its_whole_graph(
    tmp_path: Path, ros_domain: int
) -> None:
    with run_trials_process(ros_domain, tmp_path / 'out', '--rate-scale', '0.25') as (
        process,
        pgid,
    ):
        seen = wait_for_player(pgid)
        process.send_signal(signal.SIGTERM)
        _, err = process.communicate(timeout=STARTUP_S)
    assert process.returncode == 128 + signal.SIGTERM, err
    assert 'run_trials: interrupted (SIGTERM)' in err, err
    assert len(seen) >= len(graph_spec.NODES) + 1, seen
    assert_none_left(pgid, seen)


def test_a_timeout_fails_the_run_and_leaves_no_process(tmp_path: Path, ros_domain: int) -> None:
    with run_trials_process(ros_domain, tmp_path / 'out', '--timeout', '0.5') as (process, pgid):
        seen = members(pgid)  # the graph is starting
        _, err = process.communicate(timeout=STARTUP_S)
    assert process.returncode == 1, err
    assert 'after 0.5 s' in err, err
    assert len(seen) >= 1, seen
    assert_none_left(pgid, seen)
