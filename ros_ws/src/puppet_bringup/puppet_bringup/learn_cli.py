"""``learn FILE [--robot NAME] --iterations K --out DIR``: K simulated trials with learning,
offline, no ROS (``--robot``: ``db``, the default, or ``g1``).

The trial is retargeted and limited as the graph does (``trial_pipeline``), then executed K
times on the simulated DB in lockstep (``offline``), the feedforward learned in between
(learning parameters from ``config/learner.yaml`` with the robot's own actuator lag, its
YAML's ``actuator_lag``, unless ``--params`` or ``--paper-rule``). ``--plant-mismatch NAME|FILE``
makes the simulated plant differ from the description the learner keeps
(:mod:`db_sim_robot.plant`: ``realistic`` is shipped).
Writes, per iteration ``k`` (0 = without feedforward), ``DIR/iteration_<k>.npz`` with
``names``, ``t`` [s], ``q_ik`` (mapped, not limited), ``desired`` and ``desired_velocity``
(the command), ``executed``, ``executed_velocity``, ``effort`` (applied torque) and
``feedforward``; and ``DIR/summary.json`` with ``rms_rad`` and ``rms_rad_eight`` (one value per
iteration: over all joints, over the eight assessment joints), ``lag_ms`` (per joint, per
iteration, from cross-correlation), the options and the wall time.

Errors are one line, ``<file>: <what>``, and exit status 2.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from db_sim_robot.plant import load_mismatch
from db_sim_robot.simulation import DBSimulation
from humanoid_description.errors import DescriptionError
from humanoid_description.files import robot_files
from humanoid_description.robot_yaml import robot_config
from limit_filters.errors import LimitFiltersError
from tracking_learner.assessment import lag_ms, rms_error
from tracking_learner.errors import LearningError
from tracking_learner.learning import LearningOptions
from tracking_learner.learning_params import learning_options

from .errors import BringupError
from .offline import learn, shipped_options
from .trial_pipeline import limited_trial


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog='learn', description='Simulated trials with feedforward learning (offline).'
    )
    parser.add_argument('file', type=Path, help='motion file (.amc, .bvh, .c3d)')
    parser.add_argument('--asf', type=Path, default=None, help='ASF of an AMC file')
    parser.add_argument('--robot', default='db', help='robot by name (default %(default)s)')
    parser.add_argument('--iterations', type=int, default=3, help='trials to run (3)')
    parser.add_argument('--out', type=Path, required=True, help='output directory')
    parser.add_argument(
        '--plant-mismatch',
        default='exact',
        metavar='NAME|FILE',
        help='the simulated plant differs from the description the learner knows: exact '
        '(default), realistic, or a YAML file of the same form (db_sim_robot/config/plant)',
    )
    rule = parser.add_mutually_exclusive_group()
    rule.add_argument('--params', type=Path, default=None, help='learner parameter file')
    rule.add_argument(
        '--paper-rule', action='store_true', help="the paper's rule: next τ_ff = recorded τ"
    )
    return parser


def _finite(values: np.ndarray) -> list[float | None]:
    return [None if not math.isfinite(v) else round(float(v), 3) for v in values]


def main(argv: Sequence[str] | None = None) -> int:
    from mocap_bridge.errors import MocapBridgeError
    from retarget_core.errors import RetargetError

    args = _parser().parse_args(argv)
    try:
        if args.iterations < 1:
            raise BringupError(f'--iterations: expected >= 1, got {args.iterations}')
        robot = robot_config(args.robot)
        if args.paper_rule:
            options = LearningOptions()
        elif args.params is not None:
            options = learning_options(args.params)
        else:
            options = shipped_options(args.robot)
        start = time.perf_counter()
        plant = load_mismatch(args.plant_mismatch)
        trial = limited_trial(args.file, args.asf, args.robot)
        _output_folder(args.out)  # before the trials run, not after
        urdf, _ = robot_files(args.robot)
        sim = DBSimulation(trial.names, urdf, robot, plant=plant)
        runs = learn(trial, args.iterations, options, sim)
        wall = time.perf_counter() - start
        eight = [trial.names.index(j) for j in robot.assessment_joints]
    except (
        BringupError,
        LearningError,
        MocapBridgeError,
        RetargetError,
        DescriptionError,
        LimitFiltersError,
    ) as err:
        print(f'learn: {err}', file=sys.stderr)
        return 2
    try:
        _write(args, trial, runs, options, wall, eight)
    except OSError as err:
        print(f'learn: {args.out}: cannot write ({err.strerror or err})', file=sys.stderr)
        return 2
    rms = ', '.join(f'{v:.4f}' for v in (rms_error(trial.q_desired, r.position) for r in runs))
    print(f'{args.file.name}: rms_rad per iteration [{rms}] -> {args.out}')
    return 0


def _output_folder(out: Path) -> None:
    """Create the output folder ``out``.

    Raises:
        BringupError: ``--out <path>: <why>`` if it is a file or cannot be created.
    """
    if out.exists() and not out.is_dir():
        raise BringupError(f'--out {out}: is a file; expected a folder')
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise BringupError(f'--out {out}: cannot create the folder ({err.strerror})') from None


def _write(
    args: argparse.Namespace,
    trial: Any,
    runs: Sequence[Any],
    options: LearningOptions,
    wall: float,
    eight: list[int],
) -> None:
    """``iteration_<k>.npz`` per run and ``summary.json`` into ``args.out``."""
    t = np.arange(len(trial.q_desired)) / trial.rate_hz
    for k, run in enumerate(runs):
        np.savez_compressed(
            args.out / f'iteration_{k}.npz',
            names=np.array(trial.names),
            t=t,
            q_ik=trial.q_ik,
            desired=trial.q_desired,
            desired_velocity=trial.qd_desired,
            executed=run.position,
            executed_velocity=run.velocity,
            effort=run.effort,
            feedforward=run.feedforward,
        )
    summary = {
        'trial': args.file.stem,
        'source': str(args.file),
        'frames': len(t),
        'rate_hz': trial.rate_hz,
        'names': list(trial.names),
        'assessment_joints': [trial.names[j] for j in eight],
        'rms_rad': [rms_error(trial.q_desired, r.position) for r in runs],
        'rms_rad_eight': [rms_error(trial.q_desired, r.position, eight) for r in runs],
        'lag_ms': [_finite(lag_ms(trial.q_desired, r.position, trial.rate_hz)) for r in runs],
        'options': options.__dict__,
        'plant_mismatch': args.plant_mismatch,
        'wall_s': round(wall, 3),
    }
    (args.out / 'summary.json').write_text(json.dumps(summary, indent=1) + '\n', encoding='utf-8')


if __name__ == '__main__':
    raise SystemExit(main())
