#!/usr/bin/env python3
"""A Figure-3-like plot of both limit filters (Pollard et al. 2002, Fig. 3).

Per joint: the input ("IK output"), after joint-angle scaling (SPEC §2.2, local mode), after
velocity limiting (SPEC §2.3), and the joint's limits. Until the retargeter lands the input
is HDM05 *human* joint angles (humerus and radius Euler channels, see
``limit_filters.sample_input``) applied to the DB's L_SFE, L_SAA and L_EB limits — they exceed
the DB's ranges and speeds as a performer's arms do.

Usage::

    python ros_ws/src/limit_filters/scripts/plot_figure3.py [--out docs/figure3_limits.png]
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

_PACKAGE = Path(__file__).resolve().parents[1]
for _path in (_PACKAGE, _PACKAGE.parent / 'db_sim_robot', _PACKAGE.parent / 'mocap_bridge'):
    if str(_path) not in sys.path:
        sys.path.insert(0, str(_path))

import matplotlib  # noqa: E402

matplotlib.use('Agg')

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from limit_filters.joint_limit_scaling import scale_trajectory  # noqa: E402
from limit_filters.limits import VelocityOptions, load_robot_limits  # noqa: E402
from limit_filters.sample_input import (  # noqa: E402
    HDM05_CHANNELS,
    hdm05_joint_trajectories,
    hdm05_trials,
    project_root,
)
from limit_filters.velocity_limiting import limit_trajectory_velocity  # noqa: E402

#: (DB joint, HDM05 trial) per panel: trials where that channel leaves the joint's range.
PANELS = (
    ('L_SFE', 'HDM_bk_throwBasketball_004_120.amc'),
    ('L_SAA', 'HDM_tr_throwBasketball_013_120.amc'),
    ('L_EB', 'HDM_dg_elbowToKnee1RepsLelbowStart_014_120.amc'),
)


def plot(out: Path, panels: Sequence[tuple[str, str]] = PANELS) -> Path:
    """Draw the figure into ``out`` (PNG) and return its path."""
    robot = load_robot_limits()
    trials = {path.name: path for path in hdm05_trials()}
    fig, axes = plt.subplots(len(panels), 1, figsize=(10, 3.1 * len(panels)), squeeze=False)
    for ax, (joint, trial) in zip(axes[:, 0], panels, strict=True):
        limits = robot.limits.select([joint])
        names, t, q = hdm05_joint_trajectories(trials[trial], robot.limits, [joint])
        position, scaled = scale_trajectory(q, limits)
        options = VelocityOptions(k_s={joint: robot.k_s[joint]}, rate_hz=1.0 / (t[1] - t[0]))
        velocity, _ = limit_trajectory_velocity(position, limits, options)
        deg = np.degrees
        ax.plot(t, deg(q[:, 0]), color='0.55', lw=1.2, label='input (IK output)')
        ax.plot(t, deg(position[:, 0]), color='tab:blue', lw=1.4, label='after angle scaling')
        ax.plot(t, deg(velocity[:, 0]), color='tab:red', lw=1.6, label='after velocity scaling')
        for bound in (limits.min_position[0], limits.max_position[0]):
            ax.axhline(deg(bound), color='k', ls='--', lw=0.9)
        for a, b in scaled.bounds[0]:
            ax.axvspan(t[a], t[b], color='tab:blue', alpha=0.07, lw=0)
        vmax = deg(limits.max_velocity[0])
        ax.set_title(
            f'{joint} ← {HDM05_CHANNELS[joint]} of {trial.removesuffix(".amc")}  '
            f'(limits {deg(limits.min_position[0]):.0f}…{deg(limits.max_position[0]):.0f}°, '
            f'{vmax:.0f}°/s)',
            fontsize=9.5,
        )
        ax.set_ylabel('angle [°]')
        ax.grid(alpha=0.3)
    axes[0, 0].legend(loc='lower left', fontsize=8.5, ncol=3, framealpha=0.9)
    axes[-1, 0].set_xlabel('time [s]')
    fig.suptitle(
        'Joint-angle and velocity limits on the DB (cf. Pollard et al. 2002, Fig. 3)\n'
        'test input: HDM05 human joint angles, used until the retargeter lands; dashed: limits; '
        'shaded: expanded segments',
        fontsize=10.5,
    )
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point: ``--out`` (default ``docs/figure3_limits.png`` of the checkout)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument('--out', type=Path, default=project_root() / 'docs' / 'figure3_limits.png')
    args = parser.parse_args(argv)
    print(plot(args.out))
    return 0


if __name__ == '__main__':
    sys.exit(main())
