"""Run one entry point as a subprocess and sort what happened into an outcome class.

Outcome classes (``Outcome.kind``):

- ``good``: what the case expects. Damaged input: exit 2 and the last non-empty line of
  stderr names the place (the bag, the file, the parameter or the argument). Intact input
  (a control): exit 0, or a long-lived node still serving when it was stopped.
- ``traceback``: ``Traceback (most recent call last)`` in stderr, whatever the exit code.
- ``hang``: still running at the case's timeout (a one-shot command, or a node that never
  came up), then stopped.
- ``bad-exit``: an exit code other than 0 and 2 (a signal is a negative code).
- ``exit0-on-damage``: exit 0 on damaged input: a silently wrong result.
- ``accepted``: a long-lived node that came up and served with a damaged parameter.
- ``unlocated``: exit 2, but the last stderr line names none of the expected places.
- ``refused-intact``: a control (intact input) refused or failed.
- ``orphans``: the entry point exited but left processes of its own session running (they
  are killed).

Benign mutations (they change nothing the entry point reads) accept exit 0 and a located
exit 2 alike.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
RUN = ROOT / 'scripts' / 'run'
TRACEBACK = 'Traceback (most recent call last)'

#: what a case's input is: damaged (must be refused), benign (may be accepted), intact
EXPECTS = ('damaged', 'benign', 'intact')
KINDS = (
    'good',
    'traceback',
    'hang',
    'bad-exit',
    'exit0-on-damage',
    'accepted',
    'unlocated',
    'refused-intact',
    'orphans',
)


@dataclass(frozen=True)
class Invocation:
    """One run of an entry point.

    Attributes:
        argv: ``PKG EXE ARGS...`` as ``scripts/run`` takes them.
        locators: the last stderr line must contain one of these (damaged input).
        timeout_s: longest run [s] before the case counts as a hang.
        ready: a long-lived node: this regex on its output means it came up and serves;
            ``None`` for commands that end by themselves.
        grace_s: a ready node is stopped this long after the regex matched [s] (a refusal
            that comes after the first log line still counts).
        cwd: working directory (the project root: shipped files use relative paths).
    """

    argv: tuple[str, ...]
    locators: tuple[str, ...]
    timeout_s: float = 30.0
    ready: str | None = None
    grace_s: float = 3.0
    cwd: Path = ROOT


@dataclass(frozen=True)
class Outcome:
    """What one run did.

    Attributes:
        kind: the outcome class (see the module docstring).
        code: exit code (``None`` when it had to be stopped).
        last_line: last non-empty line of stderr.
        wall_s: run time [s].
        detail: a sentence for the failure message.
    """

    kind: str
    code: int | None
    last_line: str
    wall_s: float
    detail: str


def _session_processes(sid: int) -> list[int]:
    """Live processes (pids, zombies left out) whose session id is ``sid``."""
    pids = []
    for entry in Path('/proc').iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / 'stat').read_text()
        except OSError:
            continue
        fields = stat[stat.rindex(')') + 2 :].split()
        if len(fields) > 3 and int(fields[3]) == sid and fields[0] != 'Z':
            pids.append(int(entry.name))
    return pids


def _stop(pid: int, sid: int) -> None:
    """SIGINT the run's session, then SIGKILL whatever is left after 5 s."""
    for sig, wait_s in ((signal.SIGINT, 5.0), (signal.SIGKILL, 2.0)):
        for member in _session_processes(sid) or [pid]:
            try:
                os.kill(member, sig)
            except ProcessLookupError:
                pass
        deadline = time.monotonic() + wait_s
        while time.monotonic() < deadline and _session_processes(sid):
            time.sleep(0.05)
        if not _session_processes(sid):
            return


def child_environment(domain: int) -> dict[str, str]:
    """The environment of a run: this one, localhost-only DDS on ``domain``."""
    env = dict(os.environ)
    # scripts/run re-enters the venv itself; a bootstrapped ROS wheel hook must not leak
    env.pop('_ROS_WHEELS_BOOTSTRAP_COMPLETE', None)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env['ROS_DOMAIN_ID'] = str(domain)
    env['PYTHONUNBUFFERED'] = '1'
    return env


def run(inv: Invocation, expect: str, domain: int, logdir: Path) -> Outcome:
    """Run ``inv`` and classify it.

    Args:
        inv: what to run.
        expect: ``damaged``, ``benign`` or ``intact``.
        domain: ROS_DOMAIN_ID of the run.
        logdir: stdout and stderr go to files here.

    Returns:
        The outcome.
    """
    assert expect in EXPECTS, expect
    logdir.mkdir(parents=True, exist_ok=True)
    out_path, err_path = logdir / 'stdout.txt', logdir / 'stderr.txt'
    start = time.monotonic()
    with out_path.open('wb') as out, err_path.open('wb') as err:
        proc = subprocess.Popen(
            [str(RUN), *inv.argv],
            cwd=inv.cwd,
            env=child_environment(domain),
            stdin=subprocess.DEVNULL,
            stdout=out,
            stderr=err,
            start_new_session=True,
        )
    sid = proc.pid
    ready_at: float | None = None
    stopped = ''
    pattern = re.compile(inv.ready) if inv.ready else None
    while proc.poll() is None:
        now = time.monotonic()
        if pattern is not None and ready_at is None:
            text = err_path.read_text(errors='replace') + out_path.read_text(errors='replace')
            if pattern.search(text):
                ready_at = now
        if ready_at is not None and now - ready_at > inv.grace_s:
            stopped = 'ready'
        elif now - start > inv.timeout_s:
            stopped = 'timeout'
        if stopped:
            _stop(proc.pid, sid)
            proc.wait()
            break
        time.sleep(0.05)
    wall = time.monotonic() - start
    leftover = [] if stopped else _session_processes(sid)
    if leftover:
        _stop(proc.pid, sid)
    stderr = err_path.read_text(errors='replace')
    lines = [line for line in stderr.splitlines() if line.strip()]
    last = lines[-1].strip() if lines else ''
    code = None if stopped else proc.returncode
    kind, code, detail = _classify(inv, expect, code, stopped, stderr, last, leftover)
    return Outcome(kind=kind, code=code, last_line=last, wall_s=wall, detail=detail)


def _classify(
    inv: Invocation,
    expect: str,
    code: int | None,
    stopped: str,
    stderr: str,
    last: str,
    leftover: list[int],
) -> tuple[str, int | None, str]:
    """(kind, code, detail) of a finished or stopped run."""
    if TRACEBACK in stderr:
        exc = next((ln for ln in reversed(stderr.splitlines()) if ln.strip()), '')
        return 'traceback', code, f'traceback: {exc.strip()[:200]}'
    if stopped == 'timeout':
        return 'hang', code, f'still running after {inv.timeout_s:.0f} s'
    if stopped == 'ready':
        if expect == 'damaged':
            return 'accepted', code, 'the node came up and served with the damaged input'
        return 'good', code, 'served'
    if leftover:
        return 'orphans', code, f'exit {code} but left processes {leftover}'
    assert code is not None
    if code not in (0, 2):
        return 'bad-exit', code, f'exit {code}'
    if code == 0:
        if expect == 'damaged':
            return 'exit0-on-damage', code, 'exit 0 on damaged input'
        return 'good', code, 'exit 0'
    if expect == 'intact':
        return 'refused-intact', code, f'intact input refused: {last}'
    if not any(loc in last for loc in inv.locators):
        return 'unlocated', code, f'exit 2, but the last line names none of {inv.locators}'
    return 'good', code, 'located exit 2'
