"""One root error per package (issue 15, item 5): every exception class a package defines
derives from the first class of its ``errors.py``, so a caller catches one type per package.

Control flow that is not an error (``BaseException`` only, e.g. ``run_trials``' signal) and
warnings are not errors.
"""

from __future__ import annotations

import ast
import importlib
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / 'ros_ws' / 'src'
PACKAGES = sorted(p.parent.name for p in SRC.glob('*/package.xml'))


def root_error(package: str) -> type[Exception]:
    """The first class of ``<package>/errors.py``."""
    tree = ast.parse((SRC / package / package / 'errors.py').read_text())
    first = next(node.name for node in tree.body if isinstance(node, ast.ClassDef))
    root: type[Exception] = getattr(importlib.import_module(f'{package}.errors'), first)
    return root


def defined_exceptions(package: str) -> list[type[BaseException]]:
    """Every exception class defined at module level in the package's modules."""
    found = []
    for path in sorted((SRC / package / package).rglob('*.py')):
        tree = ast.parse(path.read_text())
        classes = [node.name for node in tree.body if isinstance(node, ast.ClassDef)]
        if not classes:
            continue
        parts = path.relative_to(SRC / package).with_suffix('').parts
        module_name = '.'.join(parts[:-1] if parts[-1] == '__init__' else parts)
        module = importlib.import_module(module_name)
        for name in classes:
            cls = getattr(module, name)
            if isinstance(cls, type) and issubclass(cls, BaseException):
                found.append(cls)
    return found


@pytest.mark.parametrize('package', PACKAGES)
def test_every_error_of_a_package_derives_from_its_root(package: str) -> None:
    root = root_error(package)
    errors = [
        cls
        for cls in defined_exceptions(package)
        if issubclass(cls, Exception) and not issubclass(cls, Warning)
    ]
    assert root in errors
    stray = [cls.__qualname__ for cls in errors if not issubclass(cls, root)]
    assert not stray, f'{package}: not under {root.__name__}: {stray}'
