"""How well could any limiter do? The error matrix with every robot trial replaced by the best
trajectory the robot's limits allow.

For each trial (a set of takes of the same motion, offline: retargeting with the shipped
defaults, no ROS), each of the eight assessed joints gets
:func:`tracking_learner.assessment.best_feasible` — the trajectory inside its position limits
and speed limit nearest to the performer's mapped motion. The error matrix of SPEC §2.5 over
those "best robots" bounds what the real pipeline (joint-limit scaling, velocity limiting,
tracking) can reach: if even the best robot trial of a take is not nearest its own performer,
no choice of filters makes that row's diagonal smallest. Printed: the counts for the
pipeline's own commands (``limits/velocity``, as limited offline), for the best feasible
robots, and for the best feasible robots with the speed limits scaled by ``--speed``.

    python scripts/feasible_bound.py 'data/mocap/hdm05/amc/rotateArmsBothBackward1Reps/*.amc'
"""

from __future__ import annotations

import argparse
import glob
import sys

import numpy as np

from limit_filters.limits import load_robot_limits
from tracking_learner.assessment import best_feasible
from tracking_learner.report import assessment_joints, error_matrix, performer_of, row_counts
from tracking_learner.trial_pipeline import LimitedTrial, limited_trial


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('trials', nargs='+', help='motion files or globs (AMC/BVH/C3D)')
    parser.add_argument('--speed', type=float, nargs='*', default=[2.0, 3.0])
    parser.add_argument('--align', choices=('common', 'dtw'), default='common')
    args = parser.parse_args(argv)
    files = sorted({f for pattern in args.trials for f in glob.glob(pattern) or [pattern]})
    trials = [limited_trial(f) for f in files]
    labels = [t.source.stem for t in trials]
    performers = [performer_of(label) for label in labels]
    robot = load_robot_limits()
    joints = assessment_joints()

    def columns(trial: LimitedTrial) -> list[int]:
        return [trial.names.index(j) for j in joints]

    def counts(robots: list[np.ndarray]) -> str:
        matrix = error_matrix(humans, robots, args.align)
        c = row_counts(matrix, performers)
        n = len(labels)
        return (
            f'diagonal smallest {c.diagonal_smallest_rows}/{n}, same performer nearest '
            f'{c.same_performer_nearest_rows}/{n}, mean diagonal {np.trace(matrix) / n:.1f}'
        )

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
                        )
                        for c in columns(trial)
                    ],
                    axis=1,
                )
            )
        return robots

    humans = [t.q_ik[:, columns(t)] for t in trials]
    commands = [t.q_desired[:, columns(t)] for t in trials]
    print(f'{len(labels)} trials, align {args.align}, joints {", ".join(joints)}')
    print(f'pipeline commands (offline limits):   {counts(commands)}')
    print(f'best feasible at the robot limits:    {counts(best(1.0))}')
    for speed in args.speed:
        print(f'best feasible, speed limits x{speed:g}:   {counts(best(speed))}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
