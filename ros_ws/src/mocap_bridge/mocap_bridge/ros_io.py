"""ROS plumbing shared by the graph's nodes: QoS, topic names, message lookup, node start-up.

This is the only module of the package, with the ``*_node.py`` files, that imports rclpy.
"""

from __future__ import annotations

import array
import gc
import importlib
import math
import os
import signal
import sys
import threading
import time
from collections import Counter, deque
from collections.abc import Callable, Sequence
from dataclasses import fields
from pathlib import Path
from typing import Any, TypeVar

import numpy as np
import rclpy
from builtin_interfaces.msg import Time
from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
from rclpy._rclpy_pybind11 import RCLError, UnknownROSArgsError
from rclpy.duration import Duration
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from . import latency_budget, param_docs
from .errors import MocapBridgeError
from .joint_stream import (  # noqa: F401  (the sanity ranges: nodes use them as ros_io.*)
    MAX_ABS_HUMAN_CHANNEL,
    MAX_ABS_JOINT_ANGLE,
    MAX_ABS_JOINT_EFFORT,
    MAX_ABS_JOINT_VELOCITY,
    Dropped,
    JointFrameChecker,
    out_of_range,
)
from .trial import TrialEvent

#: Joint streams: reliable and unbounded, so a trial replayed faster than real time loses no
#: frame (ENVIRONMENT.md: KEEP_LAST 10 lost frames at 1 kHz; KEEP_ALL on both ends did not).
STREAM_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_ALL,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)
#: Descriptions (URDF strings): the latest one is kept for subscribers that join later.
LATCHED_QOS = QoSProfile(
    depth=1,
    history=HistoryPolicy.KEEP_LAST,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)
EVENT_QOS = STREAM_QOS

HUMAN_JOINT_STATES = 'human/joint_states'
HUMAN_DESCRIPTION = 'human/robot_description'
TRIAL_EVENTS = 'trial/events'
TRIAL_REQUESTS = 'trial/requests'  # to a serving replay: play this (not recorded)
TRIAL_REQUEST_STATUS = 'trial/request_status'  # its answer once played

#: The graph's topics and their types (SPEC §3), recorded by default.
GRAPH_TOPICS: dict[str, str] = {
    HUMAN_JOINT_STATES: 'sensor_msgs/msg/JointState',
    HUMAN_DESCRIPTION: 'std_msgs/msg/String',
    TRIAL_EVENTS: 'std_msgs/msg/String',
    'retarget/joint_states': 'sensor_msgs/msg/JointState',
    'limits/position/joint_states': 'sensor_msgs/msg/JointState',
    'limits/velocity/joint_states': 'sensor_msgs/msg/JointState',
    'db/joint_states': 'sensor_msgs/msg/JointState',
    'feedforward/effort': 'sensor_msgs/msg/JointState',
    'robot_description': 'std_msgs/msg/String',
}
LATCHED_TOPICS = frozenset({HUMAN_DESCRIPTION, 'robot_description'})


def message_class(msgtype: str) -> Any:
    """The Python class of a ROS message type such as ``sensor_msgs/msg/JointState``."""
    parts = msgtype.split('/')
    if len(parts) != 3 or parts[1] != 'msg':
        raise ValueError(f"message type must look like 'pkg/msg/Type', got {msgtype!r}")
    try:
        return getattr(importlib.import_module(f'{parts[0]}.msg'), parts[2])
    except (ImportError, AttributeError):
        raise ValueError(f'message type {msgtype!r} is not installed') from None


def offered_qos(topic: str) -> list[dict[str, Any]]:
    """The QoS a topic is offered with, as rosbag2 metadata lists it."""
    from .bag import qos_profile

    if qos_for(topic) is LATCHED_QOS:
        return [qos_profile(durability='transient_local', history='keep_last', depth=1)]
    return [qos_profile(durability='volatile', history='keep_all')]


def qos_for(topic: str) -> QoSProfile:
    """The QoS the graph uses on a topic (latched for descriptions, else the stream QoS)."""
    return LATCHED_QOS if topic.rstrip('/').split('/')[-1] == 'robot_description' else STREAM_QOS


T = TypeVar('T')

# --- parameters: where each one comes from, typed declaration, located errors -----------------

#: The command line the running process was started with (set by :func:`run`; else sys.argv).
_argv: list[str] | None = None
#: The node being constructed, so that an error raised while it starts can name its sources.
_starting: list[Node] = []

#: ``--ros-args`` options that take a value (the value is not an argument of its own).
_VALUE_OPTIONS = frozenset(
    {'-r', '--remap', '-e', '--enclave', '--log-level', '--log-config-file', '--log-file-name'}
)


class ParameterError(MocapBridgeError):
    """A parameter file or parameter value is not usable (the message says where and why).

    ``located`` tells whether the message names the source already (see :func:`located`).
    """

    def __init__(self, message: str, *, located: bool = True) -> None:
        super().__init__(message)
        self.located = located


def _ros_arguments(argv: Sequence[str]) -> list[tuple[str, str]]:
    """The ``--params-file`` and ``-p``/``--param`` entries of a command line, in order, as
    ``('file', path)`` or ``('param', 'name:=value')`` (outside ``--ros-args`` … ``--``
    nothing is a ROS argument)."""
    entries: list[tuple[str, str]] = []
    inside = False
    items = iter(argv)
    for arg in items:
        if arg == '--ros-args':
            inside = True
        elif not inside:
            continue
        elif arg == '--':
            inside = False
        elif arg == '--params-file':
            entries.append(('file', next(items, '')))
        elif arg in ('-p', '--param'):
            entries.append(('param', next(items, '')))
        elif arg in _VALUE_OPTIONS:
            next(items, None)
    return entries


def _yaml_line(node: Any) -> int:
    return int(node.start_mark.line) + 1


def _parameter_file(path: str) -> Any:
    """The composed YAML tree of a ``--params-file`` (with line numbers), checked.

    Raises:
        ParameterError: ``<file>[:<line>]: <what>`` — missing, not a regular file, not
            readable, not YAML, or not ``<node>: ros__parameters: {…}``.
    """
    import stat

    import yaml

    where = f'{path or "(empty name)"}'
    try:
        mode = Path(path).stat().st_mode
    except FileNotFoundError:
        raise ParameterError(f'{where}: parameter file not found (--params-file)') from None
    except OSError as exc:
        raise ParameterError(f'{where}: cannot open parameter file ({exc.strerror})') from None
    if not stat.S_ISREG(mode):  # a folder, or a FIFO that would block the reader forever
        raise ParameterError(f'{where}: expected a parameter file (YAML), got no regular file')
    try:
        text = Path(path).read_text(encoding='utf-8')
    except OSError as exc:
        raise ParameterError(f'{where}: cannot read parameter file ({exc.strerror})') from None
    except UnicodeDecodeError:
        raise ParameterError(f'{where}: not a text file (UTF-8 YAML expected)') from None
    try:
        tree = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, 'problem_mark', None)
        line = f':{mark.line + 1}' if mark is not None else ''
        problem = ' '.join(str(getattr(exc, 'problem', None) or exc).split())
        raise ParameterError(f'{where}{line}: not valid YAML ({problem})') from None
    expected = "expected '<node name>: ros__parameters: {name: value, ...}'"
    if not isinstance(tree, yaml.MappingNode) or not tree.value:
        raise ParameterError(f'{where}: {expected}, got an empty file or no mapping')

    def check(node: Any, key: str) -> None:
        if not isinstance(node, yaml.MappingNode) or not node.value:
            raise ParameterError(f'{where}:{_yaml_line(node)}: {key}: {expected}')
        for k, v in node.value:
            if not isinstance(k, yaml.ScalarNode):
                raise ParameterError(f'{where}:{_yaml_line(k)}: {expected}')
            if k.value == 'ros__parameters':
                if not isinstance(v, yaml.MappingNode):
                    raise ParameterError(
                        f'{where}:{_yaml_line(v)}: {key}.ros__parameters: expected a mapping '
                        'of parameter names to values'
                    )
            else:
                check(v, f'{key}/{k.value}' if key else k.value)

    check(tree, '')
    return tree


def _pattern_matches(pattern: str, node: Node) -> bool:
    """Whether a parameter file's node key (``learner``, ``/ns/learner``, ``/**``) applies to
    ``node`` (rcl's wildcards: ``*`` one name, ``**`` any)."""
    import re

    full = node.get_fully_qualified_name()
    key = '/' + pattern.strip('/')
    regex = re.escape(key).replace(r'/\*\*', '(/[^/]+)*').replace(r'\*', '[^/]+')
    return re.fullmatch(regex, full) is not None or pattern.strip('/') == node.get_name()


def _file_parameters(path: str, tree: Any, node: Node) -> dict[str, str] | None:
    """Parameter name → ``<file>:<line>`` of what the file sets for ``node``; None if no key
    of the file applies to the node."""
    import yaml

    found: dict[str, str] | None = None

    def flatten(params: Any, prefix: str, into: dict[str, str]) -> None:
        for k, v in params.value:
            name = f'{prefix}{k.value}'
            if isinstance(v, yaml.MappingNode):
                flatten(v, name + '.', into)
            else:
                into[name] = f'{path}:{_yaml_line(k)}'

    def walk(mapping: Any, key: str) -> None:
        nonlocal found
        for k, v in mapping.value:
            if k.value == 'ros__parameters':
                if _pattern_matches(key, node):
                    found = {} if found is None else found
                    flatten(v, '', found)
            elif isinstance(v, yaml.MappingNode):
                walk(v, f'{key}/{k.value}')

    walk(tree, '')
    return found


def parameter_sources(node: Node, argv: Sequence[str] | None = None) -> dict[str, str]:
    """Where each parameter given to ``node`` comes from: ``<file>:<line>`` of a parameter
    file, or ``command line (-p name:=value)`` — the last one given wins, as in rcl."""
    sources: dict[str, str] = {}
    for kind, value in _ros_arguments(argv if argv is not None else _argv or sys.argv):
        if kind == 'param':
            name = value.partition(':=')[0]
            if ':' in name:  # node-specific: 'learner:gain:=1.0'
                target, _, name = name.rpartition(':')
                if target.strip('/') != node.get_name():
                    continue
            sources[name] = f'command line (-p {value})'
            continue
        try:
            tree = _parameter_file(value)
        except ParameterError:
            continue
        sources.update(_file_parameters(value, tree, node) or {})
    return sources


def located(node: Node, message: str) -> str:
    """``message`` prefixed with the source of the parameter it is about (the first given
    parameter it names), and the node's name: ``<file>:<line>: <node>: <message>``."""
    import re

    sources = parameter_sources(node)
    prefix = node.get_name()
    if not message.startswith(prefix + ':'):
        message = f'{prefix}: {message}'
    mentioned = sorted(
        (match.start(), name)
        for name in sources
        for match in [re.search(rf'(?<![\w.]){re.escape(name)}(?![\w])', message)]
        if match is not None
    )
    if mentioned:
        source = sources[mentioned[0][1]]
        if source.split(':')[0] not in message:
            message = f'{source}: {message}'
    return message


def _kind(value: Any) -> str:
    if isinstance(value, bool):
        return 'true/false'
    if isinstance(value, int):
        return 'an integer'
    if isinstance(value, float):
        return 'a number'
    if isinstance(value, str):
        return 'a string'
    if isinstance(value, list | tuple | array.array):
        return 'a list'
    return type(value).__name__


def typed_value(name: str, value: Any, default: Any) -> Any:
    """A parameter value given for ``name`` as the type of its ``default``.

    Integers are fine where a number is expected (``1`` for ``1.0``); NaN is never a usable
    setting; anything else of another type is refused.

    Raises:
        ParameterError: ``<name>: expected <type>, got <value> (<its type>)``.
    """
    if isinstance(value, array.array):
        value = list(value)
    if isinstance(default, bool):
        ok, want = isinstance(value, bool), 'true or false'
    elif isinstance(default, int):
        ok, want = isinstance(value, int) and not isinstance(value, bool), 'an integer'
    elif isinstance(default, float):
        ok, want = isinstance(value, int | float) and not isinstance(value, bool), 'a number'
        if ok:
            value = float(value)
            if math.isnan(value):
                raise ParameterError(f'{name}: expected a number, got nan', located=False)
    elif isinstance(default, str):
        ok, want = isinstance(value, str), "a string (quote it: '...')"
    elif isinstance(default, tuple):
        if value is None:
            value = []
        ok = isinstance(value, list) and all(isinstance(v, str) for v in value)
        want = "a list of strings (e.g. ['a', 'b'])"
        if ok:
            value = tuple(value)
    else:
        ok, want = True, ''
    if not ok:
        raise ParameterError(
            f'{name}: expected {want}, got {value!r} ({_kind(value)})', located=False
        )
    return value


def declare_value(node: Node, name: str, default: Any, description: str = '') -> Any:
    """Declare one parameter with its default and return the value given, of the default's
    type (:func:`typed_value`); an empty tuple default is a string list.

    The parameter is read-only (the graph's nodes read their parameters at start-up) and its
    descriptor carries ``description`` and its unit, so ``ros2 param describe`` shows both and
    why it cannot be set, and rclpy refuses ``ros2 param set`` as a read-only parameter.

    Raises:
        ParameterError: a value of the wrong type (the message does not yet say where from:
            :func:`located` does).
    """
    override = getattr(node, '_parameter_overrides', {}).get(name)
    value = default if override is None else typed_value(name, override.value, default)
    if isinstance(default, tuple):
        initial: Any = list(value) if value else Parameter.Type.STRING_ARRAY
    else:
        initial = value
    unit = param_docs.field_unit(description)
    descriptor = ParameterDescriptor(
        name=name,
        description=description,
        additional_constraints=(f'unit: {unit}; ' if unit else '') + READ_AT_START,
        read_only=True,
    )
    # the checked value, not rclpy's strict type match of the override (1 for 1.0)
    node.declare_parameter(name, initial, descriptor, ignore_override=override is not None)
    return value


#: The constraint every node parameter states: why ``ros2 param set`` is refused.
READ_AT_START = 'read at start-up only: restart the node with the new value'


def declare_options(node: Node, cls: type[T]) -> T:
    """Declare one ROS parameter per field of a frozen options dataclass and build it.

    The field defaults are the parameter defaults; the values go through
    :func:`typed_value` and then the dataclass's own validation, so a YAML file and the
    command line are checked the same way, and a bad value is refused with a message naming
    the parameter and where it was set (the parameter file and line, or the command line).

    Raises:
        ParameterError: a parameter file with nothing for ``node`` (checked first: a
            required parameter it lacks is not the problem then); a value of the wrong type,
            NaN, or refused by ``cls``.
    """
    _starting[:] = [node]
    check_file_sections(node)  # another node's file: say so, not "parameter X is required"
    values: dict[str, Any] = {}
    try:
        docs = param_docs.field_docs(cls)
        for field in fields(cls):  # type: ignore[arg-type]
            values[field.name] = declare_value(
                node, field.name, field.default, docs.get(field.name, '')
            )
        return cls(**values)
    except Exception as exc:  # a package's option error, or the type check above
        raise ParameterError(located(node, str(exc))) from None


#: Sanity bounds of the nodes' timing parameters: more is a typo, not a setting.
#: A lookahead [s] delays the robot by as much; no capture system streams faster [Hz].
MAX_LOOKAHEAD_S = latency_budget.MAX_S
MAX_RATE_HZ = 10_000.0


def out_of_bounds(params: object, bounds: dict[str, tuple[float, bool, float, str]]) -> str | None:
    """The first of ``params``' attributes outside its bounds, as ``'<name>: expected …, got
    …'`` (both ends in one message, which never contradicts the value); None if all are in.

    Args:
        params: the parameter object.
        bounds: attribute name → (low, low excluded, high (included), unit); NaN is outside.
    """
    for name, (low, strict, high, unit) in bounds.items():
        value = getattr(params, name)
        if not ((value > low if strict else value >= low) and value <= high):  # NaN fails
            return (
                f'{name}: expected {low:g} {"<" if strict else "<="} {name} <= {high:g} '
                f'[{unit}], got {value}'
            )
    return None


def check_file_sections(node: Node) -> None:
    """Refuse a ``--params-file`` that has nothing for ``node`` (another node's file).

    :func:`declare_options` calls it before it validates the values, so that the message
    names the file rather than a required parameter the file was never going to set.

    Raises:
        ParameterError: ``<file>: nothing for node '/<name>' (the file is for <keys>); ...``.
    """
    for kind, path in _ros_arguments(_argv or sys.argv):
        if kind != 'file':
            continue
        try:
            tree = _parameter_file(path)
        except ParameterError:
            continue  # run() refused it before rclpy saw it
        if _file_parameters(path, tree, node) is None:
            keys = [k.value for k, _ in tree.value]
            raise ParameterError(
                f'{path}: nothing for node {node.get_fully_qualified_name()!r} '
                f'(the file is for {", ".join(map(str, keys))}); expected '
                f"'{node.get_name()}:' or '/**:' with 'ros__parameters:'"
            )


def freeze_parameters(node: Node) -> None:
    """Refuse unknown parameters, and parameter changes at run time: the graph's nodes read
    them at start-up only.

    Call it after the node has declared all its parameters: a parameter file or command line
    that sets one the node does not have (a typo, a key of another node) is an error that
    names it and where it was set, not a setting silently ignored; so is a parameter file
    that has nothing for this node (another node's file).

    Raises:
        MocapBridgeError: naming the unknown parameters and the node's own.
    """
    # rclpy keeps the --ros-args overrides for this node here (no public accessor)
    given = set(getattr(node, '_parameter_overrides', {}))
    declared = {name for name in node._parameters}
    unknown = sorted(given - declared)
    if unknown:
        import difflib
        import re

        sources = parameter_sources(node)
        where = sources.get(unknown[0])
        own = sorted(
            {re.sub(r'^joint_limits\.[^.]+\.', 'joint_limits.<joint>.', n) for n in declared}
            - {'use_sim_time', 'start_type_description_service'}
        )
        close = difflib.get_close_matches(unknown[0], sorted(declared), n=1)
        raise ParameterError(
            (f'{where}: ' if where else '')
            + f'{node.get_name()}: unknown parameter(s) {", ".join(unknown)}'
            + (f' (did you mean {close[0]}?)' if close else '')
            + f'; its parameters: {", ".join(own)}'
        )
    check_file_sections(node)

    def refuse(params: list[Parameter]) -> SetParametersResult:
        return SetParametersResult(
            successful=False,
            reason=f'{node.get_name()}: parameters are read at start-up only '
            f'({", ".join(p.name for p in params)})',
        )

    node.add_on_set_parameters_callback(refuse)


def wait_for_subscribers(
    node: Node, publishers: Sequence[Any], count: int, timeout: float, stop: threading.Event
) -> bool:
    """Wait until every publisher has ``count`` matched subscriptions.

    DDS matches each topic on its own: a subscriber that sees one of our topics may not see
    the next one yet, so a source waits for all of its streams. Returns False (after a
    warning) on timeout, or when ``stop`` is set.
    """
    deadline = time.monotonic() + timeout
    while True:
        missing = [p.topic_name for p in publishers if p.get_subscription_count() < count]
        if not missing:
            return True
        if time.monotonic() > deadline:
            node.get_logger().warning(
                f'fewer than {count} subscribers on {", ".join(missing)} after {timeout:g} s; '
                'starting anyway'
            )
            return False
        if stop.wait(0.01):
            return False


def _interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt


def _rcl_message(exc: Exception) -> str:
    """rcl's refusal of a command line, in one line without its C source locations."""
    import re

    text = ' '.join(str(exc).split())
    text = re.sub(r',? at /\S+:\d+', '', text)
    text = text.replace('failed to initialize rcl: ', '')
    file = re.search(r"Couldn't parse params file: '--params-file (.*?)'\. Error: (.*)", text)
    if file:
        return f'{file.group(1)}: not a ROS parameter file ({file.group(2).rstrip(". ")})'
    rule = re.search(r"Couldn't parse parameter override rule: '(.*?)'", text)
    if rule:
        return f"command line: {rule.group(1)}: expected '-p name:=value'"
    return f'command line: {text}'


def _init_quietly(args: Sequence[str] | None) -> None:
    """``rclpy.init``, with what rcl prints to stderr held back: on a refused command line rcl
    logs its own lines before raising, and the caller prints the one line that counts."""
    import tempfile

    sys.stderr.flush()
    with tempfile.TemporaryFile() as held:
        saved = os.dup(2)
        os.dup2(held.fileno(), 2)
        try:
            rclpy.init(
                args=None if args is None else list(args),
                signal_handler_options=SignalHandlerOptions.NO,
            )
        except BaseException:
            os.dup2(saved, 2)
            raise
        finally:
            os.dup2(saved, 2)
            os.close(saved)
        held.seek(0)
        sys.stderr.write(held.read().decode('utf-8', 'replace'))


def check_command_line(argv: Sequence[str]) -> None:
    """Check every ``--params-file`` of a command line before rcl reads it (rcl raises on a
    missing or unparsable file, and would block on a FIFO).

    Raises:
        ParameterError: ``<file>[:<line>]: <what was expected>``.
    """
    for kind, value in _ros_arguments(argv):
        if kind == 'file':
            _parameter_file(value)


def run(make_node: Callable[[], Node], args: Sequence[str] | None = None) -> int:
    """Start rclpy, spin the node until SIGINT/SIGTERM or until it sets ``finished``.

    A bad command line (a missing or unparsable parameter file, a malformed ``-p``) and an
    error raised while the node is constructed (a bad parameter, an unreadable file) are
    printed as one line — where (the parameter file and line, or the command line) and what
    was expected — without a traceback, and give exit code 2. Before exiting, the node's
    ``close()`` (if any) runs, so recorders finalize their bags.
    """
    global _argv
    _argv = list(sys.argv if args is None else args)
    # Our own SIGINT/SIGTERM handling, so that close() still logs and finalizes with a live
    # context (rclpy's handler shuts the context down first).
    try:
        check_command_line(_argv)
        _init_quietly(args)
    except ParameterError as exc:
        print(f'[FATAL] {exc}', file=sys.stderr)
        return 2
    except RCLError as exc:
        print(f'[FATAL] {_rcl_message(exc)}', file=sys.stderr)
        return 2
    except UnknownROSArgsError as exc:
        print(f'[FATAL] command line: unknown ROS argument(s) {exc}', file=sys.stderr)
        return 2
    signal.signal(signal.SIGTERM, _interrupt)
    node: Node | None = None
    code = 0
    try:
        try:
            node = make_node()
        except Exception as exc:  # any package's configuration error, a file, a parameter
            message = ' '.join(str(exc).split()) or type(exc).__name__
            if _starting and not getattr(exc, 'located', False):
                message = located(_starting[-1], message)
            print(f'[FATAL] {message}', file=sys.stderr)
            return 2
        finally:
            _starting.clear()
        # What start-up built (modules, models, the node) lives until exit: out of the
        # garbage collector's sight, so a full collection in the frame loop costs ~0 ms
        # instead of ~20-50 ms (a stage's latency p99 and max; measured on 2 cores)
        gc.collect()
        gc.freeze()
        # rclpy's EventsExecutor: about 2.5x less CPU per callback than the default executor,
        # which matters for a chain of Python nodes on 2 cores (its spin() would ignore
        # SIGINT, so spin_once in our own loop)
        executor = EventsExecutor()
        executor.add_node(node)
        # from here a signal only asks the loop to end (within 0.1 s): raised inside a
        # callback it would abort that callback midway and log a FATAL error at every stop
        stop = threading.Event()
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, lambda signum, frame: stop.set())
        while rclpy.ok() and not stop.is_set() and not getattr(node, 'finished', False):
            executor.spin_once(timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            close = getattr(node, 'close', None)
            if callable(close):
                close()
            node.destroy_node()
        rclpy.try_shutdown()
    return code


def stamp_ns(stamp: Any) -> int:
    """A ``builtin_interfaces/Time`` as integer nanoseconds."""
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def stamp_msg(ns: int) -> Time:
    """Integer nanoseconds as a ``builtin_interfaces/Time``."""
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


#: How long a node keeps offering a frame its readers have no room for, before it counts the
#: frame as dropped [s]. A reliable keep-all writer refuses a sample while its queue is full
#: (a reader that far behind); each refused attempt has already waited the writer's blocking
#: time (100 ms). While a stage waits it takes no input, so the queue of its own upstream
#: writer fills in turn: the pressure reaches the source, which slows down (``replay`` sends
#: a refused frame again), and no frame is lost. A reader full for this long is stuck; a
#: killed one is unmatched after the DDS lease (10 s, config/fastdds_profiles.xml).
PUBLISH_PATIENCE_S = 5.0


def publish_or_count(
    node: Node,
    publisher: Any,
    msg: Any,
    drops: Counter[str],
    patience_s: float = PUBLISH_PATIENCE_S,
) -> bool:
    """Publish, waiting up to ``patience_s`` while the middleware refuses the frame (its
    readers are behind: backpressure). Still refused after that, it is counted and logged as
    the drop ``publish_failed``, never raised: a node does not crash because its readers are
    slow. Returns whether the frame went out."""
    deadline = time.monotonic() + patience_s
    while True:
        try:
            publisher.publish(msg)
            return True
        except RCLError as exc:
            if time.monotonic() >= deadline:
                count_drop(node, drops, 'publish_failed', f'{publisher.topic_name}: {exc}')
                return False


#: How long a source waits, before it exits, for its readers to acknowledge every frame [s].
DELIVER_TIMEOUT_S = 120.0


class SourcePublisher:
    """A source's frames: never lost to a full graph, never lost at exit.

    A reliable keep-all writer refuses a frame while its readers are too far behind; the frame
    is then sent again (every 10 ms) until it is taken — the source slows down, it does not
    lose frames. Frames not yet acknowledged when a source exits are gone with its writer, so
    :meth:`deliver_all` waits for them first.
    """

    def __init__(self, node: Node, stop: threading.Event) -> None:
        self.node = node
        self.stop = stop
        self.pushed_back = 0  # publishes refused while the graph's queues were full

    def publish(self, publisher: Any, msg: Any) -> bool:
        """Publish ``msg``, again until it is taken; False if stopped meanwhile."""
        while True:
            try:
                publisher.publish(msg)
                return True
            except RCLError:
                self.pushed_back += 1
                if self.pushed_back == 1 or self.pushed_back % 100 == 0:
                    self.node.get_logger().warning(
                        f'{publisher.topic_name}: the graph cannot keep up, frame sent again '
                        f'({self.pushed_back} so far)'
                    )
                if self.stop.wait(0.01):
                    return False

    def deliver_all(self, publishers: Sequence[Any], timeout_s: float = DELIVER_TIMEOUT_S) -> bool:
        """Wait until every reader has acknowledged every frame (a backlog drains first);
        False, after a warning naming the topic, if that takes longer than ``timeout_s``."""
        deadline = time.monotonic() + timeout_s
        for publisher in publishers:
            left = max(0.0, deadline - time.monotonic())
            if not publisher.wait_for_all_acked(timeout=Duration(seconds=left)):
                self.node.get_logger().warning(
                    f'{publisher.topic_name}: frames not acknowledged after {timeout_s:g} s '
                    '(readers still behind); they are lost if this source exits now'
                )
                return False
        return True


def checked_frame(
    checker: JointFrameChecker,
    stamp: int,
    names: Sequence[str],
    values: Sequence[float],
    bound: float,
    what: str = 'position',
    unit: str = 'rad',
) -> np.ndarray | Dropped:
    """``checker.check`` (joints, NaN, stamps), then the sanity range ``bound``: a frame
    beyond it is dropped as ``out_of_range`` and does not count as the last one used."""
    previous = checker.last_stamp_ns
    q = checker.check(stamp, names, values)
    if isinstance(q, Dropped):
        return q
    bad = out_of_range(q, checker.names, bound, what, unit)
    if bad is None:
        return q
    checker.last_stamp_ns = previous
    checker.accepted -= 1
    checker.drops[bad.reason] += 1
    return bad


#: A flush's frames go out at the input's frame interval (see :class:`StageNode`): the mean of
#: this many of the last input intervals, at most the trial's frame period.
PACING_INTERVALS = 32
#: A pacing interval shorter than this [s] (faster than 1 kHz: a stream replayed faster than
#: real time) sends the frames at once.
MIN_PACING_S = 0.001
#: Frames other than a flush's (a backlog after a stall, frames held for their performer's
#: URDF) go out no faster than this many times the input's frame rate, after a burst of at
#: most CATCH_UP_BURST frames (a token bucket: a stall of a few frames costs no latency, a
#: backlog of dozens does not flood a depth-10 reader).
CATCH_UP_RATE = 3.0
CATCH_UP_BURST = 4.0


def count_drop(node: Node, drops: Counter[str], reason: str, detail: str) -> None:
    """Count a frame (or event) a node does not use, and log the first of each reason and
    then every 100th — a bad stream is reported, never raised, and does not flood the log."""
    drops[reason] += 1
    count = drops[reason]
    if count == 1 or count % 100 == 0:
        node.get_logger().warning(f'dropped ({reason}, {count} so far): {detail}')


class StageNode(Node):
    """A stage of the graph: JointState frames in, JointState frames out, stamps preserved.

    Subclasses implement :meth:`on_frame` and :meth:`flush` (emit what a lookahead buffer
    holds), optionally :meth:`on_trial_start` and :meth:`catch_up` (finish work deferred from
    the last frame), and call :meth:`publish_frame`; after each frame they use they call
    :meth:`frame_used`. Frames that cannot be used are reported with
    :meth:`drop`: counted by reason and logged (the first of each reason, then every 100th),
    never raised.

    When a buffer is flushed: at a trial's start (what is left of the last trial); at its end
    event once the frames the event announces have arrived (an end event can overtake the
    trial's last frames: DDS orders per topic, not across topics); and ``idle_timeout_s``
    after the last input frame (a live source that stopped, or frames dropped upstream),
    logged. Down the chain each stage's idle timeout is longer than the one before it: when a
    source stops, a stage's idle flush then reaches the next stage before that one's own
    timeout, which would otherwise flush its buffer before the last frames came (equal
    timeouts made the output after a stop depend on which timer fired first).

    The output is paced, so that a reader with ROS's default QoS (keep last 10, reliable)
    loses no frame of it, as it loses none of the source's stream: a flush's frames go into
    an outbox that a timer sends at the input's frame interval (the mean of the last
    :data:`PACING_INTERVALS` input intervals, at most the trial's frame period; at once above
    1 kHz, :data:`MIN_PACING_S`) — a flush of 90 frames was a burst that such a reader lost
    most of. Other frames (a backlog the stage works off after a stall, frames that waited
    for their performer's URDF) go out at once up to a burst of :data:`CATCH_UP_BURST`, then
    at :data:`CATCH_UP_RATE` times the input's rate (a token bucket): a stall of a few frames
    adds no latency (spacing every frame so cost the live graph 20-30 ms of p99), a backlog
    of dozens is spread out. The outbox keeps the order; it is sent at once when the next
    trial starts, and when the node closes.

    A trial's start that comes before the last trial's frames (its end event came, not yet
    all the frames it announced: a stage upstream still sends its flush) waits for them, with
    :attr:`defers_start`: it is taken once they are in, or when a frame of the new trial or
    another event arrives, or after ``idle_timeout_s`` without input — the last trial's late
    frames go through the stage as that trial's, not as the new one's first frames. Only
    frames stamped from the current trial's start on count as its frames.
    """

    #: a start event waits for the last trial's frames (see above); a stage without a
    #: lookahead buffer may take it at once
    defers_start = True

    def __init__(self, name: str, input_topic: str, output_topic: str) -> None:
        super().__init__(name)
        self.drops: Counter[str] = Counter()
        self.idle_timeout_s = 0.5
        self.frames_in = 0
        self.frames_out = 0
        self._last_input = 0.0
        self._idle_reported = True
        self.trial_frames = 0
        self._recent: deque[int] = deque(maxlen=1000)  # stamps of the last frames used
        self._end_after: int | None = None
        self._trial_start_ns: int | None = None  # the current trial's first stamp
        self._pending_start: TrialEvent | None = None  # a start waiting for the last trial
        self._pending_since = 0.0
        # pacing (see the class docstring): input arrival times, the trial's frame period
        self._arrivals: deque[float] = deque(maxlen=PACING_INTERVALS + 1)
        self._period_s = math.inf
        # (a flush's frame, the frame's fields for _send)
        self._outbox: deque[tuple[bool, tuple[int, tuple[str, ...], Any, Any, Any]]] = deque()
        self._flushing = False  # publish_frame puts a flush's frames into the outbox
        self._last_sent = 0.0
        self._tokens, self._tokens_at = CATCH_UP_BURST, 0.0  # the catch-up token bucket
        self._pace_timer = self.create_timer(1.0, self._pace)
        self._pace_timer.cancel()
        self.output = self.create_publisher(JointState, output_topic, STREAM_QOS)
        self._out = JointState()
        self._out_names: tuple[str, ...] = ()
        self.create_subscription(JointState, input_topic, self._frame_received, STREAM_QOS)
        self.create_subscription(String, TRIAL_EVENTS, self._event_received, EVENT_QOS)
        # checks for idle input when the idle timeout would run out (re-armed each check),
        # so a steady stream wakes it twice a second, not at a polling rate
        self._idle_timer = self.create_timer(self.idle_timeout_s, self._check_idle)

    def _frame_received(self, msg: Any) -> None:
        self.frames_in += 1
        self._last_input = time.monotonic()
        self._arrivals.append(self._last_input)
        self._idle_reported = False
        stamp = stamp_ns(msg.header.stamp)
        pending = self._pending_start
        if pending is not None and stamp >= pending.stamp_ns:
            self._start_trial(pending, 0)  # the new trial's first frame: the last one is over
        self.on_frame(stamp, msg)

    def _event_received(self, msg: Any) -> None:
        self.catch_up()  # every frame that arrived before the event is in the buffer
        try:
            event = TrialEvent.from_json(msg.data)
        except MocapBridgeError as exc:
            self.drop('bad_trial_event', str(exc))
            return
        if self._pending_start is not None:
            self._start_trial(self._pending_start, 0)
        if event.kind == 'start':
            self._drain()
            # frames stamped within the new trial may have overtaken its start event: they
            # belong to it and stay in the buffer
            last = event.stamp_ns + round((event.frames + 1) / event.rate_hz * 1e9)
            early = sum(1 for stamp in self._recent if event.stamp_ns <= stamp <= last)
            if not early and self._end_after is not None and self.defers_start:
                # the last trial's end came before all its frames: they are still coming
                self.get_logger().debug(
                    f"trial {event.trial} starts: waiting for the last trial's "
                    f'{self._end_after - self.trial_frames} frames'
                )
                self._pending_start = event
                self._pending_since = time.monotonic()
                self._rearm_idle(self.idle_timeout_s)
                return
            self._start_trial(event, early)
        elif self.trial_frames >= event.frames:
            self.get_logger().debug(f'trial {event.trial} ends ({self.trial_frames} frames)')
            self._flush()
        else:
            self.get_logger().debug(
                f'trial {event.trial} ends: {self.trial_frames} of {event.frames} frames here'
            )
            self._end_after = event.frames

    def _start_trial(self, event: TrialEvent, early: int) -> None:
        """Take a trial's start: flush what is left of the last trial (unless ``early``
        frames of the new one are in the buffer already), then :meth:`on_trial_start`."""
        self._pending_start = None
        if not early:
            self._flush()
            self._drain()
        self._end_after = None
        self.trial_frames = early
        self._trial_start_ns = event.stamp_ns
        self._period_s = 1.0 / event.rate_hz
        self.get_logger().debug(f'trial {event.trial} starts ({early} frames early)')
        self.on_trial_start(event, early)

    def frame_used(self, stamp: int) -> None:
        """Count a frame of the current trial; flush once its end event's count is reached."""
        self._recent.append(stamp)
        if self._trial_start_ns is None or stamp >= self._trial_start_ns:
            self.trial_frames += 1
        if self._end_after is not None and self.trial_frames >= self._end_after:
            self._flush()
            if self._pending_start is not None:
                self._start_trial(self._pending_start, 0)

    def _flush(self) -> None:
        """Flush the buffer into the outbox; it goes out paced (see the class docstring)."""
        self._end_after = None
        self.catch_up()
        self._flushing = True
        try:
            self.flush()
        finally:
            self._flushing = False
        self._pace()

    def pacing_interval_s(self) -> float:
        """The interval [s] the outbox is sent at: the mean of the last input intervals, at
        most the trial's frame period; 0 (at once) below :data:`MIN_PACING_S`."""
        arrivals = self._arrivals
        mean = (
            (arrivals[-1] - arrivals[0]) / (len(arrivals) - 1) if len(arrivals) > 1 else math.inf
        )
        interval = min(mean, self._period_s)
        return interval if MIN_PACING_S <= interval < math.inf else 0.0

    def _pace(self) -> None:
        """Send the outbox's frames that are due: a flush's one interval after the last frame
        sent, any other's when the catch-up bucket has a token."""
        self._pace_timer.cancel()
        interval = self.pacing_interval_s()
        while self._outbox:
            flushed, frame = self._outbox[0]
            now = time.monotonic()
            wait = self._last_sent + interval - now if flushed else self._token_wait(now)
            if wait > 0:
                self._pace_timer.timer_period_ns = max(100_000, round(wait * 1e9))
                self._pace_timer.reset()
                return
            self._outbox.popleft()
            if not flushed:
                self._tokens -= 1.0
            self._send(*frame)

    def _token_wait(self, now: float) -> float:
        """Refill the catch-up bucket; how long until it holds a token [s] (0: it does)."""
        gap = self.pacing_interval_s() / CATCH_UP_RATE
        if gap < MIN_PACING_S:
            self._tokens = CATCH_UP_BURST
            return 0.0
        self._tokens = min(CATCH_UP_BURST, self._tokens + (now - self._tokens_at) / gap)
        self._tokens_at = now
        return 0.0 if self._tokens >= 1.0 else (1.0 - self._tokens) * gap

    def _drain(self) -> None:
        """Send the whole outbox now, in order."""
        self._pace_timer.cancel()
        while self._outbox:
            self._send(*self._outbox.popleft()[1])

    def _check_idle(self) -> None:
        idle = time.monotonic() - self._last_input
        wait = self.idle_timeout_s
        if self._pending_start is not None:
            waited = time.monotonic() - max(self._last_input, self._pending_since)
            if waited >= self.idle_timeout_s:
                self._idle_reported = True
                self._start_trial(self._pending_start, 0)  # the last trial's frames are lost
            else:
                wait = self.idle_timeout_s - waited
        elif not self._idle_reported:
            if idle >= self.idle_timeout_s:
                self._idle_reported = True
                before = self.frames_out + len(self._outbox)
                self._flush()
                flushed = self.frames_out + len(self._outbox) - before
                if flushed:
                    self.get_logger().info(f'no input for {idle:.2f} s: flushed {flushed} frames')
            else:
                wait = self.idle_timeout_s - idle  # when it runs out if no frame comes
        self._rearm_idle(wait)

    def _rearm_idle(self, wait: float) -> None:
        self._idle_timer.timer_period_ns = max(1_000_000, round(wait * 1e9))
        self._idle_timer.reset()

    def drop(self, reason: str, detail: str) -> None:
        """Count and log a frame (or event) that is not used."""
        count_drop(self, self.drops, reason, detail)

    def publish_frame(
        self,
        stamp: int,
        names: Sequence[str],
        position: Sequence[float],
        velocity: Sequence[float] | None = None,
        effort: Sequence[float] | None = None,
    ) -> None:
        """Publish one frame with the stamp of the input frame it came from [ns] — during a
        flush, or while the outbox holds frames, into the outbox (sent paced, in order).

        One message is reused (``publish`` serialises it before it returns) and its names
        are set only when they change: building a JointState, whose generated setters check
        every element in Python, took more time than a relay spends on a frame.
        """
        frame = (
            int(stamp),
            tuple(names),
            _doubles(position),
            None if velocity is None else _doubles(velocity),
            None if effort is None else _doubles(effort),
        )
        if self._flushing:
            self._outbox.append((True, frame))
            return
        if self._outbox or self._token_wait(time.monotonic()) > 0:
            self._outbox.append((False, frame))
            self._pace()
            return
        self._tokens -= 1.0
        self._send(*frame)

    def _send(
        self,
        stamp: int,
        names: tuple[str, ...],
        position: array.array[float],
        velocity: array.array[float] | None,
        effort: array.array[float] | None,
    ) -> None:
        msg = self._out
        if names != self._out_names:
            self._out_names = names
            msg.name = list(names)
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp, 1_000_000_000)
        msg.position = position
        if velocity is not None or msg.velocity:
            msg.velocity = _doubles(()) if velocity is None else velocity
        if effort is not None or msg.effort:
            msg.effort = _doubles(()) if effort is None else effort
        self._last_sent = time.monotonic()
        if publish_or_count(self, self.output, msg, self.drops):
            self.frames_out += 1

    def on_frame(self, stamp: int, msg: Any) -> None:
        raise NotImplementedError

    def flush(self) -> None:
        """Emit every buffered frame (default: nothing is buffered)."""

    def catch_up(self) -> None:
        """Finish the work a subclass deferred from the frames received so far (default:
        none); called before a trial event is handled and before a flush."""

    def on_trial_start(self, event: TrialEvent, early: int) -> None:
        """A trial starts, after the last one's frames are flushed (default: nothing).

        ``early`` frames of the new trial arrived before its start event and are already in
        the stage's buffer: a stage must then keep its state instead of resetting it.
        """

    def close(self) -> None:
        self._drain()  # nothing a flush put in the outbox is lost at exit
        total = sum(self.drops.values())
        self.get_logger().info(
            f'{self.frames_in} frames in, {self.frames_out} out, {total} dropped'
            + (f' {dict(self.drops)}' if total else '')
        )


def _doubles(values: Sequence[float]) -> array.array[float]:
    """A message's float64[] field (an ``array('d')`` skips the setter's per-element checks)."""
    if isinstance(values, np.ndarray):
        return array.array('d', np.ascontiguousarray(values, dtype=np.float64).tobytes())
    return array.array('d', (float(v) for v in values))


def wait_for_graph(
    node: Node, endpoints: dict[str, tuple[int, int]], timeout: float, settle: float = 0.5
) -> None:
    """Wait until every topic has at least (publishers, subscriptions) in the ROS graph.

    For an orchestrator or a test that starts a graph: a frame published before its writer
    has matched a reader is lost to that reader (volatile QoS), so the source must not start
    before every stage's endpoints are known. The graph is seen from ``node``; ``settle``
    more seconds let the stages themselves finish matching what ``node`` already sees.

    Raises:
        TimeoutError: naming the topics still short of endpoints.
    """
    deadline = time.monotonic() + timeout
    while True:
        short = {
            topic: (node.count_publishers(topic), node.count_subscribers(topic))
            for topic, (pubs, subs) in endpoints.items()
            if node.count_publishers(topic) < pubs or node.count_subscribers(topic) < subs
        }
        if not short:
            break
        if time.monotonic() > deadline:
            raise TimeoutError(
                f'graph not ready after {timeout:g} s: (publishers, subscribers) {short}'
            )
        rclpy.spin_once(node, timeout_sec=0.05)
    end = time.monotonic() + settle
    while time.monotonic() < end:
        rclpy.spin_once(node, timeout_sec=0.05)
