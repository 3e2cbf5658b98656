"""ASF skeletons: the types, :func:`read_asf` in steps after the line pass, the model
skeleton built (the package docstring gives the mapping)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from mocap_bridge.motion import (
    ROTATIONS,
    TRANSLATIONS,
    Y_UP_TO_Z_UP,
    FloatArray,
    Skeleton,
)
from mocap_bridge.text import numbers, read_lines

from .asf_sections import _AsfText, _euler, _parse_sections

INCH_M = 0.0254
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
    text = _parse_sections(path, lines)
    unit_m, angle_unit, mass = _units(text)
    degrees = angle_unit == 'deg'
    order, parent_of = _tree(text)
    root_bone, root_rot = _root_bone(text, degrees)
    bones = [root_bone, *_bones(text, order, unit_m, degrees)]
    skeleton = _skeleton(bones, parent_of, text.root_position[0] * unit_m, root_rot)
    text.info['documentation'] = '\n'.join(text.documentation)
    text.info['units'] = {k: v for k, (v, _) in text.units.items()}
    return AsfSkeleton(
        path=str(path),
        skeleton=skeleton,
        bones=tuple(bones),
        length_unit_m=unit_m,
        angle_unit=angle_unit,
        mass=mass,
        root_position=text.root_position[0] * unit_m,
        info=text.info,
    )


def _units(text: _AsfText) -> tuple[float, str, float]:
    """The ``:units``: metres per length unit, angle unit (``'deg'``/``'rad'``), mass factor."""
    path, units = text.path, text.units
    length_factor, angle_unit, mass = 1.0, 'deg', 1.0
    if 'length' in units:
        value, lineno = units['length']
        length_factor = float(numbers(path, lineno, [value], 1, "'length <factor>'")[0])
        if length_factor <= 0:
            raise text.fail(lineno, f'expected a positive length factor, got {value!r}')
    if 'angle' in units:
        value, lineno = units['angle']
        if value.lower() not in ('deg', 'rad'):
            raise text.fail(lineno, f"expected 'angle deg' or 'angle rad', got {value!r}")
        angle_unit = value.lower()
    if 'mass' in units:
        value, lineno = units['mass']
        mass = float(numbers(path, lineno, [value], 1, "'mass <value>'")[0])
    unit_m = INCH_M / length_factor
    return unit_m, angle_unit, mass


def _tree(text: _AsfText) -> tuple[list[str], dict[str, str]]:
    """Bone names depth-first from the root (children in :hierarchy order), and each parent."""
    raw_bones = text.raw_bones
    by_name = {b.name: b for b in raw_bones}
    children: dict[str, list[str]] = {}
    parent_of: dict[str, str] = {}
    for lineno, tokens in text.hierarchy:
        parent = tokens[0]
        if parent != 'root' and parent not in by_name:
            raise text.fail(lineno, f'expected a bone name, got unknown bone {parent!r}')
        if len(tokens) < 2:
            raise text.fail(lineno, f"expected '<parent> <child> ...', got {' '.join(tokens)!r}")
        for child in tokens[1:]:
            if child not in by_name:
                raise text.fail(lineno, f'expected a bone name, got unknown bone {child!r}')
            if child in parent_of:
                raise text.fail(lineno, f'expected one parent for {child!r}, got a second')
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
        raise text.fail(
            missing[0].line, f'expected bone {missing[0].name!r} under root in :hierarchy'
        )
    return order, parent_of


def _root_bone(text: _AsfText, degrees: bool) -> tuple[AsfBone, Rotation]:
    """The root as a bone, and its rest rotation (the ``orientation`` in the ``axis`` order)."""
    root_rot = _euler(
        text.path, text.root_axis[1], text.root_axis[0], text.root_orientation[0], degrees
    )
    root_bone = AsfBone(
        name='root',
        id=None,
        direction=np.zeros(3),
        length=0.0,
        axis=root_rot.as_quat(),
        dofs=text.root_order,
        limits=(),
        line=text.root_axis[1],
    )
    return root_bone, root_rot


def _bones(text: _AsfText, order: list[str], unit_m: float, degrees: bool) -> list[AsfBone]:
    """The bones other than the root, in ``order``, in SI units."""
    by_name = {b.name: b for b in text.raw_bones}
    to_rad = np.pi / 180.0 if degrees else 1.0
    bones: list[AsfBone] = []
    for name in order[1:]:
        raw = by_name[name]
        assert raw.direction is not None and raw.length is not None
        norm = float(np.linalg.norm(raw.direction))
        direction = raw.direction / norm if norm > 0 else raw.direction
        if raw.axis is None:
            axis = Rotation.identity()
        else:
            axis = _euler(text.path, raw.axis[2], raw.axis[1], raw.axis[0], degrees)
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
    return bones


def _skeleton(
    bones: list[AsfBone], parent_of: dict[str, str], root_position: FloatArray, root_rot: Rotation
) -> Skeleton:
    """The model skeleton of the bones (root first) at ``root_position`` [m]."""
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
            offsets[i] = root_position
            rests[i] = frames[i].as_quat()
        else:
            offsets[i] = frames[p].inv().apply(bones[p].direction * bones[p].length)
            rests[i] = (frames[p].inv() * frames[i]).as_quat()
        ends[i] = frames[i].inv().apply(b.direction * b.length)
        channels.append(_model_channels(b.dofs, root=p < 0, rotated=p < 0 and _turned(root_rot)))
    return Skeleton(
        names=tuple(b.name for b in bones),
        parents=parents,
        offsets=offsets,
        rest_rotations=rests,
        channels=tuple(channels),
        ends=ends,
        world_rotation=Y_UP_TO_Z_UP.as_quat(),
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
