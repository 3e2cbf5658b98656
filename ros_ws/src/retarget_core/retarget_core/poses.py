"""Human segment world poses by name: what the retargeter reads, and where they come from.

:class:`SegmentPoses` is the retargeter's only view of the performer: per frame, the world
orientation and origin of each named segment (z-up ROS world, metres). Builders:

* :func:`segment_poses_from_motion` — from a :class:`mocap_bridge.motion.Motion` (a file);
* :func:`human_body_from_skeleton` — the rest pose and segment tree of a
  :class:`mocap_bridge.motion.Skeleton`, which the calibration needs;
* :class:`HumanUrdfKinematics` — both from the performer's URDF (``human/robot_description``,
  written by :func:`mocap_bridge.urdf.skeleton_to_urdf`) and a ``human/joint_states`` vector,
  with Pinocchio: what the ``ik_mapper`` node uses. Its link poses equal the Motion's (the
  URDF's FK is the motion model's FK; tested).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt
from scipy.spatial.transform import Rotation

from .errors import RetargetInputError

if TYPE_CHECKING:
    from mocap_bridge.motion import Motion, Skeleton

FloatArray = npt.NDArray[np.float64]

#: Channel suffixes of the intermediate links ``<segment>__<channel>`` of a performer URDF.
_CHANNELS = ('tx', 'ty', 'tz', 'rx', 'ry', 'rz')
_URDF_ROOTS = ('world', 'source_world')


@dataclass(frozen=True)
class SegmentPoses:
    """World poses of named human segments over frames.

    Attributes:
        names: Segment names, shape (S,).
        rotations: ``(N, S, 4)`` world orientation of each segment frame, quaternion
            (x, y, z, w).
        positions: ``(N, S, 3)`` world position of each segment frame's origin [m].
    """

    names: tuple[str, ...]
    rotations: FloatArray
    positions: FloatArray

    def __post_init__(self) -> None:
        object.__setattr__(self, 'names', tuple(self.names))
        s = len(self.names)
        if len(set(self.names)) != s:
            raise RetargetInputError('SegmentPoses: segment names must be unique')
        rot = np.asarray(self.rotations, dtype=np.float64)
        pos = np.asarray(self.positions, dtype=np.float64)
        if rot.ndim != 3 or rot.shape[1:] != (s, 4):
            raise RetargetInputError(
                f'SegmentPoses: rotations must be (N, {s}, 4), got {rot.shape}'
            )
        if pos.shape != rot.shape[:2] + (3,):
            raise RetargetInputError(
                f'SegmentPoses: positions must be ({rot.shape[0]}, {s}, 3), got {pos.shape}'
            )
        object.__setattr__(self, 'rotations', rot)
        object.__setattr__(self, 'positions', pos)

    @property
    def frames(self) -> int:
        """Number of frames N."""
        return int(self.rotations.shape[0])

    def index(self, name: str) -> int:
        """Column of segment ``name``.

        Raises:
            RetargetInputError: No such segment.
        """
        try:
            return self.names.index(name)
        except ValueError:
            raise RetargetInputError(f'SegmentPoses: no segment {name!r}') from None

    def frames_slice(self, start: int, stop: int | None = None) -> SegmentPoses:
        """Frames ``start:stop`` (a view)."""
        return SegmentPoses(self.names, self.rotations[start:stop], self.positions[start:stop])

    def select(self, names: Sequence[str]) -> SegmentPoses:
        """Only the segments ``names``, in that order.

        Raises:
            RetargetInputError: A name that is not a segment.
        """
        cols = [self.index(n) for n in names]
        return SegmentPoses(tuple(names), self.rotations[:, cols], self.positions[:, cols])


@dataclass(frozen=True)
class HumanBody:
    """What the calibration needs of the performer besides the trial: rest pose and tree.

    Attributes:
        rest: One frame: every segment's world pose with all channel values zero.
        parents: Segment → parent segment (``None`` for the root).
    """

    rest: SegmentPoses
    parents: Mapping[str, str | None]

    def __post_init__(self) -> None:
        if self.rest.frames != 1:
            raise RetargetInputError(f'HumanBody: rest must be one frame, got {self.rest.frames}')
        object.__setattr__(self, 'parents', MappingProxyType(dict(self.parents)))


def segment_poses_from_motion(motion: Motion) -> SegmentPoses:
    """The segment world poses of a trial read from a file.

    Args:
        motion: A :class:`mocap_bridge.motion.Motion`.

    Returns:
        Poses of every segment of ``motion.skeleton``, ``motion.frames`` frames.
    """
    return SegmentPoses(motion.skeleton.names, motion.rotations, motion.positions)


def human_body_from_skeleton(skeleton: Skeleton) -> HumanBody:
    """Rest pose (all channel values zero) and segment tree of a skeleton.

    Args:
        skeleton: A :class:`mocap_bridge.motion.Skeleton`.
    """
    from mocap_bridge.motion import forward_kinematics

    positions, rotations = forward_kinematics(skeleton, np.zeros((1, len(skeleton.channel_names))))
    parents = {
        name: (skeleton.names[p] if p >= 0 else None)
        for name, p in zip(skeleton.names, skeleton.parents, strict=True)
    }
    return HumanBody(SegmentPoses(skeleton.names, rotations, positions), parents)


class HumanUrdfKinematics:
    """Segment world poses from a performer URDF and joint positions, with Pinocchio.

    The URDF is the one :func:`mocap_bridge.urdf.skeleton_to_urdf` writes: a link per segment,
    joints ``<segment>_<channel>`` joined by links ``<segment>__<channel>``, rooted at ``world``.
    The Pinocchio model is built once; :meth:`poses` runs forward kinematics per frame and
    reads only the segments asked for.

    Args:
        urdf_xml: The URDF document.
        segments: The segments :meth:`poses` returns by default (default: all).

    Raises:
        RetargetInputError: The URDF cannot be read, or names an unknown segment.
    """

    def __init__(self, urdf_xml: str, segments: Sequence[str] | None = None) -> None:
        import pinocchio as pin

        self._pin = pin
        try:
            root = ET.fromstring(urdf_xml)
            self.model = pin.buildModelFromXML(urdf_xml)
        except (ET.ParseError, RuntimeError, ValueError) as err:
            raise RetargetInputError(f'human URDF: cannot be read: {err}') from None
        self.data = self.model.createData()
        links = [link.get('name', '') for link in root.findall('link')]
        parent_of = {
            j.find('child').get('link', ''): j.find('parent').get('link', '')  # type: ignore[union-attr]
            for j in root.findall('joint')
            if j.find('child') is not None and j.find('parent') is not None
        }
        names = set(links)

        def is_intermediate(link: str) -> bool:
            base, sep, chan = link.rpartition('__')
            return bool(sep) and chan in _CHANNELS and base in names

        self.segment_names: tuple[str, ...] = tuple(
            link for link in links if link not in _URDF_ROOTS and not is_intermediate(link)
        )
        seg_set = set(self.segment_names)
        parents: dict[str, str | None] = {}
        for seg in self.segment_names:
            up = parent_of.get(seg)
            while up is not None and up not in seg_set and up not in _URDF_ROOTS:
                up = parent_of.get(up)
            parents[seg] = up if up in seg_set else None
        self.parents: Mapping[str, str | None] = MappingProxyType(parents)
        self.joint_names: tuple[str, ...] = tuple(
            self.model.names[j] for j in range(1, self.model.njoints)
        )
        if self.model.nq != len(self.joint_names):
            raise RetargetInputError('human URDF: expected 1-DOF joints only')
        self._q_index = {
            self.model.names[j]: int(self.model.joints[j].idx_q)
            for j in range(1, self.model.njoints)
        }
        self._frame_ids = {
            seg: int(self.model.getFrameId(seg, pin.BODY)) for seg in self.segment_names
        }
        self.default_segments = tuple(segments) if segments is not None else self.segment_names
        for seg in self.default_segments:
            if seg not in self._frame_ids:
                raise RetargetInputError(f'human URDF: no segment link {seg!r}')

    def joint_order(self, names: Sequence[str]) -> npt.NDArray[np.int64]:
        """Pinocchio q index of each joint-state name, to reorder a JointState by name.

        Raises:
            RetargetInputError: A name that is not a joint of the URDF, or a joint missing.
        """
        unknown = [n for n in names if n not in self._q_index]
        if unknown:
            raise RetargetInputError(f'human joint states: unknown joints {unknown[:5]}')
        if len(set(names)) != len(self._q_index):
            missing = sorted(set(self._q_index) - set(names))
            raise RetargetInputError(f'human joint states: missing joints {missing[:5]}')
        return np.array([self._q_index[n] for n in names], dtype=np.int64)

    def q_from_joint_states(self, names: Sequence[str], positions: Sequence[float]) -> FloatArray:
        """The Pinocchio configuration ``(nq,)`` from a joint-state (names, positions) pair."""
        q = np.empty(self.model.nq)
        q[self.joint_order(names)] = np.asarray(positions, dtype=np.float64)
        return q

    def poses(self, q: FloatArray, segments: Sequence[str] | None = None) -> SegmentPoses:
        """Segment world poses for configurations ``q``.

        Args:
            q: ``(nq,)`` or ``(N, nq)`` joint positions in Pinocchio order (see
                :meth:`q_from_joint_states`) [m, rad].
            segments: Segments to return (default: ``default_segments``).

        Returns:
            Poses with N frames (1 for a single configuration).

        Raises:
            RetargetInputError: Wrong shape or non-finite values.
        """
        pin = self._pin
        qs = np.atleast_2d(np.asarray(q, dtype=np.float64))
        if qs.shape[1] != self.model.nq:
            raise RetargetInputError(
                f'human q: expected {self.model.nq} values, got {qs.shape[1]}'
            )
        if not np.isfinite(qs).all():
            raise RetargetInputError('human q: non-finite joint positions')
        segs = tuple(segments) if segments is not None else self.default_segments
        ids = [self._frame_ids[s] for s in segs]
        mats = np.empty((qs.shape[0], len(segs), 3, 3))
        pos = np.empty((qs.shape[0], len(segs), 3))
        for n, qn in enumerate(qs):
            pin.forwardKinematics(self.model, self.data, qn)
            for k, fid in enumerate(ids):
                placement = pin.updateFramePlacement(self.model, self.data, fid)
                mats[n, k] = placement.rotation
                pos[n, k] = placement.translation
        quats = Rotation.from_matrix(mats.reshape(-1, 3, 3), assume_valid=True).as_quat()
        return SegmentPoses(segs, quats.reshape(qs.shape[0], len(segs), 4), pos)

    def body(self) -> HumanBody:
        """Rest pose (q = 0) of every segment and the segment tree, for the calibration."""
        return HumanBody(self.poses(np.zeros(self.model.nq), self.segment_names), self.parents)
