"""The two maps that tell the retargeter what to match, as validated, frozen values.

A **skeleton map** (``config/skeleton_maps/<family>.yaml``, one per skeleton family) says
which human segment drives which robot *role* (``head``, ``left_upper_arm``, ...), which
segments give the waist and shoulder points of the torso triangle, which segment is the
pelvis, where the arm bones start and end, and the reference pose of the calibration: which
human pose (``rest``, ``first_frame`` or a pose given by segment ``axes``) corresponds to which
robot pose (a named pose of the robot map, or joint angles).

A **robot map** (``config/robots/<robot>.yaml``) says which URDF link plays each role, which
joints form each 3-DOF group (in chain order, from the parent role's link to the child
role's link) or 1-DOF hinge, where a group is singular, which roles form each arm, the named
reference poses, and the joints held still. Nothing in the code knows the DB: another robot is
another robot map (and its URDF).

Angles in the YAML files are degrees (keys ending ``_deg``, and pose tables); the values here
are radians. Every problem raises :class:`RetargetConfigError` ``<file>: <key>: <what>``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

import yaml

from .errors import RetargetConfigError

PACKAGE = 'retarget_core'
_SOURCE_ROOT = Path(__file__).resolve().parents[1]

#: Motion file formats a skeleton map can be chosen for (``Motion.format``).
FORMATS = ('bvh', 'amc', 'c3d')
#: How the human reference pose of the calibration is obtained.
HUMAN_REFERENCES = ('rest', 'first_frame', 'axes')
#: How a singular period's middle angle is set (:class:`RetargetOptions`).
SINGULAR_MIDDLE = ('measured', 'interpolated')
#: The role of the robot's fixed root link; the human pelvis segment maps onto it.
ROOT_ROLE = 'pelvis'
_AXIS_NAMES = ('x', 'y', 'z')


# --- files ----------------------------------------------------------------------------------
def config_dir() -> Path:
    """The package's configuration folder: installed ``share/retarget_core/config``, else the
    source ``config/``.

    Returns:
        Path of the folder holding ``skeleton_maps/`` and ``robots/``.
    """
    try:
        from ament_index_python.packages import get_package_share_directory

        share = Path(get_package_share_directory(PACKAGE)) / 'config'
    except (ImportError, LookupError, OSError, ValueError):  # not installed
        share = None
    if share is not None and (share / 'skeleton_maps').is_dir():
        return share
    return _SOURCE_ROOT / 'config'


def skeleton_map_paths() -> list[Path]:
    """Every skeleton map the package ships, sorted by file name."""
    return sorted((config_dir() / 'skeleton_maps').glob('*.yaml'))


def robot_map_path(name: str = 'db') -> Path:
    """The shipped robot map ``config/robots/<name>.yaml``."""
    return config_dir() / 'robots' / f'{name}.yaml'


def _read_yaml(path: Path) -> Any:
    try:
        with path.open(encoding='utf-8') as stream:
            return yaml.safe_load(stream)
    except FileNotFoundError:
        raise RetargetConfigError(f'{path}: no such file') from None
    except UnicodeDecodeError:
        raise RetargetConfigError(f'{path}: not a text file (a YAML map expected)') from None
    except OSError as err:
        raise RetargetConfigError(f'{path}: cannot read it ({err.strerror or err})') from None
    except yaml.YAMLError as err:  # one line: where, and what the parser found
        mark = getattr(err, 'problem_mark', None)
        where = f':{mark.line + 1}' if mark is not None else ''
        problem = ' '.join(str(getattr(err, 'problem', None) or err).split())
        raise RetargetConfigError(f'{path}{where}: not valid YAML ({problem})') from None


# --- small validators -----------------------------------------------------------------------
class _Reader:
    """Typed access to a parsed YAML document; every failure names the source and the key."""

    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, key: str, what: str) -> RetargetConfigError:
        return RetargetConfigError(f'{self.source}: {key}: {what}')

    def mapping(
        self,
        value: object,
        key: str,
        required: Sequence[str] = (),
        optional: Sequence[str] | None = (),
    ) -> dict[str, Any]:
        """A mapping with string keys; ``optional=None`` allows any further key."""
        if not isinstance(value, dict):
            raise self.fail(key, f'expected a mapping, got {type(value).__name__}')
        for k in value:
            if not isinstance(k, str):
                raise self.fail(key, f'expected string keys, got {k!r}')
        for k in required:
            if k not in value:
                raise self.fail(f'{key}.{k}' if key else k, 'missing')
        if optional is not None:
            known = set(required) | set(optional)
            for k in value:
                if k not in known:
                    where = f'{key}.{k}' if key else k
                    raise self.fail(where, f'unknown key, expected one of {sorted(known)}')
        return value

    def name(self, value: object, key: str) -> str:
        if not isinstance(value, str) or not value.strip():
            raise self.fail(key, f'expected a non-empty name, got {value!r}')
        return value

    def names(
        self, value: object, key: str, lengths: Sequence[int] | None = None
    ) -> tuple[str, ...]:
        if not isinstance(value, list):
            raise self.fail(key, f'expected a list of names, got {type(value).__name__}')
        out = tuple(self.name(v, f'{key}[{i}]') for i, v in enumerate(value))
        if len(set(out)) != len(out):
            raise self.fail(key, f'a name is listed twice in {list(out)}')
        if lengths is not None and len(out) not in lengths:
            raise self.fail(
                key, f'expected {" or ".join(map(str, lengths))} names, got {len(out)}'
            )
        return out

    def number(self, value: object, key: str) -> float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.fail(key, f'expected a number, got {value!r}')
        if not math.isfinite(value):
            raise self.fail(key, f'expected a finite number, got {value!r}')
        return float(value)

    def vector(self, value: object, key: str) -> tuple[float, float, float]:
        if not isinstance(value, list) or len(value) != 3:
            raise self.fail(key, f'expected a list of 3 numbers, got {value!r}')
        x, y, z = (self.number(v, f'{key}[{i}]') for i, v in enumerate(value))
        if math.hypot(x, y, z) < 1e-9:
            raise self.fail(key, 'expected a non-zero vector')
        return x, y, z

    def angles_deg(self, value: object, key: str) -> dict[str, float]:
        table = self.mapping(value, key, optional=None) if value is not None else {}
        return {
            self.name(k, key): math.radians(self.number(v, f'{key}.{k}')) for k, v in table.items()
        }


# --- skeleton maps --------------------------------------------------------------------------
@dataclass(frozen=True)
class TorsoTriangle:
    """The human segments whose world positions (segment origins) span the torso triangle.

    Attributes:
        role: The robot role the triangle's orientation drives (the link carrying both
            shoulders, e.g. ``thorax``).
        waist: Segment whose origin is the waist point.
        left_shoulder: Segment whose origin is the left shoulder point.
        right_shoulder: Segment whose origin is the right shoulder point.
    """

    role: str
    waist: str
    left_shoulder: str
    right_shoulder: str


@dataclass(frozen=True)
class SkeletonMap:
    """Which human segment drives which robot role, for one skeleton family.

    Attributes:
        family: Name of the skeleton family (the file's stem).
        formats: Motion formats (``Motion.format``) this map may be chosen for automatically.
        pelvis: The human pelvis segment; everything is expressed relative to it.
        triangle: The torso triangle (drives ``triangle.role``).
        links: Robot role → human segment whose orientation the role's link takes.
        bones: Role → (segment, tip segment): the human bone of that role runs from the
            first segment's origin to the second's; used for the elbow fit and reported for
            the assessment.
        human_reference: ``rest`` (all channel values zero), ``first_frame`` (the trial's
            first frame) or ``axes`` (segment orientations given by :attr:`reference_axes`).
        robot_reference: The robot pose matching the human reference: the name of a pose in
            the robot map's ``reference_poses``, or joint name → angle [rad].
        reference_axes: For ``axes``: segment → {local axis letter: its world direction
            (x forward, y left, z up)} with two orthogonal axes per segment. Segments not
            listed keep their rest orientation relative to their parent.
        source: The file it was read from (for messages).
    """

    family: str
    formats: tuple[str, ...]
    pelvis: str
    triangle: TorsoTriangle
    links: Mapping[str, str]
    bones: Mapping[str, tuple[str, str]]
    human_reference: str
    robot_reference: str | Mapping[str, float]
    reference_axes: Mapping[str, Mapping[str, tuple[float, float, float]]] = field(
        default_factory=dict
    )
    source: str = '<skeleton map>'

    def __post_init__(self) -> None:
        r = _Reader(self.source)
        object.__setattr__(self, 'links', MappingProxyType(dict(self.links)))
        object.__setattr__(self, 'bones', MappingProxyType(dict(self.bones)))
        axes = {k: MappingProxyType(dict(v)) for k, v in self.reference_axes.items()}
        object.__setattr__(self, 'reference_axes', MappingProxyType(axes))
        if not isinstance(self.robot_reference, str):
            object.__setattr__(
                self, 'robot_reference', MappingProxyType(dict(self.robot_reference))
            )
        for fmt in self.formats:
            if fmt not in FORMATS:
                raise r.fail('formats', f'unknown format {fmt!r}, expected some of {FORMATS}')
        if ROOT_ROLE in self.links or self.triangle.role == ROOT_ROLE:
            raise r.fail('links', f'the role {ROOT_ROLE!r} is the pelvis; use the key "pelvis"')
        if self.triangle.role in self.links:
            raise r.fail(
                f'links.{self.triangle.role}', 'this role is already driven by the triangle'
            )
        if self.human_reference not in HUMAN_REFERENCES:
            raise r.fail(
                'reference.human',
                f'expected one of {HUMAN_REFERENCES}, got {self.human_reference!r}',
            )
        if (self.human_reference == 'axes') != bool(self.reference_axes):
            raise r.fail(
                'reference.axes', 'required when reference.human is "axes", and only then'
            )
        for segment, table in self.reference_axes.items():
            _check_axes(r, f'reference.axes.{segment}', table)

    @property
    def segments(self) -> tuple[str, ...]:
        """Every human segment the map refers to, without repeats, in a stable order."""
        t = self.triangle
        names = [self.pelvis, t.waist, t.left_shoulder, t.right_shoulder, *self.links.values()]
        for a, b in self.bones.values():
            names += [a, b]
        names += list(self.reference_axes)
        return tuple(dict.fromkeys(names))

    def check_segments(self, available: Sequence[str]) -> None:
        """Check every segment the map needs is in ``available``.

        Raises:
            RetargetConfigError: Naming the first key whose segment is missing.
        """
        have = set(available)
        t = self.triangle
        keyed: list[tuple[str, str]] = [
            ('pelvis', self.pelvis),
            ('triangle.waist', t.waist),
            ('triangle.left_shoulder', t.left_shoulder),
            ('triangle.right_shoulder', t.right_shoulder),
        ]
        keyed += [(f'links.{role}', seg) for role, seg in self.links.items()]
        for role, (a, b) in self.bones.items():
            keyed += [(f'bones.{role}[0]', a), (f'bones.{role}[1]', b)]
        keyed += [(f'reference.axes.{seg}', seg) for seg in self.reference_axes]
        for key, segment in keyed:
            if segment not in have:
                shown = ', '.join(sorted(have)[:40])
                raise RetargetConfigError(
                    f'{self.source}: {key}: segment {segment!r} is not in the skeleton '
                    f'(segments: {shown})'
                )


def _check_axes(r: _Reader, key: str, table: Mapping[str, tuple[float, float, float]]) -> None:
    if len(table) != 2 or any(k not in _AXIS_NAMES for k in table):
        raise r.fail(key, f'expected two of x, y, z, got {sorted(table)}')
    (_, u), (_, v) = table.items()
    nu, nv = math.hypot(*u), math.hypot(*v)
    dot = sum(a * b for a, b in zip(u, v, strict=True)) / (nu * nv)
    if abs(dot) > 1e-6:
        raise r.fail(key, f'the two axes must be orthogonal (cosine {dot:.3g})')


def skeleton_map_from_dict(data: object, source: str) -> SkeletonMap:
    """Validate a parsed skeleton-map document.

    Args:
        data: The parsed YAML.
        source: File name for messages; its stem is the family name unless ``family`` is given.

    Returns:
        The map.

    Raises:
        RetargetConfigError: ``<source>: <key>: <what>`` for unknown or missing keys and bad
            values.
    """
    r = _Reader(source)
    top = r.mapping(
        data,
        '',
        required=('formats', 'pelvis', 'triangle', 'links', 'bones', 'reference'),
        optional=('family', 'description'),
    )
    family = r.name(top.get('family', Path(source).stem), 'family')
    formats = r.names(top['formats'], 'formats')
    tri = r.mapping(
        top['triangle'], 'triangle', required=('role', 'waist', 'left_shoulder', 'right_shoulder')
    )
    triangle = TorsoTriangle(**{k: r.name(v, f'triangle.{k}') for k, v in tri.items()})
    links = {
        r.name(role, 'links'): r.name(seg, f'links.{role}')
        for role, seg in r.mapping(top['links'], 'links', optional=None).items()
    }
    bones: dict[str, tuple[str, str]] = {}
    for role, pair in r.mapping(top['bones'], 'bones', optional=None).items():
        a, b = r.names(pair, f'bones.{role}', lengths=(2,))
        bones[role] = (a, b)
    ref = r.mapping(top['reference'], 'reference', required=('human', 'robot'), optional=('axes',))
    human = r.name(ref['human'], 'reference.human')
    robot_ref: str | dict[str, float]
    if isinstance(ref['robot'], str):
        robot_ref = r.name(ref['robot'], 'reference.robot')
    else:
        robot_ref = r.angles_deg(ref['robot'], 'reference.robot')
    axes: dict[str, dict[str, tuple[float, float, float]]] = {}
    if 'axes' in ref:
        for segment, table in r.mapping(ref['axes'], 'reference.axes', optional=None).items():
            key = f'reference.axes.{segment}'
            entries = r.mapping(table, key, optional=_AXIS_NAMES)
            axes[segment] = {k: r.vector(v, f'{key}.{k}') for k, v in entries.items()}
    return SkeletonMap(
        family=family,
        formats=formats,
        pelvis=r.name(top['pelvis'], 'pelvis'),
        triangle=triangle,
        links=links,
        bones=bones,
        human_reference=human,
        robot_reference=robot_ref,
        reference_axes=axes,
        source=source,
    )


def load_skeleton_map(path: str | Path) -> SkeletonMap:
    """Read and validate a skeleton map YAML.

    Raises:
        RetargetConfigError: Unreadable file or invalid content (names the file and key).
    """
    path = Path(path)
    return skeleton_map_from_dict(_read_yaml(path), str(path))


def choose_skeleton_map(
    fmt: str, segments: Sequence[str], candidates: Sequence[Path] | None = None
) -> SkeletonMap:
    """The shipped skeleton map for a motion: its format must be listed by the map, and every
    segment the map needs must exist.

    Args:
        fmt: ``Motion.format``.
        segments: The skeleton's segment names.
        candidates: Map files to choose from (default :func:`skeleton_map_paths`).

    Returns:
        The one matching map.

    Raises:
        RetargetConfigError: No map or several maps match.
    """
    have = set(segments)
    matches = []
    for path in candidates if candidates is not None else skeleton_map_paths():
        smap = load_skeleton_map(path)
        if fmt in smap.formats and set(smap.segments) <= have:
            matches.append(smap)
    if len(matches) != 1:
        what = 'no skeleton map fits' if not matches else 'several skeleton maps fit'
        names = ', '.join(m.family for m in matches) or 'none'
        raise RetargetConfigError(
            f'skeleton map: {what} a {fmt} skeleton with segments '
            f'{", ".join(list(segments)[:12])}... (matching: {names}); pass one explicitly'
        )
    return matches[0]


# --- robot maps -----------------------------------------------------------------------------
@dataclass(frozen=True)
class JointGroup:
    """Joints between two mapped links: a 3-DOF group (Euler split) or a 1-DOF hinge.

    Attributes:
        name: Group name (e.g. ``left_shoulder``).
        joints: Joint names in chain order from the parent role's link to the child's (3 or 1).
        parent: Role of the link before the first joint.
        child: Role of the link after the last joint.
        singular_joint: 3-DOF only: the middle joint, where the outer axes align.
        singular_at: Angles [rad] of ``singular_joint`` at which the group is singular
            (each ±π/2 mod 2π: where the orthogonal-axes Euler split loses a DOF).
    """

    name: str
    joints: tuple[str, ...]
    parent: str
    child: str
    singular_joint: str | None = None
    singular_at: tuple[float, ...] = ()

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
            if len(group.joints) not in (1, 3):
                raise r.fail(f'{key}.joints', 'expected 3 joints (a 3-DOF group) or 1 (a hinge)')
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
                continue
            if group.singular_joint is None:
                continue
            if group.singular_joint != group.joints[1]:
                raise r.fail(
                    f'{key}.singular_joint',
                    f'expected the middle joint {group.joints[1]} (the outer axes align when '
                    'it is at ±90°)',
                )
            if not group.singular_at:
                raise r.fail(f'{key}.singular_at_deg', 'expected at least one angle')
            for value in group.singular_at:
                if abs(math.cos(value)) > 1e-9:
                    raise r.fail(
                        f'{key}.singular_at_deg',
                        f'{math.degrees(value):g}: a 3-DOF group with orthogonal axes is '
                        'singular only at ±90°',
                    )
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
            candidates = []
            try:
                from ament_index_python.packages import get_package_share_directory

                candidates.append(Path(get_package_share_directory(pkg)) / rel)
            except (ImportError, LookupError, OSError, ValueError):
                pass
            candidates.append(_SOURCE_ROOT.parent / pkg / rel)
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
            optional=('singular_joint', 'singular_at_deg', 'fit'),
        )
        joints = r.names(g['joints'], f'{key}.joints', lengths=(1, 3))
        if 'fit' in g and (len(joints) != 1 or g['fit'] != 'bone_direction'):
            raise r.fail(f'{key}.fit', 'only hinges have a fit, and it is "bone_direction"')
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


# --- options --------------------------------------------------------------------------------
@dataclass(frozen=True)
class RetargetOptions:
    """Tunable settings of the retargeter.

    Attributes:
        singular_threshold: A 3-DOF group is *near its singularity* on frames where its middle
            angle is within this of a singular angle [rad]; those frames get the singular-region
            treatment. Default 10°. Must be in (0, π/4).
        singular_middle: The middle angle inside a singular period: ``measured`` (default: the
            rotation's distance from the singularity, on the side the interpolation says) or
            ``interpolated`` (the linear guess itself); see :mod:`retarget_core.singular`.
        track_window: A run's solution track is the one closest to mid-range over its first
            ``track_window`` frames [frames]; None (default): the whole run in the batch, the
            part in the lookahead buffer when streaming. Set it to the stream's lookahead to
            make the batch take the stream's decisions.
        glitch_angle: A group's input turning more than this in one frame and back within
            ``glitch_frames`` is a source glitch, repaired (:mod:`retarget_core.glitch`)
            [rad]. Default 90°. In (0, π).
        glitch_frames: The longest glitch repaired [frames]; 0 turns the repair off. Default
            36 (0.3 s at 120 Hz; the carried HDM05 takes have them up to 32 frames long). The
            stream repairs those whose return is in its lookahead.
        limit_steps: Hold every joint step within ``min(max_step, step_gain·Δθ +
            step_floor)``, Δθ the group input's rotation in the frame
            (:mod:`retarget_core.steps`). Default True.
        step_gain: The multiple of the segment's own rotation a joint may move in a frame
            [1]. Default 5 (the exact split never needs more farther than 14° from the
            singularity: ``1 + cot 14° = 5``).
        step_floor: Allowance on top [rad/frame]. Default 0.01.
        max_step: Absolute bound on a joint's step [rad/frame]. Default 0.45.
    """

    singular_threshold: float = math.radians(10.0)
    singular_middle: str = 'measured'
    track_window: int | None = None
    glitch_angle: float = math.pi / 2
    glitch_frames: int = 36
    limit_steps: bool = True
    step_gain: float = 5.0
    step_floor: float = 0.01
    max_step: float = 0.45

    def __post_init__(self) -> None:
        t = self.singular_threshold
        if isinstance(t, bool) or not isinstance(t, int | float) or not 0.0 < t < math.pi / 4:
            raise RetargetConfigError(
                f'options: singular_threshold: expected an angle in (0, pi/4) [rad], got {t!r}'
            )
        w = self.track_window
        if w is not None and (isinstance(w, bool) or not isinstance(w, int) or w < 1):
            raise RetargetConfigError(
                f'options: track_window: expected None or an integer >= 1 [frames], got {w!r}'
            )
        g = self.glitch_angle
        if isinstance(g, bool) or not isinstance(g, int | float) or not 0.0 < g < math.pi:
            raise RetargetConfigError(
                f'options: glitch_angle: expected an angle in (0, pi) [rad], got {g!r}'
            )
        n = self.glitch_frames
        if isinstance(n, bool) or not isinstance(n, int) or n < 0:
            raise RetargetConfigError(
                f'options: glitch_frames: expected an integer >= 0 [frames], got {n!r}'
            )
        if not isinstance(self.limit_steps, bool):
            raise RetargetConfigError(
                f'options: limit_steps: expected true or false, got {self.limit_steps!r}'
            )
        for key, low in (('step_gain', 1.0), ('step_floor', 0.0), ('max_step', 0.0)):
            v = getattr(self, key)
            ok = not isinstance(v, bool) and isinstance(v, int | float) and math.isfinite(v)
            if not ok or v < low or (key == 'max_step' and v == 0.0):
                unit = '' if key == 'step_gain' else ' [rad/frame]'
                raise RetargetConfigError(
                    f'options: {key}: expected a finite number '
                    f'{">" if key == "max_step" else ">="} {low:g}{unit}, got {v!r}'
                )
        if self.singular_middle not in SINGULAR_MIDDLE:
            raise RetargetConfigError(
                f'options: singular_middle: expected one of {SINGULAR_MIDDLE}, '
                f'got {self.singular_middle!r}'
            )
