"""Start and stop the graph's nodes as separate processes, the way ``ros2 run`` would.

Used by the graph tests (launch_testing style: start, poll readiness, check exit codes after
shutdown) and by the trial orchestrator. No rclpy here: readiness is polled by the caller
(a subscriber count, a file appearing), never by blind sleeps.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import IO

import yaml

from .errors import MocapBridgeError


class NodeProcessError(MocapBridgeError):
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
    try:
        from ament_index_python.packages import get_package_share_directory

        path = Path(get_package_share_directory('mocap_bridge')) / 'config'
    except (LookupError, ValueError, ImportError):
        path = Path(__file__).resolve().parents[1] / 'config'
    return path / 'fastdds_profiles.xml'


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
    """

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
    ) -> None:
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
        self._log = open(self.log_path, 'wb')
        self.process = subprocess.Popen(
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
