"""The robot map, as a validated, frozen value.

A **robot map** (``config/robots/<robot>.yaml``) says which URDF link plays each role, which
joints form each group between two roles (in chain order, from the parent role's link to the
child role's link: 3 joints, 2, or a 1-joint hinge and how it is fitted), where a group is
singular, which roles form each arm, the named reference poses, and the joints held still.
Nothing in the code knows the DB: another robot is another robot map (and its URDF).

Angles in the YAML file are degrees (keys ending ``_deg``, and pose tables); the values here
are radians. Every problem raises :class:`RetargetConfigError` ``<file>: <key>: <what>``. The
file is read and checked with :mod:`retarget_core.config`'s readers, as the skeleton maps are.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType

from puppet_graph.files import package_file

from .config import ROOT_ROLE, _read_yaml, _Reader, robot_map_path
from .errors import RetargetConfigError

#: How a hinge (a 1-joint group) is fitted: its child's bone pointed as near the human's as
#: the hinge allows (an elbow), or the rotation about its axis nearest the target's (a torso
#: that only turns).
HINGE_FITS = ('bone_direction', 'rotation')


@dataclass(frozen=True)
class JointGroup:
    """Joints between two mapped links: a 3- or 2-joint group (an Euler split) or a hinge.

    Attributes:
        name: Group name (e.g. ``left_shoulder``).
        joints: Joint names in chain order from the parent role's link to the child's (3, 2
            or 1).
        parent: Role of the link before the first joint.
        child: Role of the link after the last joint.
        singular_joint: Optional, 3 or 2 joints: the second joint, at whose singular angles the
            split is singular.
        singular_at: Angles [rad] of ``singular_joint`` at which the group is singular
            (optional: :class:`retarget_core.robot.RobotKinematics` finds them from the axes
            and refuses a map whose values differ).
        fit: Hinges only: one of :data:`HINGE_FITS`.
        bone: Hinges fitted to a bone whose child role ends its arm: the bone's direction in
            the child link's frame (otherwise the bone runs to the next role of the arm).
    """

    name: str
    joints: tuple[str, ...]
    parent: str
    child: str
    singular_joint: str | None = None
    singular_at: tuple[float, ...] = ()
    fit: str = 'bone_direction'
    bone: tuple[float, float, float] | None = None

    @property
    def is_hinge(self) -> bool:
        return len(self.joints) == 1


@dataclass(frozen=True)
class RobotMap:
    """What the retargeter needs to know about a robot besides its URDF.

    Attributes:
        name: Robot name.
        urdf: The URDF: ``package://<pkg>/<path>``, an absolute path or one relative to the map.
        links: Role → URDF link name; must include the root role ``pelvis``.
        groups: The joint groups, parents before children.
        arms: Side → roles from the upper arm outwards (bones run between consecutive
            roles' link origins).
        reference_poses: Pose name → joint → angle [rad] (unlisted joints 0).
        hold: Joints no human segment drives → the angle they are held at [rad].
        source: The file it was read from.
    """

    name: str
    urdf: str
    links: Mapping[str, str]
    groups: tuple[JointGroup, ...]
    arms: Mapping[str, tuple[str, ...]]
    reference_poses: Mapping[str, Mapping[str, float]]
    hold: Mapping[str, float] = field(default_factory=dict)
    source: str = '<robot map>'

    def __post_init__(self) -> None:
        r = _Reader(self.source)
        object.__setattr__(self, 'links', MappingProxyType(dict(self.links)))
        object.__setattr__(self, 'arms', MappingProxyType(dict(self.arms)))
        object.__setattr__(self, 'hold', MappingProxyType(dict(self.hold)))
        poses = {k: MappingProxyType(dict(v)) for k, v in self.reference_poses.items()}
        object.__setattr__(self, 'reference_poses', MappingProxyType(poses))
        if ROOT_ROLE not in self.links:
            raise r.fail(f'links.{ROOT_ROLE}', 'missing: the fixed root link of the robot')
        seen_joints: dict[str, str] = {}
        children: set[str] = set()
        known_roles = {ROOT_ROLE}
        for group in self.groups:
            key = f'groups.{group.name}'
            if len(group.joints) not in (1, 2, 3):
                raise r.fail(f'{key}.joints', 'expected 3, 2 or 1 joints (a hinge)')
            for role, what in ((group.parent, 'parent'), (group.child, 'child')):
                if role not in self.links:
                    raise r.fail(f'{key}.{what}', f'role {role!r} is not in links')
            if group.parent not in known_roles:
                raise r.fail(
                    f'{key}.parent', f'role {group.parent!r} is not the child of an earlier group'
                )
            if group.child in children or group.child == ROOT_ROLE:
                raise r.fail(f'{key}.child', f'role {group.child!r} is driven twice')
            children.add(group.child)
            known_roles.add(group.child)
            for joint in group.joints:
                if joint in seen_joints:
                    raise r.fail(f'{key}.joints', f'{joint} is already in {seen_joints[joint]}')
                seen_joints[joint] = key
            if group.is_hinge:
                if group.singular_joint is not None or group.singular_at:
                    raise r.fail(key, 'a hinge has no singularity keys')
                if group.fit not in HINGE_FITS:
                    raise r.fail(f'{key}.fit', f'expected one of {", ".join(HINGE_FITS)}')
                if group.bone is not None and group.fit != 'bone_direction':
                    raise r.fail(f'{key}.bone', 'only a hinge fitted to a bone has one')
                continue
            if group.fit != 'bone_direction' or group.bone is not None:
                raise r.fail(key, 'only hinges have a fit or a bone')
            if group.singular_joint is None:
                continue
            if group.singular_joint != group.joints[1]:
                raise r.fail(
                    f'{key}.singular_joint',
                    f'expected the second joint {group.joints[1]} (the split is singular at '
                    'its angles where the first and the last axis align)',
                )
            if not group.singular_at:
                raise r.fail(f'{key}.singular_at_deg', 'expected at least one angle')
        for joint in self.hold:
            if joint in seen_joints:
                raise r.fail(f'hold.{joint}', f'the joint is driven by {seen_joints[joint]}')
        for side, roles in self.arms.items():
            if len(roles) < 2:
                raise r.fail(f'arms.{side}', 'expected at least two roles (one bone)')
            for role in roles:
                if role not in self.links:
                    raise r.fail(f'arms.{side}', f'role {role!r} is not in links')
        joints = set(seen_joints) | set(self.hold)
        for pose, table in self.reference_poses.items():
            for joint in table:
                if joint not in joints:
                    raise r.fail(
                        f'reference_poses.{pose}.{joint}', 'not a joint of the groups or hold'
                    )

    @property
    def joints(self) -> tuple[str, ...]:
        """Every joint of the groups, then the held ones."""
        return tuple(j for g in self.groups for j in g.joints) + tuple(self.hold)

    def reference_angles(self, reference: str | Mapping[str, float], key: str) -> dict[str, float]:
        """Joint angles [rad] of a reference pose (a pose name or a joint → angle table).

        Raises:
            RetargetConfigError: Unknown pose name or joint.
        """
        if isinstance(reference, str):
            if reference not in self.reference_poses:
                raise RetargetConfigError(
                    f'{key}: robot pose {reference!r} is not in {self.source} reference_poses '
                    f'({", ".join(self.reference_poses)})'
                )
            return dict(self.reference_poses[reference])
        unknown = [j for j in reference if j not in self.joints]
        if unknown:
            raise RetargetConfigError(f'{key}: not joints of the robot {self.name}: {unknown}')
        return dict(reference)

    def resolve_urdf(self) -> Path:
        """The URDF file: ``package://pkg/path`` via the ament index, else the workspace source
        tree (``ros_ws/src/pkg/path``); other paths relative to the map's folder.

        Raises:
            RetargetConfigError: The file does not exist.
        """
        text = self.urdf
        if text.startswith('package://'):
            pkg, _, rel = text[len('package://') :].partition('/')
            candidates = [package_file(pkg, rel)]
        else:
            path = Path(text)
            candidates = [path if path.is_absolute() else Path(self.source).parent / path]
        for candidate in candidates:
            if candidate.is_file():
                return candidate
        raise RetargetConfigError(
            f'{self.source}: urdf: {text!r} not found (looked in {candidates})'
        )


def robot_map_from_dict(data: object, source: str) -> RobotMap:
    """Validate a parsed robot-map document.

    Raises:
        RetargetConfigError: ``<source>: <key>: <what>``.
    """
    r = _Reader(source)
    top = r.mapping(
        data,
        '',
        required=('name', 'urdf', 'links', 'groups', 'arms', 'reference_poses'),
        optional=('hold', 'description'),
    )
    links = {
        r.name(role, 'links'): r.name(link, f'links.{role}')
        for role, link in r.mapping(top['links'], 'links', optional=None).items()
    }
    groups = []
    for name, spec in r.mapping(top['groups'], 'groups', optional=None).items():
        key = f'groups.{name}'
        g = r.mapping(
            spec,
            key,
            required=('joints', 'parent', 'child'),
            optional=('singular_joint', 'singular_at_deg', 'fit', 'bone'),
        )
        joints = r.names(g['joints'], f'{key}.joints', lengths=(1, 2, 3))
        for only in ('fit', 'bone'):
            if only in g and len(joints) != 1:
                raise r.fail(f'{key}.{only}', 'only a hinge (one joint) has one')
        fit = g.get('fit', 'bone_direction')
        if not isinstance(fit, str):
            raise r.fail(f'{key}.fit', f'expected one of {", ".join(HINGE_FITS)}, got {fit!r}')
        at = g.get('singular_at_deg', [])
        if not isinstance(at, list):
            raise r.fail(f'{key}.singular_at_deg', 'expected a list of angles [deg]')
        groups.append(
            JointGroup(
                name=name,
                joints=joints,
                parent=r.name(g['parent'], f'{key}.parent'),
                child=r.name(g['child'], f'{key}.child'),
                singular_joint=(
                    r.name(g['singular_joint'], f'{key}.singular_joint')
                    if 'singular_joint' in g
                    else None
                ),
                singular_at=tuple(
                    math.radians(r.number(v, f'{key}.singular_at_deg[{i}]'))
                    for i, v in enumerate(at)
                ),
                fit=fit,
                bone=r.vector(g['bone'], f'{key}.bone') if 'bone' in g else None,
            )
        )
    arms = {
        r.name(side, 'arms'): r.names(roles, f'arms.{side}')
        for side, roles in r.mapping(top['arms'], 'arms', optional=None).items()
    }
    poses = {
        r.name(pose, 'reference_poses'): r.angles_deg(table, f'reference_poses.{pose}')
        for pose, table in r.mapping(
            top['reference_poses'], 'reference_poses', optional=None
        ).items()
    }
    return RobotMap(
        name=r.name(top['name'], 'name'),
        urdf=r.name(top['urdf'], 'urdf'),
        links=links,
        groups=tuple(groups),
        arms=arms,
        reference_poses=poses,
        hold=r.angles_deg(top.get('hold'), 'hold'),
        source=source,
    )


def load_robot_map(path: str | Path | None = None) -> RobotMap:
    """Read and validate a robot map YAML (default: the shipped ``robots/db.yaml``).

    Raises:
        RetargetConfigError: Unreadable file or invalid content (names the file and key).
    """
    path = Path(path) if path is not None else robot_map_path()
    return robot_map_from_dict(_read_yaml(path), str(path))
