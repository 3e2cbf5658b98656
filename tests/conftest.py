"""Cross-package tests: one DDS domain per test."""

from __future__ import annotations

import signal
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))  # graph_helpers


@pytest.fixture
def ros_domain() -> Iterator[int]:
    """A ROS_DOMAIN_ID no other test run on this machine is using."""
    from domain_coordinator import domain_id

    with domain_id() as domain:
        yield int(domain)


@pytest.fixture
def in_process(ros_domain: int, monkeypatch: pytest.MonkeyPatch) -> Iterator[None]:
    """This process on its own domain, its signal handlers restored after ``run``."""
    monkeypatch.setenv('ROS_DOMAIN_ID', str(ros_domain))
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    handlers = {sig: signal.getsignal(sig) for sig in (signal.SIGINT, signal.SIGTERM)}
    yield
    for sig, handler in handlers.items():
        signal.signal(sig, handler)
