"""The one in-memory motion model that every reader produces, whatever the source format.

A :class:`Skeleton` is a tree of segments. Each segment has a frame; at rest (all channel
values zero) the frame of segment ``j`` sits at ``offsets[j]`` in its parent's frame, rotated
by ``rest_rotations[j]``. The segment then moves by its *channels*, applied in order from the
parent side to the child side, each in the frame left by the ones before it:

* ``tx``, ``ty``, ``tz`` translate along the current x, y, z axis [m];
* ``rx``, ``ry``, ``rz`` rotate about the current x, y, z axis [rad].

This is exactly a URDF chain of prismatic/revolute joints named ``<segment>_<channel>``
(see :mod:`mocap_bridge.urdf`), so the ``human/joint_states`` values are the channel values.
Sources map onto it as follows: a BVH ``CHANNELS ... Zrotation Xrotation Yrotation`` line is
``rz, rx, ry`` (intrinsic, in the file's order); BVH position channels, which replace the
OFFSET, become translations relative to the OFFSET; an ASF bone's ``axis`` gives the rest
rotation of its frame.

World coordinates are ROS's (REP 103): metres, z up. ``Skeleton.world_rotation`` is the fixed
rotation from the source's world axes (y up for BVH and ASF/AMC) into that frame; it is the
parent frame of the root.

A :class:`Motion` holds the channel values per frame and the world pose of every segment per
frame. For skeleton files the poses are the forward kinematics of the values; for marker files
they come from the markers and the values are fitted to them (see :mod:`mocap_bridge.c3d`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
from scipy.spatial.transform import Rotation

FloatArray = npt.NDArray[np.float64]

_AXIS_INDEX = {'x': 0, 'y': 1, 'z': 2}
TRANSLATIONS = ('tx', 'ty', 'tz')
ROTATIONS = ('rx', 'ry', 'rz')
CHANNEL_KINDS = TRANSLATIONS + ROTATIONS
AXES: dict[str, FloatArray] = {
    'x': np.array([1.0, 0.0, 0.0]),
    'y': np.array([0.0, 1.0, 0.0]),
    'z': np.array([0.0, 0.0, 1.0]),
}

#: Rotation taking y-up source coordinates (BVH, ASF/AMC: y up, the performer facing +z, so
#: +x is the performer's left) into ROS coordinates (x forward, y left, z up):
#: (x, y, z)_source → (z, x, y)_ROS. Vicon's C3D lab frame of the HDM05 takes is exactly this
#: frame of their ASF/AMC (measured on the bd rotateArms and dg parser-sample pairs).
Y_UP_TO_Z_UP = Rotation.from_matrix([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])


@dataclass(frozen=True)
class Skeleton:
    """A segment tree with rest offsets and per-segment channels.

    Attributes:
        names: segment names, parents before children; ``names[0]`` is the root.
        parents: index of each segment's parent, ``-1`` for the root.
        offsets: ``(J, 3)`` origin of each segment frame in its parent's frame at rest [m]
            (for the root: in the world frame of the source, before ``world_rotation``).
        rest_rotations: ``(J, 4)`` quaternion (x, y, z, w) of each segment frame relative to
            its parent's frame at rest.
        channels: per segment, its channel kinds (``'tx'`` … ``'rz'``) in application order.
        ends: ``(J, 3)`` the segment's tip (bone end / end site) in its own frame [m]; the
            segment's direction is from its origin to this point.
        world_rotation: quaternion (x, y, z, w) from the source's world axes to z-up.
    """

    names: tuple[str, ...]
    parents: tuple[int, ...]
    offsets: FloatArray
    rest_rotations: FloatArray
    channels: tuple[tuple[str, ...], ...]
    ends: FloatArray
    world_rotation: FloatArray = field(default_factory=lambda: np.array([0.0, 0.0, 0.0, 1.0]))

    def __post_init__(self) -> None:
        n = len(self.names)
        if len(set(self.names)) != n:
            raise ValueError('segment names must be unique')
        if len(self.parents) != n or len(self.channels) != n:
            raise ValueError('names, parents and channels must have the same length')
        for j, p in enumerate(self.parents):
            if (j == 0) != (p == -1) or p >= j:
                raise ValueError(f'segment {self.names[j]}: parent must come before it')
        for arr, width, what in (
            (self.offsets, 3, 'offsets'),
            (self.rest_rotations, 4, 'rest_rotations'),
            (self.ends, 3, 'ends'),
        ):
            if arr.shape != (n, width):
                raise ValueError(f'{what} must have shape ({n}, {width}), got {arr.shape}')
        for name, chans in zip(self.names, self.channels, strict=True):
            bad = [c for c in chans if c not in CHANNEL_KINDS]
            if bad or len(set(chans)) != len(chans):
                raise ValueError(f'segment {name}: bad channels {chans}')

    @property
    def channel_names(self) -> list[str]:
        """The joint names of all channels, ``<segment>_<channel>``, in value order."""
        pairs = zip(self.names, self.channels, strict=True)
        return [f'{segment}_{c}' for segment, chans in pairs for c in chans]

    def index(self, name: str) -> int:
        """Index of the segment called ``name`` (``KeyError`` if absent)."""
        try:
            return self.names.index(name)
        except ValueError:
            raise KeyError(name) from None

    def children(self, j: int) -> list[int]:
        """Indices of the segments whose parent is ``j``."""
        return [k for k, p in enumerate(self.parents) if p == j]


@dataclass(frozen=True)
class Gap:
    """A stretch of frames where a marker was missing (occluded, zero or NaN).

    ``first`` and ``last`` are inclusive frame indices; ``filled`` says whether the reader
    interpolated over it (short gaps) or left it (long gaps: the segments that need the marker
    are then invalid on those frames).
    """

    marker: str
    first: int
    last: int
    filled: bool

    @property
    def length(self) -> int:
        return self.last - self.first + 1


@dataclass(frozen=True)
class Motion:
    """A trial: a skeleton, its channel values per frame, and world segment poses.

    Attributes:
        source: the file it was read from.
        format: ``'bvh'``, ``'amc'`` or ``'c3d'``.
        rate_hz: frame rate [Hz].
        skeleton: the segment tree.
        values: ``(N, D)`` channel values in ``skeleton.channel_names`` order [m, rad].
        positions: ``(N, J, 3)`` world position of each segment frame's origin [m, z up].
        rotations: ``(N, J, 4)`` world orientation of each segment frame, quaternion (x, y, z, w).
        markers: marker trajectories ``(N, 3)`` [m, z up] by name (marker files only),
            after gap filling; frames of unfilled gaps are NaN.
        gaps: every marker gap found.
        info: source facts for ``inspect`` (units, header fields, ...).
    """

    source: str
    format: str
    rate_hz: float
    skeleton: Skeleton
    values: FloatArray
    positions: FloatArray
    rotations: FloatArray
    markers: dict[str, FloatArray] = field(default_factory=dict)
    gaps: tuple[Gap, ...] = ()
    info: dict[str, object] = field(default_factory=dict)

    def __post_init__(self) -> None:
        n, j = self.frames, len(self.skeleton.names)
        if self.values.shape != (n, len(self.skeleton.channel_names)):
            raise ValueError(f'values must be (N, D), got {self.values.shape}')
        if self.positions.shape != (n, j, 3) or self.rotations.shape != (n, j, 4):
            raise ValueError('positions must be (N, J, 3) and rotations (N, J, 4)')
        if not self.rate_hz > 0:
            raise ValueError(f'rate_hz must be positive, got {self.rate_hz}')

    @property
    def frames(self) -> int:
        return int(self.values.shape[0])

    @property
    def duration_s(self) -> float:
        """Time from the first to the last frame [s]."""
        return (self.frames - 1) / self.rate_hz if self.frames else 0.0

    @property
    def times(self) -> FloatArray:
        """``(N,)`` frame times from the first frame [s]."""
        return np.arange(self.frames, dtype=np.float64) / self.rate_hz


def forward_kinematics(skeleton: Skeleton, values: FloatArray) -> tuple[FloatArray, FloatArray]:
    """World poses of every segment from channel values.

    Args:
        skeleton: the segment tree.
        values: ``(N, D)`` channel values in ``skeleton.channel_names`` order [m, rad].

    Returns:
        ``(positions, rotations)``: ``(N, J, 3)`` [m] and ``(N, J, 4)`` quaternions (x, y, z, w),
        in the z-up world frame. A frame with a non-finite value gives NaN poses.

    Rotation matrices are composed with numpy (scipy's ``Rotation`` product costs ~0.5 µs per
    rotation and dominated the readers' time); elementary rotations and the conversion to
    quaternions come from scipy. Pinocchio on the URDF of the skeleton agrees to 1e-9 (test).
    """
    finite = np.isfinite(values).all(axis=1)
    if not finite.all():
        positions = np.full((values.shape[0], len(skeleton.names), 3), np.nan)
        quats = np.full((values.shape[0], len(skeleton.names), 4), np.nan)
        if finite.any():
            positions[finite], quats[finite] = forward_kinematics(skeleton, values[finite])
        return positions, quats
    n = values.shape[0]
    count = len(skeleton.names)
    world = Rotation.from_quat(skeleton.world_rotation).as_matrix()
    rests = Rotation.from_quat(skeleton.rest_rotations).as_matrix().reshape(count, 3, 3)
    # Every elementary rotation of every frame in one scipy call, as (D, N, 3, 3) contiguous.
    kinds = [kind for chans in skeleton.channels for kind in chans]
    axes = np.array([AXES[kind[1]] for kind in kinds]).reshape(-1, 3)
    rotvecs = values.T[:, :, None] * axes[:, None, :]
    steps = Rotation.from_rotvec(rotvecs.reshape(-1, 3)).as_matrix().reshape(-1, n, 3, 3)
    positions = np.empty((count, n, 3))
    matrices = np.empty((count, n, 3, 3))
    col = 0
    for j, chans in enumerate(skeleton.channels):
        parent = skeleton.parents[j]
        if parent < 0:
            base: FloatArray = np.broadcast_to(world @ rests[j], (n, 3, 3)).copy()
            pos: FloatArray = np.broadcast_to(world @ skeleton.offsets[j], (n, 3)).copy()
        else:
            base = matrices[parent] @ rests[j]
            pos = positions[parent] + matrices[parent] @ skeleton.offsets[j]
        frame = base
        for kind in chans:
            if kind in TRANSLATIONS:
                pos += frame[:, :, _AXIS_INDEX[kind[1]]] * values[:, col, None]
            else:
                frame = frame @ steps[col]
            col += 1
        positions[j] = pos
        matrices[j] = frame
    quats = Rotation.from_matrix(matrices.reshape(-1, 3, 3), assume_valid=True).as_quat()
    quats /= np.linalg.norm(quats, axis=1, keepdims=True)
    return (
        np.ascontiguousarray(positions.transpose(1, 0, 2)),
        np.ascontiguousarray(quats.reshape(count, n, 4).transpose(1, 0, 2)),
    )


def motion_from_values(
    source: str,
    fmt: str,
    rate_hz: float,
    skeleton: Skeleton,
    values: FloatArray,
    info: dict[str, object] | None = None,
) -> Motion:
    """Build a :class:`Motion` whose poses are the forward kinematics of ``values``."""
    positions, rotations = forward_kinematics(skeleton, values)
    return Motion(
        source=source,
        format=fmt,
        rate_hz=rate_hz,
        skeleton=skeleton,
        values=values,
        positions=positions,
        rotations=rotations,
        info=dict(info or {}),
    )


def segment_directions(motion: Motion, segment: str) -> FloatArray:
    """``(N, 3)`` unit vectors in world from a segment's origin towards its tip."""
    j = motion.skeleton.index(segment)
    tip = Rotation.from_quat(motion.rotations[:, j]).apply(motion.skeleton.ends[j])
    norm = np.linalg.norm(tip, axis=1, keepdims=True)
    return np.asarray(tip / np.where(norm > 0, norm, 1.0), dtype=np.float64)
