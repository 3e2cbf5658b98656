"""Bad arguments for the command-line tools: run_trials, report, inspect, limit, retarget,
learn.

Missing files, folders where a file is expected and files where a folder is, wrong file
kinds (an npz where a YAML or URDF is expected, a YAML where an npz is), negative, zero, NaN
and infinite numbers, zero joints and damaged arrays (NaN, complex, 1e300 in one frame).
One valid run per tool (but ``learn`` and ``run_trials``: slow) is the control.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .bags import BAG, TRIAL
from .outcome import ROOT, Invocation

AMC = ROOT / 'data/mocap/hdm05/amc/rotateArmsBothBackward1Reps' / f'{TRIAL}.amc'
C3D = ROOT / 'data/mocap/hdm05/c3d' / f'{TRIAL}.C3D'
#: the DB's arm joints (the limit CLI's input names robot joints)
ARM = ('L_SFE', 'L_SAA', 'L_HR', 'L_EB', 'R_SFE', 'R_SAA', 'R_HR', 'R_EB')
TOOLS = {
    'run_trials': 'puppet_bringup',
    'report': 'puppet_bringup',
    'inspect': 'mocap_bridge',
    'limit': 'limit_filters',
    'retarget': 'retarget_core',
    'learn': 'puppet_bringup',
}


def trial_npz(path: Path, edit: Callable[[dict[str, np.ndarray]], None] | None = None) -> Path:
    """A retargeted trial for ``limit`` (1 s at 120 Hz, arm joints inside their limits)."""
    t = np.arange(120) / 120.0
    q = 0.4 + 0.3 * np.sin(2 * np.pi * t[:, None] * (1 + np.arange(len(ARM))[None, :] / 4))
    data: dict[str, np.ndarray] = {'names': np.array(ARM), 't': t, 'q': q}
    if edit is not None:
        edit(data)
    np.savez(path, **data)  # type: ignore[arg-type]
    return path


def _npz(tmp: Path) -> Path:
    return trial_npz(tmp / 'trial.npz')


def _yaml(tmp: Path) -> Path:
    path = tmp / 'settings.yaml'
    path.write_text('gain: 1.0\n')
    return path


def _folder(tmp: Path) -> Path:
    path = tmp / 'folder'
    path.mkdir(exist_ok=True)
    return path


def _file(tmp: Path) -> Path:
    path = tmp / 'plain.txt'
    path.write_text('not a folder\n')
    return path


def _empty(tmp: Path, name: str) -> Path:
    path = tmp / name
    path.write_bytes(b'')
    return path


def _missing(tmp: Path, name: str) -> Path:
    return tmp / 'absent' / name


@dataclass(frozen=True)
class ArgCase:
    """One bad (or, for the controls, good) command line.

    Attributes:
        id: ``args-<tool>-<what>``.
        tool: the command.
        make: makes the inputs in a folder and returns (the arguments, the locators: the
            last stderr line must name one).
        expect: ``damaged`` or ``intact``.
        timeout_s: longest run [s].
    """

    id: str
    tool: str
    make: Callable[[Path], tuple[list[str], tuple[str, ...]]]
    expect: str = 'damaged'
    timeout_s: float = 60.0

    def build(self, tmp: Path) -> Invocation:
        """Make the inputs in ``tmp`` and say how to run the tool."""
        tmp.mkdir(parents=True, exist_ok=True)
        argv, locators = self.make(tmp)
        return Invocation(
            argv=(TOOLS[self.tool], self.tool, *argv),
            locators=locators,
            timeout_s=self.timeout_s,
        )


def _case(tool: str, what: str, make: Callable[..., tuple[list[str], tuple[str, ...]]],
          **kw: object) -> ArgCase:  # fmt: skip
    return ArgCase(f'args-{tool}-{what}', tool, make, **kw)  # type: ignore[arg-type]


_VALUE_NAMES = {'-1': 'negative', '0': 'zero', '1e300': 'huge'}


def _option(
    tool: str, base: Callable[[Path], list[str]], option: str, value: str, name: str = ''
) -> ArgCase:
    """``tool BASE... OPTION VALUE``, where VALUE is bad (named ``name`` in the id)."""
    what = f'{option.lstrip("-")}-{name or _VALUE_NAMES.get(value, value)}'
    # the option, or its name as a message spells it (--k-s: k_s, --performer-regex:
    # performer regex)
    name_ = option.lstrip('-')
    where = (option, name_, name_.replace('-', '_'), name_.replace('-', ' '))
    return _case(tool, what, lambda tmp: ([*base(tmp), option, value], where))


def _run_trials() -> list[ArgCase]:
    def out(tmp: Path) -> list[str]:
        return ['--out', str(tmp / 'out')]

    def bag_run(tmp: Path) -> list[str]:
        return ['--trials', str(BAG), '--iterations', '0', '--timeout', '20', *out(tmp)]

    def with_trials(
        make: Callable[[Path], Path],
    ) -> Callable[[Path], tuple[list[str], tuple[str, ...]]]:
        def args(tmp: Path) -> tuple[list[str], tuple[str, ...]]:
            path = make(tmp)
            return ['--trials', str(path), '--iterations', '0', *out(tmp)], (str(path),)

        return args

    def out_is_file(tmp: Path) -> tuple[list[str], tuple[str, ...]]:
        path = _file(tmp)
        return ['--trials', str(BAG), '--iterations', '0', '--out', str(path)], (str(path),)

    cases = [
        _case('run_trials', 'trials-missing', with_trials(lambda t: _missing(t, 'x.amc'))),
        _case('run_trials', 'trials-folder', with_trials(_folder)),
        _case('run_trials', 'trials-npz', with_trials(_npz)),
        _case('run_trials', 'trials-empty-amc', with_trials(lambda t: _empty(t, 'x.amc'))),
        _case(
            'run_trials',
            'trials-glob-matches-nothing',
            lambda tmp: (
                ['--trials', str(tmp / '*.amc'), '--iterations', '0', *out(tmp)],
                (str(tmp / '*.amc'),),
            ),
        ),
        _case('run_trials', 'out-is-file', out_is_file),
    ]
    for option, values in (
        ('--timeout', ('-1', '0', 'nan')),
        ('--iterations', ('-1',)),
        ('--rate-scale', ('0', '-1', 'nan')),
        ('--mode', ('bogus',)),
    ):
        cases += [_option('run_trials', bag_run, option, value) for value in values]
    return cases


def _report() -> list[ArgCase]:
    def run_dir(tmp: Path) -> list[str]:
        import shutil

        bags = tmp / 'run' / 'bags'
        bags.mkdir(parents=True, exist_ok=True)
        if not (bags / BAG.name).exists():
            shutil.copytree(BAG, bags / BAG.name)
        return [str(tmp / 'run')]

    def given(make: Callable[[Path], Path]) -> Callable[[Path], tuple[list[str], tuple[str, ...]]]:
        def args(tmp: Path) -> tuple[list[str], tuple[str, ...]]:
            path = make(tmp)
            return [str(path)], (str(path),)

        return args

    return [
        _case('report', 'valid', lambda tmp: (run_dir(tmp), ()), expect='intact'),
        _case('report', 'dir-missing', given(lambda t: _missing(t, 'run'))),
        _case('report', 'dir-is-file', given(_file)),
        _case('report', 'dir-empty', given(_folder)),
        _case('report', 'dir-is-npz', given(_npz)),
        _option('report', run_dir, '--performer-regex', '(unclosed', 'unparsable'),
        _option('report', run_dir, '--performer-regex', 'HDM', 'no-group'),
        _option('report', run_dir, '--align', 'bogus'),
    ]


def _inspect() -> list[ArgCase]:
    def given(make: Callable[[Path], Path]) -> Callable[[Path], tuple[list[str], tuple[str, ...]]]:
        def args(tmp: Path) -> tuple[list[str], tuple[str, ...]]:
            path = make(tmp)
            return [str(path)], (str(path),)

        return args

    def asf_npz(tmp: Path) -> tuple[list[str], tuple[str, ...]]:
        path = _npz(tmp)
        return [str(AMC), '--asf', str(path)], (str(path), '--asf')

    return [
        _case('inspect', 'valid', lambda tmp: ([str(AMC)], ()), expect='intact'),
        _case('inspect', 'file-missing', given(lambda t: _missing(t, 'x.amc'))),
        _case('inspect', 'file-folder', given(_folder)),
        _case('inspect', 'file-npz', given(_npz)),
        _case('inspect', 'file-empty-amc', given(lambda t: _empty(t, 'x.amc'))),
        _case('inspect', 'file-empty-c3d', given(lambda t: _empty(t, 'x.c3d'))),
        _case('inspect', 'asf-npz', asf_npz),
        _option('inspect', lambda tmp: [str(C3D)], '--max-gap', '-1'),
        _option('inspect', lambda tmp: [str(C3D)], '--max-gap', 'nan'),
        _option('inspect', lambda tmp: [str(AMC)], '--length-unit', '-1'),
        _option('inspect', lambda tmp: [str(AMC)], '--length-unit', 'nan'),
    ]


def _limit() -> list[ArgCase]:
    def base(tmp: Path) -> list[str]:
        return [str(_npz(tmp)), '--out', str(tmp / 'limited.npz')]

    def trial(what: str, edit: Callable[[dict[str, np.ndarray]], None]) -> ArgCase:
        def args(tmp: Path) -> tuple[list[str], tuple[str, ...]]:
            path = trial_npz(tmp / f'{what}.npz', edit)
            return [str(path), '--out', str(tmp / 'limited.npz')], (str(path),)

        return _case('limit', f'input-{what}', args)

    def zero_joints(d: dict[str, np.ndarray]) -> None:
        d['names'], d['q'] = np.array([], dtype=str), np.zeros((len(d['t']), 0))

    def nan_frame(d: dict[str, np.ndarray]) -> None:
        d['q'][40, 3] = np.nan

    def complex_q(d: dict[str, np.ndarray]) -> None:
        d['q'] = d['q'] + 0.1j

    def huge_frame(d: dict[str, np.ndarray]) -> None:
        d['q'][40, 3] = 1e300

    def wrong_width(d: dict[str, np.ndarray]) -> None:
        d['q'] = d['q'][:, :-1]

    def unknown_joint(d: dict[str, np.ndarray]) -> None:
        d['names'] = np.array([*ARM[:-1], 'X_NOPE'])

    def t_backwards(d: dict[str, np.ndarray]) -> None:
        d['t'][50] = d['t'][10]

    def q_missing(d: dict[str, np.ndarray]) -> None:
        del d['q']

    def swap(kind: str, make: Callable[[Path], Path], option: str) -> ArgCase:
        def args(tmp: Path) -> tuple[list[str], tuple[str, ...]]:
            path = make(tmp)
            return [*base(tmp), option, str(path)], (str(path), option)

        return _case('limit', f'{option.lstrip("-")}-{kind}', args)

    def input_is(kind: str, make: Callable[[Path], Path]) -> ArgCase:
        def args(tmp: Path) -> tuple[list[str], tuple[str, ...]]:
            path = make(tmp)
            return [str(path), '--out', str(tmp / 'limited.npz')], (str(path),)

        return _case('limit', f'input-{kind}', args)

    def out_dir(tmp: Path) -> tuple[list[str], tuple[str, ...]]:
        path = _folder(tmp)
        return [str(_npz(tmp)), '--out', str(path)], (str(path), '--out')

    cases = [
        _case('limit', 'valid', lambda tmp: (base(tmp), ()), expect='intact'),
        input_is('missing', lambda t: _missing(t, 'x.npz')),
        input_is('folder', _folder),
        input_is('yaml', _yaml),
        input_is('empty', lambda t: _empty(t, 'x.npz')),
        trial('zero-joints', zero_joints),
        trial('nan-frame', nan_frame),
        trial('complex-q', complex_q),
        trial('huge-frame', huge_frame),
        trial('q-wrong-width', wrong_width),
        trial('unknown-joint', unknown_joint),
        trial('t-backwards', t_backwards),
        trial('q-missing', q_missing),
        _case('limit', 'out-is-folder', out_dir),
        swap('npz', _npz, '--robot-urdf'),
        swap('npz', _npz, '--robot-config'),
        swap('missing', lambda t: _missing(t, 'db.yaml'), '--robot-config'),
        _case(
            'limit',
            'joint-mode-unknown-joint',
            lambda tmp: ([*base(tmp), '--joint-mode', 'X_NOPE=clamp'], ('X_NOPE',)),
        ),
    ]
    for option, values in (
        ('--margin', ('-1', 'nan', 'inf')),
        ('--k-s', ('-1', 'nan', '0', '1e300')),
        ('--rate', ('0', '-1', 'nan', 'inf')),
        ('--mode', ('bogus',)),
    ):
        cases += [_option('limit', base, option, value) for value in values]
    return cases


def _retarget() -> list[ArgCase]:
    def base(tmp: Path) -> list[str]:
        return [str(AMC), '--out', str(tmp / 'retarget.npz')]

    def swap(kind: str, make: Callable[[Path], Path], option: str) -> ArgCase:
        def args(tmp: Path) -> tuple[list[str], tuple[str, ...]]:
            path = make(tmp)
            return [*base(tmp), option, str(path)], (str(path), option)

        return _case('retarget', f'{option.lstrip("-")}-{kind}', args)

    def file_is(kind: str, make: Callable[[Path], Path]) -> ArgCase:
        def args(tmp: Path) -> tuple[list[str], tuple[str, ...]]:
            path = make(tmp)
            return [str(path), '--out', str(tmp / 'retarget.npz')], (str(path),)

        return _case('retarget', f'file-{kind}', args)

    def out_dir(tmp: Path) -> tuple[list[str], tuple[str, ...]]:
        path = _folder(tmp)
        return [str(AMC), '--out', str(path)], (str(path), '--out')

    cases = [
        _case('retarget', 'valid', lambda tmp: (base(tmp), ()), expect='intact'),
        file_is('missing', lambda t: _missing(t, 'x.amc')),
        file_is('folder', _folder),
        file_is('npz', _npz),
        file_is('empty-amc', lambda t: _empty(t, 'x.amc')),
        swap('npz', _npz, '--map'),
        swap('missing', lambda t: _missing(t, 'map.yaml'), '--map'),
        swap('npz', _npz, '--robot-map'),
        swap('yaml', _yaml, '--robot-urdf'),
        swap('npz', _npz, '--asf'),
        _case('retarget', 'out-is-folder', out_dir),
    ]
    for option, values in (
        ('--threshold-deg', ('-1', 'nan', '1e300')),
        ('--track-window', ('0', '-1')),
    ):
        cases += [_option('retarget', base, option, value) for value in values]
    return cases


def _learn() -> list[ArgCase]:
    def base(tmp: Path) -> list[str]:
        return [str(AMC), '--iterations', '1', '--out', str(tmp / 'learn')]

    def params(kind: str, make: Callable[[Path], Path]) -> ArgCase:
        def args(tmp: Path) -> tuple[list[str], tuple[str, ...]]:
            path = make(tmp)
            extra = ('gain',) if kind == 'gain-nan' else ()
            return [*base(tmp), '--params', str(path)], (str(path), '--params', *extra)

        return _case('learn', f'params-{kind}', args)

    def params_text(name: str, text: str) -> Callable[[Path], Path]:
        def make(tmp: Path) -> Path:
            path = tmp / name
            path.write_text(text)
            return path

        return make

    def file_is(kind: str, make: Callable[[Path], Path]) -> ArgCase:
        def args(tmp: Path) -> tuple[list[str], tuple[str, ...]]:
            path = make(tmp)
            return [str(path), '--out', str(tmp / 'learn')], (str(path),)

        return _case('learn', f'file-{kind}', args)

    def out_file(tmp: Path) -> tuple[list[str], tuple[str, ...]]:
        path = _file(tmp)
        return [str(AMC), '--iterations', '1', '--out', str(path)], (str(path), '--out')

    cases = [
        file_is('missing', lambda t: _missing(t, 'x.amc')),
        file_is('folder', _folder),
        file_is('npz', _npz),
        params('npz', _npz),
        params('missing', lambda t: _missing(t, 'learner.yaml')),
        params('unparsable', params_text('bad.yaml', 'learner: {ros__parameters: [\n')),
        params(
            'gain-nan',
            params_text('nan.yaml', 'learner:\n  ros__parameters:\n    gain: .nan\n'),
        ),
        _case('learn', 'out-is-file', out_file),
    ]
    cases += [
        _option('learn', lambda tmp: [str(AMC), '--out', str(tmp / 'learn')], '--iterations', v)
        for v in ('-1', '0')
    ]
    return cases


def cases() -> list[ArgCase]:
    """Every bad command line, and the controls."""
    return [*_run_trials(), *_report(), *_inspect(), *_limit(), *_retarget(), *_learn()]
