"""Start and stop the graph's nodes as separate processes, the way ``ros2 run`` would.

Used by the graph tests (launch_testing style: start, poll readiness, check exit codes after
shutdown), the benchmarks and the trial orchestrator. No rclpy here: readiness is polled by
the caller (a subscriber count, a file appearing), never by blind sleeps.

Every node process starts in a process group its launcher owns (:class:`ProcessGroup`; by
default one per launcher process), so that nothing it started outlives it: the group is
ended at exit (``atexit``: SIGINT, then SIGKILL after a timeout), and a small keeper process
that holds the group ends it too if the launcher itself dies (SIGKILL included). Ctrl-C in a
terminal reaches only the launcher, which stops its nodes in order.
"""

from __future__ import annotations

import atexit
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import IO

import yaml

from .errors import GraphError
from .files import package_file


class NodeProcessError(GraphError):
    """A node process could not be started, or ended badly (names the node, shows its log)."""


def executable(package: str, name: str) -> Path:
    """The file ``ros2 run <package> <name>`` executes: ``<prefix>/lib/<package>/<name>``."""
    from ament_index_python.packages import PackageNotFoundError, get_package_prefix

    try:
        prefix = Path(get_package_prefix(package))
    except PackageNotFoundError:
        raise NodeProcessError(
            f'package {package!r} is not installed (source scripts/env.sh)'
        ) from None
    path = prefix / 'lib' / package / name
    if not os.access(path, os.X_OK):
        raise NodeProcessError(f'no executable {name!r} in package {package!r} ({path})')
    return path


def clean_shm() -> bool:
    """Remove Fast DDS shared-memory files left by killed processes (``fastdds shm clean``:
    only segments and ports no live process holds). False if the tool is not there."""
    tool = Path(sys.executable).parent / 'fastdds'
    if not tool.exists():
        return False
    try:
        done = subprocess.run(
            [str(tool), 'shm', 'clean'], capture_output=True, timeout=30, check=False
        )
    except (OSError, subprocess.TimeoutExpired):
        return False
    return done.returncode == 0


def dds_profiles() -> Path:
    """The project's Fast DDS profiles (``config/fastdds_profiles.xml``: faster discovery
    announcements and heartbeats), installed or in the source tree."""
    return package_file('puppet_graph', 'config/fastdds_profiles.xml')


def child_env(
    domain_id: int | None = None, extra: Mapping[str, str] | None = None
) -> dict[str, str]:
    """The environment of a node process: ours, localhost-only DDS, the project's Fast DDS
    profiles (unless one is set already), an optional domain."""
    env = dict(os.environ)
    env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    env.setdefault('FASTRTPS_DEFAULT_PROFILES_FILE', str(dds_profiles()))
    if domain_id is not None:
        env['ROS_DOMAIN_ID'] = str(domain_id)
    env['PYTHONUNBUFFERED'] = '1'
    env.update(extra or {})
    return env


#: The keeper of a :class:`ProcessGroup`: its leader, which does nothing while its owner
#: lives (so the group's id stays reserved), and ends the group once the owner is gone —
#: SIGTERM, then SIGKILL after the grace period (argv: owner pid, grace [s]).
_KEEPER = """
import os, select, signal, sys, time
owner, grace = int(sys.argv[1]), float(sys.argv[2])
for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
    signal.signal(sig, signal.SIG_IGN)
try:
    select.select([os.pidfd_open(owner)], [], [])
except (AttributeError, OSError):
    while os.getppid() == owner:
        time.sleep(0.5)
os.killpg(0, signal.SIGTERM)
time.sleep(grace)
os.killpg(0, signal.SIGKILL)
"""


def _stat(pid: str) -> tuple[str, int] | None:
    """(state, process group) of a process from ``/proc/<pid>/stat``; None if it is gone."""
    try:
        text = Path(f'/proc/{pid}/stat').read_text()
    except OSError:
        return None
    fields = text[text.rfind(')') + 2 :].split()  # after 'pid (comm) '
    return fields[0], int(fields[2])


def group_members(pgid: int) -> list[int]:
    """The live processes (zombies left out) of process group ``pgid``."""
    out = []
    for entry in os.listdir('/proc'):
        if entry.isdigit():
            stat = _stat(entry)
            if stat is not None and stat[1] == pgid and stat[0] != 'Z':
                out.append(int(entry))
    return sorted(out)


class ProcessGroup:
    """A process group this process owns, for the node processes it starts.

    Its leader is a keeper (a child that sleeps, see ``_KEEPER``), so the group exists, and
    its id cannot be taken by another process, for as long as the group is in use, even when
    every node in it has ended; the keeper ends the group when this process dies without
    doing it (SIGKILL included). :meth:`close` ends it: at exit (``atexit``) if not before.

    Args:
        grace_s: how long the group's processes get to exit after SIGINT (:meth:`close`) or
            SIGTERM (the keeper) before SIGKILL [s].
    """

    def __init__(self, grace_s: float = 10.0) -> None:
        self.grace_s = grace_s
        self._keeper: subprocess.Popen[bytes] | None = None
        self._children: list[subprocess.Popen[bytes]] = []
        self.last_pgid: int | None = None  # the id of the group last started (kept after)

    @property
    def pgid(self) -> int:
        """The group's id (the keeper's pid); the keeper is started on first use."""
        if self._keeper is None or self._keeper.poll() is not None:
            self._keeper = subprocess.Popen(
                [sys.executable, '-I', '-S', '-c', _KEEPER, str(os.getpid()), str(self.grace_s)],
                stdin=subprocess.DEVNULL,
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
                process_group=0,
            )
            atexit.register(self.close)
            self.last_pgid = self._keeper.pid
        return self._keeper.pid

    def popen(self, command: Sequence[str], **kwargs: object) -> subprocess.Popen[bytes]:
        """Start ``command`` in the group (stdin from ``/dev/null``; ``kwargs`` as Popen's)."""
        pgid = self.pgid
        child: subprocess.Popen[bytes] = subprocess.Popen(
            command,
            stdin=subprocess.DEVNULL,
            process_group=pgid,
            **kwargs,  # type: ignore[call-overload]
        )
        self._children = [c for c in self._children if c.returncode is None] + [child]
        return child

    def members(self) -> list[int]:
        """The group's live processes, the keeper left out ([] if it has not started)."""
        if self._keeper is None:
            return []
        return [pid for pid in group_members(self._keeper.pid) if pid != self._keeper.pid]

    def close(self, timeout: float | None = None) -> list[int]:
        """End every process in the group: SIGINT, and SIGKILL to what is left after
        ``timeout`` (default ``grace_s``) [s]; then the keeper. The pids that had to be
        killed (their shared-memory files are removed, :func:`clean_shm`). Idempotent."""
        if self._keeper is None:
            return []
        atexit.unregister(self.close)
        pgid = self._keeper.pid
        deadline = time.monotonic() + (self.grace_s if timeout is None else timeout)
        if self.members():
            _killpg(pgid, signal.SIGINT)
        while (left := self.members()) and time.monotonic() < deadline:
            for child in self._children:
                child.poll()  # reaped: a zombie is no longer a member
            time.sleep(0.05)
        _killpg(pgid, signal.SIGKILL)  # what is left, and the keeper
        for child in (*self._children, self._keeper):
            child.wait()
        self._children = []
        self._keeper = None
        if left:
            clean_shm()
        return left


def _killpg(pgid: int, sig: signal.Signals) -> None:
    try:
        os.killpg(pgid, sig)
    except ProcessLookupError:
        pass


_default_group: ProcessGroup | None = None


def default_group() -> ProcessGroup:
    """The process group of the node processes this process starts without naming one."""
    global _default_group
    if _default_group is None:
        _default_group = ProcessGroup()
    return _default_group


def running_executables(executables: Iterable[Path], domain_id: int) -> list[tuple[int, str]]:
    """(pid, executable name) of the processes that run one of ``executables`` (scripts:
    the interpreter's first argument) with ``ROS_DOMAIN_ID`` ``domain_id`` (unset or empty:
    0), this process left out; only processes whose environment we may read (our user's)."""
    wanted = {os.path.realpath(path) for path in executables}
    names = {os.path.basename(path) for path in wanted}
    found = []
    for entry in os.listdir('/proc'):
        if not entry.isdigit() or int(entry) == os.getpid():
            continue
        try:
            argv = Path(f'/proc/{entry}/cmdline').read_bytes().split(b'\0')[:2]
            hits = [
                arg
                for arg in map(os.fsdecode, argv)
                if os.path.basename(arg) in names and os.path.realpath(arg) in wanted
            ]
            if not hits:
                continue
            environ = Path(f'/proc/{entry}/environ').read_bytes().split(b'\0')
        except OSError:  # gone, or not ours
            continue
        domain = '0'
        for item in environ:
            if item.startswith(b'ROS_DOMAIN_ID='):
                domain = os.fsdecode(item[len(b'ROS_DOMAIN_ID=') :]).strip() or '0'
        stat = _stat(entry)
        if domain.isdigit() and int(domain) == domain_id and stat and stat[0] != 'Z':
            found.append((int(entry), os.path.basename(hits[0])))
    return sorted(found)


class NodeProcess:
    """One node in its own process, its output in a log file.

    Args:
        package, name: the executable, as for ``ros2 run``.
        log_dir: where ``<node>.log`` goes (stdout and stderr).
        params_files: ``--params-file`` arguments, in order.
        params: parameter overrides, written to one more params file for node ``node_name``.
        remaps: ``from:=to`` remappings.
        node_name: the node's name (defaults to the executable name).
        env: the process environment (see :func:`child_env`).
        args: extra arguments before ``--ros-args``.
        group: the process group to start it in (default: :func:`default_group`).
    """

    group: ProcessGroup | None = None

    def __init__(
        self,
        package: str,
        name: str,
        *,
        log_dir: Path,
        params_files: Sequence[Path] = (),
        params: Mapping[str, object] | None = None,
        remaps: Mapping[str, str] | None = None,
        node_name: str | None = None,
        env: Mapping[str, str] | None = None,
        args: Sequence[str] = (),
        group: ProcessGroup | None = None,
    ) -> None:
        self.group = group
        self.package = package
        self.name = node_name or name
        self.log_path = Path(log_dir) / f'{self.name}.log'
        self.log_path.parent.mkdir(parents=True, exist_ok=True)
        command = [str(executable(package, name)), *args, '--ros-args']
        if node_name:
            command += ['-r', f'__node:={node_name}']
        for path in params_files:
            command += ['--params-file', str(path)]
        if params:
            override = self.log_path.with_suffix('.params.yaml')
            override.write_text(yaml.safe_dump({self.name: {'ros__parameters': dict(params)}}))
            command += ['--params-file', str(override)]
        for source, target in (remaps or {}).items():
            command += ['-r', f'{source}:={target}']
        self.command = command
        self.env = dict(env) if env is not None else child_env()
        self.process: subprocess.Popen[bytes] | None = None
        self._log: IO[bytes] | None = None

    def start(self) -> NodeProcess:
        """Start the process, in its group (see :class:`ProcessGroup`)."""
        self._log = open(self.log_path, 'wb')
        group = self.group or default_group()
        self.process = group.popen(
            self.command, stdout=self._log, stderr=subprocess.STDOUT, env=self.env
        )
        return self

    @property
    def pid(self) -> int:
        assert self.process is not None, 'not started'
        return self.process.pid

    def running(self) -> bool:
        return self.process is not None and self.process.poll() is None

    def wait(self, timeout: float) -> int:
        """Wait for the process to end by itself; its exit code."""
        assert self.process is not None, 'not started'
        try:
            return self.process.wait(timeout)
        except subprocess.TimeoutExpired:
            raise NodeProcessError(
                f'{self.name} still running after {timeout:g} s\n{self.log_tail()}'
            ) from None

    def stop(self, timeout: float = 10.0) -> int:
        """SIGINT (as Ctrl-C), then SIGTERM, then SIGKILL; the exit code."""
        assert self.process is not None, 'not started'
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
            if self.process.poll() is not None:
                break
            self.process.send_signal(sig)
            try:
                self.process.wait(timeout)
            except subprocess.TimeoutExpired:
                continue
        code = self.process.wait()
        self._close_log()
        return code

    def kill(self) -> int:
        """SIGKILL, as a crash would; the exit code (``-9``). The shared-memory files the
        process leaves are removed (:func:`clean_shm`)."""
        assert self.process is not None, 'not started'
        self.process.kill()
        code = self.process.wait()
        self._close_log()
        clean_shm()
        return code

    def _close_log(self) -> None:
        if self._log is not None:
            self._log.close()
            self._log = None

    def log_tail(self, lines: int = 20) -> str:
        try:
            text = self.log_path.read_text(errors='replace').splitlines()
        except OSError:
            return f'[{self.name}: no log]'
        return '\n'.join(f'[{self.name}] {line}' for line in text[-lines:])


def wait_until(condition: object, timeout: float, what: str, period: float = 0.02) -> None:
    """Poll ``condition()`` until it is true; raise :class:`NodeProcessError` after timeout."""
    assert callable(condition)
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            raise NodeProcessError(f'timed out after {timeout:g} s waiting for {what}')
        time.sleep(period)
