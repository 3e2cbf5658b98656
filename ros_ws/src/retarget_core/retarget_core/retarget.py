"""Human segment poses → robot joint angles: the whole trial at once (SPEC §2.1).

Step 1, per frame, vectorised over frames (:meth:`Retargeter.raw`). Every robot role's
target orientation is ``A · Pᵀ · D · B`` (:mod:`retarget_core.calibration`): ``D`` the
driving human segment's world orientation, or the torso triangle's for the torso role
(:mod:`retarget_core.torso`), or, for a role no segment drives, its parent's. Then, parents
first, in three stacked stages:

a. 3- and 2-joint groups hanging from a driven link: the rotation from the parent's target
   to the child's target, in the group's canonical frame, split into solution A
   (:mod:`retarget_core.euler`), frames near the singularity marked;
h. hinges (the elbows): the human bone of the child role in the parent's target frame gives
   the hinge angle (:mod:`retarget_core.elbow`); a hinge fitted to the rotation (a torso
   that only turns) takes the angle of the rotation about its axis nearest the parent→child
   target rotation;
w. split groups hanging from a hinge's child (the wrists): split from the child link the
   hinge *achieves* (parent target · R(axis, angle) · M0) to the child's target, so the
   hinge's residual rotation goes to the wrist.

A 3-DOF group's parent is its parent's *target*, not what the parent group outputs inside a
singular period: the groups do not depend on each other's singular-region treatment, and
one lookahead buffer serves all of them.

Step 2, per group over time (:meth:`Retargeter.solve`,
:func:`retarget_core.tracks.solve_group`): each run of non-singular frames takes one solution
track, each singular period the interpolated, constrained solution (:mod:`retarget_core.tracks`).
Joint limits are not applied. The values computed are in :mod:`retarget_core.results`.

Between the steps, source glitches of the 3-DOF groups' inputs (a segment flipping by more
than 90° for a few frames and back) are found and bridged (:meth:`Retargeter.repair`,
:mod:`retarget_core.glitch`); after step 2 every joint's step is held within
``min(0.45 rad, 5·Δθ + 0.01 rad)``, Δθ the group input's own rotation in the frame
(:meth:`Retargeter.solve_limited`, :mod:`retarget_core.steps`): near a singularity the
joints move at most 5 times as fast as the segment, and no frame steps more than 0.45 rad.
Where the bound does not bind, the output is the paper's exactly.
:class:`retarget_core.streaming.StreamingRetargeter` does the same frame by frame.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt
from scipy.spatial.transform import Rotation

from .calibration import Calibration, calibrate, human_reference_pose
from .config import ROOT_ROLE, SkeletonMap
from .elbow import hinge_angles, hinge_basis, hinge_rotations, twist_angles
from .errors import RetargetConfigError, RetargetInputError
from .euler import split_xyz
from .glitch import Glitch, bridge, find_glitches, turn
from .options import RetargetOptions
from .poses import HumanBody, SegmentPoses
from .results import RawFrames, RetargetResult
from .robot import GroupKinematics, RobotKinematics
from .steps import limit_steps, step_bounds
from .torso import triangle_frames
from .tracks import solve_group

if TYPE_CHECKING:
    from mocap_bridge.motion import Motion

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
IntArray = npt.NDArray[np.intp]

_LOG = logging.getLogger(__name__)


def _ints(values: list[int]) -> IntArray:
    return np.array(values, dtype=np.intp)


@dataclass(frozen=True)
class _Plan:
    """Constant index arrays and matrices of :meth:`Retargeter.raw`, fixed at calibration.

    Every role is *driven* by a row of the frame stack ``D`` (the human pelvis, a segment, or
    the torso triangle) through a constant ``B``: its target is ``T = A·Pᵀ · D_row · B`` (the
    root: the pelvis row with ``B = Aᵀ``; a role no segment drives: its parent's row, with
    ``B_parent · M0``). The relative rotations of the groups then need no world frame at all:
    ``T_pᵀ T_c = B_pᵀ (D_pᵀ D_c) B_c``. Stages: ``a`` 3-DOF groups whose parent link is driven,
    ``h`` hinges, ``w`` 3-DOF groups hanging from a hinge's child (the wrist).
    """

    a_index: list[int]  # group indices
    a_parent: IntArray  # rows of D
    a_child: IntArray
    a_left: FloatArray  # (GA, 3, 3) (B_p K)ᵀ
    a_right: FloatArray  # (GA, 3, 3) B_c M0ᵀ K
    h_index: list[int]
    h_parent: IntArray
    h_parent_b: FloatArray  # (GH, 3, 3) B_pᵀ
    h_axes: FloatArray  # (GH, 3)
    h_p0: FloatArray  # (GH, 3)
    h_side: FloatArray  # (GH, 3)
    h_bone: IntArray  # per hinge: index into the human bones, or -1
    h_child: IntArray  # rows of D (for hinges without a human bone)
    h_child_bone: FloatArray  # (GH, 3) B_c · bone in the child frame
    h_twist: IntArray  # positions in the h stage of the hinges fitted to the rotation
    h_twist_right: FloatArray  # (GT, 3, 3) B_c M0ᵀ
    w_index: list[int]
    w_hinge: IntArray  # position in the h stage
    w_upper: IntArray  # rows of D (the hinge's parent)
    w_child: IntArray
    w_left: FloatArray  # (GW, 3, 3) (M0_h K)ᵀ
    w_mid_left: FloatArray  # (GW, 3, 3) B_uᵀ
    w_right: FloatArray  # (GW, 3, 3) B_c M0ᵀ K
    sing_plus: BoolArray  # (GA + GW,) in split order
    sing_minus: BoolArray
    out_bones: list[tuple[int, int, int, int, FloatArray]]  # arm, bone, human bone or -1, row, B·b

    slots: tuple[tuple[bool, int], ...]
    h_all_bones: bool
    out_all_bones: bool
    out_bone_index: IntArray
    out_arm: IntArray
    out_pos: IntArray


class Retargeter:
    """Maps human segment poses onto a robot's joints.

    Args:
        robot: The robot's kinematics (URDF + robot map).
        skeleton_map: Which segments drive which roles, and the reference pose.
        body: The performer's rest pose and segment tree (needed unless the map's human
            reference is ``first_frame``).
        options: Singularity threshold and middle-angle rule.
        reference: For ``first_frame`` maps: the reference frame now (else the first frame
            of each batch, or of a stream, is used).

    Raises:
        RetargetConfigError: A segment the map needs is not in ``body``, the maps disagree,
            or a hinge hangs from another hinge (not supported).
    """

    def __init__(
        self,
        robot: RobotKinematics,
        skeleton_map: SkeletonMap,
        body: HumanBody | None = None,
        *,
        options: RetargetOptions | None = None,
        reference: SegmentPoses | None = None,
    ) -> None:
        self.robot = robot
        self.skeleton_map = skeleton_map
        self.options = options if options is not None else RetargetOptions()
        self.body = body
        smap = skeleton_map
        if body is not None:
            smap.check_segments(body.rest.names)
        self.groups: tuple[GroupKinematics, ...] = robot.groups
        self.arm_bones = robot.arm_bones()
        for side, bones in self.arm_bones.items():
            for role, _, _ in bones:
                if role not in smap.bones and role not in smap.links:
                    raise RetargetConfigError(
                        f'{smap.source}: bones.{role}: missing (the arm {side} of the robot '
                        'needs the human bone, or a segment driving the role)'
                    )
        t = smap.triangle
        pos_segments = [t.waist, t.left_shoulder, t.right_shoulder]
        for a, b in smap.bones.values():
            pos_segments += [a, b]
        self._rot_segments = tuple(dict.fromkeys([smap.pelvis, *smap.links.values()]))
        self._pos_segments = tuple(dict.fromkeys(pos_segments))
        self.required_segments: tuple[str, ...] = tuple(
            dict.fromkeys(self._rot_segments + self._pos_segments)
        )
        self._columns: dict[tuple[str, ...], tuple[IntArray, IntArray]] = {}
        pos_index = {seg: k for k, seg in enumerate(self._pos_segments)}
        self._tri_rows = _ints(
            [pos_index[t.waist], pos_index[t.left_shoulder], pos_index[t.right_shoulder]]
        )
        self._bone_roles = tuple(smap.bones)
        self._bone_from = _ints([pos_index[smap.bones[r][0]] for r in self._bone_roles])
        self._bone_to = _ints([pos_index[smap.bones[r][1]] for r in self._bone_roles])
        euler_order = [i for i, g in enumerate(self.groups) if not g.spec.is_hinge]
        hinge_order = [i for i, g in enumerate(self.groups) if g.spec.is_hinge]
        # 3-DOF groups whose parent is not a hinge's child come first (stage a), then stage w.
        after_hinge = {self.groups[i].spec.child for i in hinge_order}
        euler_order = [i for i in euler_order if self.groups[i].spec.parent not in after_hinge] + [
            i for i in euler_order if self.groups[i].spec.parent in after_hinge
        ]
        self._slots = tuple(
            (True, hinge_order.index(i)) if g.spec.is_hinge else (False, euler_order.index(i))
            for i, g in enumerate(self.groups)
        )
        self.calibration: Calibration | None = None
        if smap.human_reference != 'first_frame':
            self.calibration = calibrate(smap, robot, human_reference_pose(smap, body))
        elif reference is not None:
            self.calibration = calibrate(smap, robot, human_reference_pose(smap, None, reference))
        self._plan = self._make_plan(self.calibration) if self.calibration is not None else None

    def _make_plan(self, cal: Calibration) -> _Plan:
        smap = self.skeleton_map
        rows = {seg: k for k, seg in enumerate(self._rot_segments)}
        triangle_row = len(self._rot_segments)
        driver: dict[str, tuple[int, FloatArray]] = {ROOT_ROLE: (0, cal.pelvis.T)}
        for role, b_role in cal.segments.items():
            driver[role] = (rows[smap.links[role]], b_role)
        driver[smap.triangle.role] = (triangle_row, cal.triangle)
        hinge_children: dict[str, int] = {}
        bone_index = {r: k for k, r in enumerate(self._bone_roles)}
        a: dict[str, list[Any]] = {k: [] for k in ('index', 'parent', 'child', 'left', 'right')}
        h: dict[str, list[Any]] = {
            k: []
            for k in (
                'index', 'parent', 'parent_b', 'axes', 'p0', 'side', 'bone', 'child', 'cb',
                'twist', 'twist_right',
            )
        }  # fmt: skip
        w: dict[str, list[Any]] = {
            k: [] for k in ('index', 'hinge', 'upper', 'child', 'left', 'mid', 'right')
        }
        sing_a: list[tuple[bool, bool]] = []
        sing_w: list[tuple[bool, bool]] = []
        for index, grp in enumerate(self.groups):
            spec = grp.spec
            if spec.child not in driver:  # no human segment: follow the parent's target
                row, b = driver[spec.parent]
                driver[spec.child] = (row, b @ grp.zero_rotation)
            p_row, p_b = driver[spec.parent]
            c_row, c_b = driver[spec.child]
            flags = (
                any(np.sin(v) > 0 for v in grp.singular_at),
                any(np.sin(v) < 0 for v in grp.singular_at),
            )
            if spec.is_hinge:
                if spec.parent in hinge_children:
                    raise RetargetConfigError(
                        f'{self.robot.robot_map.source}: groups.{spec.name}: a hinge after a '
                        'hinge is not supported'
                    )
                axis = grp.axes[0]
                if spec.fit == 'rotation':  # no bone: any direction across the axis
                    h['twist'].append(len(h['index']))
                    h['twist_right'].append(c_b @ grp.zero_rotation.T)
                    p0, side = hinge_basis(axis, np.eye(3)[int(np.argmin(np.abs(axis)))])
                else:
                    p0, side = hinge_basis(axis, grp.bone)
                hinge_children[spec.child] = len(h['index'])
                h['index'].append(index)
                h['parent'].append(p_row)
                h['parent_b'].append(p_b.T)
                h['axes'].append(grp.axes[0])
                h['p0'].append(p0)
                h['side'].append(side)
                h['bone'].append(bone_index.get(spec.child, -1))
                h['child'].append(c_row)
                h['cb'].append(c_b @ grp.zero_rotation.T @ grp.bone)
            elif spec.parent in hinge_children:
                k = hinge_children[spec.parent]
                hinge = self.groups[h['index'][k]]
                u_row, u_b = driver[hinge.spec.parent]
                w['index'].append(index)
                w['hinge'].append(k)
                w['upper'].append(u_row)
                w['child'].append(c_row)
                w['left'].append((hinge.zero_rotation @ grp.frame).T)
                w['mid'].append(u_b.T)
                w['right'].append(c_b @ grp.split_rotation.T @ grp.frame)
                sing_w.append(flags)
            else:
                a['index'].append(index)
                a['parent'].append(p_row)
                a['child'].append(c_row)
                a['left'].append((p_b @ grp.frame).T)
                a['right'].append(c_b @ grp.split_rotation.T @ grp.frame)
                sing_a.append(flags)
        out_bones = []
        for i, arm in enumerate(self.arm_bones.values()):
            for j, (role, _, robot_bone) in enumerate(arm):
                row, b = driver[role]
                out_bones.append((i, j, bone_index.get(role, -1), row, b @ robot_bone))

        def stack(items: list[FloatArray], shape: tuple[int, ...]) -> FloatArray:
            return np.array(items, dtype=np.float64).reshape((len(items), *shape))

        flags_all = sing_a + sing_w
        order = a['index'] + w['index']
        slots = [
            (True, h['index'].index(i)) if grp.spec.is_hinge else (False, order.index(i))
            for i, grp in enumerate(self.groups)
        ]
        if tuple(slots) != self._slots:
            raise AssertionError('stage order differs from the slots')
        return _Plan(
            a_index=a['index'],
            a_parent=_ints(a['parent']),
            a_child=_ints(a['child']),
            a_left=stack(a['left'], (3, 3)),
            a_right=stack(a['right'], (3, 3)),
            h_index=h['index'],
            h_parent=_ints(h['parent']),
            h_parent_b=stack(h['parent_b'], (3, 3)),
            h_axes=stack(h['axes'], (3,)),
            h_p0=stack(h['p0'], (3,)),
            h_side=stack(h['side'], (3,)),
            h_bone=_ints(h['bone']),
            h_child=_ints(h['child']),
            h_child_bone=stack(h['cb'], (3,)),
            h_twist=_ints(h['twist']),
            h_twist_right=stack(h['twist_right'], (3, 3)),
            w_index=w['index'],
            w_hinge=_ints(w['hinge']),
            w_upper=_ints(w['upper']),
            w_child=_ints(w['child']),
            w_left=stack(w['left'], (3, 3)),
            w_mid_left=stack(w['mid'], (3, 3)),
            w_right=stack(w['right'], (3, 3)),
            sing_plus=np.array([f[0] for f in flags_all], dtype=bool),
            sing_minus=np.array([f[1] for f in flags_all], dtype=bool),
            out_bones=out_bones,
            slots=tuple(slots),
            h_all_bones=all(b >= 0 for b in h['bone']),
            out_all_bones=all(o[2] >= 0 for o in out_bones),
            out_bone_index=_ints([o[2] for o in out_bones]),
            out_arm=_ints([o[0] for o in out_bones]),
            out_pos=_ints([o[1] for o in out_bones]),
        )

    # --- public -----------------------------------------------------------------------------
    @property
    def names(self) -> tuple[str, ...]:
        """Robot joint names, the columns of ``q``."""
        return self.robot.names

    @property
    def group_names(self) -> tuple[str, ...]:
        return tuple(g.spec.name for g in self.groups)

    @property
    def slots(self) -> tuple[tuple[bool, int], ...]:
        """Per group: ``(is_hinge, column)`` in :class:`RawFrames`."""
        return self._slots

    def calibrated(self, reference: SegmentPoses) -> Retargeter:
        """A copy calibrated on ``reference`` (one frame; for ``first_frame`` maps)."""
        return Retargeter(
            self.robot,
            self.skeleton_map,
            self.body,
            options=self.options,
            reference=reference.frames_slice(0, 1),
        )

    def retarget(self, poses: SegmentPoses) -> RetargetResult:
        """Retarget a whole trial (batch).

        Args:
            poses: The trial's segment world poses (at least :attr:`required_segments`).

        Returns:
            Joint angles and the human reference data.

        Raises:
            RetargetInputError: A required segment is missing, or a pose is not finite.
        """
        if self.calibration is None:
            if poses.frames == 0:
                raise RetargetInputError('retarget: no frames')
            return self.calibrated(poses).retarget(poses)
        raw, glitches = self.repair(self.raw(poses))
        q, limited = self.solve_limited(raw)
        return RetargetResult(
            names=self.names,
            q=q,
            group_names=self.group_names,
            singular=raw.singular(),
            arm_sides=tuple(self.arm_bones),
            bone_dirs=raw.bones,
            limited=limited,
            glitches=tuple(glitches),
        )

    # --- step 1: per-frame quantities -------------------------------------------------------
    def raw(self, poses: SegmentPoses) -> RawFrames:
        """Raw group solutions, singular marks and human bones of every frame.

        Vectorised over frames, and over the groups of each stage (one scipy call for the
        quaternions, one for the hinge rotations, one for all Euler splits), so the streaming
        class can call it per frame.

        Raises:
            RetargetInputError: A required segment is missing or a pose is not finite.
        """
        plan, cal = self._plan, self.calibration
        if plan is None or cal is None:
            raise RetargetConfigError(
                f'{self.skeleton_map.source}: not calibrated yet (first_frame reference)'
            )
        n = poses.frames
        rot_cols, pos_cols = self._columns_of(poses.names)
        quats = poses.rotations[:, rot_cols]
        points = poses.positions[:, pos_cols]
        if not (np.isfinite(quats).all() and np.isfinite(points).all()):
            self._raise_not_finite(quats, points)
        frames = np.empty((n, len(rot_cols) + 1, 3, 3))
        frames[:, :-1] = Rotation.from_quat(quats.reshape(-1, 4)).as_matrix().reshape(n, -1, 3, 3)
        tri = points[:, self._tri_rows]
        frames[:, -1] = triangle_frames(tri[:, 0], tri[:, 1], tri[:, 2])
        if not np.isfinite(frames[:, -1]).all():
            bad = int(np.flatnonzero(~np.isfinite(frames[:, -1]).all(axis=(1, 2)))[0])
            raise RetargetInputError(
                f'frame {bad}: the waist and shoulder points of the torso triangle are collinear'
            )
        frames_t = np.swapaxes(frames, 2, 3)
        bones = points[:, self._bone_to] - points[:, self._bone_from]  # world
        norm = np.sqrt(np.add.reduce(bones * bones, axis=2))[..., None]
        if not (norm > 1e-9).all():
            k = int(np.flatnonzero((norm <= 1e-9).any(axis=(0, 2)))[0])
            a, b = self.skeleton_map.bones[self._bone_roles[k]]
            raise RetargetInputError(f'bones.{self._bone_roles[k]}: {a} and {b} coincide')
        bones = bones / norm
        # Stage a: T_pᵀ·T_c in the canonical frame = (B_p K)ᵀ (D_pᵀ D_c) (B_c M0ᵀ K).
        canonical = [
            plan.a_left @ frames_t[:, plan.a_parent] @ frames[:, plan.a_child] @ plan.a_right
        ]
        # Stage h: the child bone in the parent link frame, then the hinge angle.
        hinge = np.zeros((n, 0))
        if plan.h_index:
            if plan.h_all_bones:
                world = bones[:, plan.h_bone]
            else:
                world = np.empty((n, len(plan.h_index), 3))
                for k, (bone, row) in enumerate(zip(plan.h_bone, plan.h_child, strict=True)):
                    world[:, k] = (
                        bones[:, bone] if bone >= 0 else frames[:, row] @ plan.h_child_bone[k]
                    )
            v = (plan.h_parent_b @ frames_t[:, plan.h_parent] @ world[..., None])[..., 0]
            hinge = hinge_angles(plan.h_p0, plan.h_side, v)
            if plan.h_twist.size:  # T_pᵀ·T_c·M0ᵀ = B_pᵀ (D_pᵀ D_c) B_c M0ᵀ, nearest twist
                tw = plan.h_twist
                rel = frames_t[:, plan.h_parent[tw]] @ frames[:, plan.h_child[tw]]
                target = plan.h_parent_b[tw] @ rel @ plan.h_twist_right
                hinge[:, tw] = twist_angles(plan.h_axes[tw], target)
        # Stage w: from the forearm the hinge achieves, T_u·R(e, θ)·M0_h, to the child target.
        if plan.w_index:
            turn = hinge_rotations(plan.h_axes[plan.w_hinge], -hinge[:, plan.w_hinge])
            rel = frames_t[:, plan.w_upper] @ frames[:, plan.w_child]
            canonical.append(plan.w_left @ turn @ plan.w_mid_left @ rel @ plan.w_right)
        rot = np.concatenate(canonical, axis=1)
        split = split_xyz(rot.reshape(-1, 3, 3)).reshape(n, -1, 3)
        near_all, eps_all = self.marks(split)
        # The human bones reported, in the robot root frame: A·Pᵀ·d.
        to_root = cal.pelvis @ frames_t[:, 0]
        out = np.zeros((n, len(self.arm_bones), max(len(b) for b in self.arm_bones.values()), 3))
        if plan.out_all_bones:
            dirs = (to_root[:, None] @ bones[:, plan.out_bone_index, :, None])[..., 0]
            out[:, plan.out_arm, plan.out_pos] = dirs
        else:
            for i, j, bone, row, robot_bone in plan.out_bones:
                world_dir = bones[:, bone] if bone >= 0 else frames[:, row] @ robot_bone
                out[:, i, j] = (to_root @ world_dir[..., None])[..., 0]
        return RawFrames(split, hinge, near_all, eps_all, out, plan.slots, rot)

    def marks(self, split: FloatArray) -> tuple[BoolArray, FloatArray]:
        """``(near, eps)`` ``(N, G3)`` of solutions A ``(N, G3, 3)``: frames near each 3-DOF
        group's singularity, and which one (±1)."""
        plan = self._plan
        if plan is None:
            raise RetargetConfigError(f'{self.skeleton_map.source}: not calibrated yet')
        middle = split[:, :, 1]
        thr = self.options.singular_threshold
        near = (plan.sing_plus & (np.pi / 2 - middle < thr)) | (
            plan.sing_minus & (middle + np.pi / 2 < thr)
        )
        return np.asarray(near), np.where(middle < 0.0, -1.0, 1.0)

    def euler_names(self) -> tuple[str, ...]:
        """The 3-DOF groups' names in the column order of :attr:`RawFrames.euler`."""
        names = [''] * sum(1 for h, _ in self._slots if not h)
        for grp, (is_hinge, k) in zip(self.groups, self._slots, strict=True):
            if not is_hinge:
                names[k] = grp.spec.name
        return tuple(names)

    def repair(self, raw: RawFrames) -> tuple[RawFrames, list[Glitch]]:
        """Source glitches of the 3-DOF groups' inputs found and bridged
        (:mod:`retarget_core.glitch`); the raw frames unchanged when there are none.

        Returns:
            ``(raw, glitches)``: the repaired frames (a copy when any was found), and the
            glitches in group, then frame order.
        """
        opts = self.options
        found: list[Glitch] = []
        rot = raw.rot
        for k, name in enumerate(self.euler_names()):
            for start, stop in find_glitches(raw.rot[:, k], opts.glitch_angle, opts.glitch_frames):
                if rot is raw.rot:
                    rot = raw.rot.copy()
                rot[start:stop, k] = bridge(rot[start - 1, k], rot[stop, k], stop - start)
                jump = float(turn(raw.rot[start - 1, k], raw.rot[start, k]))
                found.append(Glitch(name, start, stop, jump))
                _LOG.info('%s', found[-1].describe())
        if not found:
            return raw, found
        rows = np.unique(np.concatenate([np.arange(g.start, g.stop) for g in found]))
        euler = raw.euler.copy()
        near = raw.near.copy()
        eps = raw.eps.copy()
        euler[rows] = split_xyz(rot[rows].reshape(-1, 3, 3)).reshape(rows.size, -1, 3)
        near[rows], eps[rows] = self.marks(euler[rows])
        return replace(raw, euler=euler, near=near, eps=eps, rot=rot), found

    def _columns_of(self, names: tuple[str, ...]) -> tuple[IntArray, IntArray]:
        cols = self._columns.get(names)
        if cols is None:
            missing = [s for s in self.required_segments if s not in names]
            if missing:
                raise RetargetInputError(f'poses: missing segments {missing}')
            cols = (
                _ints([names.index(s) for s in self._rot_segments]),
                _ints([names.index(s) for s in self._pos_segments]),
            )
            self._columns[names] = cols
        return cols

    def _raise_not_finite(self, quats: FloatArray, points: FloatArray) -> None:
        bad_rot: BoolArray = np.asarray(~np.isfinite(quats).all(axis=2))
        bad_pos: BoolArray = np.asarray(~np.isfinite(points).all(axis=2))
        first = int(np.flatnonzero(bad_rot.any(axis=1) | bad_pos.any(axis=1))[0])
        names = [s for k, s in enumerate(self._rot_segments) if bad_rot[first, k]]
        names += [s for k, s in enumerate(self._pos_segments) if bad_pos[first, k]]
        raise RetargetInputError(
            f'frame {first}: no finite pose for segment(s) {", ".join(dict.fromkeys(names))}'
        )

    # --- step 2: tracks and singular periods over time ---------------------------------------
    def solve(self, raw: RawFrames) -> FloatArray:
        """Joint angles ``(N, J)`` [rad] from the per-frame quantities of a whole trial, the
        step bound not applied (:meth:`solve_limited`)."""
        return self.solve_limited(raw, limit=False)[0]

    def solve_limited(
        self, raw: RawFrames, limit: bool | None = None
    ) -> tuple[FloatArray, BoolArray]:
        """Joint angles ``(N, J)`` [rad] of a whole trial with every step within its bound
        (:mod:`retarget_core.steps`; ``limit`` None: as ``options.limit_steps`` says), and
        ``(N, G)`` the frames the bound changed."""
        q = np.broadcast_to(self.robot.hold_q, (raw.frames, len(self.names))).copy()
        opts = self.options
        limit = opts.limit_steps if limit is None else limit
        limited = np.zeros((raw.frames, len(self.groups)), dtype=bool)
        t3, th = raw.turns()
        for index, grp in enumerate(self.groups):
            is_hinge, k = self._slots[index]
            phi = solve_group(grp, *raw.group(index), opts)
            if limit:
                dtheta = th[:, k] if is_hinge else t3[:, k]
                bound = step_bounds(dtheta, opts.step_gain, opts.step_floor, opts.max_step)
                phi, limited[:, index] = limit_steps(phi, bound)
            q[:, grp.q_index] = grp.to_q(phi)
        return q, limited


def retarget_motion(
    motion: Motion,
    skeleton_map: SkeletonMap | None = None,
    robot: RobotKinematics | None = None,
    options: RetargetOptions | None = None,
) -> RetargetResult:
    """Retarget a trial read from a file (the ``retarget`` command's core).

    Args:
        motion: The trial (:func:`mocap_bridge.readers.read_motion`).
        skeleton_map: Default: the shipped map for the motion's format and segments
            (:func:`retarget_core.config.choose_skeleton_map`).
        robot: Default: the DB from the shipped robot map ``robots/db.yaml``.
        options: Default :class:`RetargetOptions`.

    Raises:
        RetargetConfigError: No fitting skeleton map, or inconsistent maps.
        RetargetInputError: A non-finite pose of a needed segment.
    """
    from .config import choose_skeleton_map
    from .poses import human_body_from_skeleton, segment_poses_from_motion
    from .robot_map import load_robot_map

    smap = skeleton_map or choose_skeleton_map(motion.format, motion.skeleton.names)
    kin = robot or RobotKinematics(load_robot_map())
    body = human_body_from_skeleton(motion.skeleton)
    retargeter = Retargeter(kin, smap, body, options=options)
    return retargeter.retarget(segment_poses_from_motion(motion))
