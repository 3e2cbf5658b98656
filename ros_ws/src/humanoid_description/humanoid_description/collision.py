"""Self-collision: does a pose put one link of the robot into another (issue 18; no ROS)?

The robot's own collision geometry (the URDF's ``<collision>`` shapes, compiled by MuJoCo as
the simulator's model is, :func:`humanoid_description.models.mujoco_model`) with MuJoCo's
collision detection switched on in a model of its own (the simulator's keeps contacts off:
it tracks joint trajectories). A pair of links is checked unless they are *adjacent*: one is
the nearest link with geometry above the other in the kinematic tree (the upper arm and the
thorax meet at the shoulder through links without geometry; they always touch there). At a
pose ``q`` MuJoCo's narrow phase gives each checked pair's penetration depth; the pose
*interpenetrates* when the deepest is more than ``margin`` [m].

On the DB: the forearms and hands against the thorax, the pelvis, the head and the other arm;
the upper arms against the pelvis, the head and the other arm. One check costs
``bench/bench_robot.py``'s ``collision_check_ms_p99``.

**The repair** (:meth:`SelfCollision.repair`; the ``joint_limit_scaler`` node and
``trial_pipeline`` run it on each frame after the joint-angle scaling, the velocity limiter
re-limits after it): the deepest contact's two links are pushed apart along its normal by the
least-norm joint step through the Jacobians of the contact point, until every checked pair is
:data:`CLEARANCE_M` apart (the limiter's smoothing then does not pull the frame back in: with
a target at the margin, 12 of the HDM05 commands were back inside after three passes). The
frame is clipped into the position limits at every step. A frame the repair cannot free is
left as it is, counted (:class:`RepairReport`): ``db_sim``'s guard holds it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
import numpy.typing as npt

from humanoid_description.files import description_path
from humanoid_description.models import mujoco_joint_addresses, mujoco_model
from humanoid_description.robot_yaml import RobotConfig

FloatArray = npt.NDArray[np.float64]

#: Interpenetration tolerated [m]: what a pose may sink one link into another.
MARGIN_M = 0.005
#: A repaired pose keeps its links this far apart [m], so that the velocity limiter's
#: smoothing after the repair does not pull it back in.
CLEARANCE_M = 0.015


@dataclass
class RepairReport:
    """What :meth:`SelfCollision.repaired` did so far: frames ``checked``, ``repaired`` (they
    interpenetrated; moved out), ``left`` (still interpenetrating after the repair), the
    deepest penetration ``before`` and ``after`` [m]."""

    checked: int = 0
    repaired: int = 0
    left: int = 0
    before: float = 0.0
    after: float = 0.0

    def text(self) -> str:
        return (
            f'{self.repaired} of {self.checked} frames repaired out of self-collision '
            f'(deepest {self.before * 1e3:.1f} mm before, {self.after * 1e3:.1f} mm after; '
            f'{self.left} left)'
        )


@dataclass(frozen=True)
class Contact:
    """The deepest penetration at a pose: ``depth`` [m] (0: none) between links ``a`` and
    ``b`` (URDF link names; '' when none)."""

    depth: float
    a: str = ''
    b: str = ''


def _root_link(urdf_path: str | Path) -> str:
    """The URDF's root link: the one no joint has as its child."""
    import xml.etree.ElementTree as ET

    robot = ET.parse(urdf_path).getroot()
    children = {child.get('link') for child in robot.iter('child')}
    names = [link.get('name') or '' for link in robot.iter('link')]
    return next((name for name in names if name not in children), '')


class SelfCollision:
    """Checks poses of the robot for self-collision.

    Args:
        names: The joints, in the order of every pose given (default: the URDF's actuated).
        urdf_path: The robot URDF (default: the DB's).
        config: The robot YAML (default: the URDF's robot's).
        margin: Interpenetration tolerated [m].
    """

    def __init__(
        self,
        names: Sequence[str],
        urdf_path: str | Path | None = None,
        config: RobotConfig | None = None,
        margin: float = MARGIN_M,
    ) -> None:
        model = mujoco_model(urdf_path, config)
        model.opt.disableflags &= ~int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
        model.geom_margin[:] = CLEARANCE_M  # contacts from this distance on (the repair's)
        self.model = model
        self.data = mujoco.MjData(model)
        self.margin = float(margin)
        self.names = tuple(names)
        self._qadr, self._dadr, _ = mujoco_joint_addresses(model, self.names)
        bodies = {int(b) for b in model.geom_bodyid}
        self.link = {
            b: mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, b) or '' for b in bodies
        }
        self.link[0] = _root_link(urdf_path or description_path())  # (fused into the world)

        def geometry_parent(body: int) -> int:
            parent = int(model.body_parentid[body])
            while parent and parent not in bodies:
                parent = int(model.body_parentid[parent])
            return parent

        #: the link pairs never checked (adjacent), as body ids
        self.adjacent = {frozenset((b, geometry_parent(b))) for b in bodies if b}
        checked = [
            (a, b) for a in sorted(bodies) for b in sorted(bodies)
            if a < b and frozenset((a, b)) not in self.adjacent
        ]  # fmt: skip
        #: the link pairs checked (URDF link names)
        self.pairs = [(self.link[a], self.link[b]) for a, b in checked]

    def deepest(self, q: npt.ArrayLike) -> Contact:
        """The deepest penetration of any checked pair at the pose ``q`` [rad]."""
        found = self._deepest(q)
        return found[0] if found and found[0].depth > 0.0 else Contact(0.0)

    def _deepest(self, q: npt.ArrayLike) -> tuple[Contact, int] | None:
        """The deepest checked contact at ``q`` and its index in ``data.contact``."""
        data = self.data
        data.qpos[self._qadr] = np.asarray(q, dtype=np.float64)
        mujoco.mj_kinematics(self.model, data)
        mujoco.mj_collision(self.model, data)
        best: tuple[Contact, int] | None = None
        body = self.model.geom_bodyid
        for k in range(data.ncon):
            contact = data.contact[k]
            a, b = int(body[contact.geom1]), int(body[contact.geom2])
            if a == b or frozenset((a, b)) in self.adjacent:
                continue
            if best is None or -contact.dist > best[0].depth:
                best = (Contact(float(-contact.dist), self.link[a], self.link[b]), k)
        return best

    def repair(
        self,
        q: npt.ArrayLike,
        low: npt.ArrayLike,
        high: npt.ArrayLike,
        steps: int = 30,
    ) -> tuple[FloatArray, Contact]:
        """The pose ``q`` moved out of self-collision along the robot's Jacobian, and the
        deepest contact left (depth <= margin: repaired).

        At each step the deepest contact's two links separate along its normal ``n``: the
        joints move by the least-norm ``Δq`` with ``n·(J_b − J_a) Δq = depth + clearance``
        (:data:`CLEARANCE_M`: until every checked pair is that far apart),
        ``J_a``, ``J_b`` the Jacobians of the contact point on either link (the joints both
        links hang from cancel out: only the arms between them move); then the pose is
        clipped into ``[low, high]``. Up to ``steps`` steps (a deeper or stuck contact is
        left to the caller, reported).
        """
        pose = np.clip(np.asarray(q, dtype=np.float64), low, high)
        model, data = self.model, self.data
        jac_a, jac_b = np.zeros((3, model.nv)), np.zeros((3, model.nv))
        for _ in range(steps):
            found = self._deepest(pose)
            if found is None or found[0].depth <= -CLEARANCE_M + 1e-6:
                break
            contact = data.contact[found[1]]
            a, b = (int(model.geom_bodyid[g]) for g in (contact.geom1, contact.geom2))
            mujoco.mj_comPos(model, data)
            mujoco.mj_jac(model, data, jac_a, None, contact.pos, a)
            mujoco.mj_jac(model, data, jac_b, None, contact.pos, b)
            normal = np.asarray(contact.frame[:3])  # from geom1's link toward geom2's
            g = (normal @ (jac_b - jac_a))[self._dadr]
            norm = float(g @ g)
            if norm < 1e-12:
                break
            pose = np.clip(pose + g * ((found[0].depth + CLEARANCE_M) / norm), low, high)
        return pose, self.deepest(pose)

    def repaired(
        self, q: npt.ArrayLike, low: npt.ArrayLike, high: npt.ArrayLike, report: RepairReport
    ) -> FloatArray:
        """``q`` if it does not interpenetrate, else :meth:`repair`'s pose; ``report``
        counts it."""
        pose = np.asarray(q, dtype=np.float64)
        report.checked += 1
        contact = self.deepest(pose)
        if contact.depth <= self.margin:
            return pose
        fixed, left = self.repair(pose, low, high)
        report.repaired += 1
        report.left += left.depth > self.margin
        report.before = max(report.before, contact.depth)
        report.after = max(report.after, left.depth)
        return fixed
