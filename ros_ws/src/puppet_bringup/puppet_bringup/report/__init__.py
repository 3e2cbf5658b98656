"""The report of a recorded run (SPEC §2.5): error matrix, tracking and the paper's figures.

No ROS here: a run is read from its bags alone — one rosbag2 folder per trial and iteration,
``<trial>_iter<k>``, in ``DIR/bags/`` or in ``DIR`` itself. In each bag the frames of every
stage are matched by ``header.stamp`` (a frame keeps its stamp through the graph) and joints by
name, never by index (:func:`read_trial`).

What is computed (:func:`summarize`):

- the error matrix ``E[a, b]`` (SPEC §2.5): the mean over frames of the sum over the eight
  assessment joints of ``(θ_human,a − θ_robot,b)²`` in tenths of rad², with human = the IK
  output (``/retarget``, mapped, not limited) of trial ``a`` and robot = what the simulated
  robot executed (``/db``) in trial ``b``'s last iteration. Trials of different length are
  compared over their first ``min(Na, Nb)`` frames (``align='common'``), or along the
  dynamic-time-warping path that minimizes the summed error (``align='dtw'``; the mean is
  then over the path's frame pairs);
- the row counts (:func:`row_counts`): rows whose diagonal entry is the strict minimum, and
  rows whose nearest off-diagonal entry is another take of the same performer (performers
  from the labels by a regex, :func:`performer_of`);
- tracking: RMS of command (``/limits/velocity``) − executed (``/db``) per trial and
  iteration, over all joints and over the eight, and the delay of the eight
  (:func:`tracking_learner.assessment.lag_ms`).

What is drawn (:func:`make_report`, PNG files next to ``summary.json`` and ``index.html`` in
``DIR/report/``): the error matrix (the paper's Figure 7), the IK output, the angle-scaled and
the velocity-scaled command with the joint limits (Figure 3), desired vs executed in the first
and last iteration (Figure 4), RMS per iteration, and a filmstrip every 0.33 s of the
performer's skeleton (forward kinematics of the performer URDF with Pinocchio) above the robot
at the executed pose (MuJoCo, rendered offscreen; Figure 6).

The package, one module per section: :mod:`.common` (types, :class:`ReportError`),
:mod:`.bags` (reading a run), :mod:`.metrics` (the §2.5 numbers; no matplotlib, no MuJoCo),
:mod:`.figures`, :mod:`.filmstrip`, :mod:`.page` (the run's page, :func:`make_report`) and
:mod:`.compare` (comparing runs). Every name of the former ``report.py`` is importable from here.

Importing a submodule runs this ``__init__`` first, so it imports only the light modules
(common, bags, metrics) eagerly; the names of the matplotlib/MuJoCo modules (figures,
filmstrip, page, compare) are resolved on first use by the module-level :func:`__getattr__`
(PEP 562), which imports their module then. ``import puppet_bringup.report.metrics`` thus
loads neither matplotlib nor MuJoCo; type checkers see the lazy names through the
``TYPE_CHECKING`` imports.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from .bags import _BAG_NAME as _BAG_NAME
from .bags import _JOINT_TOPICS as _JOINT_TOPICS
from .bags import _STRING_TOPICS as _STRING_TOPICS
from .bags import COMMAND as COMMAND
from .bags import EVENTS as EVENTS
from .bags import EXECUTED as EXECUTED
from .bags import FEEDFORWARD as FEEDFORWARD
from .bags import HUMAN as HUMAN
from .bags import HUMAN_DESCRIPTION as HUMAN_DESCRIPTION
from .bags import LIMITED as LIMITED
from .bags import REQUIRED_TOPICS as REQUIRED_TOPICS
from .bags import RETARGET as RETARGET
from .bags import ROBOT_DESCRIPTION as ROBOT_DESCRIPTION
from .bags import Run as Run
from .bags import TrialRun as TrialRun
from .bags import _bag_identity as _bag_identity
from .bags import _event as _event
from .bags import _is_bag as _is_bag
from .bags import _JointFrame as _JointFrame
from .bags import _rate_hz as _rate_hz
from .bags import _table as _table
from .bags import find_bags as find_bags
from .bags import load_run as load_run
from .bags import read_trial as read_trial
from .common import ALIGNS as ALIGNS
from .common import DEFAULT_PERFORMER_REGEX as DEFAULT_PERFORMER_REGEX
from .common import Align as Align
from .common import FloatArray as FloatArray
from .common import IntArray as IntArray
from .common import ReportError as ReportError
from .common import UInt8Array as UInt8Array
from .common import _offscreen_gl as _offscreen_gl
from .metrics import RowCounts as RowCounts
from .metrics import _finite as _finite
from .metrics import _frames as _frames
from .metrics import _lags as _lags
from .metrics import _performer_match as _performer_match
from .metrics import _squared_distances as _squared_distances
from .metrics import angle_difference as angle_difference
from .metrics import assessment_joints as assessment_joints
from .metrics import check_performer_regex as check_performer_regex
from .metrics import counts_sentence as counts_sentence
from .metrics import dtw_mean_cost as dtw_mean_cost
from .metrics import error_matrix as error_matrix
from .metrics import motion_of as motion_of
from .metrics import pair_error as pair_error
from .metrics import performer_of as performer_of
from .metrics import row_counts as row_counts
from .metrics import short_label as short_label
from .metrics import summarize as summarize
from .metrics import take_of as take_of

if TYPE_CHECKING:
    from .compare import _block as _block
    from .compare import _matrix_html as _matrix_html
    from .compare import _run_order as _run_order
    from .compare import compare_robots as compare_robots
    from .compare import compare_runs as compare_runs
    from .compare import comparison_table as comparison_table
    from .compare import matrix_table as matrix_table
    from .compare import motion_block as motion_block
    from .compare import plot_fidelity_vs_budget as plot_fidelity_vs_budget
    from .compare import robots_table as robots_table
    from .compare import write_comparison as write_comparison
    from .figures import _limits as _limits
    from .figures import _safe_name as _safe_name
    from .figures import _save as _save
    from .figures import plot_error_matrix as plot_error_matrix
    from .figures import plot_rms as plot_rms
    from .figures import plot_stages as plot_stages
    from .figures import plot_tracking as plot_tracking
    from .filmstrip import FILMSTRIP_COLUMNS as FILMSTRIP_COLUMNS
    from .filmstrip import FILMSTRIP_PERIOD_S as FILMSTRIP_PERIOD_S
    from .filmstrip import RENDER_HEIGHT as RENDER_HEIGHT
    from .filmstrip import RENDER_WIDTH as RENDER_WIDTH
    from .filmstrip import _mirror_names as _mirror_names
    from .filmstrip import filmstrip_frames as filmstrip_frames
    from .filmstrip import plot_filmstrip as plot_filmstrip
    from .filmstrip import render_robot as render_robot
    from .filmstrip import skeleton_segments as skeleton_segments
    from .page import Report as Report
    from .page import _fmt as _fmt
    from .page import _non_finite as _non_finite
    from .page import make_report as make_report
    from .page import write_html as write_html

#: Name -> submodule, for the names imported on first use (their modules load matplotlib).
_LAZY = {
    '_save': 'figures',
    '_safe_name': 'figures',
    'plot_error_matrix': 'figures',
    '_limits': 'figures',
    'plot_stages': 'figures',
    'plot_tracking': 'figures',
    'plot_rms': 'figures',
    'FILMSTRIP_PERIOD_S': 'filmstrip',
    'FILMSTRIP_COLUMNS': 'filmstrip',
    'RENDER_WIDTH': 'filmstrip',
    'RENDER_HEIGHT': 'filmstrip',
    '_mirror_names': 'filmstrip',
    'skeleton_segments': 'filmstrip',
    'render_robot': 'filmstrip',
    'filmstrip_frames': 'filmstrip',
    'plot_filmstrip': 'filmstrip',
    '_fmt': 'page',
    'write_html': 'page',
    'Report': 'page',
    '_non_finite': 'page',
    'make_report': 'page',
    'motion_block': 'compare',
    '_block': 'compare',
    'compare_runs': 'compare',
    'compare_robots': 'compare',
    'robots_table': 'compare',
    'comparison_table': 'compare',
    '_run_order': 'compare',
    'plot_fidelity_vs_budget': 'compare',
    'matrix_table': 'compare',
    '_matrix_html': 'compare',
    'write_comparison': 'compare',
}


def __getattr__(name: str) -> Any:
    """Import the submodule that holds ``name`` (a lazy name) and return ``name`` from it."""
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f'module {__name__!r} has no attribute {name!r}')
    value = getattr(importlib.import_module(f'.{module}', __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *_LAZY})
