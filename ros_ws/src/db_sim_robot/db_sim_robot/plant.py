"""The simulated plant as it differs from the robot's description (issue 18; no ROS here).

A real robot is never its model. The learner (``tracking_learner``) computes its model term
from the robot's URDF and inverts the actuator lag the robot YAML states; a
:class:`PlantMismatch` makes the simulator's plant differ from both, so what is learned is
tested against a robot the software does not know exactly:

- ``mass_scale``, ``inertia_scale``: each link's mass and rotational inertia times a factor
  drawn uniformly from ``[low, high]`` (one draw per link, ``seed``: the same plant every run);
- ``lag_scale``: the actuators' first-order lag times a factor (the robot YAML states the
  nominal lag: the DB's 20 ms, the G1's 5 ms);
- ``friction_scale``, ``damping_scale``: every joint's Coulomb friction and viscous damping
  times a factor.

``exact`` (no mismatch) and ``realistic`` (``config/plant/realistic.yaml``: masses and
inertias ±20 %, the lag ×1.5 — the DB's 20 → 30 ms —, friction ×2, damping ×1.5) are shipped
by name; any YAML file of the same form is taken by path.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from puppet_graph.files import package_file

from .errors import SimulationError

#: The shipped mismatches by name (``exact`` is the description itself).
SHIPPED = ('exact', 'realistic')


@dataclass(frozen=True)
class PlantMismatch:
    """How the simulated plant differs from the description (defaults: not at all)."""

    name: str = 'exact'
    mass_scale: tuple[float, float] = (1.0, 1.0)
    inertia_scale: tuple[float, float] = (1.0, 1.0)
    lag_scale: float = 1.0
    friction_scale: float = 1.0
    damping_scale: float = 1.0
    seed: int = 0

    @property
    def exact(self) -> bool:
        return self == PlantMismatch(name=self.name)

    def apply(self, model: Any) -> None:
        """Perturb a compiled ``mujoco.MjModel`` in place (bodies after the world one)."""
        rng = np.random.default_rng(self.seed)
        bodies = model.nbody - 1
        mass = rng.uniform(*self.mass_scale, size=bodies)
        inertia = rng.uniform(*self.inertia_scale, size=bodies)
        model.body_mass[1:] *= mass
        model.body_inertia[1:] *= inertia[:, None]
        model.dof_frictionloss[:] *= self.friction_scale
        model.dof_damping[:] *= self.damping_scale
        if self.lag_scale != 1.0:
            # (humanoid_description.models: a lag's time constant in dynprm[0], else 0)
            if not (model.actuator_dynprm[:, 0] > 0).all():
                raise SimulationError(
                    f'plant mismatch {self.name!r}: lag_scale needs actuators with a lag '
                    '(the robot YAML has actuator_lag 0)'
                )
            model.actuator_dynprm[:, 0] *= self.lag_scale


def _range(value: Any, key: str, source: str) -> tuple[float, float]:
    bounds = [value, value] if not isinstance(value, list) else value
    numbers = all(isinstance(v, int | float) and not isinstance(v, bool) for v in bounds)
    low, high = bounds if numbers and len(bounds) == 2 else (math.nan, math.nan)
    if not (math.isfinite(low) and math.isfinite(high) and 0.0 < low <= high):
        raise SimulationError(
            f'{source}: {key}: expected a factor > 0 or [low, high], got {value!r}'
        )
    return float(low), float(high)


def _factor(value: Any, key: str, source: str, low: float = 0.0) -> float:
    ok = isinstance(value, int | float) and not isinstance(value, bool)
    if not (ok and math.isfinite(value) and (value > low if low > 0 else value >= 0.0)):
        raise SimulationError(f'{source}: {key}: expected a factor >= {low}, got {value!r}')
    return float(value)


def load_mismatch(spec: str) -> PlantMismatch:
    """A shipped mismatch by name (:data:`SHIPPED`) or one read from a YAML file.

    Raises:
        SimulationError: An unknown name, an unreadable file, an unknown key or a bad value (the
            file and key named).
    """
    if spec in ('', 'exact'):
        return PlantMismatch()
    path = (
        package_file('db_sim_robot', f'config/plant/{spec}.yaml') if spec in SHIPPED else None
    ) or Path(spec)
    if not path.is_file():
        raise SimulationError(
            f'plant mismatch {spec!r}: not a shipped one ({", ".join(SHIPPED)}) nor a file'
        )
    source = str(path)
    try:
        data = yaml.safe_load(path.read_text(encoding='utf-8'))
    except (OSError, yaml.YAMLError) as err:
        raise SimulationError(f'{source}: cannot read it: {err}') from None
    known = {f.name for f in fields(PlantMismatch)} - {'name'}
    if not isinstance(data, dict):
        raise SimulationError(f'{source}: expected a mapping of {sorted(known)}')
    unknown = sorted(set(data) - known)
    if unknown:
        raise SimulationError(f'{source}: unknown keys {unknown} (known: {sorted(known)})')
    seed = data.get('seed', 0)
    if not isinstance(seed, int) or isinstance(seed, bool):
        raise SimulationError(f'{source}: seed: expected an integer, got {seed!r}')
    return PlantMismatch(
        name=path.stem if spec not in SHIPPED else spec,
        mass_scale=_range(data.get('mass_scale', 1.0), 'mass_scale', source),
        inertia_scale=_range(data.get('inertia_scale', 1.0), 'inertia_scale', source),
        lag_scale=_factor(data.get('lag_scale', 1.0), 'lag_scale', source, low=1e-9),
        friction_scale=_factor(data.get('friction_scale', 1.0), 'friction_scale', source),
        damping_scale=_factor(data.get('damping_scale', 1.0), 'damping_scale', source),
        seed=seed,
    )
