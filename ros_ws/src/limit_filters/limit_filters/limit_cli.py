"""``limit IN.npz --out OUT.npz``: both limit filters over a retargeted trial, offline.

Reads ``names`` ``(J,)``, ``t`` ``(N,)`` [s] and ``q`` ``(N, J)`` [rad] (other keys are
ignored) as written by ``retarget``; scales the joint angles into the robot's position limits
(SPEC §2.2), then limits their velocity (SPEC §2.3); writes ``names``, ``t``, ``q_ik`` (the
input), ``q_position`` (after angle scaling), ``q_velocity`` (after velocity limiting) and the
limits used, ``min_position``, ``max_position`` [rad], ``max_velocity`` [rad/s], with the
options (``modes``, ``k_s``, ``margin``, ``rate_hz``) and the reports per joint
(``position_*``, ``velocity_*`` counts and the largest clamp corrections [rad]).

Errors are one line, ``<file>: <what>``, and exit status 2.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import cast

import numpy as np
import numpy.typing as npt

from humanoid_description.errors import DescriptionError
from humanoid_description.files import robot_files

from .errors import LimitFiltersError
from .joint_limit_scaling import scale_trajectory
from .limits import (
    MAX_ABS_ANGLE,
    MODES,
    Mode,
    ScalerOptions,
    VelocityOptions,
    load_robot_limits,
)
from .velocity_limiting import limit_trajectory_velocity

FloatArray = npt.NDArray[np.float64]

#: Relative spread of the frame intervals above which ``t`` is not evenly spaced.
SPACING_TOLERANCE = 0.01


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog='limit',
        description='Joint-limit scaling and velocity limiting of a retargeted trial (npz).',
    )
    parser.add_argument('input', type=Path, help='npz with names, t [s], q (N, J) [rad]')
    parser.add_argument('--out', type=Path, required=True, help='npz to write')
    parser.add_argument('--margin', type=float, default=0.2, help='expansion margin m (0.2)')
    parser.add_argument('--mode', default='local', help=f'default mode: {", ".join(MODES)}')
    parser.add_argument(
        '--joint-mode',
        action='append',
        default=[],
        metavar='JOINT=MODE',
        help='mode of one joint (repeatable)',
    )
    parser.add_argument(
        '--coupled',
        action='append',
        default=[],
        metavar='J1,J2,...',
        help="a coupled group (repeatable); with --mode coupled and none given, the robot's "
        '3-DOF chains',
    )
    parser.add_argument(
        '--k-s',
        type=float,
        default=None,
        help="k_s of every joint [1/frame² at 120 Hz, the paper's rate: the same response in "
        'seconds at any frame rate]',
    )
    parser.add_argument('--rate', type=float, default=None, help='frame rate [Hz] (from t)')
    parser.add_argument('--robot', default='db', help='robot by name (default %(default)s)')
    parser.add_argument('--robot-urdf', type=Path, default=None, help="URDF (the --robot's)")
    parser.add_argument('--robot-config', type=Path, default=None, help="YAML (the --robot's)")
    return parser


def read_trial(path: Path) -> tuple[tuple[str, ...], FloatArray, FloatArray]:
    """``names``, ``t`` [s] and ``q`` [rad] of a retargeted trial, checked.

    ``t`` and ``q`` must be real numbers (not complex, text or objects), ``q`` finite and
    within :data:`~limit_filters.limits.MAX_ABS_ANGLE` [rad] (a retargeted angle, before the
    limits; the takes the project carries stay within 14.4 rad), ``t`` increasing.

    Raises:
        LimitFiltersError: ``<file>: <what>`` for a missing file or key, no joints, a wrong
            shape or type, a non-finite or out-of-range value (naming frame and joint), or
            stamps that do not increase.
    """
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {key: data[key] for key in ('names', 't', 'q') if key in data.files}
            keys = set(data.files)
    except FileNotFoundError:
        raise LimitFiltersError(f'{path}: no such file') from None
    except (OSError, ValueError, EOFError) as err:  # EOFError: an empty file
        raise LimitFiltersError(f'{path}: not a readable npz file ({err or "empty"})') from None
    for key in ('names', 't', 'q'):
        if key not in keys:
            raise LimitFiltersError(f'{path}: missing key {key!r} (expected names, t, q)')
    raw_names = arrays['names']
    if raw_names.ndim != 1 or raw_names.dtype.kind not in 'US':
        raise LimitFiltersError(f'{path}: names: expected a 1-D array of strings')
    names = tuple(str(n) for n in raw_names.astype(str))
    if not names:
        raise LimitFiltersError(f'{path}: names: no joints (expected at least one)')
    if len(set(names)) != len(names):
        raise LimitFiltersError(f'{path}: names: a joint is listed twice')
    for key in ('t', 'q'):  # complex would lose its imaginary part, text would be parsed
        kind = arrays[key].dtype.kind
        if kind not in 'iuf':
            raise LimitFiltersError(
                f'{path}: {key}: expected real numbers, got {arrays[key].dtype} values'
            )
    t = np.asarray(arrays['t'], dtype=np.float64)
    q = np.asarray(arrays['q'], dtype=np.float64)
    if q.ndim != 2 or q.shape[1] != len(names):
        raise LimitFiltersError(f'{path}: q: expected shape (N, {len(names)}), got {q.shape}')
    if t.shape != (q.shape[0],):
        raise LimitFiltersError(f'{path}: t: expected shape ({q.shape[0]},), got {t.shape}')
    if q.shape[0] == 0:
        raise LimitFiltersError(f'{path}: q: no frames')
    bad = ~np.isfinite(q)
    if bad.any():
        frame, joint = np.argwhere(bad)[0]
        raise LimitFiltersError(f'{path}: q: not finite at frame {frame}, joint {names[joint]}')
    big = np.abs(q) > MAX_ABS_ANGLE
    if big.any():
        frame, joint = np.argwhere(big)[0]
        raise LimitFiltersError(
            f'{path}: q: frame {frame}, joint {names[joint]}: {q[frame, joint]:.6g} rad is '
            f'outside the sanity range |q| <= {MAX_ABS_ANGLE:g} rad'
        )
    if not np.isfinite(t).all():
        raise LimitFiltersError(f'{path}: t: not finite at frame {int(np.argmin(np.isfinite(t)))}')
    steps = np.diff(t)
    if (steps <= 0).any():
        frame = int(np.flatnonzero(steps <= 0)[0]) + 1
        raise LimitFiltersError(f'{path}: t: frame {frame} is not after frame {frame - 1}')
    return names, t, q


def frame_rate(path: Path, t: FloatArray, given: float | None) -> float:
    """The trial's frame rate [Hz]: ``given``, else from evenly spaced stamps ``t`` [s].

    Raises:
        LimitFiltersError: Uneven stamps, or a single frame and no rate given.
    """
    if given is not None:
        if not (np.isfinite(given) and given > 0):
            raise LimitFiltersError(f'limit: --rate: expected a number > 0, got {given}')
        return float(given)
    if t.size < 2:
        raise LimitFiltersError(f'{path}: t: one frame gives no frame rate; pass --rate')
    steps = np.diff(t)
    mean = float((t[-1] - t[0]) / (t.size - 1))
    if float(np.max(np.abs(steps - mean))) > SPACING_TOLERANCE * mean:
        raise LimitFiltersError(
            f'{path}: t: frames are not evenly spaced (intervals {steps.min():.6g} to '
            f'{steps.max():.6g} s); the filters need a fixed rate'
        )
    return 1.0 / mean


def _options(
    args: argparse.Namespace, names: Sequence[str], chains: Sequence[Sequence[str]], rate: float
) -> ScalerOptions:
    if args.mode not in MODES:
        raise LimitFiltersError(
            f'limit: --mode: expected one of {", ".join(MODES)}, got {args.mode!r}'
        )
    modes: dict[str, Mode] = {}
    for item in args.joint_mode:
        joint, sep, mode = item.partition('=')
        if not sep or mode not in MODES:
            raise LimitFiltersError(f'limit: --joint-mode: expected JOINT=MODE, got {item!r}')
        modes[joint] = cast(Mode, mode)
    groups = [tuple(g for g in item.split(',') if g) for item in args.coupled]
    if not groups and (args.mode == 'coupled' or 'coupled' in modes.values()):
        wanted = {n for n in names if modes.get(n, args.mode) == 'coupled'}
        groups = [tuple(j for j in chain if j in wanted) for chain in chains]
        groups = [g for g in groups if g]
    try:
        return ScalerOptions(
            margin=args.margin,
            default_mode=cast(Mode, args.mode),
            modes=modes,
            coupled_groups=tuple(groups),
            rate_hz=rate,
        )
    except (LimitFiltersError, DescriptionError) as err:
        raise LimitFiltersError(f'limit: {err}') from None


def run(args: argparse.Namespace) -> str:
    """Filter ``args.input`` into ``args.out``; return a one-line summary.

    Raises:
        LimitFiltersError: ``<file>: <what>``.
    """
    path: Path = args.input
    names, t, q = read_trial(path)
    rate = frame_rate(path, t, args.rate)
    try:
        urdf_file, config_file = robot_files(args.robot)
    except DescriptionError as err:
        raise LimitFiltersError(f'--robot: {err}') from None
    robot = load_robot_limits(args.robot_urdf or urdf_file, args.robot_config or config_file)
    try:
        limits = robot.limits.select(names)
    except (LimitFiltersError, DescriptionError) as err:
        urdf = args.robot_urdf or 'the robot description'
        raise LimitFiltersError(f'{path}: {err} in {urdf}') from None
    scaler = _options(args, names, robot.chains, rate)
    k_s = {n: robot.k_s[n] for n in names} if args.k_s is None else {n: args.k_s for n in names}
    try:
        velocity = VelocityOptions(k_s=k_s, rate_hz=rate)
    except (LimitFiltersError, DescriptionError) as err:
        raise LimitFiltersError(f'limit: {err}') from None
    q_position, position = scale_trajectory(q, limits, scaler)
    q_velocity, speed = limit_trajectory_velocity(q_position, limits, velocity)
    modes, _ = scaler.resolve(names)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    try:
        with args.out.open('wb') as stream:
            np.savez(
                stream,
                names=np.array(names),
                t=t,
                q_ik=q,
                q_position=q_position,
                q_velocity=q_velocity,
                min_position=limits.min_position,
                max_position=limits.max_position,
                max_velocity=limits.max_velocity,
                max_acceleration=limits.acceleration,
                modes=np.array(modes),
                k_s=velocity.k_s_vector(names),
                k_s_rate_hz=np.float64(velocity.k_s_rate_hz),
                margin=np.float64(scaler.margin),
                rate_hz=np.float64(rate),
                position_runs_above=position.runs_above,
                position_runs_below=position.runs_below,
                position_segments=position.segments,
                position_merged=position.merged,
                position_pivots_clipped=position.pivots_clipped,
                position_clamped=position.clamped,
                position_clamp_excess=position.clamp_excess,
                velocity_saturated=speed.saturated,
                velocity_clamped=speed.clamped,
                velocity_clamp_excess=speed.clamp_excess,
                velocity_accelerated=speed.accelerated,
            )
    except OSError as err:
        raise LimitFiltersError(f'{args.out}: cannot write ({err.strerror})') from None
    return (
        f'{args.out}: {q.shape[0]} frames x {len(names)} joints at {rate:g} Hz; '
        f'{int(position.segments.sum())} limit segments '
        f'(final clamp: {int(position.clamped.sum())} frames, largest '
        f'{float(position.clamp_excess.max()):.2g} rad); '
        f'{int(speed.saturated.sum())} speed-limited frames, '
        f'{int(speed.accelerated.sum())} acceleration-limited '
        f'(position clamp: {int(speed.clamped.sum())} frames, largest '
        f'{float(speed.clamp_excess.max()):.2g} rad)'
    )


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``limit``.

    Args:
        argv: Arguments (default ``sys.argv[1:]``).

    Returns:
        0 on success, 2 on bad input (one line on stderr, no traceback).
    """
    args = _parser().parse_args(argv)
    try:
        summary = run(args)
    except (LimitFiltersError, DescriptionError) as err:
        print(f'{err}', file=sys.stderr)
        return 2
    print(summary)
    return 0


if __name__ == '__main__':
    sys.exit(main())
