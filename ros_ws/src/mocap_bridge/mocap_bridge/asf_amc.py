"""Acclaim ASF skeletons and AMC motions (CMU, HDM05): read into the motion model.

ASF → :class:`~mocap_bridge.motion.Skeleton` (lengths in metres, angles in radians; ASF world
axes, y up, mapped to z up by ``Skeleton.world_rotation`` =
:data:`~mocap_bridge.motion.Y_UP_TO_Z_UP`):

* Units: ``:units length f`` means file lengths are inches × ``f`` (CMU and HDM05 write
  ``length 0.45``), so metres = value / f × 0.0254; ``angle deg|rad`` is the unit of ``axis``,
  ``orientation`` and ``limits`` (degrees when absent).
* A bone's frame is its ``axis a b c XYZ`` rotation ``C`` (absolute, in ASF world axes). The
  letters give the order in which the angles apply about fixed axes, first letter first:
  ``XYZ`` is ``C = Rz(c)·Ry(b)·Rx(a)``. In the model the bone's rest rotation is
  ``C_parent⁻¹·C``, so at rest every segment frame is its ``C`` in world.
* A bone starts at the end of its parent bone: offset = ``C_parent⁻¹·direction_parent·
  length_parent``; the root's children start at the root (offset 0), the root at ``position``
  (ASF world axes). The bone's tip (``ends``) is ``C⁻¹·direction·length``.
* Degrees of freedom: the AMC gives a bone's ``dof`` values in the listed order; a rotation
  ``dof rx ry rz`` is ``M = Rz·Ry·Rx`` (x applied first about fixed axes), i.e. the intrinsic
  channel chain ``rz, ry, rx``: rotation channels are the reversed ``dof`` order. Translation
  dofs (``tx ty tz``) come first in the chain, along the bone's ``C`` axes [m]. The stretch dof
  ``l`` has no counterpart in the model: its values are read and checked, then dropped (listed
  in ``Motion.info['ignored_dofs']``). Bones without dofs are fixed segments.
* The root: ``order TX TY TZ RX RY RZ`` becomes channels ``tx, ty, tz, rz, ry, rx``; its rest
  rotation is the ``orientation`` (angles in the root ``axis`` order). The AMC root position is
  absolute in ASF world, so the translation values are ``C_root⁻¹·(t − position)`` [m] (zero
  values are the rest pose at ``position``).

These conventions were checked against the marker data (C3D) of the same HDM05 takes
(``HDM_bd_rotateArmsBothBackward1Reps_001`` and ``parser_sample/HDM_dg_06-03_03``), see
``test_conventions_agree_with_the_markers``. Median angles over all frames between a segment's
direction and its marker vector: humerus vs. shoulder→elbow 7–15°, radius vs. elbow→wrist
3–10°, tibia vs. knee→ankle 3–11°; the root follows the pelvis-marker centroid with a
per-axis spread under 7 mm. The alternatives are clearly worse (not reversing the dof order:
humerus/radius/tibia ≈ 30°; intrinsic ``axis`` angles: arms 55–68°). The Vicon (C3D) lab
frame of these takes is the model's world itself (the C3D's (x, y, z) is the ASF's (z, x, y),
which is what ``Y_UP_TO_Z_UP`` does).

AMC: ``:FULLY-SPECIFIED``; ``:DEGREES`` (or ``:RADIANS``; radians when neither is given); then per
frame a frame-number line and one line per bone with dofs, in any order. The frame rate is not
stored: it is taken from a ``_<rate>`` suffix of the file name (HDM05 ``…_001_120.amc``), else
120 Hz (CMU); ``Motion.info['rate_source']`` says which.
"""

from __future__ import annotations

import re
import warnings
from collections.abc import Iterator
from dataclasses import dataclass, field
from itertools import chain
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from .errors import MocapParseError
from .motion import (
    ROTATIONS,
    TRANSLATIONS,
    Y_UP_TO_Z_UP,
    FloatArray,
    Motion,
    Skeleton,
    motion_from_values,
)
from .text import NUMBER, numbers, read_lines

__all__ = ['CMU_BVH_NAMES', 'AsfBone', 'AsfSkeleton', 'find_asf', 'read_amc', 'read_asf']

INCH_M = 0.0254
#: Frame rate [Hz] of AMC files whose name does not say it (the CMU database's rate).
DEFAULT_AMC_RATE_HZ = 120.0
#: Rates accepted from a ``_<rate>`` file-name suffix [Hz].
_NAMED_RATES = (24, 25, 30, 48, 50, 60, 100, 120, 180, 200, 240, 250, 300, 360, 480, 500, 1000)
#: CMU/HDM05 ASF bone names → the joint names of the CMU BVH conversions (cgspeed style).
CMU_BVH_NAMES: dict[str, str] = {
    'root': 'Hips',
    'lowerback': 'LowerBack',
    'upperback': 'Spine',
    'thorax': 'Spine1',
    'lowerneck': 'Neck',
    'upperneck': 'Neck1',
    'head': 'Head',
    **{
        f'{s}{bone}': f'{side}{name}'
        for s, side in (('l', 'Left'), ('r', 'Right'))
        for bone, name in (
            ('femur', 'UpLeg'),
            ('tibia', 'Leg'),
            ('foot', 'Foot'),
            ('toes', 'ToeBase'),
            ('clavicle', 'Shoulder'),
            ('humerus', 'Arm'),
            ('radius', 'ForeArm'),
            ('wrist', 'Hand'),
            ('hand', 'FingerBase'),
            ('fingers', 'HandIndex1'),
        )
    },
    'lhipjoint': 'LHipJoint',
    'rhipjoint': 'RHipJoint',
    'lthumb': 'LThumb',
    'rthumb': 'RThumb',
}
_DOFS = ('rx', 'ry', 'rz', 'tx', 'ty', 'tz', 'l')
_LIMIT = re.compile(r'\(\s*(\S+)\s+(\S+)\s*\)')


@dataclass(frozen=True)
class AsfBone:
    """One ASF bone (or the root, with ``name == 'root'``), in SI units.

    Attributes:
        name: the bone name.
        id: the ``id`` field (``None`` for the root or when absent).
        direction: ``(3,)`` unit direction in ASF world axes at rest (zero for the root).
        length: bone length [m] (0 for the root).
        axis: ``(4,)`` quaternion (x, y, z, w) of the bone frame ``C`` in ASF world axes.
        dofs: degrees of freedom in file (= AMC value) order: ``'rx'`` … ``'tz'``, ``'l'``.
        limits: per dof ``(min, max)`` [rad or m], ``±inf`` when open; empty when not given.
        line: line of the bone's definition in the ASF file.
    """

    name: str
    id: int | None
    direction: FloatArray
    length: float
    axis: FloatArray
    dofs: tuple[str, ...]
    limits: tuple[tuple[float, float], ...]
    line: int


@dataclass(frozen=True)
class AsfSkeleton:
    """An ASF file: the model skeleton plus what reading AMC files needs.

    Attributes:
        path: the ASF file.
        skeleton: the segment tree (``names[0] == 'root'``; then bones depth-first in
            ``:hierarchy`` order).
        bones: per segment of ``skeleton`` (same order), its ASF definition.
        length_unit_m: metres per ASF length unit [m].
        angle_unit: ``'deg'`` or ``'rad'``, the ASF's angle unit.
        mass: the ``:units mass`` factor (1.0 when absent).
        root_position: ``(3,)`` root ``position`` in ASF world axes [m].
        info: ``version``, ``name``, ``documentation`` and ``units`` text of the file.
    """

    path: str
    skeleton: Skeleton
    bones: tuple[AsfBone, ...]
    length_unit_m: float
    angle_unit: str
    mass: float
    root_position: FloatArray
    info: dict[str, object] = field(default_factory=dict)

    def bone(self, name: str) -> AsfBone:
        """The bone called ``name`` (``KeyError`` if absent)."""
        return self.bones[self.skeleton.index(name)]


def _euler(path: Path, lineno: int, order: str, angles: FloatArray, degrees: bool) -> Rotation:
    """``R_last·…·R_first``: angles about fixed axes, applied in the letters' order."""
    if len(order) != 3 or sorted(order.upper()) != ['X', 'Y', 'Z']:
        raise MocapParseError(
            path, f'line {lineno}', f'expected an axis order such as XYZ, got {order!r}'
        )
    return Rotation.from_euler(order.lower(), angles, degrees=degrees)


@dataclass
class _RawBone:
    name: str
    line: int
    id: int | None = None
    direction: FloatArray | None = None
    length: float | None = None
    axis: tuple[FloatArray, str, int] | None = None
    dofs: tuple[str, ...] = ()
    limits: list[tuple[float, float]] = field(default_factory=list)


def _sections(lines: list[str]) -> Iterator[tuple[int, list[str]]]:
    """Non-empty, non-comment lines as ``(line number, tokens)``."""
    for index, line in enumerate(lines):
        tokens = line.split()
        if tokens and not tokens[0].startswith('#'):
            yield index + 1, tokens


def read_asf(path: str | Path) -> AsfSkeleton:
    """Read an ASF skeleton file.

    Args:
        path: the ``.asf`` file.

    Returns:
        The skeleton in SI units with the per-bone dofs needed by :func:`read_amc` (mapping in
        the module docstring).

    Raises:
        MocapParseError: the file is not a well-formed ASF file (the error names the line).
    """
    path = Path(path)
    lines = read_lines(path)

    def fail(lineno: int, message: str) -> MocapParseError:
        return MocapParseError(path, f'line {lineno}', message)

    section = ''
    units: dict[str, tuple[str, int]] = {}
    info: dict[str, object] = {}
    documentation: list[str] = []
    root_order: tuple[str, ...] = ()
    root_axis = ('XYZ', 0)
    root_position = (np.zeros(3), 0)
    root_orientation = (np.zeros(3), 0)
    raw_bones: list[_RawBone] = []
    bone: _RawBone | None = None
    limits_open = False
    hierarchy: list[tuple[int, list[str]]] = []
    hierarchy_state = ''
    seen: set[str] = set()
    for lineno, tokens in _sections(lines):
        head = tokens[0]
        if head.startswith(':'):
            keyword = head.lower()
            if bone is not None:
                raise fail(lineno, f"expected 'end' closing bone {bone.name!r}, got {head!r}")
            if keyword in seen and keyword not in (':documentation',):
                raise fail(lineno, f'expected one {head} section, got a second')
            seen.add(keyword)
            section = keyword
            limits_open = False
            if keyword in (':version', ':name'):
                info[keyword[1:]] = ' '.join(tokens[1:])
            elif keyword == ':documentation':
                documentation.append(' '.join(tokens[1:]))
            elif len(tokens) > 1:
                raise fail(lineno, f'expected nothing after {head}, got {" ".join(tokens[1:])!r}')
            continue
        key = head.lower()
        if section == ':units':
            if len(tokens) != 2:
                raise fail(
                    lineno, f"expected '<unit> <value>' in :units, got {' '.join(tokens)!r}"
                )
            units[key] = (tokens[1], lineno)
        elif section == ':documentation':
            documentation.append(' '.join(tokens))
        elif section == ':root':
            if key == 'order':
                root_order = tuple(t.lower() for t in tokens[1:])
                bad = [t for t in root_order if t not in _DOFS or t == 'l']
                if bad or len(set(root_order)) != len(root_order):
                    raise fail(
                        lineno, f'expected root order of TX TY TZ RX RY RZ, got {tokens[1:]}'
                    )
            elif key == 'axis':
                if len(tokens) != 2:
                    raise fail(lineno, f"expected 'axis XYZ', got {' '.join(tokens)!r}")
                root_axis = (tokens[1], lineno)
            elif key == 'position':
                root_position = (numbers(path, lineno, tokens[1:], 3, "'position x y z'"), lineno)
            elif key == 'orientation':
                angles = numbers(path, lineno, tokens[1:], 3, "'orientation a b c'")
                root_orientation = (angles, lineno)
            else:
                raise fail(lineno, f'expected order, axis, position or orientation, got {head!r}')
        elif section == ':bonedata':
            if bone is None:
                if key != 'begin' or len(tokens) != 1:
                    raise fail(lineno, f"expected 'begin' of a bone, got {' '.join(tokens)!r}")
                bone = _RawBone(name='', line=lineno)
                continue
            if limits_open and head.startswith('('):
                pass
            else:
                limits_open = False
            if key == 'end':
                if not bone.name:
                    raise fail(lineno, f'expected a name for the bone begun at line {bone.line}')
                if bone.direction is None or bone.length is None:
                    raise fail(lineno, f'expected direction and length for bone {bone.name!r}')
                if bone.limits and len(bone.limits) != len(bone.dofs):
                    raise fail(
                        lineno,
                        f'expected {len(bone.dofs)} limits for bone {bone.name!r}, got '
                        f'{len(bone.limits)}',
                    )
                raw_bones.append(bone)
                bone = None
            elif key == 'id':
                if len(tokens) != 2 or not (tokens[1].isascii() and tokens[1].isdigit()):
                    raise fail(lineno, f"expected 'id <number>', got {' '.join(tokens)!r}")
                bone.id = int(tokens[1])
            elif key == 'name':
                if len(tokens) != 2:
                    raise fail(lineno, f"expected 'name <bone>', got {' '.join(tokens)!r}")
                if tokens[1] == 'root' or any(b.name == tokens[1] for b in raw_bones):
                    raise fail(lineno, f'expected a unique bone name, got {tokens[1]!r} again')
                bone.name = tokens[1]
            elif key == 'direction':
                bone.direction = numbers(path, lineno, tokens[1:], 3, "'direction x y z'")
            elif key == 'length':
                bone.length = float(numbers(path, lineno, tokens[1:], 1, "'length <value>'")[0])
                if bone.length < 0:
                    raise fail(lineno, f'expected a non-negative length, got {tokens[1]!r}')
            elif key == 'axis':
                if len(tokens) != 5:
                    raise fail(lineno, f"expected 'axis a b c XYZ', got {' '.join(tokens)!r}")
                angles = numbers(path, lineno, tokens[1:4], 3, "'axis a b c XYZ'")
                _euler(path, lineno, tokens[4], angles, True)
                bone.axis = (angles, tokens[4], lineno)
            elif key == 'dof':
                dofs = tuple(t.lower() for t in tokens[1:])
                bad = [t for t in dofs if t not in _DOFS]
                if bad or not dofs or len(set(dofs)) != len(dofs):
                    raise fail(
                        lineno, f'expected dof names out of rx ry rz tx ty tz l, got {tokens[1:]}'
                    )
                bone.dofs = dofs
            elif key == 'limits' or limits_open:
                text = ' '.join(tokens[1:] if key == 'limits' else tokens)
                pairs = _LIMIT.findall(text)
                if not pairs or _LIMIT.sub('', text).strip():
                    raise fail(lineno, f"expected limits as '(min max)', got {text!r}")
                for low, high in pairs:
                    if not (NUMBER.fullmatch(low) and NUMBER.fullmatch(high)):
                        raise fail(lineno, f"expected limits as numbers '(min max)', got {text!r}")
                    if np.isnan(float(low)) or np.isnan(float(high)):
                        raise fail(lineno, f'expected limits without NaN, got {text!r}')
                    bone.limits.append((float(low), float(high)))
                limits_open = True
            elif key in ('bodymass', 'cofmass'):
                pass
            else:
                raise fail(
                    lineno, f'expected a bone field (id, name, direction, ...), got {head!r}'
                )
        elif section == ':hierarchy':
            if hierarchy_state == '':
                if key != 'begin' or len(tokens) != 1:
                    raise fail(lineno, f"expected 'begin' of :hierarchy, got {' '.join(tokens)!r}")
                hierarchy_state = 'open'
            elif hierarchy_state == 'open':
                if key == 'end' and len(tokens) == 1:
                    hierarchy_state = 'closed'
                else:
                    hierarchy.append((lineno, tokens))
            else:
                raise fail(lineno, f'expected a new section after :hierarchy, got {head!r}')
        elif section:
            continue  # an unknown section (e.g. :skin): ignored
        else:
            raise fail(lineno, f"expected an ASF section such as ':units', got {head!r}")
    if bone is not None:
        raise fail(len(lines), f"expected 'end' closing bone {bone.name!r}, got end of file")
    if hierarchy_state != 'closed':
        raise fail(len(lines), "expected ':hierarchy' with 'begin' ... 'end', got end of file")

    # Units.
    length_factor, angle_unit, mass = 1.0, 'deg', 1.0
    if 'length' in units:
        text, lineno = units['length']
        length_factor = float(numbers(path, lineno, [text], 1, "'length <factor>'")[0])
        if length_factor <= 0:
            raise fail(lineno, f'expected a positive length factor, got {text!r}')
    if 'angle' in units:
        text, lineno = units['angle']
        if text.lower() not in ('deg', 'rad'):
            raise fail(lineno, f"expected 'angle deg' or 'angle rad', got {text!r}")
        angle_unit = text.lower()
    if 'mass' in units:
        text, lineno = units['mass']
        mass = float(numbers(path, lineno, [text], 1, "'mass <value>'")[0])
    unit_m = INCH_M / length_factor
    degrees = angle_unit == 'deg'
    to_rad = np.pi / 180.0 if degrees else 1.0

    # Tree: depth-first from the root, children in :hierarchy order.
    by_name = {b.name: b for b in raw_bones}
    children: dict[str, list[str]] = {}
    parent_of: dict[str, str] = {}
    for lineno, tokens in hierarchy:
        parent = tokens[0]
        if parent != 'root' and parent not in by_name:
            raise fail(lineno, f'expected a bone name, got unknown bone {parent!r}')
        if len(tokens) < 2:
            raise fail(lineno, f"expected '<parent> <child> ...', got {' '.join(tokens)!r}")
        for child in tokens[1:]:
            if child not in by_name:
                raise fail(lineno, f'expected a bone name, got unknown bone {child!r}')
            if child in parent_of:
                raise fail(lineno, f'expected one parent for {child!r}, got a second')
            parent_of[child] = parent
            children.setdefault(parent, []).append(child)
    order: list[str] = []
    todo = ['root']
    while todo:
        name = todo.pop()
        order.append(name)
        todo.extend(reversed(children.get(name, [])))
    missing = [b for b in raw_bones if b.name not in set(order)]
    if missing:
        raise fail(missing[0].line, f'expected bone {missing[0].name!r} under root in :hierarchy')

    root_rot = _euler(path, root_axis[1], root_axis[0], root_orientation[0], degrees)
    root_bone = AsfBone(
        name='root',
        id=None,
        direction=np.zeros(3),
        length=0.0,
        axis=root_rot.as_quat(),
        dofs=root_order,
        limits=(),
        line=root_axis[1],
    )
    bones: list[AsfBone] = [root_bone]
    for name in order[1:]:
        raw = by_name[name]
        assert raw.direction is not None and raw.length is not None
        norm = float(np.linalg.norm(raw.direction))
        direction = raw.direction / norm if norm > 0 else raw.direction
        if raw.axis is None:
            axis = Rotation.identity()
        else:
            axis = _euler(path, raw.axis[2], raw.axis[1], raw.axis[0], degrees)
        limits = tuple(
            (lo * to_rad, hi * to_rad) if dof.startswith('r') else (lo * unit_m, hi * unit_m)
            for dof, (lo, hi) in zip(raw.dofs, raw.limits, strict=False)
        )
        bones.append(
            AsfBone(
                name=name,
                id=raw.id,
                direction=direction,
                length=raw.length * unit_m,
                axis=axis.as_quat(),
                dofs=raw.dofs,
                limits=limits,
                line=raw.line,
            )
        )

    index = {b.name: i for i, b in enumerate(bones)}
    parents = tuple(-1 if i == 0 else index[parent_of[b.name]] for i, b in enumerate(bones))
    frames = [Rotation.from_quat(b.axis) for b in bones]
    offsets = np.zeros((len(bones), 3))
    rests = np.zeros((len(bones), 4))
    ends = np.zeros((len(bones), 3))
    channels: list[tuple[str, ...]] = []
    for i, b in enumerate(bones):
        p = parents[i]
        if p < 0:
            offsets[i] = root_position[0] * unit_m
            rests[i] = frames[i].as_quat()
        else:
            offsets[i] = frames[p].inv().apply(bones[p].direction * bones[p].length)
            rests[i] = (frames[p].inv() * frames[i]).as_quat()
        ends[i] = frames[i].inv().apply(b.direction * b.length)
        channels.append(_model_channels(b.dofs, root=p < 0, rotated=p < 0 and _turned(root_rot)))
    skeleton = Skeleton(
        names=tuple(b.name for b in bones),
        parents=parents,
        offsets=offsets,
        rest_rotations=rests,
        channels=tuple(channels),
        ends=ends,
        world_rotation=Y_UP_TO_Z_UP.as_quat(),
    )
    info['documentation'] = '\n'.join(documentation)
    info['units'] = {k: v for k, (v, _) in units.items()}
    return AsfSkeleton(
        path=str(path),
        skeleton=skeleton,
        bones=tuple(bones),
        length_unit_m=unit_m,
        angle_unit=angle_unit,
        mass=mass,
        root_position=root_position[0] * unit_m,
        info=info,
    )


def _turned(rotation: Rotation) -> bool:
    """Whether ``rotation`` is not the identity."""
    return bool(rotation.magnitude() > 1e-12)


def _model_channels(dofs: tuple[str, ...], *, root: bool, rotated: bool) -> tuple[str, ...]:
    """Model channel chain of a dof list: translations in order, then rotations reversed.

    A root with a turned ``orientation`` gets all three translations (its world translation
    is expressed in the turned frame).
    """
    translations = [d for d in dofs if d in TRANSLATIONS]
    if root and rotated and translations:
        translations = list(TRANSLATIONS)
    rotations = [d for d in reversed(dofs) if d in ROTATIONS]
    return tuple(translations + rotations)


def _rate_from_name(path: Path) -> tuple[float, str]:
    """Frame rate [Hz] from a ``_<rate>`` file-name suffix, else the CMU default."""
    stem = path.stem
    match = re.search(r'_([1-9]\d*)$', stem)
    cmu_like = re.fullmatch(r'\d+_\d+', stem) is not None
    if match and not cmu_like and int(match.group(1)) in _NAMED_RATES:
        return float(match.group(1)), f"file name suffix '_{match.group(1)}'"
    return DEFAULT_AMC_RATE_HZ, f'default {DEFAULT_AMC_RATE_HZ:g} Hz (CMU): no rate in the name'


def find_asf(amc_path: str | Path) -> Path:
    """Find the ASF skeleton of an AMC file by the subject prefix of its name.

    Candidates are the file name's ``_``-separated prefixes, longest first (``26_03.amc`` →
    ``26_03.asf``, ``26.asf``; ``HDM_bd_walk_001_120.amc`` → … ``HDM_bd.asf``, ``HDM.asf``),
    extension in any case. Searched in the AMC's folder and each parent up to the filesystem
    root, in each folder itself and then its ``asf/`` subfolder; the first match wins.

    Args:
        amc_path: the ``.amc`` file.

    Returns:
        The ASF file.

    Raises:
        MocapParseError: no candidate found (the message says where it looked).
    """
    amc_path = Path(amc_path)
    tokens = amc_path.stem.split('_')
    wanted = ['_'.join(tokens[:k]).lower() + '.asf' for k in range(len(tokens), 0, -1)]
    folder = amc_path.resolve().parent
    searched: list[Path] = []
    for base in (folder, *folder.parents):
        for where in (base, base / 'asf'):
            searched.append(where)
            try:
                if not where.is_dir():
                    continue
                found = {p.name.lower(): p for p in where.iterdir() if p.is_file()}
            except OSError:
                continue
            for name in wanted:
                if name in found:
                    return found[name]
    raise MocapParseError(
        amc_path,
        'file name',
        f'expected an ASF skeleton named {" or ".join(wanted)} '
        f'(any case); looked in {folder} and every parent folder up to {folder.anchor}, each '
        f'with its asf/ subfolder ({len(searched)} folders); none found: give the skeleton '
        "with '--asf <file.asf>'",
    )


@dataclass
class _Layout:
    """Where each AMC bone's values go in the flat per-frame row."""

    bones: list[int]  # skeleton index of each bone with dofs (row order)
    counts: list[int]  # values per bone
    index: dict[str, int]  # bone name -> position in ``bones``


def _layout(asf: AsfSkeleton) -> _Layout:
    bones = [i for i, b in enumerate(asf.bones) if b.dofs]
    return _Layout(
        bones=bones,
        counts=[len(asf.bones[i].dofs) for i in bones],
        index={asf.bones[i].name: k for k, i in enumerate(bones)},
    )


@dataclass
class _AmcHeader:
    """The AMC keywords before the first frame, and where the frames start."""

    angle_unit: str  # 'deg', 'rad' or '' (no keyword)
    fully_specified: bool
    start: int  # index in the lines of the first frame-number line


def _is_frame_number(tokens: list[str]) -> bool:
    return len(tokens) == 1 and tokens[0].isdigit() and tokens[0].isascii()


def _amc_header(path: Path, lines: list[str]) -> _AmcHeader:
    angle_unit = ''
    fully_specified = False
    for index, line in enumerate(lines):
        tokens = line.split()
        if not tokens or tokens[0].startswith('#'):
            continue
        if _is_frame_number(tokens):
            return _AmcHeader(angle_unit, fully_specified, index)
        head = tokens[0]
        if head.startswith(':') and len(tokens) == 1:
            keyword = head.upper()
            if keyword == ':FULLY-SPECIFIED':
                fully_specified = True
            elif keyword in (':DEGREES', ':RADIANS'):
                if angle_unit:
                    raise MocapParseError(
                        path, f'line {index + 1}', f'expected one angle unit keyword, got {head}'
                    )
                angle_unit = 'deg' if keyword == ':DEGREES' else 'rad'
            continue
        raise MocapParseError(
            path, f'line {index + 1}', f'expected a frame number, got {line.strip()[:40]!r}'
        )
    raise MocapParseError(path, f'line {len(lines)}', 'expected frames, got none')


def _fast_frames(
    lines: list[str], start: int, asf: AsfSkeleton, layout: _Layout
) -> tuple[FloatArray, int] | None:
    """Bulk-parse frames that all have the first frame's layout; ``None`` if any differs.

    Returns:
        ``(raw, first frame number)``: ``raw`` is ``(N, V)``, the bones' values in layout order.
    """
    width = len(layout.bones)
    body = lines[start:]
    while body and not body[-1].strip():
        body.pop()
    period = width + 1
    if width == 0 or not body or len(body) % period:
        return None
    frames = len(body) // period
    numbers = [s.strip() for s in body[0::period]]
    if not numbers[0].isdigit() or not numbers[0].isascii():
        return None
    first = int(numbers[0])
    if numbers != [str(first + f) for f in range(frames)]:
        return None
    blocks: list[FloatArray | None] = [None] * width
    for b in range(width):
        column = body[1 + b :: period]
        name = column[0].split(None, 1)[0] if column[0].strip() else ''
        k = layout.index.get(name)
        if k is None or blocks[k] is not None:
            return None
        text = '\n' + '\n'.join(column)
        prefix = '\n' + name
        if text.count(prefix + ' ') + text.count(prefix + '\t') != frames:
            return None
        text = text.replace(prefix + ' ', '\n').replace(prefix + '\t', '\n')
        try:
            with warnings.catch_warnings():
                warnings.simplefilter('ignore')
                block = np.loadtxt(text.split('\n')[1:], dtype=np.float64, comments=None, ndmin=2)
        except ValueError:
            return None
        if block.shape != (frames, layout.counts[k]) or not np.all(np.isfinite(block)):
            return None
        blocks[k] = block
    return np.concatenate([b for b in blocks if b is not None], axis=1), first


def _checked_frames(
    path: Path, lines: list[str], start: int, asf: AsfSkeleton, layout: _Layout
) -> tuple[FloatArray, int]:
    """Line-by-line parse of the frames, raising the first fault; as :func:`_fast_frames`."""
    width = len(layout.bones)
    slots: list[list[str] | None] = []
    slot_lines: list[int] = []
    frame_lines: list[int] = []
    first_frame = 0
    current = -1
    filled = 0

    def where(lineno: int) -> str:
        return f'line {lineno}, frame {first_frame + current}'

    def close_frame(ending: str) -> None:
        if current >= 0 and filled != width:
            row = slots[current * width : (current + 1) * width]
            absent = [asf.bones[layout.bones[k]].name for k, s in enumerate(row) if s is None]
            raise MocapParseError(
                path,
                f'line {frame_lines[current]}, frame {first_frame + current}',
                f'expected a line for every bone with dofs, {ending} without {", ".join(absent)}',
            )

    for index in range(start, len(lines)):
        tokens = lines[index].split()
        if not tokens:
            continue
        lineno = index + 1
        head = tokens[0]
        if _is_frame_number(tokens):
            number = int(head)
            if current < 0:
                first_frame = number
            elif number != first_frame + current + 1:
                raise MocapParseError(
                    path,
                    f'line {lineno}, frame {first_frame + current + 1}',
                    f'expected frame number {first_frame + current + 1}, got {number}',
                )
            close_frame(f'frame {number} starts')
            current += 1
            filled = 0
            frame_lines.append(lineno)
            slots.extend([None] * width)
            slot_lines.extend([0] * width)
            continue
        k = layout.index.get(head)
        if k is None:
            known = head in asf.skeleton.names
            if known and len(tokens) == 1:
                continue  # a bone without dofs, listed with no values
            detail = 'has no dofs in the ASF' if known else 'is not in the ASF'
            raise MocapParseError(
                path,
                where(lineno),
                f'expected a bone with dofs or a frame number, got {head[:40]!r}, which {detail} '
                f'({asf.path})',
            )
        slot = current * width + k
        if slots[slot] is not None:
            raise MocapParseError(
                path,
                where(lineno),
                f'expected bone {head!r} once per frame, got it again '
                f'(first at line {slot_lines[slot]})',
            )
        given = tokens[1:]
        if len(given) != layout.counts[k]:
            dofs = ' '.join(asf.bones[layout.bones[k]].dofs)
            raise MocapParseError(
                path,
                where(lineno),
                f'expected {layout.counts[k]} values for bone {head!r} ({dofs}), got {len(given)}',
            )
        for token in given:
            try:
                bad = not np.isfinite(float(token))
            except ValueError:
                bad = True
            if bad:
                raise MocapParseError(
                    path,
                    where(lineno),
                    f'expected finite numbers for bone {head!r}, got {token!r}',
                )
        slots[slot] = given
        slot_lines[slot] = lineno
        filled += 1
    close_frame('the file ends')
    flat = list(chain.from_iterable(s for s in slots if s is not None))
    raw = np.array([float(t) for t in flat], dtype=np.float64).reshape(current + 1, -1)
    return raw, first_frame


def read_amc(
    path: str | Path,
    asf: str | Path | AsfSkeleton | None = None,
    *,
    rate_hz: float | None = None,
) -> Motion:
    """Read an AMC motion file.

    Frames are parsed in bulk when every frame lists the bones in the first frame's order
    (as Vicon writes them); otherwise, or on any fault, line by line, naming the faulty line.

    Args:
        path: the ``.amc`` file.
        asf: its skeleton: an ASF file, an already read :class:`AsfSkeleton`, or ``None`` to
            look for it with :func:`find_asf`.
        rate_hz: frame rate [Hz]; when ``None``, from the file name (see module docstring).

    Returns:
        The motion (format ``'amc'``): values ``(N, D)`` [m, rad] in ``skeleton.channel_names``
        order, poses in the z-up world [m]. ``info`` holds ``asf``, ``rate_source``,
        ``angle_unit``, ``length_unit_m``, ``first_frame`` and ``ignored_dofs``.

    Raises:
        MocapParseError: the file (or its ASF) is malformed; the error names the line and,
            inside the frames, the frame number.
    """
    path = Path(path)
    skeleton_file = asf if isinstance(asf, AsfSkeleton) else read_asf(asf or find_asf(path))
    lines = read_lines(path)
    layout = _layout(skeleton_file)
    header = _amc_header(path, lines)
    fast = _fast_frames(lines, header.start, skeleton_file, layout)
    if fast is None:
        raw, first_frame = _checked_frames(path, lines, header.start, skeleton_file, layout)
    else:
        raw, first_frame = fast
    frames = raw.shape[0]
    angle_unit, fully_specified = header.angle_unit, header.fully_specified

    if not angle_unit:
        angle_unit_used, unit_source = 'rad', 'no :DEGREES keyword: radians'
    elif angle_unit == 'deg':
        angle_unit_used, unit_source = 'deg', 'the :DEGREES keyword'
    else:
        angle_unit_used, unit_source = 'rad', 'the :RADIANS keyword'
    to_rad = np.pi / 180.0 if angle_unit_used == 'deg' else 1.0
    unit_m = skeleton_file.length_unit_m

    skeleton = skeleton_file.skeleton
    starts = np.cumsum([0] + [len(c) for c in skeleton.channels])
    values = np.zeros((frames, int(starts[-1])))
    raw_starts = np.cumsum([0] + layout.counts)
    ignored: list[str] = []
    for k, i in enumerate(layout.bones):
        bone = skeleton_file.bones[i]
        block = raw[:, raw_starts[k] : raw_starts[k + 1]]
        chans = skeleton.channels[i]
        col = {c: int(starts[i]) + n for n, c in enumerate(chans)}
        if skeleton.parents[i] < 0 and any(d in TRANSLATIONS for d in bone.dofs):
            # Root: absolute position in ASF world → translation in the rest frame.
            t = np.tile(skeleton_file.root_position, (frames, 1))
            for n, dof in enumerate(bone.dofs):
                if dof in TRANSLATIONS:
                    t[:, 'xyz'.index(dof[1])] = block[:, n] * unit_m
            local = Rotation.from_quat(bone.axis).inv().apply(t - skeleton_file.root_position)
            for c in chans:
                if c in TRANSLATIONS:
                    values[:, col[c]] = local[:, 'xyz'.index(c[1])]
        for n, dof in enumerate(bone.dofs):
            if dof == 'l':
                ignored.append(f'{bone.name}.l')
            elif dof in ROTATIONS:
                values[:, col[dof]] = block[:, n] * to_rad
            elif skeleton.parents[i] >= 0:
                values[:, col[dof]] = block[:, n] * unit_m
    if rate_hz is None:
        rate, rate_source = _rate_from_name(path)
    else:
        if not (np.isfinite(rate_hz) and rate_hz > 0):
            raise ValueError(f'rate_hz must be positive, got {rate_hz}')
        rate, rate_source = float(rate_hz), 'given'
    info: dict[str, object] = {
        'asf': skeleton_file.path,
        'rate_source': rate_source,
        'angle_unit': angle_unit_used,
        'angle_unit_source': unit_source,
        'length_unit_m': unit_m,
        'fully_specified': fully_specified,
        'first_frame': first_frame,
        'ignored_dofs': ignored,
        'up_axis': 'y',
    }
    return motion_from_values(str(path), 'amc', rate, skeleton, values, info)
