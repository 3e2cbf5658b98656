"""Every entry point refuses bad input with one located line and exit code 2 (issue 20).

Nodes: a missing, unparsable, empty or special parameter file, wrong types, NaN, values out of
range, unknown names and another node's file — for all eight nodes, called in-process through
their ``main(argv)`` (the command line is checked before rclpy starts; a bad value stops the
node in its constructor), plus two real processes for what only a process shows (rcl's own
stderr lines, a FIFO that would block). Streams: a frame beyond the sanity range is a counted
drop. CLIs: ``limit``, ``retarget`` and ``learn`` on bad files and arguments.
"""

from __future__ import annotations

import importlib
import math
import os
import re
import subprocess
from collections.abc import Callable
from dataclasses import fields
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from graph_helpers import one_line

from puppet_graph import ros_io
from puppet_graph.joint_stream import Dropped, JointFrameChecker
from puppet_graph.processes import child_env

ROOT = Path(__file__).resolve().parents[1]
AMC = ROOT / 'data/mocap/hdm05/amc/rotateArmsBothBackward1Reps'
AMC = AMC / 'HDM_bd_rotateArmsBothBackward1Reps_001_120.amc'
BAG = ROOT / 'bags/reference/HDM_bd_rotateArmsBothBackward1Reps_001_120_iter0'

#: node → (module with main, required parameters, a float parameter, a value out of its range)
NODES: dict[str, tuple[str, dict[str, str], str, str]] = {
    'replay': ('mocap_bridge.replay_node', {'file': str(AMC)}, 'rate_scale', '-1.0'),
    'record': ('puppet_graph.record_node', {}, 'flush_period_s', '0.0'),
    'bag_replay': ('mocap_bridge.bag_replay_node', {'bag': str(BAG)}, 'rate_scale', '0.0'),
    'ik_mapper': ('retarget_core.ik_mapper_node', {}, 'rate_hz', '0.0'),
    'joint_limit_scaler': ('limit_filters.joint_limit_scaler_node', {}, 'margin', '-1.0'),
    'velocity_limiter': ('limit_filters.velocity_limiter_node', {}, 'default_k_s', '-5.0'),
    'db_sim': ('db_sim_robot.db_sim_node', {}, 'stale_timeout_s', '-1.0'),
    'learner': ('tracking_learner.learner_node', {}, 'gain', '2.5'),
}


def call(node: str, *ros_args: str, capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    """``main(argv)`` of a node with its required parameters; (exit code, stderr)."""
    module, required, _, _ = NODES[node]
    argv = [node, '--ros-args', *(a for k, v in required.items() for a in ('-p', f'{k}:={v}'))]
    main: Callable[[list[str]], int] = importlib.import_module(module).main
    code = main([*argv, *ros_args])
    return code, capsys.readouterr().err


def params_file(path: Path, node: str, body: str) -> Path:
    path.write_text(f'{node}:\n  ros__parameters:\n{body}', encoding='utf-8')
    return path


# --- parameter files --------------------------------------------------------------------------
@pytest.mark.parametrize('node', NODES)
def test_missing_and_unparsable_parameter_files(
    node: str, tmp_path: Path, in_process: None, capsys: pytest.CaptureFixture[str]
) -> None:
    missing = tmp_path / 'missing.yaml'
    code, err = call(node, '--params-file', str(missing), capsys=capsys)
    assert code == 2
    assert one_line(err) == f'[FATAL] {missing}: parameter file not found (--params-file)'
    broken = tmp_path / 'broken.yaml'
    broken.write_text(f'{node}:\n  ros__parameters:\n    a: [1\n', encoding='utf-8')
    code, err = call(node, '--params-file', str(broken), capsys=capsys)
    assert code == 2
    assert one_line(err).startswith(f'[FATAL] {broken}:4: not valid YAML ('), err


@pytest.mark.parametrize(
    ('text', 'expected'),
    [
        ('', 'got an empty file or no mapping'),
        ('- a\n- b\n', 'got an empty file or no mapping'),
        ('learner:\n  gain: 1.0\n', ":2: learner/gain: expected '<node name>: ros__parameters"),
        ('learner:\n  ros__parameters: [1, 2]\n', ':2: learner.ros__parameters: expected a'),
        ('\x89PNG\x00', 'not valid YAML'),
    ],
)
def test_parameter_files_that_are_no_parameter_files(
    text: str, expected: str, tmp_path: Path, in_process: None, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / 'p.yaml'
    path.write_text(text, encoding='utf-8')
    code, err = call('learner', '--params-file', str(path), capsys=capsys)
    assert code == 2
    line = one_line(err)
    assert line.startswith(f'[FATAL] {path}') and expected in line, line


@pytest.mark.parametrize('node', NODES)
def test_bad_values_name_the_file_line_parameter_and_expectation(
    node: str, tmp_path: Path, in_process: None, capsys: pytest.CaptureFixture[str]
) -> None:
    _, _, name, out_of_range = NODES[node]
    nan = params_file(tmp_path / 'nan.yaml', node, f'    {name}: .nan\n')
    code, err = call(node, '--params-file', str(nan), capsys=capsys)
    assert code == 2
    assert one_line(err) == f'[FATAL] {nan}:3: {node}: {name}: expected a number, got nan'
    code, err = call(node, '-p', f'{name}:=fast', capsys=capsys)
    assert code == 2
    assert one_line(err) == (
        f'[FATAL] command line (-p {name}:=fast): {node}: {name}: expected a number, '
        "got 'fast' (a string)"
    )
    bad = params_file(tmp_path / 'range.yaml', node, f'    {name}: {out_of_range}\n')
    code, err = call(node, '--params-file', str(bad), capsys=capsys)
    assert code == 2
    line = one_line(err)
    assert line.startswith(f'[FATAL] {bad}:3: {node}: ') and name in line, line
    assert line.endswith(f'got {float(out_of_range)}'), line
    typo = params_file(tmp_path / 'typo.yaml', node, f'    {name}x: 1.0\n')
    code, err = call(node, '--params-file', str(typo), capsys=capsys)
    assert code == 2
    line = one_line(err)
    assert line.startswith(f'[FATAL] {typo}:3: {node}: unknown parameter(s) {name}x'), line
    assert f'(did you mean {name}?)' in line


def test_another_nodes_file_and_integers_for_numbers(
    tmp_path: Path, in_process: None, capsys: pytest.CaptureFixture[str]
) -> None:
    other = params_file(tmp_path / 'learner.yaml', 'learner', '    gain: 0.5\n')
    code, err = call('db_sim', '--params-file', str(other), capsys=capsys)
    assert code == 2
    assert one_line(err).startswith(f"[FATAL] {other}: nothing for node '/db_sim' (the file is")
    # an integer is a fine number (rclpy alone refuses 1 for a DOUBLE): refused only by range
    code, err = call('learner', '-p', 'gain:=2', capsys=capsys)
    assert code == 2
    assert one_line(err) == (
        '[FATAL] command line (-p gain:=2): learner: gain: expected 0 < gain < 2, got 2.0'
    )
    code, err = call('joint_limit_scaler', '-p', 'joints:=L_EB', capsys=capsys)
    assert code == 2
    assert "joints: expected a list of strings (e.g. ['a', 'b']), got 'L_EB'" in one_line(err)
    code, err = call('velocity_limiter', '-p', 'joint_limits.L_EB.max_position:=3', capsys=capsys)
    assert code == 2
    assert one_line(err).startswith(
        '[FATAL] command line (-p joint_limits.L_EB.max_position:=3): velocity_limiter: '
        "joint_limits.L_EB.max_position: may only tighten the robot description's limits"
    )
    code, err = call(
        'velocity_limiter', '-p', 'joint_limits.L_SFE.max_acceleration:=1000.0', capsys=capsys
    )
    assert code == 2
    assert "joint_limits.L_SFE.max_acceleration: may only tighten the robot description's" in (
        one_line(err)
    )


@pytest.mark.parametrize('value', ['.nan', '-5.0', '0.9'])
def test_velocity_limiter_refuses_a_bad_default_k_s(
    value: str, in_process: None, capsys: pytest.CaptureFixture[str]
) -> None:
    # it ran on the robot's per-joint proposal for anything not > 0 (NaN and -5.0 included)
    code, err = call('velocity_limiter', '-p', f'default_k_s:={value}', capsys=capsys)
    assert code == 2
    assert 'velocity_limiter: default_k_s: expected ' in one_line(err)


def test_a_bad_command_line_is_one_line_from_a_real_process(tmp_path: Path) -> None:
    """rcl prints its own error lines before it raises; a FIFO would block its file reader."""
    env = child_env(None, {'ROS_DOMAIN_ID': '0', 'ROS_LOG_DIR': str(tmp_path / 'log')})
    exe = ROOT / 'ros_ws/install/tracking_learner/lib/tracking_learner/learner'
    fifo = tmp_path / 'fifo.yaml'
    os.mkfifo(fifo)
    for args, expected in [
        (['-p', 'gain'], "[FATAL] command line: -p gain: expected '-p name:=value'"),
        (['--params-file', str(fifo)], f'[FATAL] {fifo}: expected a parameter file (YAML),'),
    ]:
        done = subprocess.run(
            [str(exe), '--ros-args', *args], env=env, capture_output=True, text=True, timeout=30
        )
        assert done.returncode == 2, done.stderr
        assert one_line(done.stderr + done.stdout).startswith(expected), done.stderr


# --- no message contradicts itself -----------------------------------------------------------
def _params_classes() -> list[tuple[type, dict[str, Any]]]:
    from db_sim_robot.db_sim_node import DBSimParams
    from limit_filters.joint_limit_scaler_node import ScalerParams
    from limit_filters.velocity_limiter_node import VelocityParams
    from mocap_bridge.replay import ReplayOptions
    from retarget_core.ik_mapper_node import IkParams
    from tracking_learner.learner_node import LearnerParams
    from tracking_learner.learning import LearningOptions

    return [
        (IkParams, {}),
        (ScalerParams, {}),
        (VelocityParams, {}),
        (DBSimParams, {}),
        (LearnerParams, {}),
        (LearningOptions, {}),
        (ReplayOptions, {'file': 'x.amc'}),
    ]


BOUND = re.compile(r'expected (a finite number |a number |)(>=|>) (-?[\d.]+), got (\S+)')


@pytest.mark.parametrize('value', [0.0, -1.0, math.nan, math.inf, -math.inf])
def test_range_messages_agree_with_the_value_they_refuse(value: float) -> None:
    """'expected >= 0, got 0.0' (ik_mapper's rate_hz) and 'expected >= 0, got inf' refused a
    value the message allows; every refusal must state a bound the value breaks, and NaN is
    refused by every float parameter."""
    for cls, required in _params_classes():
        for field in fields(cls):
            if not isinstance(field.default, float) or isinstance(field.default, bool):
                continue
            try:
                cls(**{**required, field.name: value})
            except Exception as exc:
                message = str(exc)
                assert field.name in message, message
                match = BOUND.search(message)
                if match:
                    finite, op, bound = match.group(1), match.group(2), float(match.group(3))
                    allowed = value >= bound if op == '>=' else value > bound
                    assert not allowed or (finite == 'a finite number ' and math.isinf(value)), (
                        f'{cls.__name__}.{field.name}: {message}'
                    )
            else:
                assert not math.isnan(value), f'{cls.__name__}.{field.name} accepts NaN'


# --- streams ----------------------------------------------------------------------------------
def test_a_frame_beyond_the_sanity_range_is_a_counted_drop() -> None:
    names = ['a', 'b']
    checker = JointFrameChecker(names)
    bound = ros_io.MAX_ABS_JOINT_ANGLE
    assert not isinstance(ros_io.checked_frame(checker, 1, names, [0.1, 0.2], bound), Dropped)
    bad = ros_io.checked_frame(checker, 2, names, [0.1, 1e300], bound)
    assert isinstance(bad, Dropped) and bad.reason == 'out_of_range'
    assert 'position of b: 1e+300 rad is outside |position| <= 25.1327 rad' == bad.detail
    assert checker.last_stamp_ns == 1 and checker.accepted == 1
    assert checker.drops['out_of_range'] == 1
    # the dropped frame's stamp was not taken: a good frame with it is used
    assert not isinstance(ros_io.checked_frame(checker, 2, names, [0.1, -3.0], bound), Dropped)


# --- CLIs -------------------------------------------------------------------------------------
@pytest.fixture(scope='module')
def retargeted(tmp_path_factory: pytest.TempPathFactory) -> Path:
    from retarget_core.retarget_cli import main

    out = tmp_path_factory.mktemp('retarget') / 'r.npz'
    assert main([str(AMC), '--out', str(out)]) == 0
    return out


@pytest.mark.parametrize(
    ('damage', 'expected'),
    [
        ('no_joints', 'names: no joints (expected at least one)'),
        ('complex', 'q: expected real numbers, got complex128 values'),
        ('text', 'q: expected real numbers, got <U'),
        ('huge', 'q: frame 40, joint L_EB: 1e+300 rad is outside the sanity range |q| <= 25.13'),
        ('complex_t', 't: expected real numbers, got complex128 values'),
    ],
)
def test_limit_refuses_damaged_trials(
    damage: str,
    expected: str,
    retargeted: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    from limit_filters.limit_cli import main

    with np.load(retargeted) as data:
        names, t, q = data['names'], data['t'], data['q']
    if damage == 'no_joints':
        names, q = names[:0], q[:, :0]
    elif damage == 'complex':
        q = q + 0.5j  # the imaginary part was dropped silently (exit 0)
    elif damage == 'text':
        q = q.astype(str)
    elif damage == 'huge':
        q = q.copy()
        q[40, list(names).index('L_EB')] = 1e300  # moved all 92 output frames (exit 0)
    elif damage == 'complex_t':
        t = t + 0j
    path = tmp_path / 'in.npz'
    np.savez(path, names=names, t=t, q=q)
    code = main([str(path), '--out', str(tmp_path / 'out.npz')])
    assert code == 2
    assert one_line(capsys.readouterr().err).startswith(f'{path}: {expected}')
    assert not (tmp_path / 'out.npz').exists()


def test_limit_refuses_an_empty_input_and_a_binary_robot_config(
    retargeted: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from limit_filters.limit_cli import main

    empty = tmp_path / 'empty.npz'
    empty.write_bytes(b'')  # was an EOFError traceback
    assert main([str(empty), '--out', str(tmp_path / 'o.npz')]) == 2
    assert one_line(capsys.readouterr().err).startswith(f'{empty}: not a readable npz file')
    # was a UnicodeDecodeError traceback
    code = main([str(retargeted), '--robot-config', str(retargeted), '--out', str(tmp_path / 'o')])
    assert code == 2
    assert one_line(capsys.readouterr().err).endswith(
        f'{retargeted}: not a text file (a YAML robot description expected)'
    )
    assert not list(tmp_path.glob('o*'))


def test_retarget_map_and_out(
    retargeted: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from retarget_core.retarget_cli import main

    capsys.readouterr()
    code = main([str(AMC), '--map', str(retargeted), '--out', str(tmp_path / 'x.npz')])
    assert code == 2
    assert one_line(capsys.readouterr().err).endswith(
        f'{retargeted}: not a text file (a YAML map expected)'
    )
    folder = tmp_path / 'folder'
    folder.mkdir()
    assert main([str(AMC), '--out', str(folder)]) == 2
    assert (
        one_line(capsys.readouterr().err)
        == f'{folder}: is a folder; expected an output file name (.npz)'
    )
    assert not (tmp_path / 'folder.npz').exists()
    # np.savez adds '.npz': the message names the file written
    assert main([str(AMC), '--out', str(tmp_path / 'plain')]) == 0
    assert capsys.readouterr().out.rstrip().endswith(f'-> {tmp_path / "plain.npz"}')
    assert (tmp_path / 'plain.npz').is_file()
    assert main([str(AMC), '--threshold-deg', 'nan', '--out', str(tmp_path / 'y.npz')]) == 2
    assert one_line(capsys.readouterr().err) == (
        'retarget: --threshold-deg: expected an angle in (0, 45) [deg], got nan'
    )


def test_learn_refuses_an_output_that_is_a_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from puppet_bringup.learn_cli import main

    file = tmp_path / 'afile'
    file.write_text('')
    assert main([str(AMC), '--iterations', '1', '--out', str(file)]) == 2
    assert (
        one_line(capsys.readouterr().err) == f'learn: --out {file}: is a file; expected a folder'
    )
    assert main([str(AMC), '--iterations', '1', '--out', str(file / 'sub')]) == 2
    assert one_line(capsys.readouterr().err) == (
        f'learn: --out {file / "sub"}: cannot create the folder (Not a directory)'
    )
