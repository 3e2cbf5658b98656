"""The offline pipeline on the second robot, the Unitree G1 (issue 16): a real HDM05 take is
retargeted with the G1's map, limited within the G1's limits, executed on MuJoCo of the G1's
own MJCF (PD + feedforward) and learned over, by the same code as the DB's.

Measured with ``learn --robot g1 --iterations 3`` on the 40 HDM05 takes (rms over the 17
joints; the shipped rule with the G1's 5 ms lag, ``offline.shipped_options``): rms[0]
0.024-0.074 rad, rms[2] / rms[0] 0.17-0.62 (median 0.24), at most 1/3 on 37 of the 40. The
three above it are rotateArmsBothBackward takes (dg_010 0.36, tr_014 0.49, tr_015 0.62) whose
shoulder pitch is at its 25 N·m torque limit on 6-10 % of the frames: what the motor cannot
give, no feedforward learns.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from humanoid_description.files import robot_files
from humanoid_description.limits import limit_arrays, load_limits
from puppet_bringup.offline import learn, shipped_options
from puppet_bringup.trial_pipeline import limited_trial
from tracking_learner.assessment import rms_error

ROOT = Path(__file__).resolve().parents[4]
TAKE = ROOT / 'data/mocap/hdm05/amc/throwBasketball/HDM_bd_throwBasketball_001_120.amc'


def test_a_real_take_runs_and_learns_on_the_g1() -> None:
    trial = limited_trial(TAKE, robot_name='g1')
    assert trial.names[0] == 'waist_yaw_joint' and len(trial.names) == 17
    urdf, config = robot_files('g1')
    limits = limit_arrays(load_limits(urdf, config_path=config), trial.names)
    # every command inside the G1's position, velocity and acceleration limits
    assert (trial.q_desired >= limits.min_position - 1e-12).all()
    assert (trial.q_desired <= limits.max_position + 1e-12).all()
    step = np.diff(trial.q_desired, axis=0) * trial.rate_hz  # the limiter's per-frame terms
    assert (np.abs(step) <= limits.max_velocity * (1 + 1e-9)).all()
    accel = np.diff(step, axis=0) * trial.rate_hz
    assert (np.abs(accel) <= limits.acceleration * (1 + 1e-6)).all()
    runs = learn(trial, 3, shipped_options('g1'))
    rms = [rms_error(trial.q_desired, run.position) for run in runs]
    assert rms[2] <= rms[0] / 3 and rms[1] < rms[0], rms  # measured: 0.0318, 0.0101, 0.0076
