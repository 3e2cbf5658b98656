"""The issue's bar on every HDM05 trial the project carries: offline learning on the simulated
DB, with the shipped learning parameters (``config/learner.yaml``).

Each trial is retargeted and limited as the graph does (``trial_pipeline``) and executed five
times in lockstep (``offline.learn``), the first time without feedforward. Measured on the
40 trials (rms over all 20 joints, [rad]; since the commands start from rest, issue 16):

- without feedforward rms 0.037-0.063 (median 0.051);
- rms[1] / rms[0] 0.172-0.326 (median 0.228), rms[2] / rms[0] 0.080-0.173 (median 0.108;
  the worst is dg_rotateArmsBothBackward1Reps_010), rms[4] / rms[0] 0.046-0.139 (median
  0.069);
- after iteration 2 the error does not grow beyond it: max(rms[2:]) == rms[2] on every trial;
  the largest rms[k + 1] / rms[k], k >= 1, is 1.00997 (tr_rotateArmsBothBackward1Reps_014,
  iteration 4 against 3, at 0.007 rad: inside the test's 1 %, with little to spare);
- the lag of iteration 0 (median over the eight assessment joints, ``assessment.lag_ms``):
  3.2-38.7 ms, median 16.7 ms; above 10 ms on 39 trials, the lowest of them 10.7 ms
  (bk_grabHighR_006). The exception, dg_elbowToKnee1RepsLelbowStart_014 (1 s long), lags
  3.2 ms: five of its eight joints show no delay, by the correlation peak and by the shift that
  best aligns them alike (the servo's error there is sag, not lag); it is marked xfail, strict.
- the paper's rule alone (``LearningOptions()``) fails the 1/3 bar on all 40 trials:
  rms[2] / rms[0] 0.53-1.26 (median 0.96), above 1 (worse than no learning) on 16 of them.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from db_sim_robot.simulation import DBSimulation
from humanoid_description.robot_yaml import load_robot_config
from limit_filters.sample_input import hdm05_trials
from puppet_bringup.offline import learn
from puppet_bringup.trial_pipeline import LimitedTrial, limited_trial
from tracking_learner.assessment import lag_ms, rms_error
from tracking_learner.learning import LearningOptions
from tracking_learner.learning_params import learning_options
from tracking_learner.robot_model import RobotDynamics

TRIALS = hdm05_trials()
ITERATIONS = 5
#: Trials whose robot, without feedforward, lags by less than the 10 ms bar (see above).
SHORT_LAG = {'HDM_dg_elbowToKnee1RepsLelbowStart_014_120'}


@dataclass(frozen=True)
class Outcome:
    rms: list[float]  # per iteration, all joints [rad]
    lag_first: np.ndarray  # iteration 0, the eight assessment joints [ms]
    lag_last: np.ndarray  # the last iteration, the same joints [ms]


@functools.cache
def _robot(names: tuple[str, ...]) -> tuple[DBSimulation, RobotDynamics, list[int]]:
    eight = [names.index(j) for j in load_robot_config().assessment_joints]
    return DBSimulation(names), RobotDynamics(names), eight


@functools.cache
def _trial(path: Path) -> LimitedTrial:
    return limited_trial(path)


@functools.cache
def outcome(path: Path) -> Outcome:
    trial = _trial(path)
    sim, dynamics, eight = _robot(trial.names)
    runs = learn(trial, ITERATIONS, learning_options(), sim, dynamics)
    lags = [lag_ms(trial.q_desired, run.position, trial.rate_hz)[eight] for run in runs]
    return Outcome([rms_error(trial.q_desired, r.position) for r in runs], lags[0], lags[-1])


@functools.cache
def paper_rule_rms(path: Path) -> list[float]:
    trial = _trial(path)
    sim, _, _ = _robot(trial.names)
    return [
        rms_error(trial.q_desired, r.position) for r in learn(trial, 3, LearningOptions(), sim)
    ]


def test_the_trials_are_there() -> None:
    assert len(TRIALS) == 40, 'the HDM05 trials are missing from data/mocap/hdm05/amc'


def trial_params(marked: set[str] | None = None, reason: str = '') -> list:
    return [
        pytest.param(
            path,
            id=path.stem,
            marks=pytest.mark.xfail(strict=True, reason=reason)
            if marked and path.stem in marked
            else (),
        )
        for path in TRIALS
    ]


@pytest.mark.parametrize('path', trial_params())
def test_learning_cuts_the_error_by_three_in_two_iterations(path: Path) -> None:
    rms = outcome(path).rms
    assert rms[2] <= rms[0] / 3, f'rms per iteration {np.round(rms, 4).tolist()}'


@pytest.mark.parametrize('path', trial_params())
def test_the_learned_error_does_not_grow(path: Path) -> None:
    rms = outcome(path).rms
    assert max(rms[2:]) <= rms[2], f'rms per iteration {np.round(rms, 5).tolist()}'
    for k in range(1, ITERATIONS - 1):
        assert rms[k + 1] <= 1.01 * rms[k], f'iteration {k + 1}: {rms[k + 1]} > 1.01 · {rms[k]}'


@pytest.mark.parametrize(
    'path', trial_params(SHORT_LAG, 'lags 3.0 ms without feedforward: its error is sag')
)
def test_without_feedforward_the_robot_lags(path: Path) -> None:
    result = outcome(path)
    assert np.nanmedian(result.lag_first) > 10.0, f'lag [ms] {np.round(result.lag_first, 1)}'


@pytest.mark.parametrize('path', trial_params())
def test_learning_removes_the_lag(path: Path) -> None:
    result = outcome(path)
    assert np.nanmedian(result.lag_last) < np.nanmedian(result.lag_first)
    assert np.nanmedian(result.lag_last) < 10.0


def test_lag_over_the_trials() -> None:
    medians = np.array([np.nanmedian(outcome(path).lag_first) for path in TRIALS])
    assert np.median(medians) > 15.0  # 17.3 ms measured
    assert np.count_nonzero(medians > 10.0) >= len(TRIALS) - len(SHORT_LAG)


def test_the_papers_rule_alone_is_worse() -> None:
    # why config/learner.yaml turns on the lag and model terms and the filter (numbers above)
    paper = {path.stem: paper_rule_rms(path) for path in TRIALS}
    failing = [stem for stem, rms in paper.items() if rms[2] > rms[0] / 3]
    assert failing, 'the paper rule met the 1/3 bar on every trial'
    assert len(failing) == len(TRIALS)  # measured: it fails on all 40
    for path in TRIALS:  # and the shipped rule does better on every trial
        assert outcome(path).rms[2] < paper[path.stem][2]
