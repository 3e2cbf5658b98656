"""``puppet_graph.tf_frames``: what the recorder's TF does with input it cannot use — counted
and skipped, never raised (the recording goes on) — and the static/moving split."""

from __future__ import annotations

import numpy as np
import pytest
from rosbags.typesys import Stores, get_typestore

from humanoid_description.files import robot_files
from puppet_graph.tf_frames import (
    TF_STATIC_TOPIC,
    TF_TOPIC,
    TfDeriver,
    TfError,
    TfFrames,
    TreeSpec,
)

STORE = get_typestore(Stores.ROS2_JAZZY)
TYPES = STORE.types
TREE = TreeSpec('/robot_description', '/db/joint_states', 'robot', (0.0, 0.0, 0.0))


def _string(text: str) -> bytes:
    return bytes(
        STORE.serialize_cdr(TYPES['std_msgs/msg/String'](data=text), 'std_msgs/msg/String')
    )


def _state(names: list[str], positions: list[float]) -> bytes:
    header = TYPES['std_msgs/msg/Header'](
        stamp=TYPES['builtin_interfaces/msg/Time'](sec=5, nanosec=7), frame_id=''
    )
    empty = np.zeros(0)
    message = TYPES['sensor_msgs/msg/JointState'](
        header=header, name=names, position=np.array(positions), velocity=empty, effort=empty
    )
    return bytes(STORE.serialize_cdr(message, 'sensor_msgs/msg/JointState'))


@pytest.fixture
def urdf() -> str:
    return robot_files('g1')[0].read_text()


def test_fixed_links_are_static_and_moving_ones_stamped(urdf: str) -> None:
    deriver = TfDeriver([TREE])
    ((topic, _, cdr, qos),) = deriver.derive('/robot_description', _string(urdf))
    static = STORE.deserialize_cdr(cdr, 'tf2_msgs/msg/TFMessage')
    assert topic == TF_STATIC_TOPIC and qos[0]['durability'] == 'transient_local'
    children = {t.child_frame_id for t in static.transforms}
    assert 'robot/pelvis' in children and 'robot/left_hip_pitch_link' in children  # legs fixed
    frames = TfFrames(urdf, 'robot')
    ((topic, _, cdr, _),) = deriver.derive('/db/joint_states', _state(frames.names, [0.1] * 17))
    moving = STORE.deserialize_cdr(cdr, 'tf2_msgs/msg/TFMessage')
    assert topic == TF_TOPIC and len(moving.transforms) == 17
    assert {t.child_frame_id for t in moving.transforms}.isdisjoint(children)
    assert (moving.transforms[0].header.stamp.sec, moving.transforms[0].header.stamp.nanosec) == (
        5,
        7,
    )


def test_unusable_frames_are_counted_and_skipped(urdf: str) -> None:
    deriver = TfDeriver([TREE])
    names = TfFrames(urdf, 'robot').names
    assert deriver.derive('/db/joint_states', _state(names, [0.0] * 17)) == []  # no URDF yet
    deriver.derive('/robot_description', _string(urdf))
    assert deriver.derive('/db/joint_states', _state(names[:-1], [0.0] * 16)) == []
    assert deriver.derive('/db/joint_states', _state(names, [np.nan] * 17)) == []
    assert deriver.derive('/db/joint_states', b'\x00\x01\x00\x00garbage') == []
    assert deriver.skipped == {'/db/joint_states': 4}
    assert deriver.derive('/other/topic', b'') == []


def test_a_description_that_is_no_urdf_drops_the_tree(urdf: str) -> None:
    deriver = TfDeriver([TREE])
    deriver.derive('/robot_description', _string(urdf))
    assert deriver.derive('/robot_description', _string('<robot name="x"><link')) == []
    assert '/robot_description' in deriver.errors
    names = TfFrames(urdf, 'robot').names
    assert deriver.derive('/db/joint_states', _state(names, [0.0] * 17)) == []
    with pytest.raises(TfError, match='URDF'):
        TfFrames('not xml', 'robot')
