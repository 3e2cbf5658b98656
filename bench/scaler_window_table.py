"""How far the streaming joint-limit scaler is from the offline one, against its window.

For each lookahead window (seconds: :data:`WINDOWS_S`) the streaming scaler
(``limit_filters.streaming.StreamingJointLimitScaler``, every DB joint ``local``, the DB's
limits) runs over every trial of a set, and its output is compared with the offline scaler
(``limit_filters.joint_limit_scaling.scale_trajectory``, the paper's local scaling) of the
same trial, over all joint-frames of the set:

* ``rms``, ``max`` — of ``|streaming − offline|`` [rad];
* ``scaled`` — joint-frames the streaming scaler changed, as a fraction of those the offline
  scaler changed;
* ``fast`` — joint-frames that move further than the input did plus the speed limit allows
  (``|y_i − y_{i−1}| > |x_i − x_{i−1}| + max_velocity / f``);
* ``side`` — joint-frames outside the side band of their input (an input beyond a limit whose
  output is in the other half of the range, or an in-range input moved by more than half the
  range); the fallback keeps both at 0, the offline scaler has a few of its own.

Sets: the HDM05 trials the project carries (``data/mocap/hdm05``, every file that reads:
ASF/AMC and C3D, 120 Hz) and, when ``../shared/mocap`` is present, the Bandai-Namco takes
listed in its ``MANIFEST.tsv`` (BVH, 30 Hz; licensed for non-commercial use, read in place,
never copied). Input: the retargeter's output (``retarget_core.retarget.retarget_motion``,
limits not applied).

Rows ``old`` are the scaler before its fallback was replaced (issue 14: scaling about the pivot
fixed when the segment opened, ``S_i = min(S_req,i, S_{i−1} + ρ)``), read from git
(:data:`OLD_COMMIT`) when the checkout has it; ``new`` is the current module.

Run: ``python bench/scaler_window_table.py`` (about a minute on one core).
"""

from __future__ import annotations

import subprocess
import sys
import types
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from humanoid_description.limits import LimitArrays
from limit_filters import streaming
from limit_filters.joint_limit_scaling import scale_trajectory
from limit_filters.limits import ScalerOptions, load_robot_limits, reorder

ROOT = Path(__file__).resolve().parents[1]

#: Lookahead windows [s].
WINDOWS_S = (0.0, 0.05, 0.1, 0.15, 0.25, 0.5, 1.0)
#: The commit whose streaming.py has the old fallback.
OLD_COMMIT = 'd6f07cc'
OLD_PATH = 'ros_ws/src/limit_filters/limit_filters/streaming.py'
SHARED = ROOT.parent / 'shared' / 'mocap'
MOTION_SUFFIXES = ('.amc', '.c3d', '.bvh')


@dataclass(frozen=True)
class Trial:
    name: str
    rate_hz: float
    q: np.ndarray  # (N, J) [rad], columns limits.names


def read_trials(paths: list[Path], names: tuple[str, ...]) -> tuple[list[Trial], list[str]]:
    """The retargeted trials that read, and a note for each that does not."""
    from mocap_bridge.readers import read_motion
    from retarget_core.retarget import retarget_motion

    trials: list[Trial] = []
    skipped: list[str] = []
    for path in paths:
        try:
            motion = read_motion(path)
            result = retarget_motion(motion)
        except Exception as err:  # a file that does not read or retarget is reported
            skipped.append(f'{path.name}: {type(err).__name__}: {err}')
            continue
        q = np.ascontiguousarray(reorder(result.q, result.names, names))
        trials.append(Trial(path.name, float(motion.rate_hz), q))
    return trials, skipped


def hdm05_paths() -> list[Path]:
    base = ROOT / 'data' / 'mocap' / 'hdm05'
    return sorted(p for p in base.rglob('*') if p.suffix.lower() in MOTION_SUFFIXES)


def bandai_paths() -> list[Path]:
    manifest = SHARED / 'MANIFEST.tsv'
    if not manifest.is_file():
        return []
    rows = [line.split('\t')[0] for line in manifest.read_text().splitlines()[1:]]
    return [
        SHARED / row
        for row in rows
        if row.startswith('bandai_namco/') and row.endswith('.bvh') and (SHARED / row).is_file()
    ]


def old_module() -> types.ModuleType | None:
    """streaming.py at :data:`OLD_COMMIT` as a module of the package, or None."""
    try:
        source = subprocess.run(
            ['git', '-C', str(ROOT), 'show', f'{OLD_COMMIT}:{OLD_PATH}'],
            check=True,
            capture_output=True,
            text=True,
        ).stdout
    except (OSError, subprocess.CalledProcessError):
        return None
    name = 'limit_filters._streaming_before_issue14'
    module = types.ModuleType(name)
    module.__package__ = 'limit_filters'
    sys.modules[name] = module  # dataclasses look their module up
    exec(compile(source.replace('cache=True', 'cache=False'), OLD_PATH, 'exec'), module.__dict__)
    return module


def stream(module: types.ModuleType, trial: Trial, limits: LimitArrays, window_s: float):
    options = ScalerOptions(lookahead_s=window_s, rate_hz=trial.rate_hz)
    scaler = module.StreamingJointLimitScaler(limits, options)
    period = int(round(1e9 / trial.rate_hz))
    stamps = period * np.arange(trial.q.shape[0], dtype=np.int64)
    return module.run_stream(scaler, stamps, trial.q)[1]


def row(
    module: types.ModuleType, trials: list[Trial], limits: LimitArrays, window_s: float
) -> tuple[float, float, float, int, int]:
    lo, hi, vmax = limits.min_position, limits.max_position, limits.max_velocity
    middle, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
    squares = 0.0
    count = 0
    worst = 0.0
    scaled = scaled_offline = fast = side = 0
    for trial in trials:
        x = trial.q
        offline, _ = scale_trajectory(x, limits, ScalerOptions(rate_hz=trial.rate_hz))
        y = stream(module, trial, limits, window_s)
        error = np.abs(y - offline)
        squares += float(np.sum(error**2))
        count += error.size
        worst = max(worst, float(error.max()))
        scaled += int(np.count_nonzero(y != x))
        scaled_offline += int(np.count_nonzero(offline != x))
        bound = np.abs(np.diff(x, axis=0)) + vmax / trial.rate_hz
        fast += int(np.count_nonzero(np.abs(np.diff(y, axis=0)) > bound + 1e-9))
        low, high = np.minimum(middle, x - half), np.maximum(middle, x + half)
        side += int(np.count_nonzero((y < low - 1e-9) | (y > high + 1e-9)))
    fraction = scaled / scaled_offline if scaled_offline else float('nan')
    return float(np.sqrt(squares / count)), worst, fraction, fast, side


def table(title: str, trials: list[Trial], limits: LimitArrays, modules: dict) -> None:
    frames = sum(t.q.shape[0] for t in trials)
    rates = sorted({t.rate_hz for t in trials})
    print(f'\n{title}: {len(trials)} trials, {frames} frames, {rates} Hz, {limits.size} joints')
    print(f'{"window [s]":>10} {"":>4} {"rms [rad]":>10} {"max [rad]":>10} {"scaled":>7}'
          f' {"fast":>6} {"side":>6}')  # fmt: skip
    offline_fast = offline_side = 0
    for window_s in WINDOWS_S:
        for label, module in modules.items():
            rms, worst, fraction, fast, side = row(module, trials, limits, window_s)
            print(f'{window_s:>10g} {label:>4} {rms:>10.4f} {worst:>10.3f} {fraction:>7.1%}'
                  f' {fast:>6d} {side:>6d}')  # fmt: skip
    lo, hi, vmax = limits.min_position, limits.max_position, limits.max_velocity
    for trial in trials:
        offline, _ = scale_trajectory(trial.q, limits, ScalerOptions(rate_hz=trial.rate_hz))
        bound = np.abs(np.diff(trial.q, axis=0)) + vmax / trial.rate_hz
        offline_fast += int(np.count_nonzero(np.abs(np.diff(offline, axis=0)) > bound + 1e-9))
        middle, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
        low = np.minimum(middle, trial.q - half)
        high = np.maximum(middle, trial.q + half)
        offline_side += int(np.count_nonzero((offline < low - 1e-9) | (offline > high + 1e-9)))
    print(
        f'{"offline":>10} {"":>4} {"":>10} {"":>10} {"":>7} {offline_fast:>6d} {offline_side:>6d}'
    )


def main() -> int:
    limits = load_robot_limits().limits
    modules: dict[str, types.ModuleType] = {}
    old = old_module()
    if old is not None:
        modules['old'] = old
    modules['new'] = streaming
    sets = [('HDM05 (data/mocap/hdm05)', hdm05_paths())]
    if SHARED.is_dir():
        sets.append(('Bandai-Namco (../shared/mocap)', bandai_paths()))
    else:
        print(f'{SHARED} is absent: HDM05 only')
    for title, paths in sets:
        trials, skipped = read_trials(paths, limits.names)
        for note in skipped:
            print(f'skipped {note}')
        table(title, trials, limits, modules)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
