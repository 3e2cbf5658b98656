"""The fuzz suite's parameter and argument findings, each as a fast test (issue 20).

- another node's parameter file given to a node with a required parameter (``replay``,
  ``bag_replay``) is named as such, not reported as "parameter 'file' is required";
- ``replay`` refuses an empty ``frame_id`` (no TF frame has an empty name);
- numeric parameters have a sanity upper bound (1e300 was accepted), stated in a message that
  the refused value breaks;
- ``inspect --max-gap`` / ``--length-unit`` are checked up front (a traceback, or exit 0);
- ``report --performer-regex`` must compile and have a group 1 (exit 0 without one).
"""

from __future__ import annotations

import importlib
import math
import re
from collections.abc import Callable
from dataclasses import fields
from pathlib import Path
from typing import Any

import pytest
from graph_helpers import one_line

ROOT = Path(__file__).resolve().parents[1]
AMC = ROOT / 'data/mocap/hdm05/amc/rotateArmsBothBackward1Reps'
AMC = AMC / 'HDM_bd_rotateArmsBothBackward1Reps_001_120.amc'

MODULES = {
    'replay': 'mocap_bridge.replay_node',
    'bag_replay': 'mocap_bridge.bag_replay_node',
    'ik_mapper': 'retarget_core.ik_mapper_node',
    'joint_limit_scaler': 'limit_filters.joint_limit_scaler_node',
    'velocity_limiter': 'limit_filters.velocity_limiter_node',
    'db_sim': 'db_sim_robot.db_sim_node',
}


def run_node(node: str, params: Path, capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    """``main(argv)`` of a node on one parameter file; (exit code, its one stderr line)."""
    main: Callable[[list[str]], int] = importlib.import_module(MODULES[node]).main
    code = main([node, '--ros-args', '--params-file', str(params)])
    return code, one_line(capsys.readouterr().err)


def params_file(path: Path, node: str, body: str) -> Path:
    path.write_text(f'{node}:\n  ros__parameters:\n{body}', encoding='utf-8')
    return path


# --- parameter files --------------------------------------------------------------------------
@pytest.mark.parametrize('node', ['replay', 'bag_replay'])
def test_another_nodes_file_is_named_before_a_required_parameter(
    node: str, tmp_path: Path, in_process: None, capsys: pytest.CaptureFixture[str]
) -> None:
    # it said "parameter 'file' is required" (or 'bag'), without naming the file
    other = params_file(tmp_path / 'learner.yaml', 'learner', '    gain: 0.5\n')
    code, line = run_node(node, other, capsys)
    assert code == 2
    assert line.startswith(f"[FATAL] {other}: nothing for node '/{node}' (the file is for "), line
    assert 'required' not in line


@pytest.mark.parametrize('value', ["''", "'   '"])
def test_replay_refuses_an_empty_frame_id(
    value: str, tmp_path: Path, in_process: None, capsys: pytest.CaptureFixture[str]
) -> None:
    path = params_file(tmp_path / 'r.yaml', 'replay', f'    file: {AMC}\n    frame_id: {value}\n')
    code, line = run_node('replay', path, capsys)
    assert code == 2
    assert line.startswith(f"[FATAL] {path}:4: replay: parameter 'frame_id': expected a TF "), line


#: (node, parameter, the message's bound) of every numeric parameter that took 1e300
HUGE = [
    ('ik_mapper', 'latency_budget_s', '0 <= latency_budget_s <= 10 [s]'),
    ('ik_mapper', 'lookahead_s', '0 <= lookahead_s <= 10 [s]'),
    ('ik_mapper', 'kinematics_delay_s', '0 <= kinematics_delay_s <= 0.5 [s]'),
    ('ik_mapper', 'rate_hz', '0 < rate_hz <= 10000 [Hz]'),
    ('joint_limit_scaler', 'margin', '0 <= margin <= 1 [fraction of an excursion]'),
    ('joint_limit_scaler', 'latency_budget_s', '0 <= latency_budget_s <= 10 [s]'),
    ('joint_limit_scaler', 'lookahead_s', '0 <= lookahead_s <= 10 [s]'),
    ('joint_limit_scaler', 'rate_hz', '0 < rate_hz <= 10000 [Hz]'),
    ('velocity_limiter', 'latency_budget_s', '0 <= latency_budget_s <= 10 [s]'),
    ('velocity_limiter', 'lookahead_s', '0 <= lookahead_s <= 10 [s]'),
    ('velocity_limiter', 'predict_s', '0 <= predict_s <= 10 [s]'),
    ('velocity_limiter', 'rate_hz', '0 < rate_hz <= 10000 [Hz]'),
    ('db_sim', 'rate_hz', '0 < rate_hz <= 10000 [Hz]'),
]


@pytest.mark.parametrize(('node', 'name', 'bound'), HUGE)
def test_a_huge_value_is_refused_with_its_sanity_bound(
    node: str,
    name: str,
    bound: str,
    tmp_path: Path,
    in_process: None,
    capsys: pytest.CaptureFixture[str],
) -> None:
    path = params_file(tmp_path / 'p.yaml', node, f'    {name}: 1.0e+300\n')
    code, line = run_node(node, path, capsys)
    assert code == 2
    assert line.startswith(f'[FATAL] {path}:3: {node}: {name}: '), line
    assert line.endswith(f'expected {bound}, got 1e+300'), line


def _params_classes() -> list[tuple[type, dict[str, Any]]]:
    from db_sim_robot.db_sim_node import DBSimParams
    from limit_filters.joint_limit_scaler_node import ScalerParams
    from limit_filters.velocity_limiter_node import VelocityParams
    from retarget_core.ik_mapper_node import IkParams

    return [(IkParams, {}), (ScalerParams, {}), (VelocityParams, {}), (DBSimParams, {})]


INTERVAL = re.compile(r'expected (-?[\d.]+) (<=|<) (\w+) <= ([\d.e+]+) \[[^]]+\], got (\S+)$')


@pytest.mark.parametrize('value', [1e300, math.inf, -1.0, 0.0, 1e-3, math.nan])
def test_interval_messages_agree_with_the_value_they_refuse(value: float) -> None:
    """Every 'expected L < name <= H' refusal names the parameter and a range the value is
    outside; every value inside it is accepted (no message contradicts itself)."""
    bounded = {name for _, name, _ in HUGE}
    for cls, required in _params_classes():
        for field in fields(cls):
            if not isinstance(field.default, float) or isinstance(field.default, bool):
                continue
            try:
                cls(**{**required, field.name: value})
            except Exception as exc:
                match = INTERVAL.search(str(exc))
                if field.name in bounded:
                    assert match is not None and match.group(3) == field.name, str(exc)
                if match:
                    low, op, high = float(match.group(1)), match.group(2), float(match.group(4))
                    inside = (value > low if op == '<' else value >= low) and value <= high
                    assert not inside, f'{cls.__name__}.{field.name}: {exc}'
            else:
                assert not math.isnan(value), f'{cls.__name__}.{field.name} accepts NaN'
                assert field.name not in bounded or value <= 10_000, (cls, field.name, value)


# --- command-line arguments -------------------------------------------------------------------
@pytest.mark.parametrize(
    ('option', 'value', 'expected'),
    [
        ('--max-gap', '-1', 'expected a gap length >= 0 [s]'),  # a ValueError traceback
        ('--max-gap', 'nan', 'expected a gap length >= 0 [s]'),  # a traceback too
        ('--max-gap', 'soon', "expected a number, got 'soon'"),
        ('--length-unit', '-1', 'expected metres per file unit, a finite number > 0'),  # exit 0
        ('--length-unit', 'nan', 'expected metres per file unit, a finite number > 0'),  # exit 0
        ('--length-unit', '0', 'expected metres per file unit, a finite number > 0'),
    ],
)
def test_inspect_checks_its_numbers_up_front(
    option: str, value: str, expected: str, capsys: pytest.CaptureFixture[str]
) -> None:
    from mocap_bridge import inspect_cli

    with pytest.raises(SystemExit) as done:
        inspect_cli.main([str(AMC), option, value])
    assert done.value.code == 2
    err = capsys.readouterr().err
    assert 'Traceback' not in err
    last = err.strip().splitlines()[-1]
    assert last.startswith(f'inspect: error: argument {option}: {expected}'), last


def test_inspect_still_takes_good_numbers(capsys: pytest.CaptureFixture[str]) -> None:
    from mocap_bridge import inspect_cli

    assert inspect_cli.main([str(AMC), '--max-gap', 'inf', '--length-unit', '0.01']) == 0


@pytest.mark.parametrize(
    ('regex', 'expected'),
    [
        ('HDM', "--performer-regex 'HDM': expected a group 1 that captures the performer"),
        ('(unclosed', "--performer-regex '(unclosed': not a valid regex (missing )"),
    ],
)
def test_report_refuses_a_performer_regex_without_group_1(
    regex: str, expected: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from puppet_bringup import report, report_cli

    # checked before the run folder is read (this one does not exist)
    assert report_cli.main([str(tmp_path / 'run'), '--performer-regex', regex]) == 2
    assert one_line(capsys.readouterr().err).startswith(f'report: {expected}')
    assert report.check_performer_regex(r'^HDM_([A-Za-z]+)_').groups == 1
    with pytest.raises(report.ReportError, match='performer regex'):
        report.make_report(tmp_path / 'run', performer_regex=regex)
