"""A robot is data: no core module names a robot's joints or links (issue 16).

Every joint and link name of every robot humanoid_description ships (the DB, the G1, the H1) is
looked for in the code of every package module — its names and string literals, docstrings and
comments aside (they may give an example) — outside the tests and scripts. A robot's names
belong in its own files: its URDF, its robot YAML, its robot map. The role vocabulary the maps
share (``pelvis``, ``thorax``, ``head``) and the skeleton maps' torso triangle (the H1's torso
joint is ``torso``) are not a robot's names.
"""

from __future__ import annotations

import ast
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from humanoid_description.files import description_path, robot_names
from humanoid_description.limits import load_limits

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / 'ros_ws' / 'src'
#: Words a robot's link or joint may share with the roles every robot map and skeleton map uses.
ROLES = frozenset({'pelvis', 'thorax', 'head', 'torso'})
#: Modules allowed a robot's names, and why.
ALLOWED = {
    # the DB's channel map for the filters' tests, benchmark and Figure 3 (HDM05 channel →
    # DB joint): test input, not a stage of the graph
    SRC / 'limit_filters' / 'limit_filters' / 'sample_input.py',
}


def _robot_words(robot: str) -> set[str]:
    urdf = description_path(robot)
    links = {link.get('name', '') for link in ET.parse(urdf).getroot().iter('link')}
    return (set(load_limits(urdf)) | links) - ROLES


def core_modules() -> list[Path]:
    return sorted(
        path
        for path in SRC.glob('*/*/**/*.py')
        if 'test' not in path.relative_to(SRC).parts[1:] and path.parts[-2] != 'scripts'
    )


def code_words(path: Path) -> set[str]:
    """The identifiers and the words of the string literals of a module, docstrings aside."""
    tree = ast.parse(path.read_text(encoding='utf-8'))
    docstrings = {
        id(node.body[0].value)
        for node in ast.walk(tree)
        if isinstance(node, ast.Module | ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef)
        and node.body
        and isinstance(node.body[0], ast.Expr)
        and isinstance(node.body[0].value, ast.Constant)
    }
    words: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Name):
            words.add(node.id)
        elif isinstance(node, ast.Constant) and isinstance(node.value, str):
            if id(node) not in docstrings:
                words.update(re.findall(r'\w+', node.value))
    return words


def test_the_modules_are_found() -> None:
    modules = core_modules()
    assert len(modules) > 100
    assert SRC / 'retarget_core' / 'retarget_core' / 'robot.py' in modules
    assert not any('test' in p.parts[-2] for p in modules)


@pytest.mark.parametrize('robot', robot_names())
def test_no_core_module_names_a_robot(robot: str) -> None:
    names = _robot_words(robot)
    assert len(names) >= 17, names
    found = {
        str(path.relative_to(SRC)): sorted(names & code_words(path))
        for path in core_modules()
        if path not in ALLOWED
    }
    offenders = {module: words for module, words in found.items() if words}
    assert not offenders, offenders


def test_the_check_catches_a_name() -> None:
    """The check sees a DB joint in code, not in a docstring."""
    tree = 'def f():\n    """L_SFE is the shoulder."""\n    return q["L_SAA"]\n'
    path = ROOT / 'out' / 'robot_names_probe.py'
    path.parent.mkdir(exist_ok=True)
    path.write_text(tree, encoding='utf-8')
    try:
        assert code_words(path) & _robot_words('db') == {'L_SAA'}
    finally:
        path.unlink()
