#!/usr/bin/env python3
"""Design and check a robot's servo gains against its inertias and its actuator lag.

For every joint: the effective inertia I = M_ii (rotor inertia included) and the gravity
stiffness k_g = ∂g_i/∂q_i at the design pose (the robot YAML's ``design_pose_deg``) and their
range over random configurations within the limits; the URDF damping; the YAML's lag.
``--design`` searches the stiffest (kp, kv) whose closed loop (``gains.servo_poles``) has every
pole's damping ratio >= 0.6 at the typical pose and >= 0.3 at every sampled configuration (the
DB's rule); ``--design-w W`` keeps the ratio kv = 1.5 I w, kp = I w² and takes the largest
w <= W meeting the same bounds (the G1's and Apollo's rule: a servo stiffer than about 30 rad/s
follows the 120 Hz command's frame steps, see g1_robot.yaml). Without either the script checks
the YAML's gains and prints, per joint, the lag-free ω_n and ζ and the poles with the lag.

    .venv/bin/python ros_ws/src/db_sim_robot/scripts/check_db_gains.py [--robot NAME]
        [--design | --design-w W]
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / 'humanoid_description'))

from db_sim_robot import gains  # noqa: E402
from humanoid_description.files import robot_files  # noqa: E402
from humanoid_description.models import pinocchio_model  # noqa: E402
from humanoid_description.robot_yaml import load_robot_config  # noqa: E402
from humanoid_description.urdf import load_dynamics  # noqa: E402

ZETA_TYPICAL = 0.6
ZETA_WORST = 0.3
SAMPLES = 500


def pose_samples(model: pin.Model, rng: np.random.Generator) -> list[gains.FloatArray]:
    lower = np.asarray(model.lowerPositionLimit)
    upper = np.asarray(model.upperPositionLimit)
    return [rng.uniform(lower, upper) for _ in range(SAMPLES)]


def worst_zeta(
    kp: float, kv: float, lag: float, damping: float, pairs: list[tuple[float, float]]
) -> float:
    """min over (I, k_g) pairs of the poles' damping ratio: the cubic's roots as the
    eigenvalues of its companion matrices, all pairs at once."""
    inertia, k_g = np.array(pairs, dtype=np.float64).T
    a = inertia * lag
    b = (inertia + damping * lag) / a
    c = (kv + damping + k_g * lag) / a
    d = (kp + k_g) / a
    companion = np.zeros((len(pairs), 3, 3))
    companion[:, 0, :] = -np.stack([b, c, d], axis=1)
    companion[:, 1, 0] = companion[:, 2, 1] = 1.0
    poles = np.linalg.eigvals(companion)
    return float(np.min(-poles.real / np.abs(poles)))


def design(
    inertia: float, k_g: float, lag: float, damping: float, pairs: list[tuple[float, float]]
) -> tuple[float, float]:
    """The largest kp (and its kv) meeting both damping bounds, on a log grid."""
    best = (math.nan, math.nan)
    for kp in np.geomspace(1.0, 20000.0, 160) * inertia:
        feasible = [
            kv
            for kv in np.geomspace(0.5, 200.0, 120) * inertia
            if gains.damping_ratio(gains.servo_poles(kp, kv, inertia, lag, damping, k_g))
            >= ZETA_TYPICAL
        ]
        for kv in feasible:
            if worst_zeta(kp, kv, lag, damping, pairs) >= ZETA_WORST:
                best = (float(kp), float(kv))
                break
    return best


def design_w(
    inertia: float,
    k_g: float,
    lag: float,
    damping: float,
    pairs: list[tuple[float, float]],
    w_max: float,
) -> tuple[float, float]:
    """kp = I w², kv = 1.5 I w (two significant digits) at the largest w <= ``w_max`` (1 rad/s
    steps) meeting both damping bounds."""
    for w in np.arange(math.floor(w_max), 0.0, -1.0):
        kp, kv = (float(f'{v:.2g}') for v in (inertia * w * w, 1.5 * inertia * w))
        typical = gains.damping_ratio(gains.servo_poles(kp, kv, inertia, lag, damping, k_g))
        if typical >= ZETA_TYPICAL and worst_zeta(kp, kv, lag, damping, pairs) >= ZETA_WORST:
            return kp, kv
    return math.nan, math.nan


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--robot', default='db', help='a shipped robot (default db)')
    rule = parser.add_mutually_exclusive_group()
    rule.add_argument('--design', action='store_true', help='search new gains')
    rule.add_argument('--design-w', type=float, metavar='W', help='new gains at w <= W')
    args = parser.parse_args()
    urdf, yaml_path = robot_files(args.robot)
    config = load_robot_config(yaml_path, urdf)
    model = pinocchio_model(urdf, config)
    dynamics = load_dynamics(urdf)
    lag = config.actuator_lag
    typical = gains.design_configuration(model, config)
    inertia = gains.effective_inertia(model, typical)
    stiffness = gains.gravity_stiffness(model, typical)
    samples = pose_samples(model, np.random.default_rng(0))
    sampled = [
        (gains.effective_inertia(model, q), gains.gravity_stiffness(model, q)) for q in samples
    ]
    pose = dict(config.design_pose_deg)
    print(f'lag T = {lag} s, timestep {config.timestep} s; design pose {pose}')
    print(
        'I = M_ii [kg m^2] at the typical pose (range over random poses), k_g = dg_i/dq_i '
        '[N m/rad], d = URDF damping [N m s/rad]; wn0, z0: lag-free I s^2 + (kv+d) s + kp+k_g; '
        'with the lag: the complex pair (wn [rad/s], z), the real pole [rad/s], and the worst '
        'damping ratio over the random poses'
    )
    print(
        f'{"joint":6s} {"I":>7s} {"I range":>15s} {"k_g":>7s} {"d":>5s} {"kp":>8s} {"kv":>7s} '
        f'{"wn0":>6s} {"z0":>5s} | {"wn":>6s} {"z":>5s} {"real":>7s} {"zmin":>5s}'
    )
    for name in config.joint_names:
        d = dynamics[name].damping
        pairs = [(i[name], k[name]) for i, k in sampled]
        if args.design:
            kp, kv = design(inertia[name], stiffness[name], lag, d, pairs)
        elif args.design_w:
            kp, kv = design_w(inertia[name], stiffness[name], lag, d, pairs, args.design_w)
        else:
            kp, kv = config.gains[name].kp, config.gains[name].kv
        wn0, z0 = gains.second_order(kp, kv, inertia[name], d, stiffness[name])
        poles = gains.servo_poles(kp, kv, inertia[name], lag, d, stiffness[name])
        pair = max(poles, key=lambda p: abs(p.imag))
        real = [p.real for p in poles if p is not pair and p != pair.conjugate()]
        lo, hi = min(p[0] for p in pairs), max(p[0] for p in pairs)
        print(
            f'{name:6s} {inertia[name]:7.4f} {lo:7.4f}..{hi:6.4f} {stiffness[name]:+7.1f} '
            f'{d:5.2f} '
            f'{kp:8.4g} {kv:7.3g} {wn0:6.1f} {z0:5.2f} | {abs(pair):6.1f} '
            f'{-pair.real / abs(pair):5.2f} {min(real, default=math.nan):7.1f} '
            f'{worst_zeta(kp, kv, lag, d, pairs):5.2f}'
        )


if __name__ == '__main__':
    main()
