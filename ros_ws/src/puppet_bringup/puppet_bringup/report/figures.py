"""The report's matplotlib figures: the error matrix (Figure 7), the stages with the joint
limits (Figure 3), desired vs executed (Figure 4) and RMS per iteration.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle

from humanoid_description.files import DEFAULT_ROBOT
from tracking_learner.assessment import rms_error

from .bags import TrialRun
from .common import _offscreen_gl
from .metrics import counts_sentence

#: Filmstrip: one picture every this many seconds; robot picture size [px].


# --- figures ----------------------------------------------------------------------------------
def _save(fig: Figure, path: Path) -> Path:
    FigureCanvasAgg(fig)
    fig.savefig(path, dpi=100)
    return path


def _safe_name(label: str) -> str:
    return re.sub(r'[^A-Za-z0-9_.-]+', '_', label) or 'trial'


def plot_error_matrix(summary: Mapping[str, Any], path: Path) -> Path:
    """Heatmap of the error matrix with its numbers (the paper's Figure 7)."""
    e = np.asarray(summary['matrix'], dtype=np.float64)
    names = list(summary['short_labels'])
    n = len(names)
    size = max(4.0, 0.75 * n + 2.5)
    fig = Figure(figsize=(size + 1.2, size))
    ax = fig.add_subplot()
    image = ax.imshow(e, cmap='Greys', vmin=0.0, vmax=max(float(e.max()), 1e-12))
    fig.colorbar(image, ax=ax, label='tenths of rad²')
    threshold = 0.5 * float(e.max())
    for a in range(n):
        for b in range(n):
            ax.text(
                b,
                a,
                f'{e[a, b]:.2f}',
                ha='center',
                va='center',
                fontsize=9 if n <= 8 else 7,
                color='white' if e[a, b] > threshold else 'black',
                fontweight='bold' if a == b else 'normal',
            )
        best = int(np.argmin(e[a]))
        ax.add_patch(Rectangle((best - 0.5, a - 0.5), 1, 1, fill=False, ec='tab:red', lw=2))
    ax.set_xticks(range(n), names, rotation=45, ha='right')
    ax.set_yticks(range(n), names)
    ax.set_xlabel('robot: executed (/db), last iteration of trial b')
    ax.set_ylabel('human: IK output (/retarget) of trial a')
    ax.set_title(
        f'E[a, b], align={summary["align"]} (red: row minimum)\n'
        + '\n'.join(counts_sentence(summary).split(' | ')),
        fontsize=9,
    )
    fig.tight_layout()
    return _save(fig, path)


def _limits(robot: str = DEFAULT_ROBOT) -> dict[str, tuple[float, float]]:
    _offscreen_gl()
    from humanoid_description.files import description_path
    from humanoid_description.limits import load_limits

    return {
        name: (limit.min_position, limit.max_position)
        for name, limit in load_limits(description_path(robot)).items()
        if limit.has_position_limits
    }


def plot_stages(
    trial: TrialRun, path: Path, joints: Sequence[str], robot: str = DEFAULT_ROBOT
) -> Path:
    """Per joint: IK output, after angle scaling, after velocity scaling, limits (Figure 3);
    of ``joints`` (the robot YAML's ``report_joints``), those the trial has."""
    names = [j for j in joints if j in trial.joints]
    limits = _limits(robot)
    t = trial.t
    fig = Figure(figsize=(8.0, 2.2 * len(names) + 0.8))
    axes = fig.subplots(len(names), 1, sharex=True, squeeze=False)[:, 0]
    for ax, name in zip(axes, names, strict=True):
        c = trial.joints.index(name)
        ax.plot(t, trial.retarget[:, c], color='tab:gray', lw=2.5, label='IK output (/retarget)')
        ax.plot(t, trial.limited[:, c], color='tab:blue', lw=1.5, label='after angle scaling')
        ax.plot(t, trial.command[:, c], 'k--', lw=1.2, label='after velocity scaling')
        if name in limits:
            for value in limits[name]:
                ax.axhline(value, color='tab:red', lw=1, ls=':')
        ax.set_ylabel(f'{name} [rad]')
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8, loc='best')
    axes[0].set_title(
        f'{trial.label}, iteration {trial.iteration} (red: joint limits)', fontsize=9
    )
    axes[-1].set_xlabel('time [s]')
    fig.tight_layout()
    return _save(fig, path)


def plot_tracking(iterations: Sequence[TrialRun], path: Path, joints: Sequence[str]) -> Path:
    """Desired vs executed in the first and the last iteration (Figure 4), of ``joints`` (the
    robot YAML's ``report_joints``) those the trials have."""
    shown = [iterations[0]] if len(iterations) == 1 else [iterations[0], iterations[-1]]
    names = [j for j in joints if j in shown[0].joints]
    fig = Figure(figsize=(5.0 * len(shown) + 0.5, 2.2 * len(names) + 0.8))
    axes = fig.subplots(len(names), len(shown), sharex=True, sharey='row', squeeze=False)
    for col, trial in enumerate(shown):
        t = trial.t
        for row, name in enumerate(names):
            ax = axes[row, col]
            c = trial.joints.index(name)
            ax.plot(t, trial.command[:, c], 'k--', lw=1.2, label='desired (command)')
            ax.plot(t, trial.executed[:, c], color='tab:orange', lw=1.5, label='executed (/db)')
            ax.grid(alpha=0.3)
            if col == 0:
                ax.set_ylabel(f'{name} [rad]')
            if row == 0:
                rms = rms_error(trial.command, trial.executed)
                ax.set_title(f'iteration {trial.iteration} (rms {rms:.4f} rad)', fontsize=9)
        axes[-1, col].set_xlabel('time [s]')
    axes[0, 0].legend(fontsize=8, loc='best')
    fig.suptitle(shown[0].label, fontsize=9)
    fig.tight_layout()
    return _save(fig, path)


def plot_rms(summary: Mapping[str, Any], path: Path) -> Path:
    """RMS tracking error per iteration, one line per trial (all joints; the eight)."""
    many = len(summary['labels']) > 12  # the legend goes beside the axes, in columns
    columns = math.ceil(len(summary['labels']) / 22) if many else 1
    fig = Figure(figsize=(10.0 + 1.4 * columns if many else 10.0, 4.0))
    axes = fig.subplots(1, 2, sharey=True)
    for ax, key, title in (
        (axes[0], 'rms_rad', 'all joints'),
        (axes[1], 'rms_rad_eight', 'the eight assessment joints'),
    ):
        for label, short in zip(summary['labels'], summary['short_labels'], strict=True):
            ax.plot(summary['iterations'][label], summary[key][label], 'o-', label=short)
        ax.set_xlabel('iteration')
        ax.set_title(f'RMS command − executed, {title}', fontsize=9)
        ax.set_yscale('log')
        ax.grid(alpha=0.3, which='both')
        ax.xaxis.get_major_locator().set_params(integer=True)
    axes[0].set_ylabel('RMS [rad]')
    if many:
        handles, names = axes[1].get_legend_handles_labels()
        fig.legend(handles, names, fontsize=6, ncols=columns, loc='center right')
        fig.tight_layout(rect=(0.0, 0.0, 10.0 / (10.0 + 1.4 * columns), 1.0))
    else:
        axes[1].legend(fontsize=8)
        fig.tight_layout()
    return _save(fig, path)
