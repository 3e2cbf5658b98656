"""Limit arrays with their names, reordering by name, options validated on construction."""

from __future__ import annotations

import math

import numpy as np
import pytest

from humanoid_description.robot_yaml import MAX_VELOCITY_FILTER_K_S
from limit_filters.errors import LimitFiltersError
from limit_filters.limits import (
    MAX_K_S,
    ScalerOptions,
    VelocityOptions,
    load_robot_limits,
    reorder,
)


def test_the_db_limits(robot) -> None:
    limits = robot.limits
    assert limits.size == 20 and 'L_SFE' in limits.names
    sfe = limits.select(['L_SFE'])
    np.testing.assert_allclose(sfe.min_position, np.radians([-45.0]))
    np.testing.assert_allclose(sfe.max_position, np.radians([100.0]))
    np.testing.assert_allclose(sfe.max_velocity, np.radians([100.0]))
    assert robot.k_s['L_EB'] == pytest.approx(0.2)
    assert ('L_SFE', 'L_SAA', 'L_HR') in robot.chains
    assert MAX_K_S == pytest.approx(MAX_VELOCITY_FILTER_K_S)


def test_robot_files_that_are_missing_name_the_file(tmp_path) -> None:
    missing = tmp_path / 'robot.urdf'
    with pytest.raises(LimitFiltersError, match=f'{missing}: no such file'):
        load_robot_limits(missing)


def test_reorder_by_name() -> None:
    q = np.arange(12.0).reshape(4, 3)
    out = reorder(q, ['a', 'b', 'c'], ['c', 'a'])
    assert np.array_equal(out, q[:, [2, 0]])
    assert np.array_equal(reorder(out, ['c', 'a'], ['a', 'c']), q[:, [0, 2]])
    assert np.array_equal(reorder(q[0], ['a', 'b', 'c'], ['b']), [1.0])


@pytest.mark.parametrize(
    ('names', 'to', 'match'),
    [
        (['a', 'b', 'c'], ['d'], "to_names: no joint named 'd'"),
        (['a', 'b', 'c'], ['a', 'a'], "to_names: joint 'a' is listed twice"),
        (['a', 'a', 'c'], ['a'], 'listed twice in the source'),
        (['a', 'b'], ['a'], 'expected a last axis of 2 joints'),
    ],
)
def test_reorder_refuses(names, to, match) -> None:
    with pytest.raises(LimitFiltersError, match=match):
        reorder(np.zeros((2, 3)), names, to)


@pytest.mark.parametrize(
    ('kwargs', 'match'),
    [
        ({'margin': -0.1}, 'margin: expected a finite number >= 0'),
        ({'margin': math.nan}, 'margin:'),
        ({'margin': '0.2'}, 'margin:'),
        ({'margin': True}, 'margin:'),
        ({'default_mode': 'shrink'}, 'default_mode: expected one of local, global'),
        ({'modes': {'L_EB': 'fast'}}, 'modes.L_EB: expected one of'),
        ({'modes': ['local']}, 'modes: expected a mapping'),
        ({'coupled_groups': 'abc'}, 'coupled_groups: expected a list'),
        ({'coupled_groups': (('a', 'b'), ())}, 'coupled_groups\\[1\\]: expected a non-empty'),
        ({'coupled_groups': (('a', 'b'), ('b',))}, "coupled_groups\\[1\\]: joint 'b' is already"),
        (
            {'coupled_groups': (('a', 'b'),), 'modes': {'b': 'clamp'}},
            "modes.b: 'clamp', but the joint is in coupled_groups\\[0\\]",
        ),
        ({'lookahead_s': -1.0}, 'lookahead_s: expected a finite number >= 0'),
        ({'rate_hz': 0}, 'rate_hz: expected a finite number > 0'),
        ({'recovery_s': 0.0}, 'recovery_s: expected a finite number > 0'),
    ],
)
def test_scaler_options_name_the_parameter(kwargs, match) -> None:
    with pytest.raises(LimitFiltersError, match=match):
        ScalerOptions(**kwargs)


@pytest.mark.parametrize(
    ('kwargs', 'match'),
    [
        ({'default_k_s': 0.0}, 'default_k_s: expected a finite number > 0'),
        ({'default_k_s': 0.7}, 'default_k_s: 0.7 makes the filter unstable'),
        ({'k_s': {'L_SFE': MAX_K_S}}, 'k_s.L_SFE: .* makes the filter unstable'),
        ({'k_s': {'L_SFE': 'x'}}, 'k_s.L_SFE: expected a finite number'),
        ({'lookahead_s': math.inf}, 'lookahead_s'),
        ({'rate_hz': -120.0}, 'rate_hz'),
    ],
)
def test_velocity_options_name_the_parameter(kwargs, match) -> None:
    with pytest.raises(LimitFiltersError, match=match):
        VelocityOptions(**kwargs)


def test_options_resolve_against_a_joint_order() -> None:
    options = ScalerOptions(
        modes={'c': 'clamp', 'd': 'global'},
        coupled_groups=(('a', 'b', 'x'),),
        default_mode='local',
    )
    modes, groups = options.resolve(['d', 'c', 'b', 'a', 'e'])
    assert modes == ('global', 'clamp', 'coupled', 'coupled', 'local')
    assert groups == ((3, 2),)  # 'x' is not in this trajectory
    with pytest.raises(LimitFiltersError, match="modes.c: no such joint in \\['a'\\]"):
        options.resolve(['a'])
    velocity = VelocityOptions(default_k_s=0.1, k_s={'b': 0.3})
    assert velocity.k_s_vector(['a', 'b']).tolist() == [0.1, 0.3]
    with pytest.raises(LimitFiltersError, match='k_s.b: no such joint'):
        velocity.k_s_vector(['a'])


def test_options_are_frozen() -> None:
    options = ScalerOptions(modes={'a': 'clamp'})
    with pytest.raises(AttributeError):
        options.margin = 0.5  # type: ignore[misc]
    with pytest.raises(TypeError):
        options.modes['a'] = 'local'  # type: ignore[index]
