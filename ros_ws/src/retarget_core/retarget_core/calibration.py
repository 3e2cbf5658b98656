"""Calibration: one constant rotation per driven segment, fixed from a reference pose.

The reference is a human pose and the robot pose that points its bones (and hinge axes) the
same way (:attr:`SkeletonMap.human_reference`, :attr:`SkeletonMap.robot_reference`). With
world orientations ``H`` of human segments and ``W`` of robot links (relative to the robot's
fixed root), ``P`` the human pelvis and superscript ``ref`` the reference pose:

* the human is modelled as the robot's links seen through a constant rotation per segment
  (the segment frame's own axes, unknown) and a world placement ``Y`` of the reference pose:
  ``H_s,ref = Y · W_r,ref · Q_s``. ``Y`` is the identity for ``rest`` and ``axes`` references
  (the skeleton's world axes are the robot's: x forward, z up) and, for ``first_frame``, the
  heading of the torso triangle's forward axis on the floor (a performer may face anywhere);
* ``A = Yᵀ · P_ref`` maps the human pelvis frame onto the robot root (the robot's pelvis is
  fixed, so everything is relative to the human pelvis);
* ``B_r = H_s,refᵀ · Y · W_r,ref`` for each role ``r`` driven by segment ``s``;
* the role's target orientation on frame t, relative to the robot root, is
  ``T_r(t) = A · P(t)ᵀ · H_s(t) · B_r``: equal to ``W_r(t)`` for any world motion of the
  performer and any segment axes (at the reference pose ``T_r = W_r,ref``); human directions
  ``d`` map to ``A · P(t)ᵀ · d``;
* the torso triangle (:mod:`retarget_core.torso`) is calibrated the same way, its frame
  ``F`` standing for a segment.

Human reference poses: ``rest`` (all channel values zero, e.g. the ASF T-pose), ``first_frame``
and ``axes``: a virtual pose for skeletons whose rest pose means nothing (Bandai's BVH has
every bone along the world x axis at zero): listed segments get the orientation given by two
of their axes' world directions, unlisted ones keep their rest orientation relative to their
parent, and positions follow the rest offsets (:func:`virtual_pose`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np
import numpy.typing as npt
from scipy.spatial.transform import Rotation

from .config import ROOT_ROLE, SkeletonMap
from .errors import RetargetConfigError, RetargetInputError
from .poses import HumanBody, SegmentPoses
from .robot import RobotKinematics
from .torso import triangle_frames

FloatArray = npt.NDArray[np.float64]
_AXIS = {'x': 0, 'y': 1, 'z': 2}


def axes_rotation(table: Mapping[str, tuple[float, float, float]]) -> FloatArray:
    """The rotation whose local axes (two of x, y, z) point along the given world directions.

    Args:
        table: Two entries ``axis letter → world direction`` (orthogonal, any length).

    Returns:
        ``(3, 3)`` matrix whose columns are the local x, y, z axes in the world.
    """
    (k1, u), (k2, v) = table.items()
    i, j = _AXIS[k1], _AXIS[k2]
    cols = np.zeros((3, 3))
    a = np.asarray(u, dtype=np.float64)
    a = a / np.linalg.norm(a)
    b = np.asarray(v, dtype=np.float64)
    b = b - (b @ a) * a
    b = b / np.linalg.norm(b)
    cols[:, i], cols[:, j] = a, b
    k = 3 - i - j
    third = np.cross(a, b)
    # (i, j, k) cyclic: e_k = e_i × e_j; otherwise e_k = e_j × e_i.
    cols[:, k] = third if (j - i) % 3 == 1 else -third
    return cols


def virtual_pose(
    body: HumanBody, axes: Mapping[str, Mapping[str, tuple[float, float, float]]]
) -> SegmentPoses:
    """A reference pose given by segment axes (see the module docstring).

    Args:
        body: The performer's rest pose and segment tree.
        axes: Segment → two axes' world directions.

    Returns:
        One frame with every segment of ``body.rest``.
    """
    rest = body.rest
    names = rest.names
    rest_rot = Rotation.from_quat(rest.rotations[0]).as_matrix()
    rest_pos = rest.positions[0]
    rot = np.empty_like(rest_rot)
    pos = np.empty_like(rest_pos)
    index = {n: k for k, n in enumerate(names)}
    done: set[str] = set()

    def place(name: str) -> None:
        if name in done:
            return
        k = index[name]
        parent = body.parents.get(name)
        if parent is None or parent not in index:
            rot[k] = axes_rotation(axes[name]) if name in axes else rest_rot[k]
            pos[k] = rest_pos[k]
        else:
            place(parent)
            p = index[parent]
            change = rot[p] @ rest_rot[p].T  # how the parent turned from rest
            rot[k] = axes_rotation(axes[name]) if name in axes else change @ rest_rot[k]
            pos[k] = pos[p] + change @ (rest_pos[k] - rest_pos[p])
        done.add(name)

    for name in names:
        place(name)
    quats = Rotation.from_matrix(rot).as_quat()
    return SegmentPoses(names, quats[None], pos[None])


def human_reference_pose(
    skeleton_map: SkeletonMap, body: HumanBody | None, first: SegmentPoses | None = None
) -> SegmentPoses:
    """The human pose of the calibration, one frame.

    Args:
        skeleton_map: Says which reference (``rest``, ``first_frame`` or ``axes``).
        body: Rest pose and tree (``rest`` and ``axes``).
        first: The trial's poses (``first_frame``: its frame 0 is used).

    Raises:
        RetargetConfigError: The information the reference needs was not given.
    """
    kind = skeleton_map.human_reference
    if kind == 'first_frame':
        if first is None or first.frames == 0:
            raise RetargetConfigError(
                f'{skeleton_map.source}: reference.human: first_frame needs a frame'
            )
        return first.frames_slice(0, 1)
    if body is None:
        raise RetargetConfigError(
            f'{skeleton_map.source}: reference.human: {kind} needs the skeleton (rest pose)'
        )
    if kind == 'rest':
        return body.rest
    return virtual_pose(body, skeleton_map.reference_axes)


@dataclass(frozen=True)
class Calibration:
    """The constant rotations of one calibration.

    Attributes:
        pelvis: ``(3, 3)`` A = Yᵀ · the human pelvis orientation in the reference pose.
        segments: Role → ``(3, 3)`` B_r for each role a human segment drives (the skeleton
            map's roles that the robot has).
        triangle: ``(3, 3)`` B of the torso triangle (drives ``skeleton_map.triangle.role``).
        robot_q: ``(nq,)`` the robot reference pose [rad].
        world: ``(3, 3)`` Y, the world placement of the reference pose (see the module).
    """

    pelvis: FloatArray
    segments: Mapping[str, FloatArray]
    triangle: FloatArray
    robot_q: FloatArray
    world: FloatArray

    def __post_init__(self) -> None:
        object.__setattr__(self, 'segments', MappingProxyType(dict(self.segments)))


def calibrate(
    skeleton_map: SkeletonMap, robot: RobotKinematics, reference: SegmentPoses
) -> Calibration:
    """Fix the calibration rotations from a human reference pose.

    Args:
        skeleton_map: Which segment drives which role, and the robot reference pose.
        robot: The robot (its reference link orientations come from its forward kinematics).
        reference: One frame: the human reference pose.

    Raises:
        RetargetConfigError: Unknown robot pose or roles.
        RetargetInputError: The reference pose is not finite or its triangle is degenerate.
    """
    smap = skeleton_map
    key = f'{smap.source}: reference.robot'
    angles = robot.robot_map.reference_angles(smap.robot_reference, key)
    q_ref = robot.q_from_angles(angles)
    # a role the robot does not have is not driven (the G1 has no neck: the human head is left)
    links = {role: seg for role, seg in smap.links.items() if role in robot.robot_map.links}
    roles = list(links) + [smap.triangle.role]
    if smap.triangle.role not in robot.robot_map.links:
        raise RetargetConfigError(
            f'{smap.source}: triangle.role: the robot {robot.robot_map.name} has no role '
            f'{smap.triangle.role!r} (roles: {", ".join(robot.robot_map.links)})'
        )
    robot_rot, _ = robot.link_poses(q_ref, [ROOT_ROLE, *roles])
    ref = reference.select(smap.segments)
    if not (np.isfinite(ref.rotations).all() and np.isfinite(ref.positions).all()):
        raise RetargetInputError(f'{smap.source}: the human reference pose is not finite')
    human = {
        name: Rotation.from_quat(ref.rotations[0, k]).as_matrix()
        for k, name in enumerate(ref.names)
    }
    t = smap.triangle
    pos = {name: ref.positions[:, k] for k, name in enumerate(ref.names)}
    frame = triangle_frames(pos[t.waist], pos[t.left_shoulder], pos[t.right_shoulder])[0]
    if not np.isfinite(frame).all():
        raise RetargetInputError(
            f'{smap.source}: triangle: the waist and shoulder points are collinear in the '
            'reference pose'
        )
    world = np.eye(3)
    if smap.human_reference == 'first_frame':
        heading = float(np.arctan2(frame[1, 0], frame[0, 0]))
        world = Rotation.from_rotvec([0.0, 0.0, heading]).as_matrix()
    segments = {
        role: human[segment].T @ world @ robot_rot[role][0] for role, segment in links.items()
    }
    return Calibration(
        pelvis=world.T @ human[smap.pelvis],
        segments=segments,
        triangle=frame.T @ world @ robot_rot[t.role][0],
        robot_q=q_ref,
        world=world,
    )
