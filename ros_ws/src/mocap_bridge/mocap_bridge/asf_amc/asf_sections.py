"""The ASF file read line by line: each section's lines (``:units``, ``:documentation``,
``:root``, ``:bonedata``, ``:hierarchy``) checked and collected, still in file units."""

from __future__ import annotations

import re
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from mocap_bridge.errors import MocapParseError
from mocap_bridge.motion import FloatArray
from mocap_bridge.text import NUMBER, numbers

_DOFS = ('rx', 'ry', 'rz', 'tx', 'ty', 'tz', 'l')
_LIMIT = re.compile(r'\(\s*(\S+)\s+(\S+)\s*\)')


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


@dataclass
class _AsfText:
    """What the line pass over an ASF file collects (file units), and where it stands."""

    path: Path
    section: str = ''
    units: dict[str, tuple[str, int]] = field(default_factory=dict)
    info: dict[str, object] = field(default_factory=dict)
    documentation: list[str] = field(default_factory=list)
    root_order: tuple[str, ...] = ()
    root_axis: tuple[str, int] = ('XYZ', 0)
    root_position: tuple[FloatArray, int] = field(default_factory=lambda: (np.zeros(3), 0))
    root_orientation: tuple[FloatArray, int] = field(default_factory=lambda: (np.zeros(3), 0))
    raw_bones: list[_RawBone] = field(default_factory=list)
    bone: _RawBone | None = None
    limits_open: bool = False
    hierarchy: list[tuple[int, list[str]]] = field(default_factory=list)
    hierarchy_state: str = ''
    seen: set[str] = field(default_factory=set)

    def fail(self, lineno: int, message: str) -> MocapParseError:
        """The parse error of the file at line ``lineno``."""
        return MocapParseError(self.path, f'line {lineno}', message)


def _parse_sections(path: Path, lines: list[str]) -> _AsfText:
    """Read every line into its section's fields, checking each line as it comes."""
    text = _AsfText(path)
    for lineno, tokens in _sections(lines):
        head = tokens[0]
        if head.startswith(':'):
            _section_keyword(text, lineno, tokens)
            continue
        if text.section == ':units':
            _units_line(text, lineno, tokens)
        elif text.section == ':documentation':
            text.documentation.append(' '.join(tokens))
        elif text.section == ':root':
            _root_line(text, lineno, tokens)
        elif text.section == ':bonedata':
            _bonedata_line(text, lineno, tokens)
        elif text.section == ':hierarchy':
            _hierarchy_line(text, lineno, tokens)
        elif text.section:
            continue  # an unknown section (e.g. :skin): ignored
        else:
            raise text.fail(lineno, f"expected an ASF section such as ':units', got {head!r}")
    if text.bone is not None:
        raise text.fail(
            len(lines), f"expected 'end' closing bone {text.bone.name!r}, got end of file"
        )
    if text.hierarchy_state != 'closed':
        raise text.fail(
            len(lines), "expected ':hierarchy' with 'begin' ... 'end', got end of file"
        )
    return text


def _section_keyword(text: _AsfText, lineno: int, tokens: list[str]) -> None:
    """Open the section of a ``:keyword`` line (``:version``, ``:name`` keep their text)."""
    head = tokens[0]
    keyword = head.lower()
    if text.bone is not None:
        raise text.fail(lineno, f"expected 'end' closing bone {text.bone.name!r}, got {head!r}")
    if keyword in text.seen and keyword not in (':documentation',):
        raise text.fail(lineno, f'expected one {head} section, got a second')
    text.seen.add(keyword)
    text.section = keyword
    text.limits_open = False
    if keyword in (':version', ':name'):
        text.info[keyword[1:]] = ' '.join(tokens[1:])
    elif keyword == ':documentation':
        text.documentation.append(' '.join(tokens[1:]))
    elif len(tokens) > 1:
        raise text.fail(lineno, f'expected nothing after {head}, got {" ".join(tokens[1:])!r}')


def _units_line(text: _AsfText, lineno: int, tokens: list[str]) -> None:
    """Keep a ``:units`` line's ``<unit> <value>`` as text, with its line number."""
    key = tokens[0].lower()
    if len(tokens) != 2:
        raise text.fail(lineno, f"expected '<unit> <value>' in :units, got {' '.join(tokens)!r}")
    text.units[key] = (tokens[1], lineno)


def _root_line(text: _AsfText, lineno: int, tokens: list[str]) -> None:
    """Read a ``:root`` line: ``order``, ``axis``, ``position`` or ``orientation``."""
    path = text.path
    head = tokens[0]
    key = head.lower()
    if key == 'order':
        text.root_order = tuple(t.lower() for t in tokens[1:])
        bad = [t for t in text.root_order if t not in _DOFS or t == 'l']
        if bad or len(set(text.root_order)) != len(text.root_order):
            raise text.fail(lineno, f'expected root order of TX TY TZ RX RY RZ, got {tokens[1:]}')
    elif key == 'axis':
        if len(tokens) != 2:
            raise text.fail(lineno, f"expected 'axis XYZ', got {' '.join(tokens)!r}")
        text.root_axis = (tokens[1], lineno)
    elif key == 'position':
        text.root_position = (numbers(path, lineno, tokens[1:], 3, "'position x y z'"), lineno)
    elif key == 'orientation':
        angles = numbers(path, lineno, tokens[1:], 3, "'orientation a b c'")
        text.root_orientation = (angles, lineno)
    else:
        raise text.fail(lineno, f'expected order, axis, position or orientation, got {head!r}')


def _bonedata_line(text: _AsfText, lineno: int, tokens: list[str]) -> None:
    """Read a ``:bonedata`` line: a bone's ``begin``, one of its fields or limits, its ``end``."""
    path = text.path
    head = tokens[0]
    key = head.lower()
    bone = text.bone
    if bone is None:
        if key != 'begin' or len(tokens) != 1:
            raise text.fail(lineno, f"expected 'begin' of a bone, got {' '.join(tokens)!r}")
        text.bone = _RawBone(name='', line=lineno)
        return
    if text.limits_open and head.startswith('('):
        pass
    else:
        text.limits_open = False
    if key == 'end':
        if not bone.name:
            raise text.fail(lineno, f'expected a name for the bone begun at line {bone.line}')
        if bone.direction is None or bone.length is None:
            raise text.fail(lineno, f'expected direction and length for bone {bone.name!r}')
        if bone.limits and len(bone.limits) != len(bone.dofs):
            raise text.fail(
                lineno,
                f'expected {len(bone.dofs)} limits for bone {bone.name!r}, got {len(bone.limits)}',
            )
        text.raw_bones.append(bone)
        text.bone = None
    elif key == 'id':
        if len(tokens) != 2 or not (tokens[1].isascii() and tokens[1].isdigit()):
            raise text.fail(lineno, f"expected 'id <number>', got {' '.join(tokens)!r}")
        bone.id = int(tokens[1])
    elif key == 'name':
        if len(tokens) != 2:
            raise text.fail(lineno, f"expected 'name <bone>', got {' '.join(tokens)!r}")
        if tokens[1] == 'root' or any(b.name == tokens[1] for b in text.raw_bones):
            raise text.fail(lineno, f'expected a unique bone name, got {tokens[1]!r} again')
        bone.name = tokens[1]
    elif key == 'direction':
        bone.direction = numbers(path, lineno, tokens[1:], 3, "'direction x y z'")
    elif key == 'length':
        bone.length = float(numbers(path, lineno, tokens[1:], 1, "'length <value>'")[0])
        if bone.length < 0:
            raise text.fail(lineno, f'expected a non-negative length, got {tokens[1]!r}')
    elif key == 'axis':
        if len(tokens) != 5:
            raise text.fail(lineno, f"expected 'axis a b c XYZ', got {' '.join(tokens)!r}")
        angles = numbers(path, lineno, tokens[1:4], 3, "'axis a b c XYZ'")
        _euler(path, lineno, tokens[4], angles, True)
        bone.axis = (angles, tokens[4], lineno)
    elif key == 'dof':
        dofs = tuple(t.lower() for t in tokens[1:])
        bad = [t for t in dofs if t not in _DOFS]
        if bad or not dofs or len(set(dofs)) != len(dofs):
            raise text.fail(
                lineno, f'expected dof names out of rx ry rz tx ty tz l, got {tokens[1:]}'
            )
        bone.dofs = dofs
    elif key == 'limits' or text.limits_open:
        limits = ' '.join(tokens[1:] if key == 'limits' else tokens)
        pairs = _LIMIT.findall(limits)
        if not pairs or _LIMIT.sub('', limits).strip():
            raise text.fail(lineno, f"expected limits as '(min max)', got {limits!r}")
        for low, high in pairs:
            if not (NUMBER.fullmatch(low) and NUMBER.fullmatch(high)):
                raise text.fail(lineno, f"expected limits as numbers '(min max)', got {limits!r}")
            if np.isnan(float(low)) or np.isnan(float(high)):
                raise text.fail(lineno, f'expected limits without NaN, got {limits!r}')
            bone.limits.append((float(low), float(high)))
        text.limits_open = True
    elif key in ('bodymass', 'cofmass'):
        pass
    else:
        raise text.fail(lineno, f'expected a bone field (id, name, direction, ...), got {head!r}')


def _hierarchy_line(text: _AsfText, lineno: int, tokens: list[str]) -> None:
    """Read a ``:hierarchy`` line: ``begin``, a ``<parent> <child> ...`` line or ``end``."""
    head = tokens[0]
    key = head.lower()
    if text.hierarchy_state == '':
        if key != 'begin' or len(tokens) != 1:
            raise text.fail(lineno, f"expected 'begin' of :hierarchy, got {' '.join(tokens)!r}")
        text.hierarchy_state = 'open'
    elif text.hierarchy_state == 'open':
        if key == 'end' and len(tokens) == 1:
            text.hierarchy_state = 'closed'
        else:
            text.hierarchy.append((lineno, tokens))
    else:
        raise text.fail(lineno, f'expected a new section after :hierarchy, got {head!r}')
