"""The two maps that tell the retargeter what to match, as validated, frozen values: the
skeleton maps here, the robot map in :mod:`retarget_core.robot_map`; the files and readers of
both.

A **skeleton map** (``config/skeleton_maps/<family>.yaml``, one per skeleton family) says
which human segment drives which robot *role* (``head``, ``left_upper_arm``, ...), which
segments give the waist and shoulder points of the torso triangle, which segment is the
pelvis, where the arm bones start and end, and the reference pose of the calibration: which
human pose (``rest``, ``first_frame`` or a pose given by segment ``axes``) corresponds to which
robot pose (a named pose of the robot map, or joint angles).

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

from puppet_graph.files import package_file, read_yaml

from .errors import RetargetConfigError

PACKAGE = 'retarget_core'
_SOURCE_ROOT = Path(__file__).resolve().parents[1]

#: Motion file formats a skeleton map can be chosen for (``Motion.format``).
FORMATS = ('bvh', 'amc', 'c3d')
#: How the human reference pose of the calibration is obtained.
HUMAN_REFERENCES = ('rest', 'first_frame', 'axes')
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
    return package_file(PACKAGE, 'config/skeleton_maps').parent


def skeleton_map_paths() -> list[Path]:
    """Every skeleton map the package ships, sorted by file name."""
    return sorted((config_dir() / 'skeleton_maps').glob('*.yaml'))


#: The robot whose map the retargeter takes when none is named (humanoid_description's default).
DEFAULT_ROBOT = 'db'


def robot_map_path(name: str = DEFAULT_ROBOT) -> Path:
    """The shipped robot map ``config/robots/<name>.yaml`` of the robot named ``name``.

    Raises:
        RetargetConfigError: No map for that robot (the robots with one are listed).
    """
    path = config_dir() / 'robots' / f'{name}.yaml'
    if not name or not path.is_file():
        known = ', '.join(sorted(p.stem for p in (config_dir() / 'robots').glob('*.yaml')))
        raise RetargetConfigError(f'robot {name!r}: no robot map (known: {known})')
    return path


def _read_yaml(path: Path) -> Any:
    return read_yaml(path, RetargetConfigError, 'a YAML map')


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
