"""The README stays a one-minute read, and every relative link in the docs lands somewhere.

Checked: ``README.md`` is at most 12 KiB and names both commands (``make demo``, ``make test``);
every relative markdown link in ``README.md``, ``docs/*.md`` and ``ros_ws/src/*/README.md``
resolves to an existing file, and a ``#anchor`` to a heading of that file, by GitHub's rule
(lowercase, spaces to ``-``, punctuation dropped except ``-`` and ``_``, a repeated heading
gets ``-1``, ``-2``, …). Links inside code (fenced blocks, inline spans) are not links.
"""

from __future__ import annotations

import re
import unicodedata
from pathlib import Path
from urllib.parse import unquote

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / 'README.md'
README_MAX_BYTES = 12 * 1024
DOCUMENTS = sorted(
    [README, *(ROOT / 'docs').glob('*.md'), *(ROOT / 'ros_ws' / 'src').glob('*/README.md')]
)

FENCE = re.compile(r'^ {0,3}(`{3,}|~{3,})')
INLINE_CODE = re.compile(r'(`+)(?:(?!\1).)+?\1', re.DOTALL)
LINK = re.compile(r'!?\[(?:[^\[\]]|\[[^\]]*\])*\]\(\s*<?([^)\s>]+)>?(?:\s+"[^"]*")?\s*\)')
HEADING = re.compile(r'^ {0,3}(#{1,6})\s+(.*?)\s*#*\s*$')
EXTERNAL = re.compile(r'^[a-zA-Z][a-zA-Z0-9+.-]*:')  # http:, https:, mailto: …


def prose_lines(text: str) -> list[str]:
    """The lines outside fenced code blocks."""
    out, fence = [], ''
    for line in text.splitlines():
        match = FENCE.match(line)
        if fence:
            if match and match.group(1)[0] == fence[0] and len(match.group(1)) >= len(fence):
                fence = ''
        elif match:
            fence = match.group(1)
        else:
            out.append(line)
    return out


def anchor(heading: str) -> str:
    """GitHub's anchor for a heading's text."""
    text = re.sub(r'!?\[([^\]]*)\]\([^)]*\)', r'\1', heading)  # a link keeps its text
    kept = []
    for char in text.lower():
        category = unicodedata.category(char)
        if char in ' -_' or category[0] in 'LNM' or category == 'Pc':
            kept.append('-' if char == ' ' else char)
    return ''.join(kept)


def anchors(path: Path) -> set[str]:
    found: set[str] = set()
    seen: dict[str, int] = {}
    for line in prose_lines(path.read_text()):
        match = HEADING.match(line)
        if match:
            base = anchor(match.group(2))
            count = seen.get(base, 0)
            seen[base] = count + 1
            found.add(base if count == 0 else f'{base}-{count}')
    return found


def links(path: Path) -> list[str]:
    """Link targets, paragraph by paragraph (a link's text or a code span may wrap a line)."""
    targets = []
    for paragraph in re.split(r'\n\s*\n', '\n'.join(prose_lines(path.read_text()))):
        targets += LINK.findall(INLINE_CODE.sub('', paragraph))
    return targets


def test_anchor_rule() -> None:
    assert anchor('The live path: one latency budget') == 'the-live-path-one-latency-budget'
    assert anchor('Does the style survive the robot?') == 'does-the-style-survive-the-robot'
    assert (
        anchor('Figures (`bench/bench_limits.py`, 2-core VM, Python 3.11)')
        == 'figures-benchbench_limitspy-2-core-vm-python-311'
    )
    assert anchor('Decisions on the cases SPEC §2.2 leaves open') == (
        'decisions-on-the-cases-spec-22-leaves-open'
    )


def test_readme_is_short() -> None:
    size = len(README.read_bytes())
    assert size <= README_MAX_BYTES, f'README.md is {size} bytes, at most {README_MAX_BYTES}'


def test_readme_names_both_commands() -> None:
    text = README.read_text()
    for command in ('make demo', 'make test'):
        assert command in text, f'README.md does not name `{command}`'


@pytest.mark.parametrize('document', DOCUMENTS, ids=lambda p: str(p.relative_to(ROOT)))
def test_relative_links_resolve(document: Path) -> None:
    broken = []
    for target in links(document):
        if EXTERNAL.match(target):
            continue
        path_part, _, fragment = target.partition('#')
        path = (document.parent / unquote(path_part)).resolve() if path_part else document
        if not path.exists():
            broken.append(f'{target}: no file {path}')
        elif fragment and path.is_file() and path.suffix == '.md':
            if unquote(fragment).lower() not in anchors(path):
                broken.append(f'{target}: no heading with anchor #{fragment} in {path.name}')
    assert not broken, f'{document.relative_to(ROOT)}:\n' + '\n'.join(broken)


def test_every_document_is_checked() -> None:
    names = {str(p.relative_to(ROOT)) for p in DOCUMENTS}
    assert 'README.md' in names and any(n.startswith('docs/') for n in names)
    assert sum(n.startswith('ros_ws/src/') for n in names) >= 1
