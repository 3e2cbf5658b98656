"""Replay options refuse bad values by name; the replay schedule's stamps and send times."""

from __future__ import annotations

import math

import pytest

from mocap_bridge.errors import MocapBridgeError
from mocap_bridge.replay import ReplayOptions, send_offset_s
from puppet_graph.trial import frame_stamp_ns


@pytest.mark.parametrize(
    ('field', 'value'),
    [
        ('rate_scale', 0.0),
        ('rate_scale', -1.0),
        ('iterations', 0),
        ('start_delay', -1.0),
        ('start_delay', math.inf),
        ('file', ''),
        ('wait_for_subscribers', -1),
    ],
)
def test_replay_options_name_the_bad_parameter(field: str, value: object) -> None:
    kwargs: dict[str, object] = {'file': 'x.amc', field: value}
    with pytest.raises(MocapBridgeError, match=field):
        ReplayOptions(**kwargs)  # type: ignore[arg-type]


def test_replay_schedule() -> None:
    assert frame_stamp_ns(1_000, 120, 120.0) == 1_000 + 1_000_000_000
    assert send_offset_s(120, 120.0, 4.0) == pytest.approx(0.25)
    assert send_offset_s(120, 120.0, math.inf) == 0.0
