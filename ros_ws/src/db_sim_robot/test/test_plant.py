"""A plant the software does not know exactly, and flow-limited actuators (issue 18).

- ``saturated_speed``: unchanged up to the limit, C¹ at it (slope 1 on both sides),
  increasing, never above 1.05 times the limit; an infinite limit changes nothing.
- A joint driven far past its limit by the servo (a step of 1 rad against the DB's gains) moves
  no faster than 1.05 times its limit; without the flow limit it overshoots it.
- ``load_mismatch``: the shipped sets by name, a YAML file by path; a bad file, key or value
  names the file and the key.
- ``realistic`` applied: every link's mass and inertia within ±20 % of the description's (not
  all equal to it), the lag 30 ms, friction ×2, damping ×1.5; ``exact`` changes nothing.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from db_sim_robot.errors import SimulationError
from db_sim_robot.plant import PlantMismatch, load_mismatch
from db_sim_robot.simulation import FLOW_MARGIN, DBSimulation, saturated_speed


def test_saturated_speed_is_the_speed_up_to_the_limit_and_bends_smoothly_below_5_percent() -> None:
    limit = 2.0
    v = np.linspace(-10 * limit, 10 * limit, 20001)
    out = saturated_speed(v, limit)
    inside = np.abs(v) <= limit
    assert np.array_equal(out[inside], v[inside])
    assert np.all(np.abs(out) <= (1 + FLOW_MARGIN) * limit)
    assert np.all(np.diff(out) >= 0)  # no speed is mapped back (flat where tanh is 1.0)
    assert np.all(np.diff(out[np.abs(v) < 1.5 * limit]) > 0)
    slope = np.gradient(out, v)
    near = np.abs(np.abs(v) - limit) < 1e-2
    assert np.allclose(slope[near], 1.0, atol=0.02)  # C¹ at the limit
    assert np.array_equal(saturated_speed(v, np.inf), v)


def test_a_servo_step_moves_the_joint_no_faster_than_105_percent_of_its_limit() -> None:
    speeds = {}
    for flow in (True, False):
        sim = DBSimulation(flow_limit=flow)
        sim.reset()
        j = sim.names.index('L_EB')
        target = np.zeros(len(sim.names))
        target[j] = 1.0  # a 1 rad step: the servo pushes far past the speed limit
        zero = np.zeros(len(sim.names))
        top = 0.0
        for _ in range(600):
            sim.step(target, zero, zero)
            top = max(top, abs(sim.qd[j]) / sim.envelope.max_velocity[j])
        speeds[flow] = top
    assert speeds[True] <= 1 + FLOW_MARGIN
    assert speeds[False] > 1.2, speeds  # what the flow limit prevents


def test_the_shipped_mismatches_load_by_name() -> None:
    assert load_mismatch('exact') == PlantMismatch()
    assert load_mismatch('').exact
    realistic = load_mismatch('realistic')
    assert realistic.name == 'realistic' and not realistic.exact
    assert realistic.mass_scale == (0.8, 1.2) and realistic.lag_scale == 1.5


@pytest.mark.parametrize(
    ('text', 'key'),
    [
        ('mass_scale: [1.2, 0.8]\n', 'mass_scale'),
        ('mass_scale: -1\n', 'mass_scale'),
        ('inertia_scale: heavy\n', 'inertia_scale'),
        ('inertia_scale: [0.9, 1.1, 1.2]\n', 'inertia_scale'),
        ('lag_scale: 0\n', 'lag_scale'),
        ('friction_scale: .nan\n', 'friction_scale'),
        ('damping_scale: yes\n', 'damping_scale'),
        ('seed: 1.5\n', 'seed'),
        ('masses: 2\n', 'unknown keys'),
        ('- 1\n', 'expected a mapping'),
        ('mass_scale: [1\n', 'cannot read it'),
    ],
)
def test_a_bad_mismatch_file_names_the_file_and_the_key(
    tmp_path: Path, text: str, key: str
) -> None:
    path = tmp_path / 'plant.yaml'
    path.write_text(text)
    with pytest.raises(SimulationError, match=key) as err:
        load_mismatch(str(path))
    assert str(path) in str(err.value)


def test_an_unknown_mismatch_is_refused_with_the_shipped_ones_listed() -> None:
    with pytest.raises(SimulationError, match='exact, realistic'):
        load_mismatch('heavy')


def test_realistic_changes_the_plant_and_exact_does_not() -> None:
    nominal = DBSimulation().model
    exact = DBSimulation(plant=load_mismatch('exact')).model
    real = DBSimulation(plant=load_mismatch('realistic')).model
    for field in ('body_mass', 'body_inertia', 'dof_frictionloss', 'dof_damping'):
        assert np.array_equal(getattr(exact, field), getattr(nominal, field)), field
    moving = nominal.body_mass > 0
    ratio = real.body_mass[moving] / nominal.body_mass[moving]
    assert np.all((ratio >= 0.8) & (ratio <= 1.2)) and ratio.std() > 0.05
    inertia = real.body_inertia[moving] / nominal.body_inertia[moving]
    assert np.all((inertia >= 0.8) & (inertia <= 1.2))
    assert np.allclose(real.actuator_dynprm[:, 0], 1.5 * nominal.actuator_dynprm[:, 0])
    assert np.allclose(real.actuator_dynprm[:, 0], 0.03)
    assert np.allclose(real.dof_frictionloss, 2.0 * nominal.dof_frictionloss)
    assert np.allclose(real.dof_damping, 1.5 * nominal.dof_damping)
    again = DBSimulation(plant=load_mismatch('realistic')).model
    assert np.array_equal(again.body_mass, real.body_mass)  # seeded: the same plant every run
