"""Parameters: where each one comes from (file and line, or the command line), typed
declaration with a ``ParameterDescriptor``, located errors, freezing after start-up."""

from __future__ import annotations

import array
import dataclasses
import math
import sys
from collections.abc import Callable, Sequence
from dataclasses import fields
from pathlib import Path
from typing import Any, TypeVar

from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    SetParametersResult,
)
from rclpy.node import Node
from rclpy.parameter import Parameter

from puppet_graph import latency_budget, param_spec
from puppet_graph.errors import GraphError
from puppet_graph.param_spec import Range

T = TypeVar('T')

# --- parameters: where each one comes from, typed declaration, located errors -----------------

#: The command line the running process was started with (set by :func:`run`; else sys.argv).
_argv: list[str] | None = None
#: The node being constructed, so that an error raised while it starts can name its sources.
_starting: list[Node] = []


def use_command_line(argv: list[str]) -> None:
    """Take ``argv`` as the process's command line, where parameter sources are looked up."""
    global _argv
    _argv = argv


#: ``--ros-args`` options that take a value (the value is not an argument of its own).
_VALUE_OPTIONS = frozenset(
    {'-r', '--remap', '-e', '--enclave', '--log-level', '--log-config-file', '--log-file-name'}
)


class ParameterError(GraphError):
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


def declare_value(
    node: Node,
    name: str,
    default: Any,
    description: str = '',
    bounds: Range | None = None,
    live: bool = False,
    enforce: bool = True,
) -> Any:
    """Declare one parameter with its default and return the value given, of the default's
    type (:func:`typed_value`); an empty tuple default is a string list.

    Its descriptor carries ``description``, its unit and its range (``bounds``: as text, and
    as rclpy's closed range where both ends are finite), and says whether it may change while
    the node runs: a parameter that is not ``live`` is read-only (read at start-up), and
    ``ros2 param set`` is refused with the reason. ``enforce=False``: the caller refuses a
    value outside ``bounds`` itself, in its own words.

    Raises:
        ParameterError: a value of the wrong type or outside ``bounds`` (the message does not
            yet say where from: :func:`located` does).
    """
    override = getattr(node, '_parameter_overrides', {}).get(name)
    value = default if override is None else typed_value(name, override.value, default)
    unit = param_spec.field_unit(description)
    inside = bounds is None or value in bounds
    if enforce and not inside:
        raise ParameterError(bounds.refusal(name, value, unit))  # type: ignore[union-attr]
    if isinstance(default, tuple):
        initial: Any = list(value) if value else Parameter.Type.STRING_ARRAY
    else:
        initial = value
    constraints = [f'unit: {unit}'] if unit else []
    if bounds is not None:
        constraints.append(f'range: {bounds.describe(name)}')
    constraints.append(LIVE if live else READ_AT_START)
    descriptor = ParameterDescriptor(
        name=name,
        description=description,
        additional_constraints='; '.join(constraints),
        read_only=not live,
    )
    low, high = bounds.envelope if bounds is not None else (math.nan, math.nan)
    if inside and math.isfinite(low + high):
        if isinstance(default, float):
            descriptor.floating_point_range = [
                FloatingPointRange(from_value=low, to_value=high, step=0.0)
            ]
        elif isinstance(default, int) and not isinstance(default, bool):
            descriptor.integer_range = [
                IntegerRange(from_value=int(low), to_value=int(high), step=1)
            ]
    # the checked value, not rclpy's strict type match of the override (1 for 1.0)
    node.declare_parameter(name, initial, descriptor, ignore_override=override is not None)
    return value


#: The constraint a parameter fixed at start-up states: why ``ros2 param set`` is refused.
READ_AT_START = 'read at start-up only: restart the node with the new value'
#: The constraint a live parameter states.
LIVE = 'may be set while the node runs (ros2 param set)'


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
        docs = param_spec.field_docs(cls)
        for field in fields(cls):  # type: ignore[arg-type]
            values[field.name] = declare_value(
                node,
                field.name,
                field.default,
                docs.get(field.name, ''),
                field.metadata.get(param_spec.RANGE),
                bool(field.metadata.get(param_spec.LIVE)),
            )
        return cls(**values)
    except Exception as exc:  # a package's option error, or the type check above
        raise ParameterError(located(node, str(exc))) from None


#: Sanity bounds of the nodes' timing parameters: more is a typo, not a setting.
#: A lookahead [s] delays the robot by as much; no capture system streams faster [Hz].
MAX_LOOKAHEAD_S = latency_budget.MAX_S
MAX_RATE_HZ = 10_000.0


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


def freeze_parameters(
    node: Node, params: Any = None, apply: Callable[[Any], None] | None = None
) -> None:
    """Refuse unknown parameters, and changes at run time of a parameter that is read at
    start-up; hand a valid change of a live one to ``apply``.

    ``params`` is the node's parameter object (:func:`declare_options`); a change of its
    ``live`` fields (:func:`puppet_graph.param_spec.live_fields`) is checked by its class, as
    at start-up (range and every other rule), then ``apply(new params)`` takes it; a refused
    change names the parameter and the reason.

    Call it after the node has declared all its parameters: a parameter file or command line
    that sets one the node does not have (a typo, a key of another node) is an error that
    names it and where it was set, not a setting silently ignored; so is a parameter file
    that has nothing for this node (another node's file).

    Raises:
        GraphError: naming the unknown parameters and the node's own.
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

    live = param_spec.live_fields(type(params)) if apply is not None else frozenset()
    current = [params]

    def on_set(changes: list[Parameter]) -> SetParametersResult:
        fixed = [p.name for p in changes if p.name not in live]
        if fixed:
            return SetParametersResult(
                successful=False, reason=f'{node.get_name()}: {", ".join(fixed)}: {READ_AT_START}'
            )
        try:
            new = dataclasses.replace(
                current[0],
                **{
                    p.name: typed_value(p.name, p.value, getattr(current[0], p.name))
                    for p in changes
                },
            )
        except Exception as exc:  # the class's own refusal: the range, or another rule
            return SetParametersResult(successful=False, reason=f'{node.get_name()}: {exc}')
        assert apply is not None
        apply(new)
        current[0] = new
        node.get_logger().info(
            'set ' + ', '.join(f'{p.name} = {getattr(new, p.name)}' for p in changes)
        )
        return SetParametersResult(successful=True)

    node.add_on_set_parameters_callback(on_set)


def check_command_line(argv: Sequence[str]) -> None:
    """Check every ``--params-file`` of a command line before rcl reads it (rcl raises on a
    missing or unparsable file, and would block on a FIFO).

    Raises:
        ParameterError: ``<file>[:<line>]: <what was expected>``.
    """
    for kind, value in _ros_arguments(argv):
        if kind == 'file':
            _parameter_file(value)
