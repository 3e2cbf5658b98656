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
    roots = [
        link.get('name') or '' for link in robot.iter('link') if link.get('name') not in children
    ]
    return roots[0] if roots else ''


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
        model.geom_margin[:] = 0.0
        self.model = model
        self.data = mujoco.MjData(model)
        self.margin = float(margin)
        self.names = tuple(names)
        self._qadr = mujoco_joint_addresses(model, self.names)[0]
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
        data = self.data
        data.qpos[self._qadr] = np.asarray(q, dtype=np.float64)
        mujoco.mj_kinematics(self.model, data)
        mujoco.mj_collision(self.model, data)
        best = Contact(0.0)
        body = self.model.geom_bodyid
        for k in range(data.ncon):
            contact = data.contact[k]
            a, b = int(body[contact.geom1]), int(body[contact.geom2])
            if a == b or frozenset((a, b)) in self.adjacent:
                continue
            if -contact.dist > best.depth:
                best = Contact(float(-contact.dist), self.link[a], self.link[b])
        return best

    def interpenetrates(self, q: npt.ArrayLike) -> bool:
        """Whether the pose ``q`` sinks one checked link into another by more than the margin."""
        return self.deepest(q).depth > self.margin
