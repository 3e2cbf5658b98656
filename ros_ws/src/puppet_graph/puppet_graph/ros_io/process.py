"""A node's process: start rclpy, spin until a signal or the node is finished, wait for the
graph; message stamps."""

from __future__ import annotations

import gc
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Sequence
from typing import Any

import rclpy
from builtin_interfaces.msg import Time
from rclpy._rclpy_pybind11 import RCLError, UnknownROSArgsError
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from .parameters import (
    ParameterError,
    _starting,
    check_command_line,
    located,
    use_command_line,
)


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


def run(make_node: Callable[[], Node], args: Sequence[str] | None = None) -> int:
    """Start rclpy, spin the node until SIGINT/SIGTERM or until it sets ``finished``.

    A bad command line (a missing or unparsable parameter file, a malformed ``-p``) and an
    error raised while the node is constructed (a bad parameter, an unreadable file) are
    printed as one line — where (the parameter file and line, or the command line) and what
    was expected — without a traceback, and give exit code 2. Before exiting, the node's
    ``close()`` (if any) runs, so recorders finalize their bags.
    """
    argv = list(sys.argv if args is None else args)
    use_command_line(argv)
    # Our own SIGINT/SIGTERM handling, so that close() still logs and finalizes with a live
    # context (rclpy's handler shuts the context down first).
    try:
        check_command_line(argv)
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
