"""No module over ~600 lines (issue 15: a module is one idea; a long file is a folder to split).

Only the folders in :data:`CHECKED_FOLDERS` are held to the limit for now; add a folder once
its modules are split, until the whole tree is covered.
"""

from __future__ import annotations

from pathlib import Path

import pytest

#: The workspace's ``ros_ws/src``.
SRC = Path(__file__).resolve().parents[2]
#: Longest module allowed [lines].
MAX_LINES = 600
#: Folders (relative to ``ros_ws/src``) whose ``.py`` modules, at any depth, are checked.
CHECKED_FOLDERS = (
    'puppet_graph/puppet_graph/bag',
    'mocap_bridge/mocap_bridge/c3d',
    'tracking_learner/tracking_learner/report',
    'humanoid_description/humanoid_description',
    'db_sim_robot/db_sim_robot',
)


def _modules() -> list[Path]:
    return sorted(p for folder in CHECKED_FOLDERS for p in (SRC / folder).rglob('*.py'))


def test_every_checked_folder_exists_and_has_modules() -> None:
    for folder in CHECKED_FOLDERS:
        assert any((SRC / folder).rglob('*.py')), f'{SRC / folder}: no .py modules'


@pytest.mark.parametrize('module', _modules(), ids=lambda p: str(p.relative_to(SRC)))
def test_module_is_at_most_max_lines(module: Path) -> None:
    with module.open(encoding='utf-8') as text:
        count = sum(1 for _ in text)
    assert count <= MAX_LINES, (
        f'{module.relative_to(SRC)}: {count} lines; at most {MAX_LINES} (split it along its '
        'sections into a package)'
    )
