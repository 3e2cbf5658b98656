"""TF for the recorded bags: the robot's and the performer's link transforms, as
``robot_state_publisher`` gives them, from a URDF and its joint states (no ROS here).

Each URDF is a tree of links; a link's transform is its pose in its parent link's frame, the
joint's origin times the joint's motion. Pinocchio reads the URDF (``buildModelFromXML``) and
computes every link's pose (forward kinematics); the transform of a link is then its parent's
pose inverted times its own. Links below a fixed joint never move: their transforms go to
``/tf_static`` once, the others to ``/tf`` at every joint-state frame, stamped with the frame's
header stamp (as ``robot_state_publisher`` does). Frame names are the URDF's link names behind
a prefix per tree (``robot/pelvis``, ``performer/lhumerus``); both trees hang from one root
frame, ``world``, at fixed offsets side by side, so a TF viewer (Foxglove's 3D panel) draws
the robot and the performer next to each other from a bag alone.

:class:`TfFrames` does it for one description topic and its joint-state topic;
:class:`TfDeriver` turns the recorder's raw messages (CDR bytes) into the ``/tf`` and
``/tf_static`` messages (``tf2_msgs/msg/TFMessage``, serialized with the rosbags Jazzy
typestore: ``tf2_msgs`` is not on PyPI for rclpy). A frame it cannot use (another joint set,
non-finite values) is counted and skipped; it never stops the recording.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, cast

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from . import topics
from .bag import qos_profile
from .errors import GraphError

FloatVector = npt.NDArray[np.float64]
Derived = tuple[str, str, bytes, list[dict[str, Any]]]
TF_TOPIC, TF_STATIC_TOPIC, TF_MESSAGE = topics.TF, topics.TF_STATIC, topics.TF_MESSAGE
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


class TfFrames:
    """The link transforms of one URDF.

    Args:
        urdf: the URDF text.
        prefix: frame-name prefix (``prefix/link``).
        offset: the root link's position in :data:`ROOT_FRAME` [m].

    Raises:
        TfError: Pinocchio cannot read the URDF.
    """

    def __init__(self, urdf: str, prefix: str, offset: Sequence[float] = (0.0, 0.0, 0.0)):
        try:
            self.model = pin.buildModelFromXML(urdf)
        except (RuntimeError, ValueError) as err:
            raise TfError(f'the URDF cannot be read: {err}') from None
        self.data = self.model.createData()
        self.prefix = prefix
        self.offset = np.asarray(offset, dtype=np.float64)
        frames = self.model.frames
        links = [f for f in range(len(frames)) if frames[f].type == pin.FrameType.BODY]
        #: (parent link frame, child link frame, fixed?) for every link but the root
        self.edges: list[tuple[int, int, bool]] = []
        for child in links:
            joint = frames[child].parentFrame
            if joint == child or frames[joint].type not in (
                pin.FrameType.JOINT,
                pin.FrameType.FIXED_JOINT,
            ):
                continue
            parent = frames[joint].parentFrame
            if frames[parent].type == pin.FrameType.BODY:
                self.edges.append((parent, child, frames[joint].type == pin.FrameType.FIXED_JOINT))
        children = {c for _, c, _ in self.edges}
        roots = [f for f in links if f not in children]
        if not roots:
            raise TfError('the URDF has no root link')
        self.root = roots[0]
        self.names = [self.model.names[j] for j in range(1, self.model.njoints)]
        self._q_index = {n: self.model.joints[self.model.getJointId(n)].idx_q for n in self.names}
        self.frame_names = {f: f'{prefix}/{frames[f].name}' for f in links}

    def poses(self, names: Sequence[str], positions: npt.ArrayLike) -> None:
        """Forward kinematics at the joint state ``names`` → ``positions``.

        Raises:
            TfError: ``names`` are not the URDF's moving joints, or a value is not finite.
        """
        if set(names) != set(self.names) or len(names) != len(self.names):
            missing = sorted(set(self.names) - set(names))[:3]
            raise TfError(f"the joint state is not this URDF's joints (missing {missing})")
        values = np.asarray(positions, dtype=np.float64)
        if values.shape != (len(names),) or not np.isfinite(values).all():
            raise TfError('the joint state has no finite position for every joint')
        q = pin.neutral(self.model)
        for name, value in zip(names, values, strict=True):
            q[self._q_index[name]] = value
        pin.framesForwardKinematics(self.model, self.data, q)

    def transforms(self, fixed: bool) -> list[tuple[str, str, FloatVector, FloatVector]]:
        """``(parent frame, child frame, translation, quaternion xyzw)`` of the fixed (static)
        or the moving links, at the last :meth:`poses`; the static ones include the root's
        placement under :data:`ROOT_FRAME`."""
        out = []
        if fixed:
            out.append(
                (ROOT_FRAME, self.frame_names[self.root], self.offset, np.array([0, 0, 0, 1.0]))
            )
        for parent, child, is_fixed in self.edges:
            if is_fixed != fixed:
                continue
            rel = self.data.oMf[parent].actInv(self.data.oMf[child])
            quaternion = pin.Quaternion(rel.rotation).coeffs()  # x, y, z, w
            out.append(
                (self.frame_names[parent], self.frame_names[child], rel.translation.copy(),
                 np.asarray(quaternion, dtype=np.float64))
            )  # fmt: skip
        return out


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
        self._unusable = (TfError, SerdeError, ValueError, TypeError, IndexError, AssertionError)
        self._by_description = {t.description_topic: t for t in trees}
        self._by_states = {t.joint_states_topic: t for t in trees}
        self._frames: dict[str, TfFrames] = {}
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
            state: Any = self._store.deserialize_cdr(cdr, topics.JOINT_STATE)
            frames.poses(list(state.name), state.position)
        except self._unusable as err:
            return self._skip(topic, str(err))
        stamp = state.header.stamp
        return [(TF_TOPIC, TF_MESSAGE, self._message(frames, False, stamp), TF_QOS)]

    def _description(self, spec: TreeSpec, cdr: bytes) -> list[Derived]:
        try:
            text = cast(Any, self._store.deserialize_cdr(cdr, topics.STRING)).data
            frames = TfFrames(text, spec.prefix, spec.offset)
            frames.poses(frames.names, np.zeros(len(frames.names)))
        except self._unusable as err:
            self.errors[spec.description_topic] = str(err)
            self._frames.pop(spec.joint_states_topic, None)
            return []
        self._frames[spec.joint_states_topic] = frames
        stamp = self._store.types['builtin_interfaces/msg/Time'](sec=0, nanosec=0)
        return [(TF_STATIC_TOPIC, TF_MESSAGE, self._message(frames, True, stamp), TF_STATIC_QOS)]

    def _skip(self, topic: str, why: str) -> list[Derived]:
        self.skipped[topic] = self.skipped.get(topic, 0) + 1
        self.errors[topic] = why
        return []

    def _message(self, frames: TfFrames, fixed: bool, stamp: Any) -> bytes:
        types = self._store.types
        transforms = [
            types['geometry_msgs/msg/TransformStamped'](
                header=types['std_msgs/msg/Header'](stamp=stamp, frame_id=parent),
                child_frame_id=child,
                transform=types['geometry_msgs/msg/Transform'](
                    translation=types['geometry_msgs/msg/Vector3'](*map(float, t)),
                    rotation=types['geometry_msgs/msg/Quaternion'](*map(float, r)),
                ),
            )
            for parent, child, t, r in frames.transforms(fixed)
        ]
        message = types[TF_MESSAGE](transforms=transforms)
        return bytes(self._store.serialize_cdr(message, TF_MESSAGE))
