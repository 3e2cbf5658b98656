"""SPEC §2.5 on real captures, offline: does each performer's style survive the robot?

The ten HDM05 ``elbowToKnee1RepsLelbowStart`` trials (5 performers × 2 takes) are limited and
executed on the simulated DB with two learning iterations (``offline.learn``); the error
matrix of the human (mapped, not limited) against the executed robot must have its diagonal
smallest in every row (the paper: 14 of 14). Measured here: 10 of 10, and the same
performer's other take nearest in 8 of 10 (the paper: 11 of 14). (On
``rotateArmsBothBackward1Reps`` — arm circles, which the DB's shoulders, stopping near 100°,
cannot make — only 4 of 10: docs/assessment.md.)
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from db_sim_robot.simulation import DBSimulation
from puppet_bringup.offline import learn
from puppet_bringup.report import error_matrix, performer_of, row_counts
from puppet_bringup.trial_pipeline import limited_trial
from tracking_learner.learning_params import learning_options

ROOT = Path(__file__).resolve().parents[4]
TRIALS = sorted((ROOT / 'data/mocap/hdm05/amc/elbowToKnee1RepsLelbowStart').glob('*.amc'))
EIGHT = ('L_SFE', 'L_SAA', 'L_HR', 'L_EB', 'R_SFE', 'R_SAA', 'R_HR', 'R_EB')


def test_each_performers_style_survives_the_robot() -> None:
    assert len(TRIALS) == 10
    humans, robots = [], []
    sim = None
    for path in TRIALS:
        trial = limited_trial(path)
        sim = sim or DBSimulation(trial.names)
        executed = learn(trial, 3, learning_options(), sim=sim)[-1].position
        columns = [trial.names.index(j) for j in EIGHT]
        humans.append(trial.q_ik[:, columns])
        robots.append(executed[:, columns])
    matrix = error_matrix(humans, robots)
    counts = row_counts(matrix, [performer_of(p.stem) for p in TRIALS])
    assert counts.diagonal_smallest_rows == 10, np.round(matrix, 2)
    assert counts.same_performer_nearest_rows >= 7, counts
