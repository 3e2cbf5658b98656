"""One latency budget for the chain (issue 14, item 1): the rule, the nodes' parameters,
``run_trials --profile / --latency-budget``.

The budget's end-to-end latency in the running graph is measured by ``bench/bench_live.py``
(``live_latency_ms_p99``) and checked from a live run's bags in ``test_live_mode.py``.
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest
import yaml

from limit_filters.errors import LimitFiltersError
from limit_filters.joint_limit_scaler_node import ScalerParams
from limit_filters.limits import lookahead_frames
from limit_filters.velocity_limiter_node import VelocityParams
from puppet_bringup import ros_orchestrator, run_plan
from puppet_bringup.errors import BringupError
from puppet_graph import latency_budget
from puppet_graph.latency_budget import PROFILES, STAGES, split_budget
from retarget_core.errors import RetargetConfigError
from retarget_core.ik_mapper_node import IkParams

ROOT = Path(__file__).resolve().parents[1]
SHORT = ROOT / (
    'data/mocap/hdm05/amc/rotateArmsBothBackward1Reps/HDM_tr_rotateArmsBothBackward1Reps_015_120.amc'
)


@pytest.mark.parametrize('rate', [30.0, 60.0, 100.0, 120.0, 240.0, 1000.0])
@pytest.mark.parametrize('budget', [0.0, 0.01, 0.05, 0.1, 0.15, 0.25, 0.5, 0.75, 2.0])
def test_the_shares_fill_the_budget_and_never_exceed_it(budget: float, rate: float) -> None:
    frames = split_budget(budget, rate)
    assert set(frames) == set(STAGES)
    assert all(isinstance(n, int) and n >= 0 for n in frames.values())
    assert sum(frames.values()) == math.floor(budget * rate + 1e-9)
    assert sum(frames.values()) / rate <= budget + 1e-12


def test_the_shares_grow_with_the_budget() -> None:
    previous = split_budget(0.0, 120.0)
    for ms in range(1, 2001):
        frames = split_budget(ms / 1000, 120.0)
        assert all(frames[s] >= previous[s] for s in STAGES), ms
        previous = frames


def test_the_shipped_profiles() -> None:
    """live: 3 + 0 + 15 frames at 120 Hz (0.15 s); fidelity: 3 + 27 + 60 (0.75 s, the three
    0.25 s windows' old total)."""
    assert PROFILES == {'live': 0.15, 'fidelity': 0.75}
    assert split_budget(0.15, 120.0) == {
        'ik_mapper': 3,
        'joint_limit_scaler': 0,
        'velocity_limiter': 15,
    }
    assert split_budget(0.75, 120.0) == {
        'ik_mapper': 3,
        'joint_limit_scaler': 27,
        'velocity_limiter': 60,
    }
    # at 30 Hz (Bandai) the live budget holds 4 frames: all to the velocity limiter
    assert split_budget(0.15, 30.0) == {
        'ik_mapper': 0,
        'joint_limit_scaler': 0,
        'velocity_limiter': 4,
    }


@pytest.mark.parametrize(('budget', 'rate'), [(-0.1, 120.0), (math.nan, 120.0), (0.1, 0.0)])
def test_a_bad_budget_is_refused(budget: float, rate: float) -> None:
    with pytest.raises(ValueError, match='latency budget'):
        split_budget(budget, rate)


def node_frames(budget: float, rate: float, **own: float) -> dict[str, int]:
    """Each node's lookahead [frames] at ``rate`` from its parameters, as the nodes compute it."""
    ik = IkParams(latency_budget_s=budget, **own).lookahead_frames(rate)
    scaler = ScalerParams(latency_budget_s=budget, **own).lookahead_at(rate)
    velocity = VelocityParams(latency_budget_s=budget, **own).lookahead_at(rate)
    return {
        'ik_mapper': ik,
        'joint_limit_scaler': lookahead_frames(scaler, rate),
        'velocity_limiter': lookahead_frames(velocity, rate),
    }


@pytest.mark.parametrize('rate', [30.0, 120.0, 1000.0])
@pytest.mark.parametrize('budget', [0.0, 0.05, 0.15, 0.75])
def test_each_node_takes_its_share(budget: float, rate: float) -> None:
    assert node_frames(budget, rate) == split_budget(budget, rate)


def test_a_nodes_own_lookahead_overrides_its_share() -> None:
    assert node_frames(0.15, 120.0, lookahead_s=0.25) == dict.fromkeys(STAGES, 30)
    assert node_frames(0.15, 120.0, lookahead_s=0.0) == dict.fromkeys(STAGES, 0)


@pytest.mark.parametrize(
    ('params', 'error'),
    [
        (IkParams, RetargetConfigError),
        (ScalerParams, LimitFiltersError),
        (VelocityParams, LimitFiltersError),
    ],
)
@pytest.mark.parametrize(
    ('given', 'message'),
    [
        ({'latency_budget_s': -0.1}, 'latency_budget_s: expected 0 <= latency_budget_s <= 10'),
        ({'latency_budget_s': math.nan}, 'latency_budget_s: expected'),
        ({'latency_budget_s': 11.0}, 'latency_budget_s: expected'),
        ({'lookahead_s': -0.25}, "lookahead_s: -1 takes this stage's share .* got -0.25"),
        ({'lookahead_s': math.nan}, 'lookahead_s: -1 takes'),
    ],
)
def test_bad_budget_parameters_are_refused(
    params: type, error: type[Exception], given: dict[str, float], message: str
) -> None:
    with pytest.raises(error, match=message):
        params(**given)


def parsed(*args: str) -> run_plan.RunOptions:
    return run_plan.run_options(run_plan.arguments_parser().parse_args(list(args)))


def test_run_trials_profile_and_budget(tmp_path: Path) -> None:
    base = ('--trials', str(SHORT), '--out', str(tmp_path))
    assert parsed(*base).latency_budget_s == PROFILES['fidelity']
    assert parsed(*base, '--profile', 'live').latency_budget_s == PROFILES['live']
    assert parsed(*base, '--profile', 'live', '--latency-budget', '0.1').latency_budget_s == 0.1
    orchestrator = ros_orchestrator.Orchestrator(parsed(*base, '--profile', 'live'), {})
    budgets = {}
    for process in orchestrator.nodes:
        files = [
            process.command[i + 1] for i, a in enumerate(process.command) if a == '--params-file'
        ]
        override = yaml.safe_load(Path(files[-1]).read_text())[process.name]['ros__parameters']
        if len(files) > 1 and 'latency_budget_s' in override:
            budgets[process.name] = override['latency_budget_s']
    assert budgets == dict.fromkeys(STAGES, 0.15)


@pytest.mark.parametrize('value', ['nan', '-1', '11'])
def test_run_trials_refuses_a_bad_budget(tmp_path: Path, value: str) -> None:
    with pytest.raises(BringupError, match='--latency-budget: expected'):
        parsed('--trials', str(SHORT), '--out', str(tmp_path), '--latency-budget', value)


def test_profile_budget_names_the_known_profiles() -> None:
    with pytest.raises(ValueError, match='live, fidelity'):
        latency_budget.profile_budget('fast')
