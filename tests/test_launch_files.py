"""The launch files (``puppet_bringup/launch/*.launch.py``) start run_trials's graph.

``launch`` and ``launch_ros`` are not installed here, so every launch file's
``generate_launch_description()`` runs against stand-ins of ``launch``, ``launch.actions``,
``launch.substitutions``, ``launch_ros`` and ``launch_ros.actions`` (put in ``sys.modules`` for
the test, then taken out) that keep what the launch file declares: its arguments, and the
keyword arguments of each ``Node``. Arguments are resolved as ``ros2 launch`` resolves them
(default, or ``name:=value``, refused outside ``choices``); ``OpaqueFunction``s run with a
context holding them. Every node must then be startable: its executable where ``ros2 run``
looks, a parameter file with a section for the node's full name (as rcl matches it), only
parameters the node declares (read from its options dataclass), of the type it declares
them, values its options accept, and remappings only of topics the node uses (graph_spec).
"""

from __future__ import annotations

import importlib
import importlib.util
import re
import sys
import tempfile
import types
from collections.abc import Callable, Iterator
from dataclasses import dataclass, fields, replace
from functools import cache
from pathlib import Path
from typing import Any

import pytest
import yaml
from ament_index_python.packages import get_package_share_directory

from puppet_bringup import graph_spec
from puppet_graph.processes import NodeProcessError, executable

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / 'ros_ws' / 'src'
LAUNCH_SRC = SRC / 'puppet_bringup' / 'launch'
GRAPH = {
    'record',
    'ik_mapper',
    'joint_limit_scaler',
    'velocity_limiter',
    'db_sim',
    'learner',
}

#: Each node's parameters: the options dataclass it declares them from (ros_io.declare_options).
OPTIONS = {
    'replay': ('mocap_bridge.replay', 'ReplayOptions'),
    'bag_replay': ('mocap_bridge.bag_replay_node', 'BagReplayOptions'),
    'record': ('puppet_graph.recording', 'RecordOptions'),
    'ik_mapper': ('retarget_core.ik_mapper_node', 'IkParams'),
    'joint_limit_scaler': ('limit_filters.joint_limit_scaler_node', 'ScalerParams'),
    'velocity_limiter': ('limit_filters.velocity_limiter_node', 'VelocityParams'),
    'db_sim': ('db_sim_robot.db_sim_node', 'DBSimParams'),
    'learner': ('tracking_learner.learner_node', 'LearnerParams'),
}
#: Nodes that also declare the robot and its limits (limit_filters.ros_limits).
ROBOT_LIMITS = {'joint_limit_scaler', 'velocity_limiter'}


# --- stand-ins of the launch API ------------------------------------------------------------
class LaunchConfiguration:
    def __init__(self, variable_name: str, *, default: str | None = None) -> None:
        self.variable_name = variable_name
        self.default = default

    def perform(self, context: Any) -> str:
        if self.variable_name in context.launch_configurations:
            return str(context.launch_configurations[self.variable_name])
        if self.default is None:
            raise LookupError(f'launch configuration {self.variable_name!r} is not set')
        return self.default


class DeclareLaunchArgument:
    def __init__(
        self,
        name: str,
        *,
        default_value: Any = None,
        description: str | None = None,
        choices: list[str] | None = None,
    ) -> None:
        self.name = name
        self.default_value = default_value
        self.description = description
        self.choices = choices


class OpaqueFunction:
    def __init__(
        self,
        *,
        function: Callable[..., Any],
        args: list[Any] | None = None,
        kwargs: dict[str, Any] | None = None,
    ) -> None:
        self.function = function
        self.args = args or []
        self.kwargs = kwargs or {}


class LaunchDescription:
    def __init__(self, initial_entities: list[Any] | None = None) -> None:
        self.entities = list(initial_entities or [])


#: ExecuteProcess keyword arguments a Node passes on (the ones a launch file here may use).
PROCESS_KWARGS = {'output', 'emulate_tty', 'respawn', 'respawn_delay', 'additional_env', 'cwd'}


class Node:
    def __init__(
        self,
        *,
        executable: str,
        package: str | None = None,
        name: str | None = None,
        namespace: str | None = None,
        exec_name: str | None = None,
        parameters: list[Any] | None = None,
        remappings: list[tuple[str, str]] | None = None,
        ros_arguments: list[str] | None = None,
        arguments: list[str] | None = None,
        **process: Any,
    ) -> None:
        unknown = set(process) - PROCESS_KWARGS
        if unknown:
            raise TypeError(f'Node() got unexpected keyword arguments {sorted(unknown)}')
        self.kwargs = {
            'executable': executable,
            'package': package,
            'name': name,
            'namespace': namespace,
            'exec_name': exec_name,
            'parameters': parameters,
            'remappings': remappings,
            'ros_arguments': ros_arguments,
            'arguments': arguments,
            **process,
        }


STUB_MODULES = (
    'launch',
    'launch.actions',
    'launch.substitutions',
    'launch_ros',
    'launch_ros.actions',
)


def _module(name: str, **members: Any) -> types.ModuleType:
    module = types.ModuleType(name)
    for key, value in members.items():
        setattr(module, key, value)
    return module


@pytest.fixture
def launch_api(tmp_path: Path) -> Iterator[None]:
    """The stand-ins in ``sys.modules`` during the test (and launch's temporary files in
    ``tmp_path``); ``sys.modules`` as it was afterwards."""
    before = {name: sys.modules.get(name) for name in STUB_MODULES}
    actions = _module(
        'launch.actions',
        DeclareLaunchArgument=DeclareLaunchArgument,
        OpaqueFunction=OpaqueFunction,
    )
    substitutions = _module('launch.substitutions', LaunchConfiguration=LaunchConfiguration)
    ros_actions = _module('launch_ros.actions', Node=Node)
    modules = {
        'launch': _module(
            'launch',
            LaunchDescription=LaunchDescription,
            actions=actions,
            substitutions=substitutions,
        ),
        'launch.actions': actions,
        'launch.substitutions': substitutions,
        'launch_ros': _module('launch_ros', actions=ros_actions),
        'launch_ros.actions': ros_actions,
    }
    with pytest.MonkeyPatch.context() as patch:
        for name, module in modules.items():
            patch.setitem(sys.modules, name, module)
        patch.setattr(tempfile, 'tempdir', str(tmp_path))
        yield
    assert {name: sys.modules.get(name) for name in STUB_MODULES} == before


# --- running a launch file ------------------------------------------------------------------
@dataclass
class Launched:
    arguments: dict[str, DeclareLaunchArgument]
    nodes: dict[str, dict[str, Any]]  # node name → Node keyword arguments
    context: Any


def _resolved(value: Any, context: Any) -> Any:
    if isinstance(value, LaunchConfiguration):
        return value.perform(context)
    if isinstance(value, dict):
        return {_resolved(k, context): _resolved(v, context) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return type(value)(_resolved(v, context) for v in value)
    return value


def run_launch(file: str, /, *, ros_namespace: str | None = None, **given: str) -> Launched:
    """Run an installed launch file as ``ros2 launch puppet_bringup FILE name:=value…``."""
    path = Path(get_package_share_directory('puppet_bringup')) / 'launch' / file
    spec = importlib.util.spec_from_file_location(f'launch_file_{file.split(".")[0]}', path)
    assert spec is not None and spec.loader is not None, path
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    description = module.generate_launch_description()
    assert isinstance(description, LaunchDescription), file
    declared = {e.name: e for e in description.entities if isinstance(e, DeclareLaunchArgument)}
    assert not set(given) - set(declared), f'{file} has no arguments {set(given) - set(declared)}'
    config: dict[str, Any] = {}
    for name, argument in declared.items():
        assert isinstance(argument.description, str) and argument.description, name
        value = given.get(name, argument.default_value)
        assert isinstance(value, str), f'{file}: argument {name} has no value'
        if argument.choices is not None:
            assert value in argument.choices, f'{name}:={value} not in {argument.choices}'
        config[name] = value
    if ros_namespace is not None:
        config['ros_namespace'] = ros_namespace  # as PushRosNamespace sets it
    context = types.SimpleNamespace(launch_configurations=config)
    nodes: list[Node] = []
    for entity in description.entities:
        if isinstance(entity, OpaqueFunction):
            nodes += entity.function(context, *entity.args, **entity.kwargs) or []
        elif isinstance(entity, Node):
            nodes.append(entity)
        else:
            assert isinstance(entity, DeclareLaunchArgument), f'{file}: unexpected {entity!r}'
    out: dict[str, dict[str, Any]] = {}
    for node in nodes:
        assert isinstance(node, Node), node
        kwargs = _resolved(node.kwargs, context)
        assert kwargs['name'] not in out, f'{file}: two nodes named {kwargs["name"]}'
        out[kwargs['name']] = kwargs
    return Launched(declared, out, context)


# --- what a node accepts --------------------------------------------------------------------
class _DeclaringNode:
    """Records the parameters code declares on it (``declare_parameter(name, default)``)."""

    def __init__(self) -> None:
        self.declared: dict[str, Any] = {}

    def declare_parameter(
        self, name: str, value: Any = None, descriptor: Any = None, ignore_override: bool = False
    ) -> Any:
        from rclpy.parameter import Parameter

        self.declared[name] = value
        return types.SimpleNamespace(value=[] if isinstance(value, Parameter.Type) else value)


def options_class(name: str) -> type:
    module, cls = OPTIONS[name]
    return getattr(importlib.import_module(module), cls)  # type: ignore[no-any-return]


@cache
def known_parameters(name: str) -> dict[str, Any]:
    """Parameter name → the default it is declared with, for the node ``name``."""
    known = {f.name: f.default for f in fields(options_class(name))}
    if name in ROBOT_LIMITS:
        from limit_filters.ros_limits import declare_limits, declare_robot

        node = _DeclaringNode()
        robot, joints = declare_robot(node)  # type: ignore[arg-type]
        declare_limits(node, robot, joints)  # type: ignore[arg-type]
        known.update(node.declared)
    return known


def _compatible(value: Any, default: Any) -> bool:
    """Would rclpy accept ``value`` for a parameter declared with ``default``?"""
    if isinstance(default, bool):
        return isinstance(value, bool)
    if isinstance(default, int):
        return isinstance(value, int) and not isinstance(value, bool)
    if isinstance(default, float):
        return isinstance(value, float)  # a double parameter refuses an integer
    if isinstance(default, str):
        return isinstance(value, str)
    return isinstance(value, list) and all(isinstance(v, str) for v in value)  # string array


def _flat(params: dict[str, Any], prefix: str = '') -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in params.items():
        if isinstance(value, dict):
            out.update(_flat(value, f'{prefix}{key}.'))
        else:
            out[f'{prefix}{key}'] = value
    return out


def _matches(key: str, full_name: str) -> bool:
    """Does a parameter file's node key name this node (rcl: a key without '/' is absolute,
    ``*`` is one name token, ``/**`` any number of namespaces)?"""
    key = key if key.startswith('/') else '/' + key
    pattern = re.escape(key).replace(r'/\*\*', '(?:/[^/]+)*').replace(r'\*', '[^/]*')
    return re.fullmatch(pattern, full_name) is not None


def _full_name(kwargs: dict[str, Any], context: Any) -> str:
    base = str(context.launch_configurations.get('ros_namespace') or '')
    namespace = kwargs.get('namespace') or ''
    if not namespace.startswith('/'):
        namespace = '/'.join(p for p in (base.strip('/'), namespace.strip('/')) if p)
    return '/' + '/'.join(p for p in (namespace.strip('/'), kwargs['name']) if p)


def graph_nodes() -> dict[tuple[str, str], graph_spec.GraphNode]:
    every = (*graph_spec.NODES, graph_spec.REPLAY, graph_spec.BAG_REPLAY)
    return {(n.package, n.executable): n for n in every}


@dataclass
class Checked:
    files: list[str]
    overrides: dict[str, Any]
    parameters: dict[str, Any]  # in force: files, then overrides


def check_node(kwargs: dict[str, Any], context: Any) -> Checked:
    """Everything ``ros2 launch`` needs to start the node, and the node to accept it."""
    package, exe, name = kwargs['package'], kwargs['executable'], kwargs['name']
    try:
        executable(package, exe)
    except NodeProcessError as exc:
        raise AssertionError(str(exc)) from None
    node = graph_nodes().get((package, exe))
    assert node is not None, f'{package}/{exe} is not a node of graph_spec'
    assert name == exe, f'{exe} is named {name!r}; its parameter files say {exe}'
    assert kwargs.get('output') == 'screen', f'{name}: output'
    full_name = _full_name(kwargs, context)
    files: list[str] = []
    overrides: dict[str, Any] = {}
    params: dict[str, Any] = {}
    for entry in kwargs.get('parameters') or []:
        if isinstance(entry, dict):
            overrides.update(_flat(entry))
            continue
        path = Path(entry)
        assert path.is_file(), f'{name}: no parameter file {path}'
        data = yaml.safe_load(path.read_text(encoding='utf-8'))
        assert isinstance(data, dict), f'{path}: not a YAML mapping'
        sections = [v for k, v in data.items() if _matches(str(k), full_name)]
        assert sections, f'{path}: no section for node {full_name} (keys {list(data)})'
        for section in sections:
            assert isinstance(section, dict) and 'ros__parameters' in section, (
                f'{path}: node {full_name} has no ros__parameters'
            )
            params.update(_flat(section['ros__parameters'] or {}))
        files.append(str(path))
    assert files, f'{name}: no parameter file'
    params.update(overrides)
    known = known_parameters(exe)
    unknown = sorted(set(params) - set(known))
    assert not unknown, f'{name}: unknown parameters {unknown} (it declares {sorted(known)})'
    for key, value in params.items():
        assert _compatible(value, known[key]), (
            f'{name}: parameter {key} = {value!r} ({type(value).__name__}), '
            f'declared as {type(known[key]).__name__}'
        )
    cls = options_class(exe)
    values = {
        f.name: tuple(params[f.name]) if isinstance(params[f.name], list) else params[f.name]
        for f in fields(cls)
        if f.name in params
    }
    try:
        cls(**values)
    except Exception as exc:
        raise AssertionError(f'{name} refuses its parameters: {exc}') from None
    uses = set(node.subscribes) | set(node.publishes)
    for source, target in kwargs.get('remappings') or []:
        assert isinstance(source, str) and isinstance(target, str) and target, (source, target)
        assert source in uses, f'{name}: remaps {source}, a topic it does not use ({uses})'
    return Checked(files, overrides, params)


def check_all(launched: Launched) -> dict[str, Checked]:
    return {name: check_node(kwargs, launched.context) for name, kwargs in launched.nodes.items()}


# --- the launch files -----------------------------------------------------------------------
STAGE_FILES = {f'{n.executable}.launch.py': n for n in (*graph_spec.NODES, graph_spec.REPLAY)}


def test_one_launch_file_per_stage_and_the_graph_all_installed() -> None:
    files = {p.name for p in LAUNCH_SRC.glob('*.launch.py')}
    assert files == {'puppet.launch.py', *STAGE_FILES}
    assert set(OPTIONS) == {n.executable for n in graph_nodes().values()}
    installed = Path(get_package_share_directory('puppet_bringup')) / 'launch'
    for name in files:
        assert (installed / name).is_file(), f'{name} not installed (make setup)'
        assert (installed / name).read_bytes() == (LAUNCH_SRC / name).read_bytes(), name
    for node in graph_nodes().values():
        source = SRC / node.package / 'config' / node.params_file
        assert node.config().read_bytes() == source.read_bytes(), f'{node.config()} (make setup)'


@pytest.mark.usefixtures('launch_api')
@pytest.mark.parametrize('file', sorted(STAGE_FILES))
def test_stage_launch_file(file: str) -> None:
    node = STAGE_FILES[file]
    launched = run_launch(file)
    assert {'params_file', 'namespace'} <= set(launched.arguments)
    assert launched.arguments['params_file'].default_value == str(node.config())
    assert list(launched.nodes) == [node.executable]
    checked = check_all(launched)[node.executable]
    assert checked.files == [str(node.config())] and checked.overrides == {}
    kwargs = launched.nodes[node.executable]
    assert (kwargs['package'], kwargs.get('namespace')) == (node.package, None)
    shipped = checked.parameters

    # in a namespace (and under a PushRosNamespace) the file's values still apply
    launched = run_launch(file, ros_namespace='/fleet', namespace='robot1')
    kwargs = launched.nodes[node.executable]
    assert kwargs['namespace'] == 'robot1'
    assert _full_name(kwargs, launched.context) == f'/fleet/robot1/{node.executable}'
    assert check_all(launched)[node.executable].parameters == shipped

    # another parameter file
    launched = run_launch(file, params_file=str(node.config()))
    assert check_all(launched)[node.executable].parameters == shipped


@pytest.mark.usefixtures('launch_api')
@pytest.mark.parametrize(
    ('file', 'given', 'expected'),
    [
        (
            'replay.launch.py',
            {'file': '/data/take.bvh', 'iterations': '3', 'rate_scale': '2'},
            {'file': '/data/take.bvh', 'iterations': 3, 'rate_scale': 2.0},
        ),
        ('replay.launch.py', {'rate_scale': 'inf'}, {'rate_scale': float('inf')}),
        ('replay.launch.py', {'file': '1'}, {'file': '1'}),
        ('record.launch.py', {'output_dir': '/tmp/bags'}, {'output_dir': '/tmp/bags'}),
        ('db_sim.launch.py', {'mode': 'live'}, {'mode': 'live'}),
        ('learner.launch.py', {'save_dir': 'ff'}, {'save_dir': 'ff'}),
        ('ik_mapper.launch.py', {'latency_budget_s': '0.15'}, {'latency_budget_s': 0.15}),
        ('velocity_limiter.launch.py', {'latency_budget_s': '0'}, {'latency_budget_s': 0.0}),
    ],
)
def test_stage_parameter_arguments(file: str, given: dict[str, str], expected: dict) -> None:
    launched = run_launch(file, **given)
    (checked,) = check_all(launched).values()
    assert checked.overrides == expected


EXPECTED_NODES = {
    ('replay', 'sim'): GRAPH | {'replay'},
    ('bag', 'sim'): GRAPH | {'bag_replay'},
    ('none', 'sim'): GRAPH,
    ('replay', 'none'): GRAPH - {'db_sim'} | {'replay'},
    ('bag', 'none'): GRAPH - {'db_sim'} | {'bag_replay'},
    ('none', 'none'): GRAPH - {'db_sim'},
}


@pytest.mark.usefixtures('launch_api')
@pytest.mark.parametrize(('source', 'robot_driver'), sorted(EXPECTED_NODES))
def test_puppet_node_set(source: str, robot_driver: str) -> None:
    launched = run_launch('puppet.launch.py', source=source, robot_driver=robot_driver)
    assert set(launched.nodes) == EXPECTED_NODES[source, robot_driver]
    checked = check_all(launched)
    for name, kwargs in launched.nodes.items():
        node = graph_nodes()[kwargs['package'], kwargs['executable']]
        assert checked[name].files == [str(node.config())], name
        assert kwargs.get('remappings') in (None, []), name
    source_name = {'replay': 'replay', 'bag': 'bag_replay'}.get(source)
    if source_name:
        waits = checked[source_name].overrides
        # every node of the graph must hear the first frame and the trial's start
        assert waits['wait_for_subscribers'] == 2
        assert waits['wait_for_event_subscribers'] == len(launched.nodes) - 1


@pytest.mark.usefixtures('launch_api')
def test_puppet_defaults() -> None:
    launched = run_launch('puppet.launch.py')
    defaults = {name: a.default_value for name, a in launched.arguments.items()}
    assert defaults['source'] == 'replay' and defaults['robot_driver'] == 'sim'
    assert defaults['mode'] == 'lockstep'
    assert launched.arguments['source'].choices == ['replay', 'bag', 'none']
    assert launched.arguments['mode'].choices == ['lockstep', 'live']
    assert launched.arguments['robot_driver'].choices == ['sim', 'none']
    assert {'file', 'iterations', 'rate_scale', 'bag', 'output_dir'} <= set(defaults)
    checked = check_all(launched)
    replay = graph_spec.REPLAY.config()
    assert (
        checked['replay'].parameters['file']
        == yaml.safe_load(replay.read_text())['replay']['ros__parameters']['file']
    )


@pytest.mark.usefixtures('launch_api')
def test_puppet_sources() -> None:
    launched = run_launch(
        'puppet.launch.py', file='/data/take.c3d', iterations='2', rate_scale='.inf'
    )
    replay = check_all(launched)['replay'].overrides
    assert (replay['file'], replay['iterations'], replay['rate_scale']) == (
        '/data/take.c3d',
        2,
        float('inf'),
    )
    bag = 'bags/reference/HDM_bd_rotateArmsBothBackward1Reps_001_120_iter0'
    launched = run_launch('puppet.launch.py', source='bag', bag=bag, rate_scale='4')
    played = check_all(launched)['bag_replay'].overrides
    assert (played['bag'], played['rate_scale']) == (bag, 4.0)
    # only the source's topics: the bag's stage outputs would collide with the live graph's
    assert played['topics'] == ['/human/joint_states', '/human/robot_description', '/trial/events']


@pytest.mark.usefixtures('launch_api')
def test_puppet_remappings() -> None:
    launched = run_launch(
        'puppet.launch.py',
        source='none',
        robot_driver='none',
        mode='live',
        human_joint_states='/mocap/joint_states',
        robot_command='/arm/command',
        robot_state='/arm/state',
    )
    check_all(launched)
    remaps = {name: dict(kwargs['remappings']) for name, kwargs in launched.nodes.items()}
    human = {'human/joint_states': '/mocap/joint_states'}
    command = {'limits/velocity/joint_states': '/arm/command'}
    state = {'db/joint_states': '/arm/state'}
    assert remaps == {
        'record': human | command | state,
        'ik_mapper': human,
        'joint_limit_scaler': {},
        'velocity_limiter': command,
        'learner': command | state,
    }


@pytest.mark.usefixtures('launch_api')
@pytest.mark.parametrize(
    'given',
    [
        {'source': 'none', 'file': 'take.amc'},
        {'source': 'bag', 'iterations': '2'},
        {'source': 'replay', 'bag': 'some/bag'},
        {'rate_scale': 'fast'},
        {'iterations': '1.5'},
        {'latency_budget': 'nan'},
        {'latency_budget': '-0.1'},
        {'latency_budget': 'short'},
    ],
)
def test_puppet_refuses_bad_arguments(given: dict[str, str]) -> None:
    with pytest.raises(ValueError, match=next(iter(given.keys() - {'source'}))):
        run_launch('puppet.launch.py', **given)


@pytest.mark.usefixtures('launch_api')
@pytest.mark.parametrize(('mode', 'profile'), [('lockstep', 'fidelity'), ('live', 'live')])
def test_puppet_is_the_graph_run_trials_starts(tmp_path: Path, mode: str, profile: str) -> None:
    from puppet_bringup.ros_orchestrator import Orchestrator, RunOptions
    from puppet_graph.latency_budget import PROFILES

    options = RunOptions((), 0, tmp_path, mode, latency_budget_s=PROFILES[profile])
    orchestrator = Orchestrator(options, {})
    expected: dict[str, tuple[list[str], dict[str, Any]]] = {}
    for process in orchestrator.nodes:
        command = process.command
        files = [command[i + 1] for i, arg in enumerate(command) if arg == '--params-file']
        overrides = {}
        if len(files) > 1:
            overrides = yaml.safe_load(Path(files[1]).read_text())[process.name]['ros__parameters']
        expected[process.name] = (files[:1], overrides)
    launched = run_launch(
        'puppet.launch.py',
        source='none',
        mode=mode,
        profile=profile,
        output_dir=str(tmp_path / 'bags'),
        save_dir=str(tmp_path / 'feedforward'),
    )
    checked = check_all(launched)
    assert {name: (c.files, c.overrides) for name, c in checked.items()} == expected


@pytest.mark.usefixtures('launch_api')
@pytest.mark.parametrize(
    ('given', 'budget'),
    [({}, None), ({'profile': 'live'}, 0.15), ({'profile': 'live', 'latency_budget': '0.1'}, 0.1)],
)
def test_puppet_latency_budget(given: dict[str, str], budget: float | None) -> None:
    """``profile:=`` / ``latency_budget:=`` set ``latency_budget_s`` of the three buffering
    stages and of no other node; without either, the files' own."""
    launched = run_launch('puppet.launch.py', **given)
    assert launched.arguments['profile'].choices == ['', 'live', 'fidelity']
    checked = check_all(launched)
    stages = {'ik_mapper', 'joint_limit_scaler', 'velocity_limiter'}
    for name, node in checked.items():
        expected = budget if name in stages else None
        assert node.overrides.get('latency_budget_s') == expected, name


@pytest.mark.usefixtures('launch_api')
def test_puppet_robot_argument() -> None:
    """``robot:=g1`` goes to every node that knows the robot, with its actuator lag to the
    learner; an unknown robot is refused by the argument's choices (the shipped robots)."""
    from puppet_bringup.ros_launch import ROBOT_NODES

    checked = check_all(run_launch('puppet.launch.py', robot='g1'))
    for name, node in checked.items():
        assert node.overrides.get('robot') == ('g1' if name in ROBOT_NODES else None), name
    assert checked['learner'].overrides['actuator_lag_s'] == 0.005
    with pytest.raises(AssertionError, match=r"robot:=nope not in \['db', 'g1', 'h1'\]"):
        run_launch('puppet.launch.py', robot='nope')


# --- the checks can fail --------------------------------------------------------------------
@pytest.mark.usefixtures('launch_api')
def test_a_wrong_executable_fails(monkeypatch: pytest.MonkeyPatch) -> None:
    wrong = tuple(
        replace(n, executable='learnr') if n.executable == 'learner' else n
        for n in graph_spec.NODES
    )
    monkeypatch.setattr(graph_spec, 'NODES', wrong)
    launched = run_launch('puppet.launch.py')
    with pytest.raises(AssertionError, match="no executable 'learnr'"):
        check_all(launched)


@pytest.mark.usefixtures('launch_api')
@pytest.mark.parametrize(
    ('file', 'text', 'error'),
    [
        ('ik_mapper', 'ik_mapper:\n  ros__parameters:\n    lookahead: 0.25\n', 'unknown'),
        ('joint_limit_scaler', 'joint_limit_scaler:\n  ros__parameters:\n    margin: 1\n', 'int'),
        ('db_sim', 'dbsim:\n  ros__parameters:\n    mode: live\n', 'no section'),
        ('db_sim', 'db_sim:\n  ros__parameters:\n    mode: fast\n', 'refuses'),
        ('record', 'record:\n  output_dir: bags\n', 'ros__parameters'),
        (
            'velocity_limiter',
            'velocity_limiter:\n  ros__parameters:\n    joint_limits:\n'
            '      L_EB:\n        max_speed: 1.0\n',
            'joint_limits.L_EB.max_speed',
        ),
    ],
)
def test_a_bad_parameter_file_fails(tmp_path: Path, file: str, text: str, error: str) -> None:
    path = tmp_path / 'params.yaml'
    path.write_text(text)
    launched = run_launch(f'{file}.launch.py', params_file=str(path))
    with pytest.raises(AssertionError, match=error):
        check_all(launched)


@pytest.mark.usefixtures('launch_api')
def test_a_tightened_limit_passes(tmp_path: Path) -> None:
    path = tmp_path / 'params.yaml'
    path.write_text(
        'velocity_limiter:\n  ros__parameters:\n    joint_limits:\n'
        '      L_EB:\n        max_velocity: 1.0\n'
    )
    check_all(run_launch('velocity_limiter.launch.py', params_file=str(path)))


@pytest.mark.usefixtures('launch_api')
def test_a_remapping_of_an_unused_topic_fails() -> None:
    launched = run_launch('puppet.launch.py')
    kwargs = dict(launched.nodes['joint_limit_scaler'])
    kwargs['remappings'] = [('db/joint_states', '/elsewhere')]
    with pytest.raises(AssertionError, match='does not use'):
        check_node(kwargs, launched.context)


def test_puppet_tf_and_view_arguments_add_the_live_tf_publisher_and_the_live_view() -> None:
    from puppet_bringup.ros_launch import puppet_nodes

    def executables(args: dict[str, str]) -> list[str]:
        return [launch.node.executable for launch in puppet_nodes(args)]

    assert 'tf_publisher' not in executables({})
    assert 'tf_publisher' in executables({'tf': 'true'})
    assert 'live_view' not in executables({})
    assert 'live_view' in executables({'view': 'true'})
    for name in ('tf', 'view'):
        with pytest.raises(ValueError, match=f"{name}:='yes'"):
            executables({name: 'yes'})
