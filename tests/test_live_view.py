"""The Foxglove live view's server on its own (issue 17, item 2; the graph run is in
``test_see_the_puppet.py``): :class:`puppet_graph.live_view.LiveView` fed in this process,
read by a real WebSocket client (``foxglove_client.py``).

- A client that subscribes after the descriptions came still gets them and the static
  transforms (the protocol keeps nothing for late joiners; the view sends them again).
- Bad frames — before any description, another joint set, non-finite values — are counted
  and skipped; the frames after them are served.
- ``package://`` meshes are served from the package's share directory, and nothing else: not
  a path that climbs out of it, not ``file://``, not an unknown package.
- The server listens on 127.0.0.1 only: this machine's other address is refused.
- The shipped layout ``docs/foxglove/puppet.json`` is the one :func:`layout` builds, and names
  only topics that the bags record and the live view serves.
"""

from __future__ import annotations

import json
import math
import socket
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from foxglove_client import FoxgloveClient

from humanoid_description.files import description_path, robot_files
from mocap_bridge.readers import read_motion
from mocap_bridge.urdf import skeleton_to_urdf
from puppet_graph import live_view, topics
from puppet_graph.tf_frames import TfFrames, graph_trees

ROOT = Path(__file__).resolve().parents[1]
LAYOUT = ROOT / 'docs' / 'foxglove' / 'puppet.json'
AMC = ROOT / 'data/mocap/hdm05/amc/throwBasketball/HDM_bd_throwBasketball_001_120.amc'
TREES = graph_trees(lambda name: topics.in_bag(name))
ROBOT_STATE, HUMAN = topics.in_bag(topics.ROBOT_STATE), topics.in_bag(topics.HUMAN_JOINT_STATES)


@pytest.fixture
def view() -> Iterator[live_view.LiveView]:
    served = live_view.LiveView(TREES, port=0)
    yield served
    served.close()


def _wait(condition: object, timeout_s: float = 10.0) -> None:
    deadline = time.monotonic() + timeout_s
    while not condition():  # type: ignore[operator]
        assert time.monotonic() < deadline, 'timed out'
        time.sleep(0.01)


def _connected(port: int, channels: int) -> FoxgloveClient:
    client = FoxgloveClient(port, connect_timeout_s=10.0)
    assert client.connected.wait(10.0), client.error
    _wait(lambda: len(client.channels) >= channels)
    time.sleep(0.2)  # its subscriptions reach the server
    return client


def test_a_late_subscriber_gets_the_descriptions_and_the_static_transforms(
    view: live_view.LiveView,
) -> None:
    robot = description_path().read_text()
    human = skeleton_to_urdf(read_motion(AMC).skeleton)
    view.description(topics.in_bag(topics.ROBOT_DESCRIPTION), robot)
    view.description(topics.in_bag(topics.HUMAN_DESCRIPTION), human)
    client = _connected(view.port, 6)
    try:
        _wait(lambda: client.decoded('/tf_static') and client.decoded('/human/robot_description'))
        assert [m['data'] for _, m in client.decoded('/robot_description')] == [robot]
        assert [m['data'] for _, m in client.decoded('/human/robot_description')] == [human]
        (_, static), *_ = client.decoded('/tf_static')
        children = {t.child_frame_id for t in static.transforms}
        assert {'robot/' + n for n in _roots(robot)} <= children
    finally:
        client.close()


def _roots(urdf: str) -> set[str]:
    import xml.etree.ElementTree as ET

    tree = ET.fromstring(urdf)
    links = {link.get('name') for link in tree.iter('link')}
    return links - {joint.find('child').get('link') for joint in tree.iter('joint')}  # type: ignore[union-attr]


def test_bad_frames_are_counted_and_the_next_good_one_is_served(
    view: live_view.LiveView,
) -> None:
    robot = description_path().read_text()
    names = list(TfFrames(robot, 'robot').names)
    client = _connected(view.port, 6)
    try:
        view.joint_state(ROBOT_STATE, 1, names, [0.0] * len(names))  # no description yet
        view.description(topics.in_bag(topics.ROBOT_DESCRIPTION), robot)
        view.joint_state(ROBOT_STATE, 2, names[1:], [0.0] * (len(names) - 1))  # a joint short
        view.joint_state(ROBOT_STATE, 3, names, [math.nan] * len(names))  # not finite
        view.joint_state(ROBOT_STATE, 4, names, [0.0] * (len(names) - 2))  # values short
        view.joint_state(ROBOT_STATE, 5, names, [0.1] * len(names))  # good
        _wait(lambda: client.decoded('/tf'))
        assert view.skipped == {ROBOT_STATE: 4}
        assert view.sent == {'robot': 1, 'performer': 0}
        ((_, message),) = client.decoded('/tf')
        assert message.transforms[0].timestamp.ToNanoseconds() == 5
        # every frame of a plotted stream is plotted as it came, posed or not
        assert len(client.decoded('/db/joint_states')) == 5
        view.joint_state(HUMAN, 6, ['x'], [0.0])  # the performer before its description
        assert view.skipped[HUMAN] == 1
    finally:
        client.close()


def test_meshes_are_served_from_the_package_share_directory_and_nothing_else(
    view: live_view.LiveView,
) -> None:
    mesh = 'package://humanoid_description/meshes/h1/torso_link.stl'
    share = robot_files('h1')[0].parent.parent  # the package's share directory
    client = _connected(view.port, 6)
    try:
        asks = {
            1: mesh,
            2: 'package://humanoid_description/../puppet_graph/package.xml',
            3: 'package://humanoid_description/meshes/../../../../../etc/passwd',
            4: 'file:///etc/passwd',
            5: 'package://no_such_package/x.stl',
        }
        for request, uri in asks.items():
            client.fetch_asset(uri, request)
        _wait(lambda: len(client.assets) == len(asks))
        ok, data = client.assets[1]
        assert ok and data == (share / 'meshes/h1/torso_link.stl').read_bytes()
        assert not any(client.assets[k][0] for k in (2, 3, 4, 5)), client.assets
    finally:
        client.close()


def _other_address() -> str | None:
    """An address of this machine that is not loopback (None: it has none)."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        try:
            probe.connect(('192.0.2.1', 9))  # no packet is sent (UDP)
        except OSError:
            return None
        address = probe.getsockname()[0]
    return None if address.startswith('127.') else str(address)


def test_it_listens_on_this_machine_only(view: live_view.LiveView) -> None:
    with socket.create_connection(('127.0.0.1', view.port), timeout=2.0):
        pass
    address = _other_address()
    if address is None:
        pytest.skip('this machine has no address but loopback')
    with pytest.raises(OSError), socket.create_connection((address, view.port), timeout=2.0):
        pass


def test_the_shipped_layout_is_the_generated_one_and_names_served_topics() -> None:
    shipped = json.loads(LAYOUT.read_text())
    assert shipped == json.loads(live_view.layout()), (
        f'{LAYOUT} is stale: python -m puppet_graph.live_view > {LAYOUT.relative_to(ROOT)}'
    )
    text = LAYOUT.read_text()
    named = set(_strings(shipped))
    served = {topics.in_bag(t) for t in (*topics.GRAPH_TOPICS, topics.TF, topics.TF_STATIC)}
    used = {s.split('.')[0] for s in named if s.startswith('/')}
    assert used and used <= served, used - served
    assert '"framePrefix":"robot/"' in text.replace(' ', '')


def _strings(value: object) -> list[str]:
    if isinstance(value, str):
        return [value]
    if isinstance(value, dict):
        return [s for v in value.values() for s in _strings(v)]
    if isinstance(value, list):
        return [s for v in value for s in _strings(v)]
    return []


def test_run_trials_view_takes_an_optional_port(tmp_path: Path) -> None:
    from puppet_bringup import run_plan

    def options(*view: str) -> run_plan.RunOptions:
        trial = str(AMC)
        args = ['--trials', trial, '--out', str(tmp_path / 'out'), *view]
        return run_plan.run_options(run_plan.arguments_parser().parse_args(args))

    assert options().view_port is None
    assert options('--view').view_port == topics.LIVE_VIEW_PORT
    assert options('--view', '9001').view_port == 9001
