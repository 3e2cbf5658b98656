"""One topic table (issue 15): no module but ``puppet_graph.topics`` spells a graph topic.

Every node, the recorder, the orchestrator, the launch files, the report and the benchmarks
take the names from :mod:`puppet_graph.topics`; a second spelling is a rename waiting to go
wrong. Docstrings may name topics (they are text for a reader); any other string constant
equal to a topic name, relative or absolute, fails here. Tests may spell names: a test that
checks a node against the literal name catches a wrong table.
"""

from __future__ import annotations

import ast
from pathlib import Path

from puppet_graph import topics

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / 'ros_ws' / 'src'
TABLE = SRC / 'puppet_graph' / 'puppet_graph' / 'topics.py'
NAMES = {
    value
    for name, value in vars(topics).items()
    if name.isupper() and isinstance(value, str) and '/msg/' not in value
}


def _modules() -> list[Path]:
    packages = [p.parent / p.parent.name for p in SRC.glob('*/package.xml')]
    found = [f for pkg in packages for f in pkg.rglob('*.py')]
    found += [f for p in SRC.glob('*/launch') for f in p.rglob('*.py')]
    found += list((ROOT / 'bench').rglob('*.py')) + list((ROOT / 'scripts').rglob('*.py'))
    return sorted(f for f in found if f != TABLE)


def _docstrings(tree: ast.AST) -> set[int]:
    """ids of the constants that are docstrings (or bare string statements)."""
    return {
        id(node.value)
        for node in ast.walk(tree)
        if isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant)
    }


def spelled_topics(path: Path, root: Path = ROOT) -> list[str]:
    """``file:line: name`` for every string constant in ``path`` that is a topic's name."""
    tree = ast.parse(path.read_text(encoding='utf-8'))
    skip = _docstrings(tree)
    return [
        f'{path.relative_to(root)}:{node.lineno}: {node.value!r}'
        for node in ast.walk(tree)
        if isinstance(node, ast.Constant)
        and isinstance(node.value, str)
        and id(node) not in skip
        and node.value.strip('/') in NAMES
    ]


def test_the_table_names_every_stream_once() -> None:
    assert len(NAMES) == 13  # the graph's 11 and the recorder's /tf, /tf_static
    assert set(topics.STAGE_STREAMS) <= set(topics.GRAPH_TOPICS)
    assert topics.LATCHED_TOPICS <= set(topics.GRAPH_TOPICS)
    assert topics.in_bag(topics.ROBOT_STATE) == '/db/joint_states'


def test_no_module_spells_a_topic_name() -> None:
    found = [hit for path in _modules() for hit in spelled_topics(path)]
    assert not found, 'use puppet_graph.topics:\n' + '\n'.join(found)


def test_the_check_finds_a_spelled_name(tmp_path: Path) -> None:
    module = tmp_path / 'probe.py'
    module.write_text('"""Names db/joint_states."""\nTOPIC = "/db/joint_states"\nX = "db"\n')
    assert spelled_topics(module, tmp_path) == ["probe.py:2: '/db/joint_states'"]
