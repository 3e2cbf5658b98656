"""Cross-package tests: one DDS domain per test."""

from __future__ import annotations

from collections.abc import Iterator

import pytest


@pytest.fixture
def ros_domain() -> Iterator[int]:
    """A ROS_DOMAIN_ID no other test run on this machine is using."""
    from domain_coordinator import domain_id

    with domain_id() as domain:
        yield int(domain)
