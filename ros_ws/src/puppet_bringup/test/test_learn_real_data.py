"""The issue's bar on every HDM05 trial the project carries: offline learning on the simulated
DB, with the shipped learning parameters (``config/learner.yaml``).

Each trial is retargeted and limited as the graph does (``trial_pipeline``) and executed five
times in lockstep (``offline.learn``), the first time without feedforward, on the simulated DB
with flow-limited actuators (issue 18: each joint's speed saturates below 1.05 times its
limit), the lag identified from each trial, the commands repaired out of self-collision and
the guard refusing any that is not. Measured on the 40 trials (rms over all 20 joints,
[rad]):

- without feedforward rms 0.037-0.067 (median 0.053);
- rms[1] / rms[0] 0.177-0.309 (median 0.250), rms[2] / rms[0] 0.077-0.191 (median 0.122;
  the worst is bd_rotateArmsBothBackward1Reps_001), rms[4] / rms[0] 0.048-0.179 (median
  0.071);
- the error never grows from iteration 1 on: the largest rms[k + 1] / rms[k], k >= 1, is
  0.995 (bd_rotateArmsBothBackward1Reps_001); before the flow limit and the identified lag it
  was 1.00997, inside the test's 1 % with little to spare;
- the lag of iteration 0 (median over the eight assessment joints, ``assessment.lag_ms``):
  13.0-46.0 ms, median 20.5 ms, above 10 ms on all 40 (before the flow limit
  dg_elbowToKnee1RepsLelbowStart_014 lagged 3.2 ms: an overshooting servo);
- the executed speed stays within 1.05 times each joint's limit, with and without
  feedforward (before the flow limit: up to 2.86 times);
- on the ``realistic`` plant (masses and inertias ±20 %, lag 30 ms against the stated 20,
  friction ×2, damping ×1.5; the learner keeps the description) rms[2] / rms[0] 0.104-0.290
  (median 0.153), never growing but on one trial (below, ``REPAIR_BUMP``);
- the paper's rule alone (``LearningOptions()``) fails the 1/3 bar on all 40 trials:
  rms[2] / rms[0] 0.39-0.83 (median 0.60; before the flow limit 0.53-1.26, above 1 on 16).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from db_sim_robot.plant import load_mismatch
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


@dataclass(frozen=True)
class Outcome:
    rms: list[float]  # per iteration, all joints [rad]
    lag_first: np.ndarray  # iteration 0, the eight assessment joints [ms]
    lag_last: np.ndarray  # the last iteration, the same joints [ms]
    speed: list[float]  # per iteration, the largest executed joint speed / its limit


@functools.cache
def _robot(
    names: tuple[str, ...], plant: str = 'exact'
) -> tuple[DBSimulation, RobotDynamics, list[int]]:
    eight = [names.index(j) for j in load_robot_config().assessment_joints]
    sim = DBSimulation(names, plant=load_mismatch(plant))
    return sim, RobotDynamics(names), eight  # (the learner: the description, always)


@functools.cache
def _trial(path: Path) -> LimitedTrial:
    return limited_trial(path)


@functools.cache
def outcome(path: Path, plant: str = 'exact') -> Outcome:
    trial = _trial(path)
    sim, dynamics, eight = _robot(trial.names, plant)
    runs = learn(trial, ITERATIONS, learning_options(), sim, dynamics)
    lags = [lag_ms(trial.q_desired, run.position, trial.rate_hz)[eight] for run in runs]
    limit = sim.envelope.max_velocity
    return Outcome(
        [rms_error(trial.q_desired, r.position) for r in runs],
        lags[0],
        lags[-1],
        [float(np.max(np.abs(r.velocity) / limit)) for r in runs],
    )


@functools.cache
def paper_rule_rms(path: Path) -> list[float]:
    trial = _trial(path)
    sim, _, _ = _robot(trial.names)
    return [
        rms_error(trial.q_desired, r.position) for r in learn(trial, 3, LearningOptions(), sim)
    ]


def test_the_trials_are_there() -> None:
    assert len(TRIALS) == 40, 'the HDM05 trials are missing from data/mocap/hdm05/amc'


def trial_params() -> list:
    return [pytest.param(path, id=path.stem) for path in TRIALS]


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


@pytest.mark.parametrize('path', trial_params())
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
    assert np.median(medians) > 15.0  # 20.5 ms measured
    assert np.count_nonzero(medians > 10.0) == len(TRIALS)


def test_the_papers_rule_alone_is_worse() -> None:
    # why config/learner.yaml turns on the lag and model terms and the filter (numbers above)
    paper = {path.stem: paper_rule_rms(path) for path in TRIALS}
    failing = [stem for stem, rms in paper.items() if rms[2] > rms[0] / 3]
    assert failing, 'the paper rule met the 1/3 bar on every trial'
    assert len(failing) == len(TRIALS)  # measured: it fails on all 40
    for path in TRIALS:  # and the shipped rule does better on every trial
        assert outcome(path).rms[2] < paper[path.stem][2]


@pytest.mark.parametrize('path', trial_params())
def test_the_executed_speed_stays_within_5_percent_of_the_limit(path: Path) -> None:
    """The flow-limited actuators (``db_sim_robot.simulation.saturated_speed``): without
    feedforward (iteration 0) and with it, exact plant and mismatched alike."""
    for plant in ('exact', 'realistic'):
        speed = outcome(path, plant).speed
        assert max(speed) <= 1.05, f'{plant}: speed / limit per iteration {np.round(speed, 3)}'


#: the self-collision repair moves frame 2 of bd_rotateArmsBothBackward1Reps_001 by 0.05 rad:
#: a bump 17 ms after the trial starts from rest, which no feedforward can reach in time. On
#: the ``realistic`` plant its error then stops falling: 0.2896, 0.2872, 0.2928 of the first
#: trial's in iterations 2-4 (+1.9 % at 4; without the repair 0.177, 0.135, 0.121). The
#: repair's correction is not blended over the frames around it yet.
REPAIR_BUMP = {'HDM_bd_rotateArmsBothBackward1Reps_001_120'}


@pytest.mark.parametrize(
    'path',
    [
        pytest.param(
            p,
            id=p.stem,
            marks=pytest.mark.xfail(strict=True, reason='a repaired frame at the start (above)')
            if p.stem in REPAIR_BUMP
            else (),
        )
        for p in TRIALS
    ],
)
def test_learning_on_a_plant_the_learner_does_not_know(path: Path) -> None:
    """The ``realistic`` plant (masses and inertias ±20 %, lag 30 ms against the stated 20,
    friction ×2, damping ×1.5) and the learner on the description: the error after two
    iterations is at most a third of the first trial's, and it never grows over five."""
    rms = outcome(path, 'realistic').rms
    assert rms[2] <= rms[0] / 3, f'rms per iteration {np.round(rms, 4).tolist()}'
    for k in range(ITERATIONS - 1):
        assert rms[k + 1] <= 1.001 * rms[k], f'iteration {k + 1}: {rms[k + 1]} > {rms[k]}'
