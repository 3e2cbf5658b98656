"""How well could any limiter do? The error matrix with every robot trial replaced by the best
trajectory the robot's limits allow (``--robot``: the DB by default).

For each trial (a set of takes of the same motion, offline: retargeting with the shipped
defaults, no ROS), each of the eight assessed joints gets
:func:`tracking_learner.assessment.best_feasible` — the trajectory inside its position,
speed and acceleration limits, from rest, nearest to the performer's mapped motion. The
error matrix of SPEC §2.5 over those "best robots" bounds what the real pipeline (joint-limit
scaling, velocity limiting, tracking) can reach: if even the best robot trial of a take is
not nearest its own performer, no choice of filters makes that row's diagonal smallest.
Printed: the counts for the pipeline's own commands (``limits/velocity``, as limited
offline), for the best feasible robots, and for those of a robot ``--speed`` times as fast
(speed limits × speed, acceleration limits × speed²: the same paths in 1/speed of the time).

    python scripts/feasible_bound.py 'data/mocap/hdm05/amc/rotateArmsBothBackward1Reps/*.amc'

Importable (``scripts/demo.py`` uses it): :func:`feasible_bound` returns the same numbers.
"""

from __future__ import annotations

import argparse
import glob
import sys
from collections.abc import Sequence
from typing import Any

import numpy as np

from humanoid_description.files import DEFAULT_ROBOT, robot_files, robot_names
from limit_filters.limits import load_robot_limits
from puppet_bringup.report import (
    Align,
    assessment_joints,
    error_matrix,
    performer_of,
    row_counts,
)
from puppet_bringup.trial_pipeline import LimitedTrial, limited_trial
from tracking_learner.assessment import best_feasible


def trial_files(patterns: Sequence[str]) -> list[str]:
    """The motion files of ``patterns`` (files or globs), sorted, each once."""
    return sorted({f for pattern in patterns for f in glob.glob(pattern) or [pattern]})


def feasible_bound(
    patterns: Sequence[str],
    speeds: Sequence[float] = (),
    align: Align = 'common',
    robot_name: str = DEFAULT_ROBOT,
) -> dict[str, Any]:
    """The bound's numbers for the trials of ``patterns`` (one motion set) on the robot
    named ``robot_name``.

    Returns a JSON-ready dict: ``labels``, ``performers``, ``joints``, ``align``, and per case
    — ``commands`` (the pipeline's offline commands), ``best`` (best feasible at the robot's
    limits) and ``best_x<speed>`` for each of ``speeds`` — a dict with ``matrix`` (tenths of
    rad², rows human, columns robot), ``rows``, ``diagonal_smallest_rows``,
    ``same_performer_nearest_rows``, ``rows_with_other_take`` and ``mean_diagonal``.
    """
    trials = [limited_trial(f, robot_name=robot_name) for f in trial_files(patterns)]
    labels = [t.source.stem for t in trials]
    performers = [performer_of(label) for label in labels]
    robot = load_robot_limits(*robot_files(robot_name))
    joints = assessment_joints(robot_name)

    def columns(trial: LimitedTrial) -> list[int]:
        return [trial.names.index(j) for j in joints]

    humans = [t.q_ik[:, columns(t)] for t in trials]

    def counts(robots: list[np.ndarray]) -> dict[str, Any]:
        matrix = error_matrix(humans, robots, align)
        c = row_counts(matrix, performers)
        return {
            'matrix': matrix.tolist(),
            'rows': len(labels),
            'diagonal_smallest_rows': c.diagonal_smallest_rows,
            'same_performer_nearest_rows': c.same_performer_nearest_rows,
            'rows_with_other_take': c.rows_with_other_take,
            'mean_diagonal': float(np.trace(matrix) / len(labels)),
        }

    def best(speed: float) -> list[np.ndarray]:
        robots = []
        for trial in trials:
            limits = robot.limits.select(list(trial.names))
            robots.append(
                np.stack(
                    [
                        best_feasible(
                            trial.q_ik[:, c],
                            float(limits.min_position[c]),
                            float(limits.max_position[c]),
                            speed * float(limits.max_velocity[c]) / trial.rate_hz,
                            max_accel=speed**2 * float(limits.acceleration[c]) / trial.rate_hz**2,
                        )
                        for c in columns(trial)
                    ],
                    axis=1,
                )
            )
        return robots

    result: dict[str, Any] = {
        'robot': robot_name,
        'labels': labels,
        'performers': performers,
        'joints': list(joints),
        'align': align,
        'commands': counts([t.q_desired[:, columns(t)] for t in trials]),
        'best': counts(best(1.0)),
    }
    for speed in speeds:
        result[f'best_x{speed:g}'] = counts(best(speed))
    return result


def counts_text(case: dict[str, Any]) -> str:
    """E.g. 'diagonal smallest 10/10, same performer nearest 9/10, mean diagonal 1.3'."""
    n = case['rows']
    return (
        f'diagonal smallest {case["diagonal_smallest_rows"]}/{n}, same performer nearest '
        f'{case["same_performer_nearest_rows"]}/{n}, mean diagonal {case["mean_diagonal"]:.1f}'
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('trials', nargs='+', help='motion files or globs (AMC/BVH/C3D)')
    parser.add_argument('--speed', type=float, nargs='*', default=[2.0, 3.0])
    parser.add_argument('--align', choices=('common', 'dtw'), default='common')
    parser.add_argument('--robot', choices=robot_names(), default=DEFAULT_ROBOT)
    args = parser.parse_args(argv)
    bound = feasible_bound(args.trials, args.speed, args.align, args.robot)
    print(
        f'{args.robot}: {len(bound["labels"])} trials, align {args.align}, joints '
        f'{", ".join(bound["joints"])}'
    )
    print(f'pipeline commands (offline limits):   {counts_text(bound["commands"])}')
    print(f'best feasible at the robot limits:    {counts_text(bound["best"])}')
    for speed in args.speed:
        print(
            f'best feasible, speed limits x{speed:g}:   {counts_text(bound[f"best_x{speed:g}"])}'
        )
    return 0


if __name__ == '__main__':
    sys.exit(main())
