"""See the puppet move (issue 17, items 1, 2 and 4): one real HDM05 take through the graph at
recorded speed (``run_trials --tf --view PORT``, every node its own process), watched three
ways at once:

- **the bag**, read with ``mcap-ros2-support`` alone — not the project's reader. Its ``/tf``
  holds one message per robot and per performer frame; the transforms of ``/tf_static`` and
  ``/tf`` chain every robot link and every performer segment to the root ``world``; the link
  positions they give equal the robot's forward kinematics (Pinocchio on its URDF) and the
  performer's (``mocap_bridge.motion.forward_kinematics``) at the recorded joint states, to
  1e-6 m.
- **live TF**: a plain rclpy ``tf2_msgs`` subscriber in a process of its own
  (``tf_listener.py``, with the workspace's ``interfaces/tf2_msgs``, as any tf2 consumer would
  see it) gets ``/tf`` at the stream rate and ``/tf_static`` latched; every robot link of the
  URDF chains to ``world`` through what it received. Measured (281 frames, this 2-core VM):
  the publisher sends all 281 robot and 281 performer messages; a listener keeping 1000 gets
  all of them; at tf2's usual depth of 100 this Python listener falls behind (its rclpy
  deserializes each 31-segment performer message into objects) and got 270 and 165 — a
  consumer's limit, not the publisher's, so the test's listener keeps 1000.
- **the Foxglove live view**: a WebSocket client (``foxglove_client.py``: ``websockets`` and
  ``google.protobuf``, no Foxglove code) connects during the run, subscribes to every channel
  and decodes what it receives by the advertised schemas: ``/tf`` at >= 90 % of the robot's
  frames, the same forward kinematics to 1e-6 m, the URDFs the bag holds, and the plotted
  robot state equal to the bag's.
"""

from __future__ import annotations

import json
import socket
import subprocess
import sys
import xml.etree.ElementTree as ET
from collections import Counter, defaultdict
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
import pytest
from foxglove_client import FoxgloveClient
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from scipy.spatial.transform import Rotation

from humanoid_description.files import description_path
from humanoid_description.models import pinocchio_model
from mocap_bridge.motion import forward_kinematics
from mocap_bridge.readers import read_motion
from puppet_bringup.ros_orchestrator import main as run_trials
from puppet_graph.tf_frames import PERFORMER_OFFSET

ROOT = Path(__file__).resolve().parents[1]
AMC = ROOT / 'data/mocap/hdm05/amc/throwBasketball/HDM_bd_throwBasketball_001_120.amc'
FRAMES = 281  # the take's


@dataclass
class Seen:
    bag: dict[str, list[Any]]  # topic → decoded messages
    listener: dict[str, list[Any]]  # what the tf2 subscriber received (tf_listener.py)
    view: FoxgloveClient  # what the Foxglove client received


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(('127.0.0.1', 0))
        return int(probe.getsockname()[1])


@pytest.fixture(scope='module')
def seen(tmp_path_factory: pytest.TempPathFactory) -> Seen:
    from domain_coordinator import domain_id

    out = tmp_path_factory.mktemp('seen')
    received = out / 'received.json'
    port = free_port()
    with domain_id() as domain, pytest.MonkeyPatch.context() as patch:
        patch.setenv('ROS_DOMAIN_ID', str(domain))
        listener = subprocess.Popen(
            [sys.executable, str(ROOT / 'tests' / 'tf_listener.py'), str(received), '1000'],
            stdout=subprocess.PIPE, text=True,
        )  # fmt: skip
        view = FoxgloveClient(port)
        try:
            assert listener.stdout is not None and listener.stdout.readline() == 'listening\n'
            code = run_trials(
                ['--trials', str(AMC), '--iterations', '0', '--out', str(out / 'run')]
                + ['--tf', '--view', str(port)]
            )
            assert code == 0
        finally:
            listener.terminate()
            listener.wait(timeout=10)
            view.close()
    assert view.error is None, view.error
    (mcap,) = sorted(out.glob('run/bags/*/*.mcap'))
    topics: dict[str, list[Any]] = defaultdict(list)
    with mcap.open('rb') as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        for _, channel, _, message in reader.iter_decoded_messages():
            topics[channel.topic].append(message)
    return Seen(topics, json.loads(received.read_text()), view)


def _stamp(header: Any) -> int:
    return int(header.stamp.sec) * 1_000_000_000 + int(header.stamp.nanosec)


def _world_positions(transforms: list[tuple[str, str, Any, Any]]) -> dict[str, np.ndarray]:
    """Every frame's position in ``world``, by walking child → parent through ``(parent,
    child, translation xyz, quaternion xyzw)`` (the static ones, then one stamp's moving
    ones)."""
    parent_of = {
        child: (parent, Rotation.from_quat(quaternion), np.asarray(translation))
        for parent, child, translation, quaternion in transforms
    }
    positions = {}
    for frame in parent_of:
        position, current, seen = np.zeros(3), frame, set()
        while current != 'world':
            assert current in parent_of, f'{frame}: the chain breaks at {current}'
            assert current not in seen, f'{frame}: a loop at {current}'
            seen.add(current)
            parent, rotation, translation = parent_of[current]
            position = rotation.apply(position) + translation
            current = parent
        positions[frame] = position
    return positions


def _ros_rows(message: Any) -> list[tuple[str, str, Any, Any]]:
    out = []
    for t in message.transforms:
        r, v = t.transform.rotation, t.transform.translation
        out.append((t.header.frame_id, t.child_frame_id, [v.x, v.y, v.z], [r.x, r.y, r.z, r.w]))
    return out


def _foxglove_rows(message: Any) -> list[tuple[str, str, Any, Any]]:
    out = []
    for t in message.transforms:
        r, v = t.rotation, t.translation
        out.append((t.parent_frame_id, t.child_frame_id, [v.x, v.y, v.z], [r.x, r.y, r.z, r.w]))
    return out


def _check_forward_kinematics(
    world: dict[str, np.ndarray], robot_state: Any, human_state: Any
) -> None:
    """The robot's links and the performer's segments in ``world`` are where Pinocchio and
    the mocap reader put them at these joint states, to 1e-6 m."""
    model = pinocchio_model(description_path())
    data = model.createData()
    q = pin.neutral(model)
    for name, value in zip(robot_state.name, robot_state.position, strict=True):
        q[model.joints[model.getJointId(name)].idx_q] = value
    pin.framesForwardKinematics(model, data, q)
    for frame in (f for f in model.frames if f.type == pin.FrameType.BODY):
        expected = data.oMf[model.getFrameId(frame.name)].translation
        assert np.abs(world[f'robot/{frame.name}'] - expected).max() < 1e-6, frame.name
    skeleton = read_motion(AMC).skeleton
    values = dict(zip(human_state.name, human_state.position, strict=True))
    positions, _ = forward_kinematics(
        skeleton, np.array([[values[c] for c in skeleton.channel_names]])
    )
    for j, segment in enumerate(skeleton.names):
        got = world[f'performer/{segment}'] - np.array(PERFORMER_OFFSET)
        assert np.abs(got - positions[0, j]).max() < 1e-6, segment


# --- the bag ----------------------------------------------------------------------------------
def test_every_frame_has_its_transforms_at_the_stream_rate(seen: Seen) -> None:
    bag = seen.bag
    robot, human = bag['/db/joint_states'], bag['/human/joint_states']
    assert len(robot) == len(human) == FRAMES
    assert len(bag['/tf']) == len(robot) + len(human)
    stamps = sorted(_stamp(m.transforms[0].header) for m in bag['/tf'])
    expected = sorted([_stamp(m.header) for m in robot] + [_stamp(m.header) for m in human])
    assert stamps == expected
    assert len(bag['/tf_static']) == 2  # one per tree, when its description is recorded


def test_the_bag_s_tree_gives_the_robot_s_and_the_performer_s_forward_kinematics(
    seen: Seen,
) -> None:
    bag = seen.bag
    static = [row for m in bag['/tf_static'] for row in _ros_rows(m)]
    for k in (0, 140, 280):
        robot_state, human_state = bag['/db/joint_states'][k], bag['/human/joint_states'][k]
        wanted = {_stamp(robot_state.header), _stamp(human_state.header)}
        moving = [m for m in bag['/tf'] if _stamp(m.transforms[0].header) in wanted]
        assert len(moving) == 2
        world = _world_positions(static + [row for m in moving for row in _ros_rows(m)])
        _check_forward_kinematics(world, robot_state, human_state)


# --- live TF ----------------------------------------------------------------------------------
def _robot_links() -> set[str]:
    return {link.get('name') for link in ET.parse(description_path()).getroot().iter('link')}


def _chains_to_world(parent: dict[str, str], frames: set[str]) -> None:
    for start in frames:
        frame, hops = start, 0
        while frame != 'world':
            assert frame in parent, f'{start}: no transform to {frame}'
            frame, hops = parent[frame], hops + 1
            assert hops < 100


def test_a_tf2_subscriber_gets_both_trees_live_at_the_stream_rate(seen: Seen) -> None:
    got = seen.listener
    prefixes = Counter(msg[0][1].split('/')[0] for msg in got['tf'] if msg)
    print(f'/tf messages received by tf2 {dict(prefixes)}, robot frames in the bag {FRAMES}')
    assert prefixes['robot'] >= 0.9 * FRAMES
    assert prefixes['performer'] >= 0.9 * FRAMES  # one performer frame per robot frame
    assert got['static'], 'no /tf_static'
    parent = {
        child: frame for msg in (got['static'][-1], *got['tf'][-20:]) for frame, child, _ in msg
    }
    _chains_to_world(parent, {f'robot/{link}' for link in _robot_links()})
    assert any(f.startswith('performer/') for f in parent)


# --- the Foxglove live view -------------------------------------------------------------------
def test_the_live_view_serves_the_transforms_at_the_stream_rate(seen: Seen) -> None:
    tf = seen.view.decoded('/tf')
    robot = [m for _, m in tf if m.transforms[0].child_frame_id.startswith('robot/')]
    performer = [m for _, m in tf if m.transforms[0].child_frame_id.startswith('performer/')]
    # the robot's tree also moves between trials (the simulator's hold frames): count the
    # trial's own frames, by stamp
    stamps = {_stamp(m.header) for m in seen.bag['/db/joint_states']}
    trial = [m for m in robot if m.transforms[0].timestamp.ToNanoseconds() in stamps]
    print(f'live view /tf: {len(robot)} robot ({len(trial)} of the trial), '
          f'{len(performer)} performer messages; {FRAMES} frames')  # fmt: skip
    assert len(trial) >= 0.9 * FRAMES
    assert len(performer) >= 0.9 * FRAMES
    static = seen.view.decoded('/tf_static')
    assert static, 'no /tf_static'
    parent = {t.child_frame_id: t.parent_frame_id for _, m in static for t in m.transforms}
    parent |= {t.child_frame_id: t.parent_frame_id for m in robot[-5:] for t in m.transforms}
    _chains_to_world(parent, {f'robot/{link}' for link in _robot_links()})


def test_the_live_view_s_transforms_give_the_forward_kinematics(seen: Seen) -> None:
    by_stamp: dict[int, Any] = {}
    for _, m in seen.view.decoded('/tf'):
        by_stamp.setdefault(m.transforms[0].timestamp.ToNanoseconds(), []).append(m)
    static = [row for _, m in seen.view.decoded('/tf_static') for row in _foxglove_rows(m)]
    checked = 0
    for robot_state, human_state in zip(
        seen.bag['/db/joint_states'], seen.bag['/human/joint_states'], strict=True
    ):
        moving = by_stamp.get(_stamp(robot_state.header), [])
        if len(moving) != 2 or checked == 3:  # (the robot's and the performer's frame)
            continue
        world = _world_positions(static + [row for m in moving for row in _foxglove_rows(m)])
        _check_forward_kinematics(world, robot_state, human_state)
        checked += 1
    assert checked == 3


def test_the_live_view_serves_the_urdfs_and_the_plotted_robot_state(seen: Seen) -> None:
    for topic in ('/robot_description', '/human/robot_description'):
        served = {m['data'] for _, m in seen.view.decoded(topic)}
        assert served == {seen.bag[topic][-1].data}, topic
    plotted = {
        m['header']['stamp']['sec'] * 1_000_000_000 + m['header']['stamp']['nanosec']: m
        for _, m in seen.view.decoded('/db/joint_states')
    }
    bag = {_stamp(m.header): m for m in seen.bag['/db/joint_states']}
    common = sorted(set(plotted) & set(bag))
    assert len(common) >= 0.9 * FRAMES
    for stamp in common[::50]:
        assert plotted[stamp]['name'] == list(bag[stamp].name)
        assert np.allclose(plotted[stamp]['position'], bag[stamp].position, rtol=0, atol=1e-12)
    assert seen.view.decoded('/limits/velocity/joint_states')
