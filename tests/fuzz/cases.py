"""Every fuzz case as one list: an id, a group, what its input is, how to build and run it.

Bag mutations (:mod:`fuzz.bags`) run through ``inspect BAG``, ``report RUN`` and
``bag_replay -p bag:=BAG -p rate_scale:=inf``; a few through ``run_trials --trials BAG
--iterations 0 --timeout 20`` (slow: a whole graph). Parameter files (:mod:`fuzz.params`)
run the node; bad arguments (:mod:`fuzz.args`) the tool.

``SAMPLE`` is the fast sample ``make test`` runs (one case of each class, on the cheapest
entry point); the rest are ``@pytest.mark.stress``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from . import args, bags, params
from .outcome import Invocation

BAG_ENTRIES = ('inspect', 'report', 'bag_replay')
#: the bag mutations run_trials also gets (a graph per case: ~15 s each)
RUN_TRIALS_BAGS = (
    'intact',
    'truncate-chunk-payload',
    'meta-dup-file',
    'meta-compression-mode-7',
    'content-wrong-schema-name',
    'content-time-jump',
)

SAMPLE = frozenset(
    {
        # bags, through inspect
        'intact.inspect',
        'truncate-magic.inspect',
        'truncate-chunk-payload.inspect',
        'truncate-summary-channel.inspect',
        'truncate-footer.inspect',
        'truncate-offset-0.inspect',
        'flip-chunk-payload.inspect',
        'flip-message-index-length.inspect',
        'flip-summary-schema-name.inspect',
        'flip-footer-crc.inspect',
        'meta-count-topic.inspect',
        'meta-dup-file.inspect',
        'meta-file-is-fifo.inspect',
        'meta-file-escapes.inspect',
        'meta-other-trial-file.inspect',
        'meta-unparsable.inspect',
        'meta-compression-mode-7.inspect',
        'content-truncated-cdr.inspect',
        'content-nan-positions.inspect',
        'content-time-jump.inspect',
        # parameter files
        'params-velocity_limiter-default_k_s-nan',
        'params-db_sim-yaml-missing',
        'params-ik_mapper-yaml-unparsable',
        'params-learner-yaml-other-node',
        'params-joint_limit_scaler-rate_hz-wrong-type',
        # arguments
        'args-run_trials-trials-folder',
        'args-limit-input-zero-joints',
        'args-retarget-map-npz',
        'args-report-dir-is-file',
        'args-learn-params-npz',
    }
)


@dataclass(frozen=True)
class Case:
    """One fuzz case.

    Attributes:
        id: readable, unique (the pytest id).
        group: the table's row (``truncate:inspect``, ``params:db_sim``, ``args:limit``).
        expect: ``damaged``, ``benign`` or ``intact``.
        build: makes the input in a folder, returns how to run it.
        why: for benign and intact cases, why they may (must) pass.
    """

    id: str
    group: str
    expect: str
    build: Callable[[Path], Invocation]
    why: str = ''

    @property
    def sample(self) -> bool:
        """In ``make test``'s fast sample."""
        return self.id in SAMPLE


def _bag_invocation(entry: str, mutation: bags.Mutation) -> Callable[[Path], Invocation]:
    def build(tmp: Path) -> Invocation:
        bag = bags.damaged_copy(mutation, tmp)
        where = (str(bag),)
        if entry == 'inspect':
            return Invocation(('mocap_bridge', 'inspect', str(bag)), where, timeout_s=20.0)
        if entry == 'report':
            run_dir = bag.parent.parent
            return Invocation(('puppet_bringup', 'report', str(run_dir)), where, 60.0)
        if entry == 'bag_replay':
            ros = ('-p', f'bag:={bag}', '-p', 'rate_scale:=inf')
            return Invocation(('mocap_bridge', 'bag_replay', '--ros-args', *ros), where, 30.0)
        assert entry == 'run_trials', entry
        argv = ('--trials', str(bag), '--iterations', '0', '--timeout', '20')
        out = ('--out', str(tmp / 'out'))
        return Invocation(('puppet_bringup', 'run_trials', *argv, *out), where, 120.0)

    return build


def _family(mutation_id: str) -> str:
    return mutation_id.split('-')[0]


def bag_cases() -> list[Case]:
    """Every bag mutation through every bag entry point (run_trials: a few)."""
    out = []
    for mutation in bags.all_mutations():
        entries = [*BAG_ENTRIES]
        if mutation.id in RUN_TRIALS_BAGS:
            entries.append('run_trials')
        for entry in entries:
            out.append(
                Case(
                    f'{mutation.id}.{entry}',
                    f'bag-{_family(mutation.id)}:{entry}',
                    mutation.expect,
                    _bag_invocation(entry, mutation),
                    mutation.why,
                )
            )
    return out


def param_cases() -> list[Case]:
    """Every broken parameter file (and one valid per node)."""
    return [Case(c.id, f'params:{c.node}', c.expect, c.build) for c in params.cases()]


def arg_cases() -> list[Case]:
    """Every bad command line (and the controls)."""
    return [Case(c.id, f'args:{c.tool}', c.expect, c.build) for c in args.cases()]


def all_cases() -> list[Case]:
    """Every case; the ids are unique."""
    out = [*bag_cases(), *param_cases(), *arg_cases()]
    ids = [c.id for c in out]
    assert len(set(ids)) == len(ids), 'duplicate case ids'
    assert SAMPLE <= set(ids), f'unknown sample ids: {sorted(SAMPLE - set(ids))}'
    return out
