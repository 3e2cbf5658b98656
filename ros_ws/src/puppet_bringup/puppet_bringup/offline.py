"""Learning over repeated trials, offline: the simulated DB runs a limited trial K times.

Each iteration starts with the robot at rest at the trial's first desired pose and executes
every frame in lockstep (:class:`db_sim_robot.driver.LockstepDriver`, the ``db_sim`` node's
lockstep mode, with the same safety guard); the torque it applied becomes the next
iteration's feedforward (:func:`tracking_learner.learning.next_feedforward`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from db_sim_robot.driver import LockstepDriver
from db_sim_robot.safety import CommandGuard
from db_sim_robot.simulation import DBSimulation
from humanoid_description.files import robot_files
from humanoid_description.robot_yaml import robot_config
from tracking_learner.learning import LearningOptions
from tracking_learner.learning_params import learning_options
from tracking_learner.robot_model import RobotDynamics, learned_feedforward

from .trial_pipeline import LimitedTrial

FloatArray = npt.NDArray[np.float64]

#: A stamp gap longer than this is a silence (offline trials have none).
STALE_TIMEOUT_S = 0.1


@dataclass(frozen=True)
class Iteration:
    """One execution of a trial. Arrays are ``(N, J)`` in the trial's joint order.

    Attributes:
        feedforward: the feedforward torque it ran with [N·m].
        position: executed joint angles [rad], at each frame's time.
        velocity: executed joint velocities [rad/s].
        effort: torque applied [N·m].
    """

    feedforward: FloatArray
    position: FloatArray
    velocity: FloatArray
    effort: FloatArray


def execute(sim: DBSimulation, trial: LimitedTrial, feedforward: FloatArray) -> Iteration:
    """Run ``trial`` once on ``sim`` (reset to rest at the trial's first desired pose)."""
    sim.reset(trial.q_desired[0])
    period = 1.0 / trial.rate_hz
    guard = CommandGuard(sim.envelope, sim.q, sim.self_collision)
    driver = LockstepDriver(sim, guard, period, STALE_TIMEOUT_S)
    n = len(trial.q_desired)
    out = np.empty((3, n, len(trial.names)))
    for i in range(n):
        state = driver.command(
            round(i * 1e9 / trial.rate_hz), trial.q_desired[i], trial.qd_desired[i], feedforward[i]
        )
        out[:, i] = state.position, state.velocity, state.effort
    return Iteration(feedforward, out[0], out[1], out[2])


def shipped_options(robot: str) -> LearningOptions:
    """The shipped learning rule (``config/learner.yaml``) on the robot named ``robot``: with
    the robot's own actuator lag, its YAML's ``actuator_lag`` (the DB's is the file's 0.02 s;
    the G1's 0.005 s — inverting the DB's lag on the G1 left rms[2]/rms[0] at 0.57)."""
    lag = robot_config(robot).actuator_lag
    return dataclasses.replace(learning_options(None), actuator_lag_s=lag)


def learn(
    trial: LimitedTrial,
    iterations: int,
    options: LearningOptions | None = None,
    sim: DBSimulation | None = None,
    dynamics: RobotDynamics | None = None,
) -> list[Iteration]:
    """Execute ``trial`` ``iterations`` times, learning the feedforward in between.

    The first iteration runs without feedforward.
    """
    opts = options or LearningOptions()
    if sim is None or (dynamics is None and opts.uses_model):
        urdf = robot_files(trial.robot)[0]
        config = robot_config(trial.robot)
        if sim is None:
            sim = DBSimulation(trial.names, urdf, config)
        if dynamics is None and opts.uses_model:
            dynamics = RobotDynamics(trial.names, urdf, config)
    feedforward = np.zeros_like(trial.q_desired)
    results: list[Iteration] = []
    for k in range(iterations):
        run = execute(sim, trial, feedforward)
        results.append(run)
        if k + 1 < iterations:
            feedforward = learn_step(trial, run, opts, dynamics)
    return results


def learn_step(
    trial: LimitedTrial,
    run: Iteration,
    options: LearningOptions,
    dynamics: RobotDynamics | None,
) -> FloatArray:
    """The next feedforward after ``run`` of ``trial``."""
    ff, _ = learned_feedforward(
        options, dynamics, run.feedforward, run.effort, trial.q_desired, run.position,
        trial.rate_hz,
    )  # fmt: skip
    return ff
