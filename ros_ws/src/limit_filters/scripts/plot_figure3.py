#!/usr/bin/env python3
"""A Figure-3-like plot of both limit filters (Pollard et al. 2002, Fig. 3).

Per joint: the retargeter's output ("IK output": ``retarget_core.retarget.retarget_motion`` of
one HDM05 trial, limits not applied), after joint-angle scaling (SPEC §2.2, local mode), after
velocity limiting (SPEC §2.3), and the joint's limits. Both filters run offline on all 20 DB
joints, as the pipeline does; three arm joints are drawn.

Usage::

    python ros_ws/src/limit_filters/scripts/plot_figure3.py [--out docs/figure3_limits.png]
        [--trial HDM_mm_elbowToKnee1RepsLelbowStart_019_120] [--joints L_SFE L_SAA L_EB]
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

_PACKAGE = Path(__file__).resolve().parents[1]
for _path in (
    _PACKAGE,
    _PACKAGE.parent / 'humanoid_description',
    _PACKAGE.parent / 'mocap_bridge',
    _PACKAGE.parent / 'puppet_graph',
    _PACKAGE.parent / 'retarget_core',
):
    if str(_path) not in sys.path:
        sys.path.insert(0, str(_path))

import matplotlib  # noqa: E402

matplotlib.use('Agg')

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

from limit_filters.joint_limit_scaling import scale_trajectory  # noqa: E402
from limit_filters.limits import VelocityOptions, load_robot_limits, reorder  # noqa: E402
from limit_filters.sample_input import hdm05_trials, project_root  # noqa: E402
from limit_filters.velocity_limiting import limit_trajectory_velocity  # noqa: E402

#: The trial drawn: the retargeted L_SAA and L_EB leave their ranges (elbow flexed past
#: 120°, arm raised past 100°) and all three joints exceed their speed limits.
TRIAL = 'HDM_mm_elbowToKnee1RepsLelbowStart_019_120'
JOINTS = ('L_SFE', 'L_SAA', 'L_EB')


def plot(out: Path, trial: str = TRIAL, joints: Sequence[str] = JOINTS) -> Path:
    """Draw the figure for ``joints`` of HDM05 ``trial`` (file stem) into ``out`` (PNG)."""
    from mocap_bridge.readers import read_motion
    from retarget_core.retarget import retarget_motion

    robot = load_robot_limits()
    limits = robot.limits
    trials = {path.stem: path for path in hdm05_trials()}
    if trial not in trials:
        raise SystemExit(f'--trial: no HDM05 trial {trial!r} in data/mocap/hdm05/amc')
    motion = read_motion(trials[trial])
    result = retarget_motion(motion)
    q = reorder(result.q, result.names, limits.names)
    t = np.arange(q.shape[0]) / motion.rate_hz
    position, scaled = scale_trajectory(q, limits)
    options = VelocityOptions(k_s=dict(robot.k_s), rate_hz=motion.rate_hz)
    velocity, _ = limit_trajectory_velocity(position, limits, options)

    deg = np.degrees
    fig, axes = plt.subplots(len(joints), 1, figsize=(10, 3.0 * len(joints)), squeeze=False)
    for ax, joint in zip(axes[:, 0], joints, strict=True):
        j = limits.names.index(joint)
        lo, hi, vmax = limits.min_position[j], limits.max_position[j], limits.max_velocity[j]
        speed = np.abs(np.diff(q[:, j])) * motion.rate_hz
        ax.plot(t, deg(q[:, j]), color='0.6', lw=3.2, label='IK output')
        ax.plot(t, deg(position[:, j]), color='tab:blue', lw=1.4, label='after angle scaling')
        ax.plot(t, deg(velocity[:, j]), color='tab:red', lw=1.6, label='after velocity scaling')
        for bound in (lo, hi):
            ax.axhline(deg(bound), color='k', ls='--', lw=0.9)
        for a, b in scaled.bounds[j]:
            ax.axvspan(t[a], t[b], color='tab:blue', alpha=0.08, lw=0)
        ax.set_title(
            f'{joint}: limits {deg(lo):.0f}…{deg(hi):.0f}°, {deg(vmax):.0f}°/s; '
            f'IK output {deg(q[:, j].min()):.0f}…{deg(q[:, j].max()):.0f}°, '
            f'up to {deg(speed.max()):.0f}°/s',
            fontsize=9.5,
        )
        ax.set_ylabel('angle [°]')
        ax.set_xlim(t[0], t[-1])
        ax.grid(alpha=0.3)
    handles, _ = axes[0, 0].get_legend_handles_labels()
    handles += [
        Line2D([], [], color='k', ls='--', lw=0.9, label='joint limits'),
        Patch(color='tab:blue', alpha=0.15, lw=0, label='expanded segment (SPEC §2.2)'),
    ]
    fig.legend(
        handles=handles,
        loc='upper center',
        ncol=5,
        fontsize=8.5,
        frameon=False,
        bbox_to_anchor=(0.5, 0.935),
    )
    axes[-1, 0].set_xlabel('time [s]')
    fig.suptitle(
        'Joint-angle and velocity limits on the DB (cf. Pollard et al. 2002, Fig. 3)\n'
        f'input: retargeter output of HDM05 trial {trial} (120 Hz, limits not applied)',
        fontsize=10.5,
    )
    fig.tight_layout(rect=(0, 0, 1, 0.975))
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point: ``--out`` (default ``docs/figure3_limits.png`` of the checkout)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument('--out', type=Path, default=project_root() / 'docs' / 'figure3_limits.png')
    parser.add_argument('--trial', default=TRIAL, help='HDM05 trial (file stem)')
    parser.add_argument('--joints', nargs='+', default=list(JOINTS), help='DB joints drawn')
    args = parser.parse_args(argv)
    print(plot(args.out, args.trial, args.joints))
    return 0


if __name__ == '__main__':
    sys.exit(main())
