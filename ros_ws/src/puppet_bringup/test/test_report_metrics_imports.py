"""The SPEC §2.5 metrics (:mod:`puppet_bringup.report.metrics`) import neither matplotlib nor
MuJoCo (issue 15): the package's ``__init__`` loads the figure, filmstrip and page modules only
on first use, so importing the metrics alone stays light. Checked in a fresh interpreter."""

from __future__ import annotations

import subprocess
import sys

CHECK = (
    'import sys, puppet_bringup.report.metrics; '
    "heavy = sorted(m for m in sys.modules if m.startswith(('matplotlib', 'mujoco'))); "
    'assert not heavy, heavy'
)


def test_metrics_import_neither_matplotlib_nor_mujoco() -> None:
    result = subprocess.run(
        [sys.executable, '-c', CHECK], capture_output=True, text=True, timeout=120, check=False
    )
    assert result.returncode == 0, result.stderr


def test_package_names_resolve_lazily() -> None:
    """The lazy names (figures, page, comparison) are still importable from the package."""
    code = (
        'from puppet_bringup.report import make_report, write_comparison, render_robot; '
        'import puppet_bringup.report as r; '
        "assert callable(make_report) and callable(r.plot_rms) and 'make_report' in dir(r)"
    )
    result = subprocess.run(
        [sys.executable, '-c', code], capture_output=True, text=True, timeout=120, check=False
    )
    assert result.returncode == 0, result.stderr
