"""Learning on a plant the software does not know exactly (issue 18): the demo trials (the 40
HDM05 takes of ``scripts/demo.py``'s four sets) executed five times offline on the simulated
DB, learning in between, for each rule and plant:

- ``paper``: the paper's rule (``τ_ff,k+1 = τ_k``) on the exact plant;
- ``shipped_exact``: the shipped rule (``config/learner.yaml``: lag identified from each trial)
  on the exact plant;
- ``stated_lag_realistic``: the shipped rule with the lag as stated (20 ms, not identified) on
  the ``realistic`` plant (masses and inertias ±20 %, lag 30 ms, friction ×2, damping ×1.5);
- ``shipped_realistic``: the shipped rule on the ``realistic`` plant.

Printed per case: the RMS tracking error after two iterations over the first trial's (median
and worst over the trials, and how many are above ⅓), how many trials' RMS ever grows over the
five iterations (by more than 0.1 %), and the largest executed joint speed over its limit (the
flow-limited actuators keep it below 1.05). Figures ``mismatch_<case>_ratio2_median``,
``_ratio2_max``, ``_over_third``, ``_growing``, ``_speed_ratio_max``.

    python bench/bench_mismatch.py [--trials N]
"""

from __future__ import annotations

import argparse
import dataclasses
import glob
import json
import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / 'scripts'))
ITERATIONS = 5


def demo_trials() -> list[str]:
    from demo import SETS  # the demo's motion sets

    return sorted(
        f for s in SETS for f in glob.glob(str(ROOT / 'data/mocap/hdm05/amc' / s / '*.amc'))
    )


def bench_mismatch(limit: int | None = None) -> dict[str, float]:
    import numpy as np

    from db_sim_robot.plant import load_mismatch
    from db_sim_robot.simulation import DBSimulation
    from humanoid_description.files import robot_files
    from humanoid_description.robot_yaml import robot_config
    from puppet_bringup.offline import learn, shipped_options
    from puppet_bringup.trial_pipeline import limited_trial
    from tracking_learner.assessment import rms_error
    from tracking_learner.learning import LearningOptions

    urdf, config = robot_files('db')[0], robot_config('db')
    shipped = shipped_options('db')
    cases: dict[str, tuple[LearningOptions, Any]] = {
        'paper': (LearningOptions(), load_mismatch('exact')),
        'shipped_exact': (shipped, load_mismatch('exact')),
        'stated_lag_realistic': (
            dataclasses.replace(shipped, identify_lag=False),
            load_mismatch('realistic'),
        ),
        'shipped_realistic': (shipped, load_mismatch('realistic')),
    }
    trials = [limited_trial(f) for f in demo_trials()[:limit]]
    out: dict[str, float] = {}
    for case, (options, plant) in cases.items():
        ratios, growing, speed = [], 0, 0.0
        for trial in trials:
            sim = DBSimulation(trial.names, urdf, config, plant=plant)
            runs = learn(trial, ITERATIONS, options, sim)
            rms = [rms_error(trial.q_desired, r.position) for r in runs]
            ratios.append(rms[2] / rms[0])
            growing += any(b > a * 1.001 for a, b in zip(rms, rms[1:], strict=False))
            limit_v = sim.envelope.max_velocity
            speed = max(speed, *(float(np.max(np.abs(r.velocity) / limit_v)) for r in runs))
        r = np.array(ratios)
        out |= {
            f'mismatch_{case}_ratio2_median': round(float(np.median(r)), 3),
            f'mismatch_{case}_ratio2_max': round(float(r.max()), 3),
            f'mismatch_{case}_over_third': int((r > 1 / 3).sum()),
            f'mismatch_{case}_growing': int(growing),
            f'mismatch_{case}_speed_ratio_max': round(speed, 3),
        }
        print(
            f'{case:22s} rms after 2 / first: median {np.median(r):.3f}, worst {r.max():.3f}, '
            f'{(r > 1 / 3).sum()} of {len(r)} above 1/3; growing in {growing}; '
            f'speed/limit max {speed:.3f}',
            flush=True,
        )
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--trials', type=int, default=None, help='the first N demo trials only')
    args = parser.parse_args(argv)
    print(json.dumps(bench_mismatch(args.trials), indent=1))
    return 0


if __name__ == '__main__':
    sys.exit(main())
