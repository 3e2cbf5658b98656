"""Broken parameter files for the graph's eight nodes.

Each case starts from the node's shipped file (``ros_ws/src/<pkg>/config/<node>.yaml``),
made runnable here (a bag copy for ``bag_replay``, ``rate_scale: .inf`` for the players, a
temporary ``output_dir`` for ``record``), then breaks it:

- the file: missing, unparsable YAML, a section for another node only;
- each parameter: a value of the wrong type (a string for a number, a number for a string,
  ``maybe`` for a bool, a number for a list);
- each numeric parameter, the values outside what it documents (NaN, negative, zero, huge),
  each string parameter that must name something: empty, or a path that does not exist.

``VALUES`` lists, per node and parameter, which of those are invalid (the config file's
comments and the README say what each means). Only invalid values are made: every case
must be refused, exit 2, the last line naming the parameter (or the file; for a path that
is not there, the path).
"""

from __future__ import annotations

import math
import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from .bags import BAG
from .outcome import ROOT, Invocation

#: node -> package (the config file is ros_ws/src/<package>/config/<node>.yaml)
NODES = {
    'replay': 'mocap_bridge',
    'record': 'puppet_graph',
    'bag_replay': 'mocap_bridge',
    'ik_mapper': 'retarget_core',
    'joint_limit_scaler': 'limit_filters',
    'velocity_limiter': 'limit_filters',
    'db_sim': 'db_sim_robot',
    'learner': 'tracking_learner',
}
#: nodes that end by themselves when their input is done (the players)
ONE_SHOT = ('replay', 'bag_replay')
MISSING = '/nonexistent/fuzz/missing.file'

# which invalid values each parameter gets, beside a value of the wrong type (all get that)
_POS = ('nan', 'negative', 'zero')  # > 0
_NONNEG = ('nan', 'negative')  # >= 0
_PATH = ('missing',)  # '' = the default; a path that does not exist is an error
VALUES: dict[str, dict[str, tuple[str, ...]]] = {
    'replay': {
        'file': ('empty', 'missing'),
        'serve': (),
        'asf': _PATH,
        'rate_scale': _POS,
        'iterations': ('negative', 'zero'),
        'first_iteration': ('negative',),
        'loop': (),
        'start_delay': _NONNEG,
        'performer_lead': _NONNEG,
        'iteration_pause': _NONNEG,
        'trial': (),
        'frame_id': ('empty',),
        'wait_for_subscribers': ('negative',),
        'wait_for_event_subscribers': ('negative',),  # -1 is "as above": -5 is not
        'wait_timeout': ('nan', 'negative'),
        'exit_when_done': (),
        'length_unit': _NONNEG,
        'max_gap_s': _NONNEG,
    },
    'record': {
        'output_dir': ('empty',),
        'topics': (),
        'end_grace_s': _NONNEG,
        'idle_timeout_s': _POS,
        'flush_period_s': _POS,
    },
    'bag_replay': {
        'bag': ('empty', 'missing'),
        'topics': (),
        'rate_scale': _POS,
        'start_delay': _NONNEG,
        'wait_for_subscribers': ('negative',),
        'wait_topics': (),
        'wait_for_event_subscribers': ('negative',),
        'wait_timeout': ('nan', 'negative'),
        'exit_when_done': (),
        'salvage': (),
    },
    'ik_mapper': {
        'robot_description_file': _PATH,
        'robot_map_file': _PATH,
        'skeleton_map_file': _PATH,
        'singular_threshold_deg': (*_POS, 'huge'),
        'lookahead_s': (*_NONNEG, 'huge'),
        'kinematics_delay_s': (*_NONNEG, 'huge'),
        'rate_hz': (*_POS, 'huge'),
        'idle_timeout_s': _POS,
        'hold_s': _NONNEG,
        'publish_robot_description': (),
    },
    'joint_limit_scaler': {
        'robot_description_file': _PATH,
        'robot_config_file': _PATH,
        'joints': (),
        'margin': (*_NONNEG, 'huge'),
        'default_mode': ('empty',),
        'modes': (),
        'coupled_groups': (),
        'lookahead_s': (*_NONNEG, 'huge'),
        'rate_hz': (*_POS, 'huge'),
        'recovery_s': _NONNEG,
        'idle_timeout_s': _POS,
        'repair_self_collision': (),
    },
    'velocity_limiter': {
        'robot_description_file': _PATH,
        'robot_config_file': _PATH,
        'joints': (),
        'default_k_s': (*_NONNEG, 'huge'),  # 0 = the robot YAML's; stable below 0.686
        'k_s_rate_hz': (*_POS, 'huge'),
        'k_s': (),
        'lookahead_s': (*_NONNEG, 'huge'),
        'rate_hz': (*_POS, 'huge'),
        'idle_timeout_s': _POS,
        'continue_across_trials': (),
    },
    'db_sim': {
        'mode': ('empty',),
        'robot_description_file': _PATH,
        'robot_config_file': _PATH,
        'rate_hz': (*_POS, 'huge'),
        'stale_timeout_s': _POS,
        'feedforward': ('empty',),
        'feedforward_timeout_s': _NONNEG,
        'initial_position': (),
        'hold_publish_hz': _NONNEG,
        'live_tick_s': _POS,
        'approach_speed': (*_NONNEG, 'huge'),
        'settle_s': _NONNEG,
        'plant_mismatch': _PATH,
        'self_collision': (),
        'self_collision_margin_m': _NONNEG,
    },
    'learner': {
        'gain': (*_POS, 'huge'),  # (0, 2)
        'lowpass_hz': _NONNEG,
        'actuator_lag_s': _NONNEG,
        'model_gain': _NONNEG,
        'robot_description_file': _PATH,
        'save_dir': (),
    },
}


def config_file(node: str) -> Path:
    """The node's shipped parameter file."""
    return ROOT / 'ros_ws' / 'src' / NODES[node] / 'config' / f'{node}.yaml'


def shipped(node: str) -> dict[str, Any]:
    """The node's shipped parameters."""
    data = yaml.safe_load(config_file(node).read_text())
    params: dict[str, Any] = data[node]['ros__parameters']
    return params


def _runnable(node: str, params: dict[str, Any], tmp: Path) -> dict[str, Any]:
    """``params`` made runnable in ``tmp`` (no writes into the project, players fast)."""
    params = dict(params)
    if node == 'bag_replay':
        bag = tmp / BAG.name
        if not bag.exists():
            shutil.copytree(BAG, bag)
        params['bag'] = str(bag)
    if node in ONE_SHOT:
        params['rate_scale'] = math.inf
    if node == 'record':
        params['output_dir'] = str(tmp / 'recorded')
    return params


def wrong_type(value: object) -> object:
    """A value of another type than ``value``'s."""
    if isinstance(value, bool):
        return 'maybe'
    if isinstance(value, int | float):
        return 'fast'
    if isinstance(value, str):
        return 42
    return 3.5  # for a list


def bad_value(kind: str, default: object) -> object:
    """The invalid value ``kind`` for a parameter whose default is ``default``."""
    is_int = isinstance(default, int) and not isinstance(default, bool)
    return {
        'nan': math.nan,
        'negative': -5 if is_int else -5.0,
        'zero': 0 if is_int else 0.0,
        'huge': 10**15 if is_int else 1e300,
        'empty': '',
        'missing': MISSING,
    }[kind]


@dataclass(frozen=True)
class ParamCase:
    """One broken parameter file.

    Attributes:
        id: ``params-<node>-<parameter>-<what>`` or ``params-<node>-<file damage>``.
        node: the node.
        param: the broken parameter (``''`` for damage to the file itself).
        kind: ``wrong-type``, a :func:`bad_value` kind, or ``yaml-missing``,
            ``yaml-unparsable``, ``yaml-other-node``, ``valid`` (the control).
    """

    id: str
    node: str
    param: str
    kind: str

    @property
    def expect(self) -> str:
        """``intact`` for the control, else ``damaged``."""
        return 'intact' if self.kind == 'valid' else 'damaged'

    def build(self, tmp: Path) -> Invocation:
        """Write the parameter file in ``tmp`` and say how to run the node on it."""
        tmp.mkdir(parents=True, exist_ok=True)
        path = tmp / f'{self.node}.yaml'
        params = _runnable(self.node, shipped(self.node), tmp)
        locators: tuple[str, ...] = (self.param,) if self.param else (str(path),)
        if self.kind == 'missing':  # the path that is not there names the place as well
            locators = (self.param, MISSING)
        if self.kind == 'yaml-missing':
            path = tmp / 'absent' / f'{self.node}.yaml'
            locators = (str(path),)
        elif self.kind == 'yaml-unparsable':
            path.write_text(f'{self.node}:\n  ros__parameters:\n    rate_hz: [1.0,\n  oops: {{\n')
        elif self.kind == 'yaml-other-node':
            other = 'learner' if self.node != 'learner' else 'db_sim'
            path.write_text(yaml.safe_dump({other: {'ros__parameters': shipped(other)}}))
        else:
            if self.kind == 'wrong-type':
                params[self.param] = wrong_type(params[self.param])
            elif self.kind != 'valid':
                params[self.param] = bad_value(self.kind, params[self.param])
            path.write_text(yaml.safe_dump({self.node: {'ros__parameters': params}}))
        pkg = NODES[self.node]
        return Invocation(
            argv=(pkg, self.node, '--ros-args', '--params-file', str(path)),
            locators=locators,
            timeout_s=40.0,
            ready=None if self.node in ONE_SHOT else rf'\[INFO\] \[[0-9.]+\] \[{self.node}\]',
        )


def cases() -> list[ParamCase]:
    """Every broken parameter file, and one valid control per node."""
    out: list[ParamCase] = []
    for node, table in VALUES.items():
        out.append(ParamCase(f'params-{node}-valid', node, '', 'valid'))
        for damage in ('yaml-missing', 'yaml-unparsable', 'yaml-other-node'):
            out.append(ParamCase(f'params-{node}-{damage}', node, '', damage))
        # the shipped file decides which parameters exist (a new one gets a wrong type)
        for param in shipped(node):
            for kind in ('wrong-type', *table.get(param, ())):
                out.append(ParamCase(f'params-{node}-{param}-{kind}', node, param, kind))
    return out
