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
    _joint_state,
    _TfMessageCdr,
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
        header=header,
        name=names,
        position=np.array(positions, float),
        velocity=empty,
        effort=empty,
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


def test_the_hand_written_cdr_is_rosbags_byte_for_byte() -> None:
    rng = np.random.default_rng(3)
    pairs = [('world', 'robot/pelvis'), ('robot/pelvis', 'robot/L_upper_arm_long_name')]
    values = rng.normal(size=(2, 7))
    layout = _TfMessageCdr(pairs)
    for sec, nanosec in ((5, 7), (1797882142, 319715818)):
        transforms = [
            TYPES['geometry_msgs/msg/TransformStamped'](
                header=TYPES['std_msgs/msg/Header'](
                    stamp=TYPES['builtin_interfaces/msg/Time'](sec=sec, nanosec=nanosec),
                    frame_id=parent,
                ),
                child_frame_id=child,
                transform=TYPES['geometry_msgs/msg/Transform'](
                    translation=TYPES['geometry_msgs/msg/Vector3'](*row[:3]),
                    rotation=TYPES['geometry_msgs/msg/Quaternion'](*row[3:]),
                ),
            )
            for (parent, child), row in zip(pairs, values, strict=True)
        ]
        message = TYPES['tf2_msgs/msg/TFMessage'](transforms=transforms)
        expected = bytes(STORE.serialize_cdr(message, 'tf2_msgs/msg/TFMessage'))
        assert layout.fill(sec, nanosec, values) == expected
    for names in (['a'], ['joint_one', 'j2', 'x' * 13], []):
        cdr = _state(names, list(range(len(names))))
        sec, nanosec, _, positions = _joint_state(cdr)
        assert (sec, nanosec) == (5, 7) and positions.tolist() == list(range(len(names)))


def test_the_moving_transforms_are_pinocchio_s(urdf: str) -> None:
    import pinocchio as pin

    frames = TfFrames(urdf, 'robot')
    model = pin.buildModelFromXML(urdf)
    data = model.createData()
    q = np.random.default_rng(4).uniform(-1, 1, len(frames.names))
    translations, quaternions = frames.moving(q)
    config = pin.neutral(model)
    for name, value in zip(frames.names, q, strict=True):
        config[model.joints[model.getJointId(name)].idx_q] = value
    pin.framesForwardKinematics(model, data, config)
    for (parent, child), t, r in zip(frames.moving_frames, translations, quaternions, strict=True):
        rel = data.oMf[model.getFrameId(parent[6:])].actInv(data.oMf[model.getFrameId(child[6:])])
        assert np.abs(rel.translation - t).max() < 1e-12
        expected = np.asarray(pin.Quaternion(rel.rotation).coeffs())
        assert min(np.abs(expected - r).max(), np.abs(expected + r).max()) < 1e-12


def test_no_bytes_make_it_raise(urdf: str) -> None:
    deriver = TfDeriver([TREE])
    deriver.derive('/robot_description', _string(urdf))
    good = _state(list(TfFrames(urdf, 'robot').names), [0.1] * 17)
    rng = np.random.default_rng(9)
    cases = [good[:n] for n in range(len(good))]
    for _ in range(300):
        flipped = bytearray(good)
        flipped[int(rng.integers(len(good)))] ^= int(rng.integers(1, 256))
        cases.append(bytes(flipped))
    cases += [
        bytes(rng.integers(0, 256, int(rng.integers(0, 400)), dtype=np.uint8)) for _ in range(200)
    ]
    for cdr in cases:
        for topic, _, out, _ in deriver.derive('/db/joint_states', cdr):
            STORE.deserialize_cdr(out, 'tf2_msgs/msg/TFMessage')  # what it writes decodes
            assert topic == TF_TOPIC
    for cdr in cases[::7]:
        deriver.derive('/robot_description', cdr)
