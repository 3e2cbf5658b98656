"""No module over ~600 lines (issue 15: a module is one idea; a long file is a folder to split).

Every module of every package under ``ros_ws/src`` is held to the limit (tests, benchmarks and
scripts are not: a test file is a list of cases).
"""

from __future__ import annotations

from pathlib import Path

import pytest

#: The workspace's ``ros_ws/src``.
SRC = Path(__file__).resolve().parents[1] / 'ros_ws' / 'src'
#: Longest module allowed [lines].
MAX_LINES = 600


def _modules() -> list[Path]:
    """Every ``.py`` of every package's Python package (``ros_ws/src/<p>/<p>/``), any depth."""
    packages = [xml.parent / xml.parent.name for xml in SRC.glob('*/package.xml')]
    return sorted(p for package in packages for p in package.rglob('*.py'))


def test_every_package_is_checked() -> None:
    checked = {p.relative_to(SRC).parts[0] for p in _modules()}
    assert checked == {xml.parent.name for xml in SRC.glob('*/package.xml')}
    assert len(checked) >= 8


@pytest.mark.parametrize('module', _modules(), ids=lambda p: str(p.relative_to(SRC)))
def test_module_is_at_most_max_lines(module: Path) -> None:
    with module.open(encoding='utf-8') as text:
        count = sum(1 for _ in text)
    assert count <= MAX_LINES, (
        f'{module.relative_to(SRC)}: {count} lines; at most {MAX_LINES} (split it along its '
        'sections into a package)'
    )
