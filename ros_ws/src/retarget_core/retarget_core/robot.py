"""The robot side, read from its URDF with Pinocchio: joint axes, zero-pose rotations, bones.

For each joint group of the robot map (:class:`retarget_core.robot_map.JointGroup`) this finds,
at the zero configuration, the joint axes ``a1, a2, a3`` expressed in the parent role's link
frame and the parent→child rotation ``M0``. Moving a joint's fixed placement past the
rotations before it gives, for any serial chain,

    ``R_parent→child(q) = R(a1, q1) · R(a2, q2) · R(a3, q3) · M0``.

When the three axes are mutually orthogonal (the DB's are), the proper rotation
``K = [a1 | a2 | s·a3]`` (columns; ``s = det[a1 a2 a3] = ±1``) turns this into the intrinsic
``XYZ`` Euler sequence:

    ``Kᵀ · R_parent→child · M0ᵀ · K = Rx(φ1) · Ry(φ2) · Rz(φ3)``,  ``φ = (q1, q2, s·q3)``,

so scipy's ``Rotation.as_euler('XYZ')`` splits any group (:mod:`retarget_core.euler`).

Where only the middle axis is perpendicular to the outer two (the G1's shoulder: its pitch axis
is tilted 0.279 rad, so ``a1·a3 = sin 0.279``), ``a3 = R(a2, −δ)·ã3`` with ``ã3 ⟂ a1, a2``
(the unit ``a1 × a2`` on ``a3``'s side) and δ the angle from ``a3`` to ``ã3`` about ``a2``;
then ``R(a3, q3) = R(a2, −δ) R(ã3, q3) R(a2, δ)`` and

    ``R_parent→child = R(a1, q1) · R(a2, q2 − δ) · R(ã3, q3) · M0'``,  ``M0' = R(a2, δ) · M0``,

the orthogonal case with ``φ = (q1, q2 − δ, s·q3)`` (:meth:`GroupKinematics.to_q`). The split
is singular where ``φ2 = ±π/2``, i.e. at ``q2 = δ ± π/2``: found from the axes here, never
assumed (the DB: ±90°; the G1's left shoulder: roll 106° and −74°). A group whose middle axis
is not perpendicular to both others cannot reach every rotation and is refused.

A **2-joint group** (perpendicular axes ``a1 ⟂ a2``, e.g. a neck's yaw and pitch) is split as a
3-joint group with a virtual third axis ``a3 = a1 × a2`` whose angle is dropped: since
``R(a3, φ3)`` leaves ``a3`` where it is, the two joints turn the child's ``a3`` direction
exactly onto the target's (a yaw–pitch neck's gaze, a pitch–roll shoulder's arm hanging along
it) and the twist about it, which the group cannot make, is not made. Singular where that
direction meets ``a1`` (``φ2 = ±π/2``), as the 3-joint split. A **hinge** is fitted either to
its child's bone (:mod:`retarget_core.elbow`; the bone runs to the next role of the arm, or is
given in the child link frame where the arm ends) or to the target rotation: the angle about
its axis ``a`` of the rotation ``T`` nearest it, ``atan2(a·(t₃₂ − t₂₃, t₁₃ − t₃₁, t₂₁ − t₁₂),
tr T − aᵀTa)`` (:func:`retarget_core.elbow.twist_angles`). Construction
checks the formula against Pinocchio's own forward kinematics and the split against the
formula on random configurations (1e-9), and that the joints form a serial chain from the
parent link to the child link.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt
from scipy.spatial.transform import Rotation

from .config import ROOT_ROLE
from .errors import RetargetConfigError
from .robot_map import JointGroup, RobotMap

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

#: Joint limits wider than this are treated as none: mid-range 0, half-range π.
_UNLIMITED = 1e6


@dataclass(frozen=True)
class GroupKinematics:
    """A joint group's constants, in the parent role's link frame at the zero configuration.

    Attributes:
        spec: The group from the robot map.
        q_index: ``(k,)`` columns of the group's joints in the robot's q vector.
        axes: ``(k, 3)`` unit joint axes in the parent link frame at q = 0.
        zero_rotation: ``(3, 3)`` M0, parent link → child link rotation at q = 0.
        frame: ``(3, 3)`` K (split groups; identity for hinges).
        signs: φ = signs · (q − offset), 3 split angles for a 3- or 2-joint group (the third a
            virtual one for 2 joints), 1 for a hinge: ``(1, 1, s)``, ``(1, 1, 1)``, ``(1,)``.
        mid: Middle of each joint's range, in φ coordinates [rad] (a virtual angle: 0).
        half: Half of each joint's range [rad] (π without limits; a virtual angle: ∞, so
            it does not weigh in the choice of solution).
        singular_at: Middle-angle values φ2 [rad] at which the split is singular (±π/2 for a
            split group; none for a hinge).
        bone: Hinges fitted to a bone: ``(3,)`` unit direction of the child link's bone in the
            *parent* link frame at q = 0 (``M0 ·`` the bone in the child frame); zeros
            otherwise.
        offset: q − signs·φ [rad]: ``(0, δ, 0)`` for a 3-joint group, 0 otherwise.
        split_rotation: ``(3, 3)`` M0' = R(a2, δ) · M0, what the split removes on the right
            (M0 where δ = 0 and for hinges).
    """

    spec: JointGroup
    q_index: IntArray
    axes: FloatArray
    zero_rotation: FloatArray
    frame: FloatArray
    signs: FloatArray
    mid: FloatArray
    half: FloatArray
    singular_at: tuple[float, ...]
    bone: FloatArray
    offset: FloatArray
    split_rotation: FloatArray

    def to_q(self, phi: FloatArray) -> FloatArray:
        """Joint angles ``(..., k)`` [rad] of split angles φ: ``signs · φ + offset`` (a 2-joint
        group's virtual third angle dropped)."""
        out: FloatArray = phi * self.signs
        out = out + self.offset if self._offset else out
        return out[..., :2] if len(self.spec.joints) == 2 else out

    @functools.cached_property
    def _offset(self) -> bool:
        """Whether :attr:`offset` is not zero (the DB's groups: no addition, bit for bit)."""
        return bool(self.offset.any())

    def to_phi(self, q: FloatArray) -> FloatArray:
        """Split angles φ of joint angles q ``(..., k)`` [rad] (the inverse of :meth:`to_q`; a
        2-joint group's virtual third angle 0)."""
        if len(self.spec.joints) == 2:
            q = np.concatenate([q, np.zeros(q.shape[:-1] + (1,))], axis=-1)
        out: FloatArray = (q - self.offset) * self.signs
        return out

    def relative_rotation(self, q: FloatArray) -> FloatArray:
        """Parent→child link rotation ``(N, 3, 3)`` for the group's joint angles ``(N, k)``."""
        out = np.broadcast_to(self.zero_rotation, (q.shape[0], 3, 3)).copy()
        for i in reversed(range(len(self.spec.joints))):
            step = Rotation.from_rotvec(q[:, i, None] * self.axes[i]).as_matrix()
            out = step @ out
        return out


class RobotKinematics:
    """A robot's URDF as the retargeter needs it: joint order, groups, reference link poses.

    Args:
        robot_map: The robot map.
        urdf_path: The URDF (default: ``robot_map.resolve_urdf()``).

    Raises:
        RetargetConfigError: The URDF and the map disagree (joints, links, chains), or a
            3-DOF group's axes are not orthogonal.
    """

    def __init__(self, robot_map: RobotMap, urdf_path: str | Path | None = None) -> None:
        import pinocchio as pin

        self._pin = pin
        self.robot_map = robot_map
        path = Path(urdf_path) if urdf_path is not None else robot_map.resolve_urdf()
        self.urdf_path = path
        where = f'{robot_map.source} with {path.name}'
        try:
            self.model = pin.buildModelFromUrdf(str(path))
        except (RuntimeError, ValueError) as err:
            raise RetargetConfigError(f'{path}: Pinocchio cannot read it: {err}') from None
        model = self.model
        self.data = model.createData()
        self.names: tuple[str, ...] = tuple(model.names[j] for j in range(1, model.njoints))
        if model.nq != len(self.names) or model.nv != len(self.names):
            raise RetargetConfigError(f'{path}: expected 1-DOF joints only')
        mapped = set(robot_map.joints)
        for name in self.names:
            if name not in mapped:
                raise RetargetConfigError(
                    f'{where}: joint {name} is in no group of the robot map and not in hold'
                )
        for name in mapped:
            if name not in self.names:
                raise RetargetConfigError(f'{where}: the URDF has no joint {name}')
        self._qi = {self.names[j - 1]: int(model.joints[j].idx_q) for j in range(1, model.njoints)}
        self._frame: dict[str, int] = {}
        for role, link in robot_map.links.items():
            if not model.existFrame(link, pin.BODY):
                raise RetargetConfigError(
                    f'{robot_map.source}: links.{role}: the URDF has no link {link!r}'
                )
            self._frame[role] = int(model.getFrameId(link, pin.BODY))
        root_joint = model.frames[self._frame[ROOT_ROLE]].parentJoint
        if root_joint != 0:
            raise RetargetConfigError(
                f'{robot_map.source}: links.{ROOT_ROLE}: {robot_map.links[ROOT_ROLE]!r} '
                'is not the fixed root link of the URDF'
            )
        self.hold_q = np.zeros(model.nq)
        for joint, value in robot_map.hold.items():
            self.hold_q[self._qi[joint]] = value
        self.groups: tuple[GroupKinematics, ...] = tuple(
            self._group(g, where) for g in robot_map.groups
        )
        self._check_groups(where)

    # --- indexing ---------------------------------------------------------------------------
    def q_index(self, names: Sequence[str]) -> IntArray:
        """Columns of ``names`` in the robot's q vector (Pinocchio order = ``self.names``)."""
        return np.array([self._qi[n] for n in names], dtype=np.int64)

    def q_from_angles(self, angles: Mapping[str, float]) -> FloatArray:
        """A configuration ``(nq,)``: held joints at their hold angle, ``angles`` [rad] set, the
        rest 0."""
        q = self.hold_q.copy()
        for name, value in angles.items():
            q[self._qi[name]] = value
        return q

    # --- forward kinematics (Pinocchio) -----------------------------------------------------
    def link_poses(
        self, q: FloatArray, roles: Sequence[str] | None = None
    ) -> tuple[dict[str, FloatArray], dict[str, FloatArray]]:
        """Link rotations and origins relative to the root link, by role.

        Args:
            q: ``(nq,)`` or ``(N, nq)`` joint angles [rad].
            roles: Roles to return (default: every role of the map).

        Returns:
            (rotations, positions): role → ``(N, 3, 3)`` and role → ``(N, 3)`` [m].
        """
        pin = self._pin
        qs = np.atleast_2d(np.asarray(q, dtype=np.float64))
        wanted = list(roles) if roles is not None else list(self._frame)
        rot = {r: np.empty((qs.shape[0], 3, 3)) for r in wanted}
        pos = {r: np.empty((qs.shape[0], 3)) for r in wanted}
        root = self._frame[ROOT_ROLE]
        for n, qn in enumerate(qs):
            pin.forwardKinematics(self.model, self.data, qn)
            base = pin.updateFramePlacement(self.model, self.data, root)
            inv = base.inverse()
            for r in wanted:
                placement = inv * pin.updateFramePlacement(self.model, self.data, self._frame[r])
                rot[r][n] = placement.rotation
                pos[r][n] = placement.translation
        return rot, pos

    def bone(self, role: str, tip_role: str) -> FloatArray:
        """Unit vector, in ``role``'s link frame, from its origin to ``tip_role``'s link origin.

        Raises:
            RetargetConfigError: The tip moves in the link frame (joints between them that do
                not pass through it), or coincides with the origin.
        """
        rng = np.random.default_rng(0)
        lo, hi = self.position_limits()
        qs = np.vstack([np.zeros(self.model.nq), rng.uniform(lo, hi, (4, self.model.nq))])
        rot, pos = self.link_poses(qs, [role, tip_role])
        local = np.einsum('nji,nj->ni', rot[role], pos[tip_role] - pos[role])
        if np.abs(local - local[0]).max() > 1e-9:
            raise RetargetConfigError(
                f'{self.robot_map.source}: arms: the origin of {tip_role} moves in the frame of '
                f'{role}; a bone needs the joints between them to rotate about its tip'
            )
        length = float(np.linalg.norm(local[0]))
        if length < 1e-6:
            raise RetargetConfigError(
                f'{self.robot_map.source}: arms: {role} and {tip_role} have the same origin'
            )
        return np.asarray(local[0] / length, dtype=np.float64)

    def arm_bones(self) -> dict[str, list[tuple[str, str, FloatArray]]]:
        """Side → [(role, tip role, unit bone in the role's link frame)] along each arm; an
        arm whose last role is a hinge's child with a ``bone`` ends with that bone (tip role
        ``''``)."""
        given = {g.child: g for g in self.robot_map.groups if g.bone is not None}
        out: dict[str, list[tuple[str, str, FloatArray]]] = {}
        for side, roles in self.robot_map.arms.items():
            out[side] = [
                (a, b, self.bone(a, b)) for a, b in zip(roles[:-1], roles[1:], strict=True)
            ]
            if roles[-1] in given:
                out[side].append((roles[-1], '', self._hinge_bone(given[roles[-1]], '')))
        return out

    # --- construction helpers ---------------------------------------------------------------
    def position_limits(self) -> tuple[FloatArray, FloatArray]:
        """``(lower, upper)`` joint limits ``(nq,)`` [rad] from the URDF; a joint without
        limits (or wider than 1e6) gets ``(−π, π)`` (mid-range 0, half-range π)."""
        lo = np.asarray(self.model.lowerPositionLimit, dtype=np.float64).copy()
        hi = np.asarray(self.model.upperPositionLimit, dtype=np.float64).copy()
        wide = ~(np.isfinite(lo) & np.isfinite(hi)) | (hi - lo > _UNLIMITED) | (hi <= lo)
        lo[wide], hi[wide] = -math.pi, math.pi
        return lo, hi

    def _group(self, spec: JointGroup, where: str) -> GroupKinematics:
        pin = self._pin
        model, data = self.model, self.data
        key = f'{where}: groups.{spec.name}'
        ids = [int(model.getJointId(j)) for j in spec.joints]
        parent_joint = model.frames[self._frame[spec.parent]].parentJoint
        chain = [parent_joint, *ids]
        for before, joint in zip(chain[:-1], chain[1:], strict=True):
            if model.parents[joint] != before:
                raise RetargetConfigError(
                    f'{key}: the joints are not a serial chain from link '
                    f'{self.robot_map.links[spec.parent]!r} (joint {model.names[joint]} follows '
                    f'{model.names[model.parents[joint]]}, expected {model.names[before]})'
                )
        if model.frames[self._frame[spec.child]].parentJoint != ids[-1]:
            raise RetargetConfigError(
                f'{key}: link {self.robot_map.links[spec.child]!r} does not hang from '
                f'{spec.joints[-1]}'
            )
        q0 = np.zeros(model.nq)
        pin.computeJointJacobians(model, data, q0)
        pin.updateFramePlacements(model, data)
        parent_rot = data.oMf[self._frame[spec.parent]].rotation
        child_rot = data.oMf[self._frame[spec.child]].rotation
        axes = []
        for jid in ids:
            jac = pin.getJointJacobian(model, data, jid, pin.WORLD)
            axis_world = jac[3:, model.joints[jid].idx_v]
            axes.append(parent_rot.T @ axis_world)
        axes_arr = np.array(axes, dtype=np.float64)
        m0 = np.asarray(parent_rot.T @ child_rot, dtype=np.float64)
        lo, hi = self.position_limits()
        qi = self.q_index(spec.joints)
        mid_q = (lo[qi] + hi[qi]) / 2.0
        half = (hi[qi] - lo[qi]) / 2.0
        if spec.is_hinge:
            bone = np.zeros(3)
            if spec.fit == 'bone_direction':
                bone = m0 @ self._hinge_bone(spec, where)
                if np.linalg.norm(np.cross(bone, axes_arr[0])) < 1e-6:
                    raise RetargetConfigError(
                        f'{key}: the bone lies along the hinge axis; the hinge cannot turn it'
                    )
            return GroupKinematics(
                spec, qi, axes_arr, m0, np.eye(3), np.ones(1), mid_q, half, (), bone,
                np.zeros(1), m0,
            )  # fmt: skip
        gram = axes_arr @ axes_arr.T
        if len(ids) == 2:
            if abs(gram[0, 1]) > 1e-9:
                raise RetargetConfigError(
                    f'{key}: the two joint axes are not perpendicular at the zero pose (cosine '
                    f'{gram[0, 1]:.6g}); a 2-joint group needs them so'
                )
            a1, a2 = axes_arr
            a3_virtual = np.cross(a1, a2)
            self._check_singular_map(spec, key, 0.0)
            return GroupKinematics(
                spec, qi, axes_arr, m0, np.column_stack([a1, a2, a3_virtual]), np.ones(3),
                np.append(mid_q, 0.0), np.append(half, math.inf), (math.pi / 2, -math.pi / 2),
                np.zeros(3), np.zeros(3), m0,
            )  # fmt: skip
        a1, a2, a3 = axes_arr
        if abs(gram[0, 1]) > 1e-9 or abs(gram[1, 2]) > 1e-9:
            raise RetargetConfigError(
                f'{key}: the middle joint axis is not perpendicular to the outer two at the '
                f'zero pose (cosines {np.round(gram[np.triu_indices(3, 1)], 6).tolist()}); '
                'only then does the group reach every rotation'
            )
        if abs(gram[0, 2]) <= 1e-9:  # mutually orthogonal: the plain Euler split
            a3_split, delta, split = a3, 0.0, m0
        else:
            a3_split = np.cross(a1, a2)
            a3_split *= np.sign(a3_split @ a3) / np.linalg.norm(a3_split)
            delta = math.atan2(float(np.cross(a3, a3_split) @ a2), float(a3 @ a3_split))
            split = Rotation.from_rotvec(delta * a2).as_matrix() @ m0
        s3 = float(np.sign(np.linalg.det(np.column_stack([a1, a2, a3_split]))))
        frame = np.column_stack([a1, a2, s3 * a3_split])
        signs = np.array([1.0, 1.0, s3])
        offset = np.array([0.0, delta, 0.0])
        self._check_singular_map(spec, key, delta)
        return GroupKinematics(
            spec, qi, axes_arr, m0, frame, signs, signs * (mid_q - offset), half,
            (math.pi / 2, -math.pi / 2), np.zeros(3), offset, split,
        )  # fmt: skip

    @staticmethod
    def _check_singular_map(spec: JointGroup, key: str, delta: float) -> None:
        """The robot map's singular angles, where it gives them, are the axes' ``δ ± π/2``."""
        if spec.singular_joint is None:
            return
        found = [math.remainder(delta + side * math.pi / 2, 2 * math.pi) for side in (1, -1)]
        for value in spec.singular_at:
            if min(abs(math.remainder(value - f, 2 * math.pi)) for f in found) > 1e-6:
                raise RetargetConfigError(
                    f'{key}.singular_at_deg: {math.degrees(value):g}: the axes make the group '
                    f'singular at {spec.singular_joint} = '
                    f'{", ".join(f"{math.degrees(f):.4g}" for f in found)} deg'
                )

    def _hinge_bone(self, spec: JointGroup, where: str) -> FloatArray:
        """The unit bone a hinge fits, in its child link's frame: to the next role of the arm,
        or the map's ``bone`` where the arm ends at the child."""
        tips = [
            r[r.index(spec.child) + 1]
            for r in self.robot_map.arms.values()
            if spec.child in r[:-1]
        ]
        key = f'{where}: groups.{spec.name}'
        if spec.bone is not None:
            if tips:
                raise RetargetConfigError(
                    f'{key}.bone: the bone of {spec.child!r} runs to {tips[0]!r} (the next role '
                    'of its arm); a bone is given only where the arm ends'
                )
            given = np.asarray(spec.bone, dtype=np.float64)
            return np.asarray(given / np.linalg.norm(given), dtype=np.float64)
        if not tips:
            raise RetargetConfigError(
                f'{key}: the hinge fits the bone of {spec.child!r}, so that role must be followed '
                'by another role in one of the arms, or the group must give its bone (or fit: '
                'rotation)'
            )
        return self.bone(spec.child, tips[0])

    def _check_groups(self, where: str) -> None:
        """The group formula against Pinocchio on random configurations (1e-9)."""
        rng = np.random.default_rng(1)
        qs = rng.uniform(-math.pi, math.pi, (8, self.model.nq))
        roles = {g.spec.parent for g in self.groups} | {g.spec.child for g in self.groups}
        rot, _ = self.link_poses(qs, sorted(roles))
        for g in self.groups:
            pin_rel = np.einsum('nji,njk->nik', rot[g.spec.parent], rot[g.spec.child])
            ours = g.relative_rotation(qs[:, g.q_index])
            err = float(np.abs(pin_rel - ours).max())
            if err > 1e-9:
                raise RetargetConfigError(
                    f'{where}: groups.{g.spec.name}: R(a1,q1)R(a2,q2)R(a3,q3)M0 differs from '
                    f'the forward kinematics by {err:.2g}'
                )
            if g.spec.is_hinge:
                continue
            split = g.frame.T @ ours @ g.split_rotation.T @ g.frame
            euler = Rotation.from_euler('XYZ', g.to_phi(qs[:, g.q_index])).as_matrix()
            err = float(np.abs(split - euler).max())
            if err > 1e-9:
                raise RetargetConfigError(
                    f'{where}: groups.{g.spec.name}: the Euler split differs from the '
                    f'forward kinematics by {err:.2g}'
                )
