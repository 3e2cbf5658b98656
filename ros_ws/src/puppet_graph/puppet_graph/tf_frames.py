"""TF for the recorded bags: the robot's and the performer's link transforms, as
``robot_state_publisher`` gives them, from a URDF and its joint states (no ROS here).

Each URDF is a tree of links; a link's transform is its pose in its parent link's frame, the
joint's origin times the joint's motion (:class:`TfFrames`: Pinocchio reads the URDF, numpy
moves every joint at once). Links below a fixed joint never move: their transforms go to
``/tf_static`` once, the others to ``/tf`` at every joint-state frame, stamped with the frame's
header stamp (as ``robot_state_publisher`` does). Frame names are the URDF's link names behind
a prefix per tree (``robot/pelvis``, ``performer/lhumerus``); both trees hang from one root
frame, ``world``, at fixed offsets side by side, so a TF viewer draws the robot and the
performer next to each other from a bag alone.

:class:`TfDeriver` turns the recorder's raw messages (CDR bytes) into the ``/tf`` and
``/tf_static`` messages (``tf2_msgs/msg/TFMessage``; ``tf2_msgs`` is not on PyPI for rclpy).
It reads the joint states' CDR and writes the TF messages' CDR itself, laid out once per tree
(:class:`_TfMessageCdr`, checked byte for byte against the rosbags serializer): through
rosbags' message objects a frame cost 1.4 ms, which at 1 kHz on two streams is more than a
core. A frame it cannot use (another joint set, non-finite values, bad bytes) is counted and
skipped; it never stops the recording.
"""

from __future__ import annotations

import struct
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, cast

import numpy as np
import numpy.typing as npt
import pinocchio as pin
from scipy.spatial.transform import Rotation

from . import topics
from .bag import qos_profile
from .errors import GraphError

FloatVector = npt.NDArray[np.float64]
Derived = tuple[str, str, bytes, list[dict[str, Any]]]
TF_TOPIC, TF_STATIC_TOPIC, TF_MESSAGE = topics.TF, topics.TF_STATIC, topics.TF_MESSAGE
_IDENTITY = np.array([0.0, 0.0, 0.0, 1.0])
_LITTLE_ENDIAN = b'\x00\x01\x00\x00'  # CDR encapsulation
#: The frame every tree hangs from.
ROOT_FRAME = 'world'
#: ``/tf_static`` as ``robot_state_publisher`` offers it (transient local: late joiners get it).
TF_STATIC_QOS = [qos_profile(durability='transient_local', history='keep_last', depth=1)]
TF_QOS = [qos_profile(durability='volatile', history='keep_last', depth=100)]


class TfError(GraphError):
    """A URDF that gives no tree, or a joint-state frame the tree cannot take."""


@dataclass(frozen=True)
class TreeSpec:
    """One tree to publish: its description topic, joint-state topic, frame prefix and the
    offset [m] of its root link from :data:`ROOT_FRAME`."""

    description_topic: str
    joint_states_topic: str
    prefix: str
    offset: tuple[float, float, float]


#: Where the performer's tree stands beside the robot's [m].
PERFORMER_OFFSET = (0.0, 1.5, 0.0)


def graph_trees(resolve: Callable[[str], str]) -> list[TreeSpec]:
    """The graph's trees, their topics resolved by a node (``resolve_topic_name``): the robot
    (its executed state) at the root frame, the performer beside it."""
    return [
        TreeSpec(resolve(topics.ROBOT_DESCRIPTION), resolve(topics.ROBOT_STATE), 'robot',
                 (0.0, 0.0, 0.0)),
        TreeSpec(resolve(topics.HUMAN_DESCRIPTION), resolve(topics.HUMAN_JOINT_STATES),
                 'performer', PERFORMER_OFFSET),
    ]  # fmt: skip


class TfFrames:
    """The link transforms of one URDF.

    A moving link's transform is ``P · M(q) · C``: ``P`` the parent link's frame to the joint's
    frame at zero and ``C`` the joint's frame to the child link's (both constant, from
    Pinocchio's model), ``M(q)`` the joint's own motion, a rotation about its axis or a
    translation along it. They are computed for all moving links at once with numpy (per link
    through Pinocchio's bindings this took 1.2 ms a frame for the DB).

    Args:
        urdf: the URDF text.
        prefix: frame-name prefix (``prefix/link``).
        offset: the root link's position in :data:`ROOT_FRAME` [m].

    Raises:
        TfError: Pinocchio cannot read the URDF, or a joint moves in more than one way.
    """

    def __init__(self, urdf: str, prefix: str, offset: Sequence[float] = (0.0, 0.0, 0.0)):
        try:
            model = pin.buildModelFromXML(urdf)
        except (RuntimeError, ValueError) as err:
            raise TfError(f'the URDF cannot be read: {err}') from None
        data = model.createData()
        # (Python lists: indexing Pinocchio's own vectors costs microseconds a time)
        frames, names = list(model.frames), list(model.names)
        placements, joint_models = list(model.jointPlacements), list(model.joints)
        links = [f for f in range(len(frames)) if frames[f].type == pin.FrameType.BODY]
        name = {f: f'{prefix}/{frames[f].name}' for f in links}
        static: list[tuple[int, int]] = []
        moving: list[tuple[int, int]] = []
        for child in links:
            joint = frames[child].parentFrame
            kind = frames[joint].type
            parent = frames[joint].parentFrame
            if joint == child or kind not in (pin.FrameType.JOINT, pin.FrameType.FIXED_JOINT):
                continue
            if frames[parent].type == pin.FrameType.BODY:
                (static if kind == pin.FrameType.FIXED_JOINT else moving).append((parent, child))
        children = {c for _, c in static + moving}
        roots = [f for f in links if f not in children]
        if not roots:
            raise TfError('the URDF has no root link')
        self.names = tuple(names[1:])
        pin.framesForwardKinematics(model, data, pin.neutral(model))
        #: (parent frame, child frame, translation, quaternion x y z w) of the fixed links and
        #: of the root under ROOT_FRAME
        self.static = [(ROOT_FRAME, name[roots[0]], np.asarray(offset, float), _IDENTITY)]
        poses = list(data.oMf)
        for parent, child in static:
            rel = poses[parent].actInv(poses[child])
            quaternion = np.asarray(pin.Quaternion(rel.rotation).coeffs(), dtype=np.float64)
            self.static.append((name[parent], name[child], rel.translation.copy(), quaternion))
        #: (parent frame, child frame) of the moving links, the order of :meth:`moving`
        self.moving_frames = [(name[p], name[c]) for p, c in moving]
        joints = [frames[c].parentJoint for _, c in moving]
        self._column = np.array([self.names.index(names[j]) for j in joints], dtype=int)
        before = [
            frames[p].placement.inverse() * placements[j]
            for (p, _), j in zip(moving, joints, strict=True)
        ]
        after = [frames[c].placement for _, c in moving]
        self._p_rot = np.array([m.rotation for m in before]).reshape(-1, 3, 3)
        self._p_pos = np.array([m.translation for m in before]).reshape(-1, 3)
        c_rot = np.array([m.rotation for m in after]).reshape(-1, 3, 3)
        self._c_pos = np.array([m.translation for m in after]).reshape(-1, 3)
        # (scipy's Rotation costs ~1 ms a call: only here, once)
        self._p_quat = Rotation.from_matrix(self._p_rot).as_quat().reshape(-1, 4)
        self._c_quat = Rotation.from_matrix(c_rot).as_quat().reshape(-1, 4)
        # each joint's motion subspace in its own frame (its Jacobian column, LOCAL): a unit
        # angular part for a revolute joint, a unit linear part for a prismatic one
        self._axis = np.zeros((len(joints), 3))
        self._turns = np.zeros(len(joints), dtype=bool)
        pin.computeJointJacobians(model, data, pin.neutral(model))
        for k, j in enumerate(joints):
            if joint_models[j].nv != 1:
                raise TfError(f'joint {names[j]}: expected one degree of freedom')
            column = pin.getJointJacobian(model, data, j, pin.LOCAL)[:, joint_models[j].idx_v]
            self._turns[k] = bool(np.linalg.norm(column[3:]) > 1e-9)
            self._axis[k] = column[3:] if self._turns[k] else column[:3]

    def columns(self, names: Sequence[str]) -> npt.NDArray[np.int64]:
        """Where each of :attr:`names` is in a joint state's name list ``names``.

        Raises:
            TfError: The list is not this URDF's joints (in any order).
        """
        if sorted(names) != sorted(self.names):
            missing = sorted(set(self.names) - set(names))[:3]
            raise TfError(f"the joint state is not this URDF's joints (missing {missing})")
        where = {name: k for k, name in enumerate(names)}
        return np.array([where[n] for n in self.names], dtype=np.int64)

    def static_rows(self) -> tuple[list[tuple[str, str]], FloatVector]:
        """The fixed transforms as ``((parent, child) pairs, (E, 7) translation and
        quaternion x y z w rows)``."""
        pairs = [(parent, child) for parent, child, _, _ in self.static]
        values = np.array([np.concatenate((t, r)) for _, _, t, r in self.static])
        return pairs, values

    def moving(self, positions: npt.ArrayLike) -> tuple[FloatVector, FloatVector]:
        """``(translations (E, 3), quaternions x y z w (E, 4))`` of the moving links at the
        joint positions ``positions`` [rad, m], in the order of :attr:`names`.

        Raises:
            TfError: Not one finite position per joint.
        """
        values = np.asarray(positions, dtype=np.float64)
        if values.shape != (len(self.names),) or not np.isfinite(values).all():
            raise TfError(f'expected {len(self.names)} finite joint positions')
        q = values[self._column]
        angle = np.where(self._turns, q, 0.0)
        k = np.zeros((len(q), 3, 3))  # the axes' cross-product matrices (Rodrigues)
        ax = self._axis
        k[:, 0, 1], k[:, 0, 2], k[:, 1, 2] = -ax[:, 2], ax[:, 1], -ax[:, 0]
        k[:, 1, 0], k[:, 2, 0], k[:, 2, 1] = ax[:, 2], -ax[:, 1], ax[:, 0]
        s, c = np.sin(angle)[:, None, None], (1.0 - np.cos(angle))[:, None, None]
        turn = np.eye(3) + s * k + c * (k @ k)
        shift = np.where(self._turns[:, None], 0.0, ax * q[:, None])
        inner = (turn @ self._c_pos[..., None])[..., 0] + shift
        translation = (self._p_rot @ inner[..., None])[..., 0] + self._p_pos
        half = (0.5 * angle)[:, None]
        motion = np.concatenate((ax * np.sin(half), np.cos(half)), axis=1)
        return translation, _product(_product(self._p_quat, motion), self._c_quat)


def _product(a: FloatVector, b: FloatVector) -> FloatVector:
    """Hamilton products of the quaternions (x, y, z, w) ``a`` and ``b``, row by row."""
    ax, ay, az, aw = a.T
    bx, by, bz, bw = b.T
    return np.stack(
        (
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ),
        axis=1,
    )


class _TfMessageCdr:
    """The CDR bytes of a ``TFMessage`` whose transforms link fixed (parent, child) pairs:
    laid out once, then each frame writes its stamp and seven numbers per transform into it
    (little-endian CDR as rclpy and rosbags write it: ``test_tf_frames.py`` compares with the
    rosbags serializer byte for byte). Building the message through rosbags' objects cost
    0.3 ms a frame, more than the kinematics.
    """

    def __init__(self, pairs: Sequence[tuple[str, str]]) -> None:
        buf = bytearray(_LITTLE_ENDIAN)

        def align(size: int) -> None:
            buf.extend(bytes(-(len(buf) - 4) % size))

        def string(text: str) -> None:
            raw = text.encode() + b'\x00'
            align(4)
            buf.extend(struct.pack('<I', len(raw)) + raw)

        buf.extend(struct.pack('<I', len(pairs)))
        self._stamps, self._values = [], []
        for parent, child in pairs:
            align(4)
            self._stamps.append(len(buf))
            buf.extend(bytes(8))
            string(parent)
            string(child)
            align(8)
            self._values.append(len(buf))
            buf.extend(bytes(56))
        self._buffer = buf

    def fill(self, sec: int, nanosec: int, values: FloatVector) -> bytes:
        """The message stamped ``sec``/``nanosec`` with ``values`` (E, 7): translation x y z,
        then quaternion x y z w, per transform."""
        buf = self._buffer
        for offset in self._stamps:
            struct.pack_into('<iI', buf, offset, sec, nanosec)
        for offset, row in zip(self._values, values.tolist(), strict=True):
            struct.pack_into('<7d', buf, offset, *row)
        return bytes(buf)


def _joint_state(cdr: bytes) -> tuple[int, int, bytes, FloatVector]:
    """``(sec, nanosec, the raw bytes of the name list, positions)`` of a little-endian
    ``sensor_msgs/JointState`` in CDR.

    Raises:
        TfError: Not a little-endian JointState of that layout (too short, bad lengths).
    """
    if cdr[:2] != _LITTLE_ENDIAN[:2]:
        raise TfError('not a little-endian CDR message')
    try:
        sec, nanosec, length = struct.unpack_from('<iII', cdr, 4)
        at = 16 + length
        at += -(at - 4) % 4
        (count,) = struct.unpack_from('<I', cdr, at)
        names_from = at = at + 4
        for _ in range(count):
            at += -(at - 4) % 4
            (length,) = struct.unpack_from('<I', cdr, at)
            at += 4 + length
        names = cdr[names_from:at]
        at += -(at - 4) % 4
        (values,) = struct.unpack_from('<I', cdr, at)
        at += 4
        at += -(at - 4) % 8
        positions = np.frombuffer(cdr, dtype='<f8', count=values, offset=at)
    except (struct.error, ValueError) as err:
        raise TfError(f'not a JointState: {err}') from None
    if count != values:
        raise TfError(f'{count} names and {values} positions')
    return sec, nanosec, names, positions


class TfDeriver:
    """``/tf`` and ``/tf_static`` messages derived from recorded descriptions and joint states.

    Args:
        trees: the trees to publish (absolute topic names).

    Attributes:
        skipped: frames that gave no transforms, per joint-state topic.
        errors: the last reason per topic a description or frame was not used.
    """

    def __init__(self, trees: Sequence[TreeSpec]) -> None:
        from rosbags.serde import SerdeError
        from rosbags.typesys import Stores, get_typestore

        self._store = get_typestore(Stores.ROS2_JAZZY)
        # what bad bytes or a bad URDF can raise on the way: counted, never out of the recorder
        self._unusable = (
            TfError, SerdeError, ValueError, TypeError, IndexError, KeyError, AssertionError,
            RuntimeError, struct.error,
        )  # fmt: skip
        self._by_description = {t.description_topic: t for t in trees}
        self._by_states = {t.joint_states_topic: t for t in trees}
        self._frames: dict[str, TfFrames] = {}
        self._layout: dict[str, _TfMessageCdr] = {}
        self._built: dict[str, tuple[str, TfFrames]] = {}
        # rosbags compiles a type's deserializer on first use (~16 ms): at start-up, not in the
        # middle of a trial's messages (it would delay the recorded receive times)
        types = self._store.types
        empty = np.zeros(0)
        header = types['std_msgs/msg/Header'](
            stamp=types['builtin_interfaces/msg/Time'](sec=0, nanosec=0), frame_id=''
        )
        for msgtype, sample in (
            (topics.STRING, types[topics.STRING](data='')),
            (topics.JOINT_STATE, types[topics.JOINT_STATE](header, [], empty, empty, empty)),
        ):
            self._store.deserialize_cdr(self._store.serialize_cdr(sample, msgtype), msgtype)
        self._order: dict[tuple[str, bytes], npt.NDArray[np.int64]] = {}
        self._static: dict[str, tuple[list[tuple[str, str]], FloatVector]] = {}
        self.skipped: dict[str, int] = {}
        self.errors: dict[str, str] = {}

    def derive(self, topic: str, cdr: bytes) -> list[Derived]:
        """The messages ``(topic, type, cdr, offered QoS)`` a recorded message adds: a
        description gives its tree's ``/tf_static``, a joint-state frame its tree's ``/tf``."""
        if topic in self._by_description:
            return self._description(self._by_description[topic], cdr)
        spec = self._by_states.get(topic)
        frames = self._frames.get(topic)
        if spec is None:
            return []
        if frames is None:
            return self._skip(topic, 'no description yet')
        try:
            sec, nanosec, names, positions = _joint_state(cdr)
            order = self._order.get((topic, names))
            if order is None:
                order = self._order[(topic, names)] = self._columns(frames, cdr)
            translations, quaternions = frames.moving(positions[order])
        except self._unusable as err:
            return self._skip(topic, str(err))
        values = np.concatenate((translations, quaternions), axis=1)
        return [(TF_TOPIC, TF_MESSAGE, self._layout[topic].fill(sec, nanosec, values), TF_QOS)]

    def _columns(self, frames: TfFrames, cdr: bytes) -> npt.NDArray[np.int64]:
        """Where each of ``frames.names`` is in this joint state's name list (decoded with
        rosbags once per name list)."""
        names = list(cast(Any, self._store.deserialize_cdr(cdr, topics.JOINT_STATE)).name)
        return frames.columns(names)

    def _description(self, spec: TreeSpec, cdr: bytes) -> list[Derived]:
        try:
            text = cast(Any, self._store.deserialize_cdr(cdr, topics.STRING)).data
            built = self._built.get(spec.description_topic)  # each bag repeats it: build once
            frames = (
                built[1]
                if built and built[0] == text
                else TfFrames(text, spec.prefix, spec.offset)
            )
            self._built[spec.description_topic] = (text, frames)
        except self._unusable as err:
            self.errors[spec.description_topic] = str(err)
            self._frames.pop(spec.joint_states_topic, None)
            return []
        self._frames[spec.joint_states_topic] = frames
        self._layout[spec.joint_states_topic] = _TfMessageCdr(frames.moving_frames)
        pairs, values = frames.static_rows()
        self._static[spec.description_topic] = (pairs, values)
        cdr = _TfMessageCdr(pairs).fill(0, 0, values)
        return [(TF_STATIC_TOPIC, TF_MESSAGE, cdr, TF_STATIC_QOS)]

    def static_union(self) -> bytes:
        """One ``/tf_static`` message of every tree's static transforms (a live publisher's:
        its topic keeps one message for late joiners, as tf2's static broadcaster does)."""
        pairs = [pair for p, _ in self._static.values() for pair in p]
        values = [v for _, v in self._static.values()]
        return _TfMessageCdr(pairs).fill(
            0, 0, np.concatenate(values) if values else np.zeros((0, 7))
        )

    def _skip(self, topic: str, why: str) -> list[Derived]:
        self.skipped[topic] = self.skipped.get(topic, 0) + 1
        self.errors[topic] = why
        return []
