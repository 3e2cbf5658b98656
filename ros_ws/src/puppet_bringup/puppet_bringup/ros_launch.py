"""The launch files' logic (``launch/*.launch.py``): the graph of SPEC §3 for ``ros2 launch``.

The node list is :mod:`graph_spec`'s, each node with its package's installed parameter file
and the overrides ``run_trials`` (:mod:`ros_orchestrator`) gives it, so a launched graph and
an orchestrated one are the same graph. Launch arguments are resolved in an
``OpaqueFunction``: which nodes start depends on them (``source``, ``robot_driver``), and a
parameter argument is converted to the type of its parameter (a ROS parameter declared as a
double refuses an integer: ``rate_scale:=2`` must reach the node as ``2.0``).

``launch`` and ``launch_ros`` are imported inside the functions that build launch actions:
they come with a ROS 2 install, not with this project's venv. Everything else here is plain
data (:func:`puppet_nodes`, :func:`stage_nodes`), checked by ``tests/test_launch_files.py``.
"""

from __future__ import annotations

import math
import os
import tempfile
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from humanoid_description.files import DEFAULT_ROBOT, robot_names
from humanoid_description.robot_yaml import robot_config
from puppet_graph import latency_budget, topics
from puppet_graph.ros_io import MAX_LOOKAHEAD_S

from . import graph_spec
from .graph_spec import GraphNode

SOURCES = ('replay', 'bag', 'none')
MODES = ('lockstep', 'live')
ROBOT_DRIVERS = ('sim', 'none')

#: A launched source waits this long [s] for the graph's subscribers (every node starts at
#: once under ``ros2 launch``; the parameter files' 10 s can be short for a first start).
WAIT_TIMEOUT_S = 60.0
#: How long the source lets the stages' own writers and readers match once its subscribers
#: have [s] (``run_trials`` waits as long after the graph is up).
SETTLE_S = 2.0

#: The robot's state, published by the robot driver (``db_sim``, or the user's own).
ROBOT_STATE = topics.ROBOT_STATE

#: Launch arguments that remap a graph topic, and the topic (their default: no remapping).
TOPIC_ARGUMENTS: dict[str, str] = {
    'human_joint_states': topics.HUMAN_JOINT_STATES,
    'human_robot_description': topics.HUMAN_DESCRIPTION,
    'robot_command': topics.ROBOT_COMMAND,
    'robot_state': ROBOT_STATE,
}

#: Per node, the parameters a launch argument of the same name sets ('' = the file's value).
PARAMETER_ARGUMENTS: dict[str, tuple[str, ...]] = {
    'replay': ('file', 'iterations', 'rate_scale'),
    'bag_replay': ('bag', 'rate_scale'),
    'record': ('output_dir',),
    'db_sim': ('mode',),
    'learner': ('save_dir',),
    **{stage: ('latency_budget_s',) for stage in latency_budget.STAGES},
}


@dataclass(frozen=True)
class Argument:
    """A launch argument (``DeclareLaunchArgument``)."""

    name: str
    default: str
    description: str
    choices: tuple[str, ...] = ()


@dataclass(frozen=True)
class NodeLaunch:
    """One node as a launch file starts it.

    Attributes:
        node: the graph node (package, executable = node name, topics).
        params_file: its parameter file (``--params-file``).
        overrides: parameters set after the file, typed as the node declares them.
        remappings: ``(from, to)`` topic remappings.
        namespace: the node's namespace ('' = none).
    """

    node: GraphNode
    params_file: str
    overrides: dict[str, Any] = field(default_factory=dict)
    remappings: tuple[tuple[str, str], ...] = ()
    namespace: str = ''


def sources() -> dict[str, GraphNode]:
    """``source`` argument → the source node."""
    return {'replay': graph_spec.REPLAY, 'bag': graph_spec.BAG_REPLAY}


def stages() -> dict[str, GraphNode]:
    """Executable → the node of its own launch file (every node but ``bag_replay``)."""
    return {node.executable: node for node in (*graph_spec.NODES, graph_spec.REPLAY)}


def params_section(path: str | Path, name: str) -> dict[str, Any]:
    """The ``<name>: ros__parameters:`` mapping of a parameter file ({} if it has none)."""
    data = yaml.safe_load(Path(path).read_text(encoding='utf-8')) or {}
    for key in (name, '/' + name):
        section = data.get(key)
        if isinstance(section, dict):
            return dict(section.get('ros__parameters') or {})
    return {}


def file_defaults(node: GraphNode) -> dict[str, Any]:
    """The parameters of a node's installed parameter file."""
    return params_section(node.config(), node.executable)


def typed(value: str, like: Any, what: str) -> Any:
    """A launch argument's text as a parameter of the type of ``like`` (its file value).

    Raises:
        ValueError: the text is not of that type (the message names the argument).
    """
    if isinstance(like, str):
        return value  # verbatim: a file named '1' stays a string
    parsed = yaml.safe_load(value)
    if isinstance(like, bool):
        if isinstance(parsed, bool):
            return parsed
    elif isinstance(like, int):
        if isinstance(parsed, int) and not isinstance(parsed, bool):
            return parsed
    elif isinstance(like, float):
        if not isinstance(parsed, bool):
            try:
                return float(parsed)  # 2 → 2.0; 'inf' and '.inf' → inf
            except (TypeError, ValueError):
                pass
    elif isinstance(like, list):
        if isinstance(parsed, list):
            return [str(v) for v in parsed]
    else:
        return parsed
    raise ValueError(f'launch argument {what}:={value!r}: expected a {type(like).__name__}')


def _parameter_overrides(node: GraphNode, args: Mapping[str, str]) -> dict[str, Any]:
    """The parameters set by launch arguments named after them (empty ones: the file's)."""
    names = [n for n in PARAMETER_ARGUMENTS.get(node.executable, ()) if args.get(n, '')]
    if not names:
        return {}
    defaults = file_defaults(node)
    return {name: typed(args[name], defaults.get(name, ''), name) for name in names}


def graph_overrides(
    executable: str,
    mode: str,
    output_dir: str = '',
    save_dir: str = '',
    latency_budget_s: float | None = None,
    robot: str | None = None,
    view_port: int | None = None,
    plant_mismatch: str | None = None,
) -> dict[str, Any]:
    """What ``run_trials`` changes in a graph node's parameter file for a run in ``mode``.

    lockstep: each iteration's command starts at the trial's own first frame (the simulator
    brings the robot there) and the simulator waits for each command's feedforward. A
    ``latency_budget_s`` goes to every buffering stage (None: the files' own); a ``robot``
    (by name) to every node that knows the robot, and its actuator lag to the learner
    (None: the files' own); a ``view_port`` to the live view and a ``plant_mismatch`` to the
    simulator (None: their files').
    """
    lockstep = mode == 'lockstep'
    overrides: dict[str, dict[str, Any]] = {
        'record': {'output_dir': output_dir} if output_dir else {},
        'velocity_limiter': {'continue_across_trials': not lockstep},
        'db_sim': {'mode': mode, 'feedforward': 'wait' if lockstep else 'optional'},
        'learner': {'save_dir': save_dir} if save_dir else {},
    }
    out = dict(overrides.get(executable, {}))
    if latency_budget_s is not None and executable in latency_budget.STAGES:
        out['latency_budget_s'] = float(latency_budget_s)
    if robot is not None and executable in ROBOT_NODES:
        out['robot'] = robot
        if executable == 'learner':  # the robot's own lag, as offline.shipped_options
            out['actuator_lag_s'] = robot_config(robot).actuator_lag
    if view_port is not None and executable == 'live_view':
        out['port'] = int(view_port)
    if plant_mismatch is not None and executable == 'db_sim':
        out['plant_mismatch'] = plant_mismatch
    return out


#: The graph's nodes that take a ``robot`` parameter (the replay and the recorder do not).
ROBOT_NODES = ('ik_mapper', 'joint_limit_scaler', 'velocity_limiter', 'db_sim', 'learner')


def budget_argument(args: Mapping[str, str]) -> float | None:
    """The latency budget [s] the ``profile`` / ``latency_budget`` arguments ask for (None:
    neither: the parameter files' own).

    Raises:
        ValueError: an unknown profile or a budget that is not a number in [0, 10] s.
    """
    text = args.get('latency_budget', '')
    if text:
        try:
            budget = float(text)
        except ValueError:
            budget = math.nan
        if not 0.0 <= budget <= MAX_LOOKAHEAD_S:  # NaN fails
            raise ValueError(
                f'launch argument latency_budget:={text!r}: expected seconds in '
                f'[0, {MAX_LOOKAHEAD_S:g}]'
            )
        return budget
    profile = args.get('profile', '')
    if not profile:
        return None
    try:
        return latency_budget.profile_budget(profile)
    except ValueError as err:
        raise ValueError(f'launch argument {err}') from None


def _subscribers(nodes: Sequence[GraphNode], topic: str) -> int:
    return sum(topic in node.subscribes for node in nodes)


def source_overrides(
    source: GraphNode, graph: Sequence[GraphNode], mode: str = 'lockstep'
) -> dict[str, Any]:
    """A source's waits for the graph it feeds (every node starts at once), and for
    ``bag_replay`` its topics: a recorded bag holds every stage's output, and only the
    source's own topics may be played into a running graph.

    The source sees its own subscribers match, not the stages' pairs among themselves (the
    learner's feedforward to the simulator, say: lost before they match, the simulator waits a
    second for the first command's), so it starts ``SETTLE_S`` later, as ``run_trials`` does
    after the graph is up. In lockstep mode ``replay`` waits for the robot to finish each
    iteration before the next (``wait_for_robot``), as ``run_trials`` plays one trial at a
    time."""
    overrides: dict[str, Any] = {
        'wait_for_subscribers': min(
            _subscribers(graph, topics.HUMAN_JOINT_STATES),
            _subscribers(graph, topics.HUMAN_DESCRIPTION),
        ),
        'wait_for_event_subscribers': _subscribers(graph, topics.TRIAL_EVENTS),
        'wait_timeout': WAIT_TIMEOUT_S,
        'start_delay': SETTLE_S,
    }
    if source.executable == graph_spec.BAG_REPLAY.executable:
        overrides['topics'] = [topics.in_bag(topic) for topic in source.publishes]
    elif mode == 'lockstep':
        overrides['wait_for_robot'] = WAIT_TIMEOUT_S
    return overrides


def _remappings(node: GraphNode, args: Mapping[str, str]) -> tuple[tuple[str, str], ...]:
    uses = set(node.subscribes) | set(node.publishes)
    return tuple(
        (topic, args[name])
        for name, topic in TOPIC_ARGUMENTS.items()
        if topic in uses and args.get(name, topic) not in ('', topic)
    )


def _choice(args: Mapping[str, str], name: str, choices: Sequence[str]) -> str:
    value = args.get(name, choices[0])
    if value not in choices:
        raise ValueError(f'launch argument {name}:={value!r}: expected one of {list(choices)}')
    return value


def puppet_arguments() -> list[Argument]:
    """The arguments of ``puppet.launch.py``."""
    replay, bag = file_defaults(graph_spec.REPLAY), file_defaults(graph_spec.BAG_REPLAY)
    record, learner = file_defaults(graph_spec.RECORD), file_defaults(graph_spec.LEARNER)
    out = [
        Argument(
            'source',
            'replay',
            "replay: a motion file (file, iterations, rate_scale); bag: a recorded bag's human "
            'topics and trial events (bag, rate_scale); none: your own source publishes '
            'human/joint_states and human/robot_description',
            SOURCES,
        ),
        Argument('file', '', f"source:=replay: the motion file ('' = {replay.get('file')!r})"),
        Argument(
            'iterations',
            '',
            f"source:=replay: plays of the file ('' = {replay.get('iterations')!r})",
        ),
        Argument(
            'rate_scale',
            '',
            f"replay speed, inf = as fast as possible ('' = {replay.get('rate_scale')!r})",
        ),
        Argument('bag', '', f"source:=bag: the bag folder ('' = {bag.get('bag')!r})"),
        Argument(
            'mode',
            'lockstep',
            'lockstep: physics per command frame, repeatable trials to learn on; live: the '
            "simulator's own clock (a live source)",
            MODES,
        ),
        Argument(
            'profile',
            '',
            'latency budget of ik_mapper + joint_limit_scaler + velocity_limiter: '
            + ', '.join(f'{k} {v:g} s' for k, v in latency_budget.PROFILES.items())
            + " ('' = the parameter files' latency_budget_s)",
            ('', *latency_budget.PROFILES),
        ),
        Argument(
            'latency_budget',
            '',
            "the budget itself [s], performer frame -> robot command ('' = profile's)",
        ),
        Argument(
            'output_dir',
            '',
            f"record: one bag per trial here ('' = {record.get('output_dir')!r})",
        ),
        Argument(
            'save_dir',
            '',
            f"learner: save each learned feedforward here ('' = {learner.get('save_dir')!r})",
        ),
        Argument(
            'robot',
            DEFAULT_ROBOT,
            'the robot by name, to every node that knows the robot (its URDF, YAML and map)',
            robot_names(),
        ),
        Argument(
            'tf',
            'false',
            'true: also tf_publisher, /tf and /tf_static of the robot and the performer live '
            '(tf2_msgs: interfaces/ builds it without a full ROS install)',
            ('false', 'true'),
        ),
        Argument(
            'view',
            'false',
            "true: also live_view, the Foxglove app's live view on ws://127.0.0.1:8765 "
            '(this machine only; docs/foxglove.md)',
            ('false', 'true'),
        ),
        Argument(
            'robot_driver',
            'sim',
            'sim: the simulated DB (db_sim); none: your own driver subscribes '
            'limits/velocity/joint_states and publishes db/joint_states',
            ROBOT_DRIVERS,
        ),
    ]
    out += [
        Argument(name, topic, f'remap {topic} to this topic in every node that uses it')
        for name, topic in TOPIC_ARGUMENTS.items()
    ]
    return out


def puppet_nodes(args: Mapping[str, str]) -> list[NodeLaunch]:
    """The nodes ``puppet.launch.py`` starts for resolved arguments: the graph (without the
    robot driver for ``robot_driver:=none``), then the source.

    Raises:
        ValueError: a bad or misplaced argument (named).
    """
    source = _choice(args, 'source', SOURCES)
    mode = _choice(args, 'mode', MODES)
    driver = _choice(args, 'robot_driver', ROBOT_DRIVERS)
    budget = budget_argument(args)
    robot = _choice({'robot': DEFAULT_ROBOT, **args}, 'robot', robot_names())
    tf = _choice(args, 'tf', ('false', 'true')) == 'true'
    view = _choice(args, 'view', ('false', 'true')) == 'true'
    graph = [
        node
        for node in graph_spec.graph_nodes(tf, view)
        if not (driver == 'none' and ROBOT_STATE in node.publishes)
    ]
    source_node = sources().get(source)
    for name in ('file', 'iterations', 'rate_scale', 'bag'):
        wanted = source_node is not None and name in PARAMETER_ARGUMENTS[source_node.executable]
        if args.get(name, '') and not wanted:
            raise ValueError(f'launch argument {name}:= does not apply to source:={source}')
    out = [
        NodeLaunch(
            node,
            str(node.config()),
            graph_overrides(
                node.executable,
                mode,
                args.get('output_dir', ''),
                args.get('save_dir', ''),
                budget,
                robot,
            ),
            _remappings(node, args),
        )
        for node in graph
    ]
    if source_node is not None:
        overrides = source_overrides(source_node, graph, mode)
        overrides.update(_parameter_overrides(source_node, args))
        out.append(
            NodeLaunch(
                source_node, str(source_node.config()), overrides, _remappings(source_node, args)
            )
        )
    return out


def stage_arguments(node: GraphNode) -> list[Argument]:
    """The arguments of a stage's own launch file."""
    defaults = file_defaults(node)
    out = [
        Argument('params_file', str(node.config()), f'the parameter file of {node.executable}'),
        Argument('namespace', '', "the node's namespace ('' = none)"),
    ]
    out += [
        Argument(
            name,
            '',
            f"parameter {name} ('' = the parameter file's; shipped: {defaults.get(name)!r})",
        )
        for name in PARAMETER_ARGUMENTS.get(node.executable, ())
    ]
    return out


def stage_nodes(executable: str, args: Mapping[str, str]) -> list[NodeLaunch]:
    """The one node of a stage's launch file, for resolved arguments."""
    node = stages()[executable]
    return [
        NodeLaunch(
            node,
            args.get('params_file') or str(node.config()),
            _parameter_overrides(node, args),
            namespace=args.get('namespace', ''),
        )
    ]


def _join_namespace(base: str, namespace: str) -> str:
    if namespace.startswith('/'):
        return namespace.rstrip('/')
    parts = [p for p in (base.strip('/'), namespace.strip('/')) if p]
    return '/' + '/'.join(parts) if parts else ''


def namespaced_params_file(path: str, name: str, namespace: str) -> str:
    """``path``, or for a node in a namespace a copy whose ``<name>:`` section is keyed by
    the node's full name: a parameter file's ``db_sim:`` names ``/db_sim`` only, so under
    ``/robot1`` the node would start with none of the file's values."""
    if not namespace:
        return path
    data = yaml.safe_load(Path(path).read_text(encoding='utf-8')) or {}
    full = f'{namespace}/{name}'
    rewritten = {full if key in (name, '/' + name) else key: value for key, value in data.items()}
    handle, copy = tempfile.mkstemp(prefix=f'{name}_params_', suffix='.yaml')
    with os.fdopen(handle, 'w', encoding='utf-8') as out:
        yaml.safe_dump(rewritten, out, sort_keys=False)
    return copy


def node_action(spec: NodeLaunch, context: Any) -> Any:
    """The ``launch_ros`` Node action of one node."""
    from launch_ros.actions import Node

    name = spec.node.executable
    base = str(context.launch_configurations.get('ros_namespace', '') or '')
    full_namespace = _join_namespace(base, spec.namespace)
    parameters: list[Any] = [namespaced_params_file(spec.params_file, name, full_namespace)]
    if spec.overrides:
        parameters.append(dict(spec.overrides))
    kwargs: dict[str, Any] = {}
    if spec.namespace:
        kwargs['namespace'] = spec.namespace
    return Node(
        package=spec.node.package,
        executable=spec.node.executable,
        name=name,
        parameters=parameters,
        remappings=list(spec.remappings),
        output='screen',
        **kwargs,
    )


def _resolved(context: Any, arguments: Sequence[Argument]) -> dict[str, str]:
    from launch.substitutions import LaunchConfiguration

    return {a.name: str(LaunchConfiguration(a.name).perform(context)) for a in arguments}


def _launch_description(arguments: Sequence[Argument], function: Any) -> Any:
    from launch import LaunchDescription
    from launch.actions import DeclareLaunchArgument, OpaqueFunction

    declared = [
        DeclareLaunchArgument(
            a.name,
            default_value=a.default,
            description=a.description,
            **({'choices': list(a.choices)} if a.choices else {}),
        )
        for a in arguments
    ]
    return LaunchDescription([*declared, OpaqueFunction(function=function)])


def puppet_launch_description() -> Any:
    """``puppet.launch.py``: the whole graph and a source."""
    arguments = puppet_arguments()

    def launch_nodes(context: Any) -> list[Any]:
        nodes = puppet_nodes(_resolved(context, arguments))
        return [node_action(spec, context) for spec in nodes]

    return _launch_description(arguments, launch_nodes)


def stage_launch_description(executable: str) -> Any:
    """``<executable>.launch.py``: one node with its parameter file, in a namespace."""
    arguments = stage_arguments(stages()[executable])

    def launch_nodes(context: Any) -> list[Any]:
        nodes = stage_nodes(executable, _resolved(context, arguments))
        return [node_action(spec, context) for spec in nodes]

    return _launch_description(arguments, launch_nodes)
