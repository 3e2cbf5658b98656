"""The BVH ``HIERARCHY`` section: its ``ROOT``, ``JOINT`` and ``End Site`` blocks parsed and
checked (lengths in file units)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from mocap_bridge.errors import MocapParseError
from mocap_bridge.motion import FloatArray
from mocap_bridge.text import numbers

#: BVH channel names (lower case) → motion-model channel kinds.
_CHANNEL_KINDS = {
    'xposition': 'tx',
    'yposition': 'ty',
    'zposition': 'tz',
    'xrotation': 'rx',
    'yrotation': 'ry',
    'zrotation': 'rz',
}


@dataclass
class _Joint:
    """A ROOT or JOINT entry while parsing (lengths in file units)."""

    name: str
    parent: int
    line: int
    offset: FloatArray | None = None
    channels: tuple[str, ...] | None = None
    end: FloatArray | None = None
    children: list[int] = field(default_factory=list)


def _parse_hierarchy(path: Path, lines: list[str]) -> tuple[list[_Joint], int]:
    """Parse the HIERARCHY section.

    Returns:
        The joints in file order and the index of the ``MOTION`` line in ``lines``.
    """
    joints: list[_Joint] = []
    # Open blocks: (kind, joint index, line of the block's keyword); kind 'joint' or 'end'.
    stack: list[tuple[str, int, int]] = []
    pending: tuple[str, int, int] | None = None
    seen_header = False
    names: dict[str, int] = {}

    def fail(lineno: int, message: str) -> MocapParseError:
        return MocapParseError(path, f'line {lineno}', message)

    def opener(block: tuple[str, int, int]) -> str:
        kind, j, opened = block
        what = f'JOINT {joints[j].name}' if kind == 'joint' else 'End Site'
        return f'{what} (line {opened})'

    for index, line in enumerate(lines):
        lineno = index + 1
        tokens = line.split()
        if not tokens:
            continue
        keyword = tokens[0].upper()
        if not seen_header:
            if keyword != 'HIERARCHY' or len(tokens) != 1:
                raise fail(lineno, f"expected 'HIERARCHY', got {line.strip()!r}")
            seen_header = True
            continue
        if keyword == 'MOTION':
            if pending is not None:
                raise fail(lineno, f"expected '{{' after {opener(pending)}, got 'MOTION'")
            if stack:
                kind, j, opened = stack[-1]
                what = f'JOINT {joints[j].name}' if kind == 'joint' else 'End Site'
                raise fail(
                    lineno, f"expected '}}' closing {what} (opened at line {opened}), got 'MOTION'"
                )
            if not joints:
                raise fail(lineno, "expected 'ROOT <name>' before 'MOTION'")
            if len(tokens) != 1:
                raise fail(lineno, f"expected 'MOTION', got {line.strip()!r}")
            return joints, index
        opens_inline = (
            len(tokens) > 1 and tokens[-1] == '{' and keyword in ('ROOT', 'JOINT', 'END')
        )
        if opens_inline:
            tokens = tokens[:-1]
        if pending is not None and keyword != '{':
            raise fail(lineno, f"expected '{{' after {opener(pending)}, got {line.strip()!r}")
        if keyword in ('ROOT', 'JOINT'):
            if len(tokens) < 2:
                raise fail(lineno, f"expected '{tokens[0]} <name>', got {line.strip()!r}")
            name = ' '.join(tokens[1:])
            if keyword == 'ROOT':
                if joints:
                    raise fail(lineno, 'expected one ROOT per file, got a second ROOT')
                parent = -1
            else:
                if not stack or stack[-1][0] != 'joint':
                    raise fail(lineno, "expected 'JOINT' inside a ROOT or JOINT block")
                parent = stack[-1][1]
            if name in names:
                raise fail(
                    lineno,
                    f'expected unique joint names, {name!r} is also at line '
                    f'{joints[names[name]].line}',
                )
            names[name] = len(joints)
            joints.append(_Joint(name=name, parent=parent, line=lineno))
            if parent >= 0:
                joints[parent].children.append(len(joints) - 1)
            pending = ('joint', len(joints) - 1, lineno)
        elif keyword == 'END':
            if len(tokens) != 2 or tokens[1].upper() != 'SITE':
                raise fail(lineno, f"expected 'End Site', got {line.strip()!r}")
            if not stack or stack[-1][0] != 'joint':
                raise fail(lineno, "expected 'End Site' inside a JOINT block")
            pending = ('end', stack[-1][1], lineno)
        elif keyword == '{':
            if len(tokens) != 1:
                raise fail(lineno, f"expected '{{' alone on its line, got {line.strip()!r}")
            if pending is None:
                raise fail(lineno, "expected ROOT, JOINT or End Site before '{', got '{'")
            stack.append(pending)
            pending = None
        elif keyword == '}':
            if len(tokens) != 1:
                raise fail(lineno, f"expected '}}' alone on its line, got {line.strip()!r}")
            if not stack:
                raise fail(
                    lineno, "expected 'MOTION' after the hierarchy, got '}' (no open block)"
                )
            kind, j, opened = stack.pop()
            joint = joints[j]
            if kind == 'joint':
                if joint.offset is None:
                    raise fail(lineno, f'expected an OFFSET in JOINT {joint.name} (line {opened})')
                if joint.channels is None:
                    raise fail(lineno, f'expected CHANNELS in JOINT {joint.name} (line {opened})')
            elif joint.end is None:
                raise fail(lineno, f'expected an OFFSET in the End Site at line {opened}')
        elif keyword == 'OFFSET':
            if not stack:
                raise fail(lineno, 'expected OFFSET inside a block')
            offset = numbers(path, lineno, tokens[1:], 3, "'OFFSET x y z'")
            kind, j, _ = stack[-1]
            joint = joints[j]
            if kind == 'joint':
                if joint.offset is not None:
                    raise fail(lineno, f'expected one OFFSET in JOINT {joint.name}, got a second')
                joint.offset = offset
            elif joint.end is None:
                joint.end = offset
            else:
                raise fail(lineno, 'expected one OFFSET in an End Site, got a second')
        elif keyword == 'CHANNELS':
            if not stack or stack[-1][0] != 'joint':
                raise fail(lineno, 'expected CHANNELS inside a ROOT or JOINT block')
            joint = joints[stack[-1][1]]
            if joint.channels is not None:
                raise fail(lineno, f'expected one CHANNELS line in JOINT {joint.name}')
            if len(tokens) < 2 or not (tokens[1].isascii() and tokens[1].isdigit()):
                raise fail(lineno, f"expected 'CHANNELS <count> <names>', got {line.strip()!r}")
            count = int(tokens[1])
            given = tokens[2:]
            if len(given) != count:
                raise fail(
                    lineno,
                    f'expected {count} channel names after CHANNELS {count}, '
                    f'got {len(given)}: {" ".join(given)!r}',
                )
            kinds = []
            for name in given:
                kind_name = _CHANNEL_KINDS.get(name.lower())
                if kind_name is None:
                    raise fail(
                        lineno, f'expected a channel name (Xposition ... Zrotation), got {name!r}'
                    )
                kinds.append(kind_name)
            if len(set(kinds)) != len(kinds):
                raise fail(lineno, f'expected each channel once, got {" ".join(given)!r}')
            joint.channels = tuple(kinds)
        else:
            raise fail(
                lineno,
                'expected ROOT, JOINT, End Site, OFFSET, CHANNELS, braces or MOTION, '
                f'got {line.strip()!r}',
            )
        if opens_inline:
            assert pending is not None
            stack.append(pending)
            pending = None
    if not seen_header:
        raise MocapParseError(path, f'line {len(lines)}', "expected 'HIERARCHY', got end of file")
    if stack or pending is not None:
        raise MocapParseError(
            path, f'line {len(lines)}', "expected '}' closing the hierarchy, got end of file"
        )
    raise MocapParseError(path, f'line {len(lines)}', "expected 'MOTION', got end of file")
