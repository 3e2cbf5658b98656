"""The one limits value: :class:`LimitArrays` from ros2_control-style joint limits, validated
on construction, read-only, selected and reordered by name; position and speed clipping."""

from __future__ import annotations

import math

import numpy as np
import pytest

from humanoid_description.errors import DescriptionError
from humanoid_description.limits import LimitArrays, limit_arrays, name_index
from humanoid_description.urdf import JointLimits


def joint(name: str, **overrides: object) -> JointLimits:
    values: dict[str, object] = {
        'name': name,
        'has_position_limits': True,
        'min_position': -1.0,
        'max_position': 2.0,
        'has_velocity_limits': True,
        'max_velocity': 3.0,
        'has_effort_limits': False,
        'max_effort': math.inf,
    }
    values.update(overrides)
    return JointLimits(**values)  # type: ignore[arg-type]


def test_limit_arrays_from_ros2_control_limits() -> None:
    limits = {
        'a': joint('a'),
        'b': joint(
            'b',
            has_position_limits=False,
            min_position=-math.inf,
            max_position=math.inf,
            has_velocity_limits=False,
            max_velocity=math.inf,
        ),
        'c': joint('c', min_position=0.0, max_position=0.5, max_velocity=1.0),
    }
    arrays = limit_arrays(limits, ['c', 'a', 'b'])
    assert arrays.names == ('c', 'a', 'b')
    assert arrays.min_position.tolist() == [0.0, -1.0, -math.inf]
    assert arrays.max_position.tolist() == [0.5, 2.0, math.inf]
    assert arrays.max_velocity.tolist() == [1.0, 3.0, math.inf]
    assert limit_arrays(limits).names == ('a', 'b', 'c')
    with pytest.raises(DescriptionError, match="names: no limits for joint 'z'"):
        limit_arrays(limits, ['a', 'z'])


def test_a_disabled_limit_is_infinite_whatever_its_value() -> None:
    limits = {'a': joint('a', has_position_limits=False)}
    arrays = limit_arrays(limits)
    assert arrays.min_position[0] == -math.inf and arrays.max_position[0] == math.inf


@pytest.mark.parametrize(
    ('kwargs', 'match'),
    [
        ({'names': ('a', 'a')}, "names: joint 'a' is listed twice"),
        ({'min_position': [0.0, 3.0]}, "joint 'b': min_position \\(3.0\\) > max_position"),
        ({'max_velocity': [1.0, 0.0]}, "joint 'b': max_velocity: expected > 0"),
        ({'max_position': [1.0]}, 'max_position: expected shape \\(2,\\)'),
        ({'min_position': [np.nan, 0.0]}, 'min_position: NaN at joint index 0'),
    ],
)
def test_limit_arrays_validate(kwargs, match) -> None:
    args = {
        'names': ('a', 'b'),
        'min_position': [-1.0, -1.0],
        'max_position': [1.0, 1.0],
        'max_velocity': [1.0, 1.0],
    }
    args.update(kwargs)
    with pytest.raises(DescriptionError, match=match):
        LimitArrays(**args)


def test_limit_arrays_are_read_only() -> None:
    arrays = LimitArrays(('a',), [-1.0], [1.0], [1.0])
    with pytest.raises(ValueError, match='read-only'):
        arrays.max_position[0] = 5.0


def test_select_reorders_limits() -> None:
    arrays = LimitArrays(('a', 'b'), [-1.0, -2.0], [1.0, 2.0], [1.0, 2.0])
    picked = arrays.select(['b', 'a'])
    assert picked.names == ('b', 'a') and picked.min_position.tolist() == [-2.0, -1.0]


def test_name_index_maps_by_name() -> None:
    assert name_index(['x', 'y'], ['y', 'x']).tolist() == [1, 0]
    with pytest.raises(DescriptionError, match="to: no joint named 'z'"):
        name_index(['x', 'y'], ['z'], 'to')


def test_effort_limits_and_clipping() -> None:
    limits = {
        'a': joint('a', has_effort_limits=True, max_effort=40.0),
        'b': joint('b'),
    }
    arrays = limit_arrays(limits)
    assert arrays.effort.tolist() == [40.0, math.inf]
    assert arrays.select(['b', 'a']).effort.tolist() == [math.inf, 40.0]
    assert arrays.clip([[5.0, -5.0]]).tolist() == [[2.0, -1.0]]
    assert arrays.clip_velocity([-9.0, 1.0]).tolist() == [-3.0, 1.0]
    with pytest.raises(DescriptionError, match="joint 'a': max_effort: expected > 0"):
        LimitArrays(('a',), [-1.0], [1.0], [1.0], max_effort=[0.0])
