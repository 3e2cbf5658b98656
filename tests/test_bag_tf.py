"""TF in every trial bag (issue 17, item 1): a real take through the graph (``run_trials``,
every node its own process), then the bag read with ``mcap-ros2-support`` alone — not the
project's reader. Its ``/tf`` holds one message per robot and per performer frame; the
transforms of ``/tf_static`` and ``/tf`` chain every robot link and every performer segment
to the root ``world``; the link positions they give equal the robot's forward kinematics
(Pinocchio on its URDF) and the performer's (``mocap_bridge.motion.forward_kinematics``) at
the recorded joint states, to 1e-6 m.
"""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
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


@pytest.fixture(scope='module')
def bag(tmp_path_factory: pytest.TempPathFactory) -> dict[str, list]:
    from domain_coordinator import domain_id

    out = tmp_path_factory.mktemp('tf')
    with domain_id() as domain, pytest.MonkeyPatch.context() as patch:
        patch.setenv('ROS_DOMAIN_ID', str(domain))
        code = run_trials(
            ['--trials', str(AMC), '--iterations', '0', '--out', str(out), '--rate-scale', 'inf']
        )
    assert code == 0
    (mcap,) = sorted(out.glob('bags/*/*.mcap'))
    topics: dict[str, list] = defaultdict(list)
    with mcap.open('rb') as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        for _, channel, _, message in reader.iter_decoded_messages():
            topics[channel.topic].append(message)
    return topics


def _stamp(header) -> int:
    return int(header.stamp.sec) * 1_000_000_000 + int(header.stamp.nanosec)


def _world_positions(static: list, moving: list) -> dict[str, np.ndarray]:
    """Every frame's position in ``world``, by walking child → parent from the bag's
    transforms (the static ones, then one stamp's moving ones)."""
    parent_of = {}
    for message in static + moving:
        for t in message.transforms:
            r, v = t.transform.rotation, t.transform.translation
            parent_of[t.child_frame_id] = (
                t.header.frame_id,
                Rotation.from_quat([r.x, r.y, r.z, r.w]),
                np.array([v.x, v.y, v.z]),
            )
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


def test_every_frame_has_its_transforms_at_the_stream_rate(bag: dict[str, list]) -> None:
    robot, human = bag['/db/joint_states'], bag['/human/joint_states']
    assert len(robot) == len(human) == 281
    assert len(bag['/tf']) == len(robot) + len(human)
    stamps = sorted(_stamp(m.transforms[0].header) for m in bag['/tf'])
    expected = sorted([_stamp(m.header) for m in robot] + [_stamp(m.header) for m in human])
    assert stamps == expected
    assert len(bag['/tf_static']) == 2  # one per tree, when its description is recorded


def test_the_tree_gives_the_robot_s_and_the_performer_s_forward_kinematics(
    bag: dict[str, list],
) -> None:
    model = pinocchio_model(description_path())
    data = model.createData()
    links = [f for f in model.frames if f.type == pin.FrameType.BODY]
    skeleton = read_motion(AMC).skeleton
    for k in (0, 140, 280):
        robot_state, human_state = bag['/db/joint_states'][k], bag['/human/joint_states'][k]
        moving = [
            m
            for m in bag['/tf']
            if _stamp(m.transforms[0].header) == _stamp(robot_state.header)
            or _stamp(m.transforms[0].header) == _stamp(human_state.header)
        ]
        assert len(moving) == 2
        world = _world_positions(bag['/tf_static'], moving)
        q = pin.neutral(model)
        for name, value in zip(robot_state.name, robot_state.position, strict=True):
            q[model.joints[model.getJointId(name)].idx_q] = value
        pin.framesForwardKinematics(model, data, q)
        for frame in links:
            expected = data.oMf[model.getFrameId(frame.name)].translation
            assert np.abs(world[f'robot/{frame.name}'] - expected).max() < 1e-6, frame.name
        values = dict(zip(human_state.name, human_state.position, strict=True))
        positions, _ = forward_kinematics(
            skeleton, np.array([[values[c] for c in skeleton.channel_names]])
        )
        for j, segment in enumerate(skeleton.names):
            got = world[f'performer/{segment}'] - np.array(PERFORMER_OFFSET)
            assert np.abs(got - positions[0, j]).max() < 1e-6, segment
