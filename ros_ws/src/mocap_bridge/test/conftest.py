"""Test set-up: the package importable from a source checkout, one DDS domain per test."""

from __future__ import annotations

import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the package
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / 'puppet_graph'))
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / 'puppet_graph' / 'test'))  # bags
sys.path.insert(0, str(Path(__file__).resolve().parent))  # test helpers


@pytest.fixture
def ros_domain() -> Iterator[int]:
    """A ROS_DOMAIN_ID no other test run on this machine is using."""
    from domain_coordinator import domain_id

    with domain_id() as domain:
        yield int(domain)
