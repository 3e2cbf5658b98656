"""Simulated DB and learning benchmarks (no ROS).

- ``sim_realtime_factor``: simulated seconds per wall second of the DB at 1 kHz with the
  Python servo in the loop (``DBSimulation.track`` via the lockstep driver, the guard
  included), executing real limited HDM05 trials; median over repeats.
- ``learn_s_per_trial_iteration``: wall time of ``offline.learn`` (5 iterations, shipped
  learning parameters, model term included) divided by the iterations, per HDM05 trial
  (retargeting and limits excluded); the median over the trials.
- ``collision_check_ms_p99``: one self-collision check of a command
  (``humanoid_description.collision.SelfCollision.deepest``: MuJoCo's kinematics and
  collision on the robot's collision geometry), p99 over every command of the trials, median
  over repeats (goal <= 0.3 ms for the DB).
"""

from __future__ import annotations

import statistics
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def bench_robot(repeats: int = 5, robot: str = 'db') -> dict[str, float]:
    import numpy as np

    from db_sim_robot.simulation import DBSimulation
    from humanoid_description.files import robot_files
    from humanoid_description.robot_yaml import robot_config
    from puppet_bringup.offline import execute, learn, shipped_options
    from puppet_bringup.trial_pipeline import limited_trial

    amc = sorted((ROOT / 'data/mocap/hdm05/amc').rglob('*.amc'))
    trials = [limited_trial(path, robot_name=robot) for path in amc[::4]]
    sim = DBSimulation(trials[0].names, robot_files(robot)[0], robot_config(robot))
    factors = []
    for _ in range(repeats):
        simulated = 0.0
        start = time.perf_counter()
        for trial in trials:
            execute(sim, trial, np.zeros_like(trial.q_desired))
            simulated += sim.time
        factors.append(simulated / (time.perf_counter() - start))
    options = shipped_options(robot)
    per_iteration = []
    for trial in trials:
        start = time.perf_counter()
        learn(trial, 5, options, sim=sim)
        per_iteration.append((time.perf_counter() - start) / 5)
    from humanoid_description.collision import SelfCollision

    check = SelfCollision(trials[0].names, robot_files(robot)[0], robot_config(robot))
    p99 = []
    for _ in range(repeats):
        costs = []
        for trial in trials:
            for q in trial.q_desired:
                start = time.perf_counter()
                check.deepest(q)
                costs.append(time.perf_counter() - start)
        p99.append(float(np.percentile(costs, 99)) * 1e3)
    return {
        'sim_realtime_factor': round(statistics.median(factors), 1),
        'learn_s_per_trial_iteration': round(statistics.median(per_iteration), 4),
        'collision_check_ms_p99': round(statistics.median(p99), 4),
    }


if __name__ == '__main__':
    for key, value in bench_robot().items():
        print(f'{key:32} {value}')
